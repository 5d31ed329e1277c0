"""The progress line of a co-simulation run on stderr: redrawn every 0.25 s on a
terminal, a plain line every 5 s otherwise (decided in the parent process of any engine)."""
from __future__ import annotations

import sys
import time
from typing import Any


def isatty(f: Any) -> bool:
    try:
        return bool(f.isatty())
    except (AttributeError, ValueError):
        return False


class Progress:
    """``show(session)`` when :meth:`due`; ``show(session, final=True)`` at the end."""

    def __init__(self, enabled: bool | None) -> None:
        """``enabled``: None = when stderr is a terminal, True = always (forced), False = never."""
        self.tty = isatty(sys.stderr)
        self.enabled = bool(self.tty if enabled is None else enabled)
        self.next = 0.0
        self.shown = False
        self.perf0 = time.perf_counter()

    @property
    def every_s(self) -> float:
        return 0.25 if self.tty else 5.0

    def start(self) -> None:
        self.perf0 = time.perf_counter()
        self.next = self.perf0 + self.every_s

    def due(self) -> bool:
        return self.enabled and time.perf_counter() >= self.next

    def show(self, s, final: bool = False) -> None:
        el = time.perf_counter() - self.perf0
        t = s.t_s
        sc = s.scorer
        line = (f"[{s.course.name} / {s.run.name}] t = {t:7.1f} s  section "
                f"{min(sc.current + 1, sc.n_sections)}/{sc.n_sections}"
                f"{' done' if sc.current >= sc.n_sections else ''}  "
                f"{t / el if el > 0 else 0:6.1f}x real time")
        if final and sc.outcome:
            line += f"  {sc.outcome}"
        if self.tty:
            sys.stderr.write("\r" + line + ("\n" if final else "\x1b[K"))
        else:
            sys.stderr.write(line + "\n")
        sys.stderr.flush()
        self.shown = True
        self.next = time.perf_counter() + self.every_s
