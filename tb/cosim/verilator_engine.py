"""Run a co-simulation session on the Verilator engine: :func:`tb.cosim.rtl_engine.run_session_rtl`
with the board converted by GHDL and built by Verilator (tb/cosim/run_verilator.py).

Everything but the simulator is the GHDL engine's: the same session and plant in this
process, the same link and messages (:class:`tb.cosim.rtl_engine._PlantServer`), the same
cocotb module in the simulator (:mod:`tb.cosim.top_session`, raw GPI timed callbacks every
plant step, so Python never wakes per clock), against tb/hdl/vl_board_sim.v, which has
board_sim's ports. The clock is generated in C++ (tb/hdl/vl_main.cpp: between two plant
steps the clock edges run in a tight loop with no VPI work).

Differences: the board is built per (CLK_HZ, profile, DIVIDER_PHASE) (cached; the
firmware is a run-time plus-argument); no waveforms (``--waves`` asks for GHDL).
"""
from __future__ import annotations

import json
import shutil
import socket
import tempfile
from pathlib import Path

from scomp.errors import UserError
from tb.simulators import verilator
from tb.cosim.rtl_engine import _PlantServer
from tb.cosim.run_rtl import profile_number
from tb.cosim.run_verilator import BOARD_TOP, build_board


def run_session_verilator(session, mif_path: Path, profile: str = "seed") -> dict:
    """Run ``session`` to its end on the Verilator engine with the firmware image
    ``mif_path`` on the board of profile ``profile`` (DIVIDER_PHASE from the session's seed)."""
    if session.waves:
        raise UserError("--waves: the Verilator engine writes no waveforms; use --engine rtl (GHDL)")
    name = build_board(int(session.clk_hz), profile_number(profile), int(session.divider_phase))
    out_dir = Path(session.out_dir).resolve()
    session.out_dir = out_dir
    out_dir.mkdir(parents=True, exist_ok=True)
    hex_file = verilator.mif_to_hex(Path(mif_path), out_dir / ".firmware.hex")
    link_dir = Path(tempfile.mkdtemp(prefix="scomp-cosim-"))   # short: a socket path has ~100 characters
    link = link_dir / "link"
    listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    listener.bind(str(link))
    listener.listen(1)
    server = _PlantServer(session, listener)
    cfg = {"link": str(link), "step_ns": int(session.step_ns), "view_every": int(session._view_every)}
    log = out_dir / "verilator.log"
    limit_s = float(session.time_limit_s) + 60.0
    from scomp.signals import become_subreaper, end_descendants
    become_subreaper()
    interrupted = False
    server.start()
    try:
        verilator.run(
            name, BOARD_TOP, "tb.cosim.top_session",
            plusargs={"clk_hz": int(session.clk_hz), "mem_hex": hex_file.resolve(),
                      "stop_ps": int(limit_s * 1e12)},
            extra_env={"SCOMP_COSIM": json.dumps(cfg), "PYTHONUNBUFFERED": "1",
                       "COCOTB_REWRITE_ASSERTION_FILES": ""},
            results_xml=out_dir / ".results.xml", log_file=log, quiet=True,
        )
    except (RuntimeError, SystemExit):
        pass
    except BaseException:            # SIGINT/SIGTERM (docs/promises.md): no simulator left, plant thread woken
        interrupted = True
        end_descendants(1.0)
        server.interrupt()
        raise
    finally:
        server.closing = True
        try:
            listener.shutdown(socket.SHUT_RDWR)         # wakes a server still waiting to be connected
        except OSError:
            pass
        listener.close()
        server.join(timeout=2.0 if interrupted else 60)
        shutil.rmtree(link_dir, ignore_errors=True)
        hex_file.unlink(missing_ok=True)
    if server.error is not None and not isinstance(server.error, (OSError, ConnectionError)):
        raise server.error
    if server.end is None or server.is_alive():
        tail = log.read_text(errors="replace").strip().splitlines()[-20:] if log.exists() else []
        why = f" ({type(server.error).__name__}: {server.error})" if server.error else ""
        raise UserError(f"the Verilator co-simulation ended without a result{why}; see {log}:\n" + "\n".join(tail))
    sim_ns, wall_s = server.end
    return session.finish(cycles=int(round(sim_ns * 1e-9 * session.clk_hz)), wall_s=wall_s, engine="verilator",
                          extra={"profile": profile})
