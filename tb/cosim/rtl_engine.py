"""Run a co-simulation session on the RTL: the whole DE2 board in GHDL, the plant in Python.

GHDL (with cocotb, :mod:`tb.cosim.top_session`) simulates the board; the session,
with the plant, the scoring and every output file, stays in this process and
runs in a thread while GHDL runs. The two talk over a Unix socket, one small
message each way per plant step, and the plant works one step ahead:

* the plant's motion over step ``n`` uses only the commands observed at the end
  of step ``n - 1`` (the session's zero-order hold), so as soon as those arrive
  this process moves the plant over step ``n`` (:meth:`CosimSession.step_plant`)
  and sends the inputs for step ``n + 1``, while GHDL is simulating step ``n``;
* at the end of step ``n`` the simulator sends the board's outputs and finds the
  inputs for step ``n + 1`` already waiting; this process then takes the outputs
  (:meth:`CosimSession.take_outputs`) and moves the plant over step ``n + 1``.

So the plant's Python time overlaps GHDL's instead of adding to it (cocotb keeps
the GIL while GHDL runs, so a thread in the simulator process could not). The
calls happen in the order of the plain loop (step_plant, take_outputs, ...),
so the run is identical to an engine calling :meth:`CosimSession.advance`.
GHDL's own output goes to ``ghdl.log`` beside the run's results.
"""
from __future__ import annotations

import json
import re
import shutil
import socket
import struct
import tempfile
import threading
from pathlib import Path

from scomp.errors import UserError
from tb.simulators import ghdl
from tb.cosim.session import BoardInputs, BoardOutputs
from tb.cosim.run_rtl import BOARD_BUILD, BOARD_TOP, build_board, profile_number

#: signals dumped with --waves (GHDL --read-wave-opt syntax: one full path a line; GHDL
#: does not expand wildcards in signal names). The board's pins and the plant's ports,
#: what the LCD shows, the CPU (state, PC, AC, IR, FETCH, halt, reset) and the IO bus.
#: The plant has its own VCD. The clock itself is left out: it would be two changes
#: per cycle, most of the file (fetch_o marks every instruction).
WAVE_SIGNALS = "$ version 1.1\n" + "".join(f"/board_sim/{name}\n" for name in (
    "key_i", "sw_i", "rstn_o",
    "pc_o", "ac_o", "ir_o", "fetch_o", "halt_o", "board/cpu/state_pos",
    "board/io_addr", "board/io_data_out", "board/io_data_in", "board/io_cycle", "board/io_write",
    "ledr_o", "ledg_o", *(f"hex{i}_o" for i in range(8)),
    "lcd_on_o", "lcd_rs_o", "lcd_rw_o", "lcd_en_o", "lcd_data_o", "lcd_line1_o", "lcd_line2_o",
    "di_i", "lcount_i", "rcount_i", *(f"echo{i}_ticks_i" for i in range(8)),
    "lvelcmd_o", "rvelcmd_o", "lvel_o", "rvel_o", "lpwm_duty_o", "lpwm_dir_o", "rpwm_duty_o", "rpwm_dir_o",
    "sonaren_o", "sonar_sel_o", "sonar_init_o", "sonar_phase_o", "sonar_active_o", "sonar_pings_o"))

# ---------------------------------------------------------------- the link's messages
#: to the simulator: the run ended with the step just simulated (1) or not (0), then
#: the inputs for the next step in board_sim's port order (tb.cosim.top_session._INPUT_PORTS):
#: LCOUNT, RCOUNT, ECHO0..7 ticks, KEYS, SWITCHES, DI
TO_SIM = struct.Struct("<BII8HBIH")
#: from the simulator, at the end of each step: kind, LVELCMD, RVELCMD (raw words),
#: LPWM, RPWM (signed drives), LVEL, RVEL (words), SONAREN, SONAR_SEL, SONAR_PHASE,
#: SONAR_ACTIVE, SONAR_PINGS; kind VIEW is followed by a 4-byte length and the view as JSON
FROM_SIM = struct.Struct("<BHHhhHHBBHBH")
OUTPUTS, VIEW, END = 0, 1, 2
#: after END: the simulated time (ns) and the loop's wall time (s)
END_INFO = struct.Struct("<dd")
VIEW_LEN = struct.Struct("<I")


def pack_inputs(inp: BoardInputs, ended: bool) -> bytes:
    return TO_SIM.pack(1 if ended else 0, inp.lcount & 0xFFFFFFFF, inp.rcount & 0xFFFFFFFF,
                       *(v & 0xFFFF for v in inp.echo_ticks), inp.keys & 0xF, inp.switches & 0x3FFFF,
                       inp.di & 0x7FF)


def unpack_outputs(msg: tuple, view: dict | None) -> BoardOutputs:
    """A FROM_SIM message (less its kind) as the session's BoardOutputs."""
    lcmd, rcmd, lpwm, rpwm, lvel, rvel, en, sel, phase, active, pings = msg
    return BoardOutputs(lcmd, rcmd, lpwm, rpwm, lvel, rvel, en, sel, phase, bool(active), pings, view)


def recv_exact(sock: socket.socket, n: int) -> bytes:
    """``n`` bytes, or ConnectionError when the other side has gone."""
    data = sock.recv(n, socket.MSG_WAITALL)
    while len(data) < n:
        more = sock.recv(n - len(data), socket.MSG_WAITALL)
        if not more:
            raise ConnectionError("the co-simulation link closed")
        data += more
    return data


class _PlantServer(threading.Thread):
    """Serves one session to the simulator over the link (see the module docstring)."""

    def __init__(self, session, listener: socket.socket) -> None:
        super().__init__(name="cosim-plant", daemon=True)
        self.session = session
        self.listener = listener
        self.end: tuple[int, float] | None = None      # the simulator's (sim_ns, wall_s) at the end
        self.error: BaseException | None = None
        self.closing = False
        self.conn: socket.socket | None = None

    def interrupt(self) -> None:
        """Wake the thread from a blocking receive (the run was interrupted)."""
        self.closing = True
        conn = self.conn
        if conn is not None:
            try:
                conn.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass

    def run(self) -> None:
        try:
            conn, _ = self.listener.accept()
        except OSError as e:            # closed: the simulator never connected
            if not self.closing:
                self.error = e
            return
        self.conn = conn
        try:
            with conn:
                self._serve(conn)
        except BaseException as e:      # reported by run_session_rtl
            self.error = e

    def _serve(self, conn: socket.socket) -> None:
        s = self.session
        conn.sendall(pack_inputs(s.inputs(), False))
        running = s.step_plant()                        # the plant over step 0
        nxt = s.peek_inputs()
        conn.sendall(pack_inputs(nxt, not running))     # step 1's inputs, or: the run ends with step 0
        while True:
            kind, *outs = FROM_SIM.unpack(recv_exact(conn, FROM_SIM.size))
            if kind == END:
                self.end = END_INFO.unpack(recv_exact(conn, END_INFO.size))
                return
            view = None
            if kind == VIEW:
                (n,) = VIEW_LEN.unpack(recv_exact(conn, VIEW_LEN.size))
                view = json.loads(recv_exact(conn, n))
            s.take_outputs(unpack_outputs(outs, view))
            if s.ended:
                continue                                # the simulator sends END next
            s.inputs_applied(nxt)                       # the simulator is applying them now
            running = s.step_plant()
            nxt = s.peek_inputs()
            conn.sendall(pack_inputs(nxt, not running))


_EMPTY_TIME = re.compile(rb"#[0-9]+\n(?=#)")


def compact_vcd(path: Path, chunk: int = 1 << 23) -> None:
    """Drop the time stamps GHDL writes for time steps in which no dumped signal
    changed (one at every clock edge: half the file at 100 kHz, the clock not
    being dumped). Rewrites ``path`` in place (through a temporary file)."""
    tmp = path.with_name(path.name + ".tmp")
    with open(path, "rb") as src, open(tmp, "wb") as dst:
        carry = b""
        while True:
            block = src.read(chunk)
            data = carry + block
            if not block:
                dst.write(data)                       # the last time stamp stays: the dump's end
                break
            cut = data.rfind(b"\n#")                  # the last time stamp waits for what follows it
            if cut < 0:
                carry = data
                continue
            dst.write(_EMPTY_TIME.sub(b"", data[:cut + 2])[:-1])
            carry = data[cut + 1:]
    tmp.replace(path)


def run_session_rtl(session, mif_path: Path, profile: str = "seed") -> dict:
    """Run ``session`` to its end on the RTL with the firmware image ``mif_path``
    on the board of profile ``profile`` (DIVIDER_PHASE from the session's seed)."""
    from scomp.signals import become_subreaper, end_descendants
    become_subreaper()          # `ghdl -r` runs the simulation as its own child: keep it ours
    try:
        build_board()
    except BaseException:       # SIGINT/SIGTERM during the build: no compiler left running
        end_descendants(1.0)
        raise
    out_dir = Path(session.out_dir).resolve()
    session.out_dir = out_dir  # the simulator runs in the build folder
    out_dir.mkdir(parents=True, exist_ok=True)
    link_dir = Path(tempfile.mkdtemp(prefix="scomp-cosim-"))   # short: a socket path has ~100 characters
    link = link_dir / "link"
    listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    listener.bind(str(link))
    listener.listen(1)
    server = _PlantServer(session, listener)
    cfg = {"link": str(link), "step_ns": int(session.step_ns), "view_every": int(session._view_every)}
    vcd = wave_opt = None
    if session.waves:
        vcd = out_dir / "rtl.vcd"
        wave_opt = out_dir / ".waves.opt"
        wave_opt.write_text(WAVE_SIGNALS)
    log = out_dir / "ghdl.log"
    limit_s = float(session.time_limit_s) + 60.0
    interrupted = False
    server.start()
    try:
        ghdl.run(
            BOARD_BUILD,
            BOARD_TOP,
            "tb.cosim.top_session",
            # SCOMP's state signal only when it is dumped (it costs about 4 % of GHDL's time)
            parameters={"CLK_HZ": session.clk_hz, "MEM_INIT_FILE": str(Path(mif_path).resolve()),
                        "BOARD_PROFILE": profile_number(profile),
                        "DIVIDER_PHASE": int(session.divider_phase),
                        "WAVE_STATE": bool(session.waves)},
            # no pytest assertion rewriting in the simulator: cocotb applies it to every
            # module imported by default, which made Python code there about 3 x slower
            extra_env={"SCOMP_COSIM": json.dumps(cfg), "PYTHONUNBUFFERED": "1",
                       "COCOTB_REWRITE_ASSERTION_FILES": ""},
            stop_time=f"{int(limit_s * 1000)}ms",
            vcd=vcd,
            wave_opt=wave_opt,
            results_xml=out_dir / ".results.xml",
            log_file=log,
            quiet=True,
        )
    except (RuntimeError, SystemExit):
        pass
    except BaseException:
        # SIGINT/SIGTERM (docs/promises.md): subprocess killed only the `ghdl -r`
        # driver; end the simulation it started too, and wake the plant thread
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
        if wave_opt is not None:
            wave_opt.unlink(missing_ok=True)
    if server.error is not None and not isinstance(server.error, (OSError, ConnectionError)):
        raise server.error                              # the session's own error (a bug, a UserError)
    if server.end is None or server.is_alive():
        tail = log.read_text(errors="replace").strip().splitlines()[-20:] if log.exists() else []
        why = f" ({type(server.error).__name__}: {server.error})" if server.error else ""
        raise UserError(f"the RTL co-simulation ended without a result{why}; see {log}:\n" + "\n".join(tail))
    if vcd is not None and vcd.exists():
        compact_vcd(vcd)
    sim_ns, wall_s = server.end
    return session.finish(cycles=int(round(sim_ns * 1e-9 * session.clk_hz)), wall_s=wall_s, engine="rtl",
                          extra={"profile": profile})
