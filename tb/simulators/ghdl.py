"""GHDL through the cocotb runner: back-end choice, per-design build folders, locking.

Every bench (pytest's and the ``scomp`` command's) builds and runs through
:func:`build` and :func:`run`, so the VHDL standard flags, the back end and the
build folders are decided in one place.

* Back end: ``$GHDL_BACKEND`` when set, otherwise ``llvm`` when Debian's
  ``ghdl-llvm`` is installed (it simulates several times faster), else ``mcode``.
* Build folders: ``build/ghdl/<backend>/<name>``; one per design and parameter
  set, so benches can run side by side (pytest -n). A file lock serialises
  builds of the same folder across processes (``scomp batch``).
* ``--std=08`` goes to both the build and the run (the runner's build_args do
  not reach ``ghdl -r``).
* A bench's ``extra_env`` wins over the caller's environment (:func:`runner_test`);
  ``waves=`` dumps FST, GHW or VCD by the file's suffix (:func:`wave_plusargs`).
* Public cocotb API only (``cocotb_tools.runner``: ``build``, ``test`` with
  ``test_args``, ``plusargs``, ``extra_env``); cocotb is pinned to the tested
  minor in pyproject.toml.
"""
from __future__ import annotations

import os
import shutil
import threading
from collections.abc import Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path

from scomp.util.errors import UserError
from scomp.util.fileio import build_lock
from scomp.util.resources import build_root, data, package_dir

RTL = data("rtl")
TB_HDL = package_dir("tb") / "hdl"

#: the files of entity scomp, in analysis order (the benches add their top)
SCOMP_FILES = ("scomp_pkg.vhd", "mif_pkg.vhd", "scomp_ram.vhd", "lpm_mult16.vhd", "lpm_divide16.vhd",
               "lpm_clshift16.vhd", "scomp.vhd")
BUILD = build_root() / "ghdl"
STD_ARGS = ["--std=08", "-frelaxed"]


def available_backends() -> list[str]:
    """The GHDL back ends installed here (``mcode``, ``llvm``, ``gcc``)."""
    found = []
    for name in ("mcode", "llvm", "gcc"):
        if shutil.which(f"ghdl-{name}") or Path(f"/usr/lib/ghdl/{name}").is_dir():
            found.append(name)
    if not found and shutil.which("ghdl"):
        found.append("default")
    return found


def backend() -> str:
    """The back end to use: $GHDL_BACKEND, else llvm when present, else mcode."""
    env = os.environ.get("GHDL_BACKEND")
    if env:
        return env
    have = available_backends()
    if not have:
        raise UserError(
            "GHDL not found: run `make setup` (as root it installs Debian's ghdl), "
            "or install it yourself, e.g. `sudo apt-get install ghdl ghdl-llvm`"
        )
    return "llvm" if "llvm" in have else have[0]


def _select_backend() -> str:
    name = backend()
    if name != "default":
        os.environ["GHDL_BACKEND"] = name
    return name


def rtl(*names: str) -> list[Path]:
    """Paths of files in rtl/ (``"scomp.vhd"``) or tb/hdl/ (``"tb/..."``)."""
    out = []
    for n in names:
        p = TB_HDL / n[3:] if n.startswith("tb/") else RTL / n
        if not p.exists():
            raise FileNotFoundError(p)
        out.append(p)
    return out


def _locked(folder: Path):
    """One build of ``folder`` at a time (scomp.util.fileio.build_lock: the one lock)."""
    return build_lock(folder)


def build_dir(name: str) -> Path:
    return BUILD / backend() / name


def build(name: str, toplevel: str, sources: Sequence[Path], *, quiet: bool = False,
          stamp: str | None = None) -> Path:
    """Analyse and elaborate ``toplevel`` into build/ghdl/<backend>/<name>; return that folder.

    With ``quiet`` GHDL's output goes to ``build.log`` in that folder; a failed
    build raises :class:`UserError` naming the log and quoting its end.
    ``stamp`` (e.g. a digest of the sources): the build is skipped when the
    folder's ``.stamp`` holds it, checked and written INSIDE the build lock, so
    processes building one design at once compile it once.
    """
    from cocotb_tools.runner import get_runner

    _select_backend()
    folder = build_dir(name)
    with _locked(folder):
        stamp_file = folder / ".stamp"
        if stamp is not None and stamp_file.exists() and stamp_file.read_text() == stamp \
                and any(folder.glob("*.cf")):
            return folder
        stamp_file.unlink(missing_ok=True)
        runner = get_runner("ghdl")
        log = folder / "build.log"
        try:
            runner.build(
                sources=[str(s) for s in sources],
                hdl_toplevel=toplevel,
                build_args=STD_ARGS,
                build_dir=str(folder),
                log_file=str(log) if quiet else None,
            )
        except RuntimeError as e:
            tail = log.read_text(errors="replace").strip().splitlines()[-15:] if quiet and log.exists() else []
            raise UserError(f"GHDL could not build {toplevel} ({e}); see {log}:\n" + "\n".join(tail)) from None
        if stamp is not None:
            stamp_file.write_text(stamp)
    return folder


#: the variables :func:`_bench_env_first` holds out of ``os.environ``: name -> [runs holding it,
#: the caller's value (None: it had none)], changed under _HELD_LOCK only
_HELD: dict[str, list] = {}
_HELD_LOCK = threading.Lock()


@contextmanager
def _bench_env_first(env: Mapping[str, str]):
    """Take the bench's variable names out of ``os.environ`` for the duration of a run.

    Runs at once in threads (``scomp sim --jobs``) share one ``os.environ``: the first
    run to hold a name takes it out, the last to let it go puts the caller's value back,
    so no run sees it restored under it (cocotb's runner copies ``os.environ`` as it
    starts) and ``os.environ`` changes only when no run of the same names is starting."""
    names = list(dict.fromkeys(env))
    with _HELD_LOCK:
        for k in names:
            held = _HELD.setdefault(k, [0, None])
            if held[0] == 0:
                held[1] = os.environ.pop(k, None)
            held[0] += 1
    try:
        yield
    finally:
        with _HELD_LOCK:
            for k in names:
                held = _HELD[k]
                held[0] -= 1
                if held[0] == 0:
                    if held[1] is not None:
                        os.environ[k] = held[1]
                    del _HELD[k]


def runner_test(runner, bench_env: Mapping[str, str], **test_kwargs) -> Path:
    """``runner.test(**test_kwargs)`` with the bench's variables (``bench_env``) winning.

    cocotb 2.1's runner copies ``extra_env`` and then updates it with
    ``os.environ``, so a variable the user set (``DIFF_SEED=7 pytest ...``) beat
    the value a bench passes for one run (tests/hdl/test_scomp_lockstep.py gives each
    program its own DIFF_SEED: with DIFF_SEED in the shell every program after
    the first was checked against the wrong one). The runner has no public way
    to change that order, so the bench's names are left out of ``os.environ``
    while ``runner.test`` builds the simulator's environment (they are put
    back after); only public API is used. tests/hdl/test_ghdl.py fails if the
    user's variable wins again. ``test_kwargs["extra_env"]`` must hold
    ``bench_env``. Used by :func:`run` and tb/simulators/verilator.py.
    """
    with _bench_env_first(bench_env):
        return runner.test(**test_kwargs)


def wave_plusargs(waves: Path, wave_opt: Path | None = None) -> list[str]:
    """GHDL's run options that dump the waves to ``waves``: FST for ``.fst``, GHW for
    ``.ghw``, else VCD; only the signals listed in ``wave_opt`` when given."""
    path = Path(waves).resolve()
    kind = {".fst": "fst", ".ghw": "wave"}.get(path.suffix, "vcd")
    args = [f"--{kind}={path}"]
    if wave_opt is not None:
        args.append(f"--read-wave-opt={Path(wave_opt).resolve()}")
    return args


def run(
    name: str,
    toplevel: str,
    test_module: str,
    *,
    parameters: Mapping[str, object] | None = None,
    testcase: str | Sequence[str] | None = None,
    test_filter: str | None = None,
    extra_env: Mapping[str, str] | None = None,
    stop_time: str | None = None,
    waves: Path | None = None,
    wave_opt: Path | None = None,
    results_xml: Path | None = None,
    log_file: Path | None = None,
    quiet: bool = False,
) -> Path:
    """Run the cocotb ``test_module`` against the design built by :func:`build`.

    Returns the results XML. Under pytest a failing cocotb test fails the
    pytest test (the runner raises). ``testcase`` names cocotb tests (the
    runner's matching); ``test_filter`` is a regular expression on the tests'
    full names (``@cocotb.parametrize`` adds ``/name=value`` to them).
    ``extra_env`` is the bench's: it wins over the caller's environment
    (:func:`runner_test`). ``stop_time`` (e.g. ``"10ms"``) is a backstop so a
    hung bench ends; ``waves`` dumps the waveforms there (FST for ``.fst``,
    VCD for ``.vcd``: :func:`wave_plusargs`),
    limited to the signals listed in ``wave_opt`` when given. ``log_file``
    takes the simulator's whole output instead of the terminal.
    """
    from cocotb_tools.runner import get_runner

    _select_backend()
    folder = build_dir(name)
    plusargs: list[str] = []
    if stop_time:
        plusargs.append(f"--stop-time={stop_time}")
    if waves is not None:
        plusargs += wave_plusargs(waves, wave_opt)
    # defaults (the caller's environment may override them), then the bench's own variables
    env = {"COCOTB_TRUST_INERTIAL_WRITES": "1"}
    if quiet:
        env.setdefault("COCOTB_LOG_LEVEL", "WARNING")
    env.update(extra_env or {})
    if results_xml is None:
        results_xml = folder / f"{test_module.rsplit('.', 1)[-1]}.{os.getpid()}.results.xml"
    return runner_test(
        get_runner("ghdl"), dict(extra_env or {}),
        hdl_toplevel=toplevel,
        hdl_toplevel_lang="vhdl",
        test_module=test_module,
        testcase=testcase,
        test_filter=test_filter,
        test_args=list(STD_ARGS),
        plusargs=plusargs,
        parameters=dict(parameters or {}),
        extra_env=env,
        build_dir=str(folder),
        test_dir=str(folder),
        results_xml=str(Path(results_xml).resolve()),
        log_file=str(Path(log_file).resolve()) if log_file is not None else None,
    )
