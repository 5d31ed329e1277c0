"""Progress and logging of the ``scomp`` commands (docs/cli.md, "Progress and logging").

* :func:`configure_logging`: the loggers of the three packages (``scomp``, ``tb``,
  ``robot_model``: every module below the command line logs through
  ``logging.getLogger(__name__)``, a command through :func:`get_logger`) on stderr;
  ``-q`` shows warnings and errors only, ``-v`` adds debug lines and the logger's name.
  Results (tables, JSON lines) are not logged: the commands print them to stdout.
* :class:`Progress`: one long task (a run's robot seconds, a batch's jobs).
  On a terminal, a tqdm bar with the ETA on stderr; when stderr is not a
  terminal, a plain line every :data:`PLAIN_EVERY_S` seconds instead::

      sim Right Wall: 12.0/240 s robot time, 0:41 elapsed, ETA 13:40

  Nothing with ``-q``.  A ``poll`` function (e.g. the session's simulated
  time) is read by a thread of the progress itself, so the loop that does the
  work never calls into it.
"""
from __future__ import annotations

import logging
import sys
import threading
import time
from typing import Callable, TextIO

#: seconds between two plain progress lines (stderr not a terminal)
PLAIN_EVERY_S = 30.0
#: seconds between two refreshes of a bar fed by ``poll``
BAR_EVERY_S = 0.25

LOGGER = "scomp"
#: the packages whose modules log (``logging.getLogger(__name__)``): one handler each
PACKAGES = ("scomp", "tb", "robot_model")
QUIET, NORMAL, VERBOSE = -1, 0, 1


class _StderrHandler(logging.Handler):
    """Log lines on the current ``sys.stderr``, above any progress bar."""

    def emit(self, record: logging.LogRecord) -> None:
        try:
            msg = self.format(record)
            stream = sys.stderr
            if Progress.active:
                from tqdm import tqdm
                tqdm.write(msg, file=stream)
            else:
                stream.write(msg + "\n")
                stream.flush()
        except Exception:                      # a closed stderr must not end the command
            self.handleError(record)


_verbosity = NORMAL


def _roots() -> list[logging.Logger]:
    """The packages' loggers, each with its stderr handler (set up on first use)."""
    logs = [logging.getLogger(name) for name in PACKAGES]
    for log in logs:
        if not any(isinstance(h, _StderrHandler) for h in log.handlers):
            h = _StderrHandler()
            h.setFormatter(logging.Formatter("%(message)s"))
            log.addHandler(h)
            log.propagate = False
            log.setLevel(logging.INFO)
    return logs


def configure_logging(verbosity: int = NORMAL) -> None:
    """``verbosity``: :data:`QUIET` (-q: warnings only, no progress),
    :data:`NORMAL`, :data:`VERBOSE` (-v: debug lines too)."""
    global _verbosity
    _verbosity = verbosity
    fmt = "%(name)s: %(message)s" if verbosity >= VERBOSE else "%(message)s"
    for log in _roots():
        log.setLevel(logging.WARNING if verbosity <= QUIET else logging.DEBUG if verbosity >= VERBOSE
                     else logging.INFO)
        for h in log.handlers:
            if isinstance(h, _StderrHandler):
                h.setFormatter(logging.Formatter(fmt))


def get_logger(name: str) -> logging.Logger:
    """The logger of one tool (``scomp.<name>``), set up on first use."""
    _roots()
    return logging.getLogger(f"{LOGGER}.{name}")


def quiet() -> bool:
    return _verbosity <= QUIET


def hms(seconds: float | None) -> str:
    """``m:ss`` (or ``h:mm:ss``), ``?`` when unknown."""
    if seconds is None or seconds != seconds or seconds < 0 or seconds == float("inf"):
        return "?"
    s = int(round(seconds))
    h, m = divmod(s // 60, 60)
    return f"{h}:{m:02d}:{s % 60:02d}" if h else f"{m}:{s % 60:02d}"


def _isatty(stream: TextIO) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


def _size(stream: TextIO) -> tuple[int, int]:
    import os
    try:
        return tuple(os.get_terminal_size(stream.fileno()))   # type: ignore[return-value]
    except (AttributeError, ValueError, OSError):
        return 0, 0


class Progress:
    """One long task of ``total`` units, ``n`` done so far (see the module).

    ``unit``: how a plain line names the units (``"s robot time"``,
    ``"runs"``); ``decimals``: digits of ``n`` shown; ``poll``: a function
    returning ``n``, read every :data:`BAR_EVERY_S` (a bar) or before each
    plain line; ``enabled``: None = unless ``-q``; ``stream``: default stderr.
    ``position``: the bar's line below the cursor (tqdm's), so that tasks running
    at once (``scomp sim --jobs``) each have their own; ``leave``: the bar stays on
    the screen when it closes (tasks at once: False, each says its end in a log line).
    """

    active = 0                     # bars open now (log lines are written above them)
    _lock = threading.Lock()

    def __init__(self, desc: str, total: float, unit: str, *, decimals: int = 0,
                 poll: Callable[[], float] | None = None, enabled: bool | None = None,
                 stream: TextIO | None = None, plain_every_s: float = PLAIN_EVERY_S,
                 position: int | None = None, leave: bool = True) -> None:
        self.desc, self.total, self.unit, self.decimals = desc, float(total), unit, decimals
        self.poll = poll
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = (not quiet()) if enabled is None else enabled
        self.plain_every_s = plain_every_s
        self.n = 0.0
        self.t0 = time.monotonic()
        self._next_plain = self.t0 + plain_every_s
        self._bar = None
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        if not self.enabled:
            return
        if _isatty(self.stream):
            from tqdm import tqdm
            d = self.decimals
            cols, rows = _size(self.stream)            # a terminal of unknown size: 100 x 24
            sized = cols > 0 and rows > 0
            self._bar = tqdm(total=self.total, desc=desc, file=self.stream, dynamic_ncols=sized,
                             ncols=None if sized else 100, nrows=None if sized else 24,
                             position=position, leave=leave,
                             bar_format="{l_bar}{bar}| {n:.%df}/{total:.0f} %s [{elapsed}<{remaining}]"
                             % (d, unit))
            with Progress._lock:
                Progress.active += 1
        if poll is not None or self._bar is None:
            self._thread = threading.Thread(target=self._tick, name=f"progress {desc}", daemon=True)
            self._thread.start()

    # ---------------------------------------------------------------- feeding
    def update_to(self, n: float) -> None:
        """``n`` units are done."""
        self.n = float(n)
        if self._bar is not None:
            self._bar.n = min(self.n, self.total) if self.total else self.n
            self._bar.refresh()

    def advance(self, k: float = 1) -> None:
        self.update_to(self.n + k)

    def write(self, line: str, file: TextIO | None = None) -> None:
        """Print ``line`` (default on stdout) above the bar."""
        out = file if file is not None else sys.stdout
        if self._bar is not None:
            from tqdm import tqdm
            tqdm.write(line, file=out)
        else:
            out.write(line + "\n")
        out.flush()

    # ---------------------------------------------------------------- output
    def plain_line(self) -> str:
        el = time.monotonic() - self.t0
        eta = el * (self.total - self.n) / self.n if self.n > 0 else None
        return (f"{self.desc}: {self.n:.{self.decimals}f}/{self.total:g} {self.unit}, "
                f"{hms(el)} elapsed, ETA {hms(eta)}")

    def _tick(self) -> None:
        every = BAR_EVERY_S if self._bar is not None else min(1.0, self.plain_every_s)
        while not self._stop.wait(every):
            if self.poll is not None:
                try:
                    self.update_to(self.poll())
                except Exception:              # the task's state mid-change: next time
                    continue
            if self._bar is None and time.monotonic() >= self._next_plain:
                self._next_plain += self.plain_every_s
                try:
                    self.stream.write(self.plain_line() + "\n")
                    self.stream.flush()
                except (OSError, ValueError):
                    return

    def close(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(2.0)
            self._thread = None
        if self._bar is not None:
            if self.poll is not None:
                try:
                    self.update_to(self.poll())
                except Exception:
                    pass
            self._bar.close()
            self._bar = None
            with Progress._lock:
                Progress.active -= 1

    def __enter__(self) -> "Progress":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
