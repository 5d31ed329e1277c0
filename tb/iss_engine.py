"""Run a co-simulation session with the instruction-set simulator instead of the RTL.

The same :class:`tb.cosim_core.CosimSession` protocol as the RTL engine: each
plant step of ``session.step_cycles`` clocks the board's inputs are set from
the session, the ISS runs, and the board's outputs at the step's end go back
to the session.

Steps are cut exactly where the RTL cuts them.  The ISS runs whole
instructions, and the last one of a step may run a few clocks past the
boundary, so the IO bus is watched: an IN or OUT whose strobe falls in the
next step first closes the step (the outputs as they are then go to the
session, the plant steps, the next inputs are applied) and only then reads or
writes.  So an IN strobed in the next step sees the next step's inputs and
an OUT strobed there counts for the next step.

Where is the boundary in cycles?  Step ``n`` ends at simulated time
``n * step_s`` = ``n * step_cycles`` clock periods.  On the RTL (the clock
generated in ``tb/hdl/board_sim.vhd``, rising edges half a period in, and
SCOMP's first FETCH one clock after that) cycle ``c`` in the architecture's
numbering (0 = the first FETCH after reset) ends at the edge at
``(c + 2.5)`` periods, where IN data is latched and OUT data is taken: so the
strobes of cycles ``n * step_cycles - 2`` and later fall after the boundary
(:data:`RTL_CYCLE_LAG`).  With that, ISS and RTL co-simulations of the demo
give byte-identical trajectories (checked by
``tests/test_sim_cli.py::test_iss_and_rtl_engines_agree``).

KEY0 (bit 0 of the keys, active low) is SCOMP's reset: while it is held the
ISS and the board's output registers are held in reset and no instruction
runs; when it is released the program starts again from address 0 with its
memory as it was (the RTL does the same), its clock count from 0, and the
step grid with it.  The board clock keeps running, so ``cycles`` in the result
counts every clock of the run (steps x step_cycles), as the RTL's does.
"""
from __future__ import annotations

import time
from typing import Sequence

from scomp.devices import Board
from scomp.iss import Iss
from tb.cosim_core import BoardInputs, BoardOutputs, CosimSession


#: Clocks between the RTL's time 0 and the end of the ISS's cycle -1 (see above):
#: a strobe in cycle ``>= boundary - RTL_CYCLE_LAG`` belongs to the next step.
RTL_CYCLE_LAG = 2


class _RunEnded(Exception):
    """The session said the run is over (raised from inside an IO access)."""


class _SteppedBus:
    """The board on SCOMP's IO bus, closing plant steps at their exact cycle."""

    def __init__(self, session: CosimSession, board: Board) -> None:
        self.session = session
        self.board = board
        self.step = session.step_cycles
        self.boundary = self.step            # the step ends at the ISS's cycle boundary - RTL_CYCLE_LAG
        self.apply(session.inputs())

    def apply(self, inp: BoardInputs) -> None:
        b = self.board
        b.switches = inp.switches
        b.keys = inp.keys
        b.dist = list(inp.dist)
        b.lpos = inp.lpos
        b.rpos = inp.rpos
        b.lvel = inp.lvel
        b.rvel = inp.rvel

    def close_step(self) -> None:
        """Outputs now -> session; the plant steps; the next inputs go on the board."""
        b = self.board
        s = self.session
        out = BoardOutputs(b.lvelcmd, b.rvelcmd, b.sonaren, b.view() if s.wants_view() else None)
        if not s.advance(out):
            raise _RunEnded
        self.boundary += self.step
        self.apply(s.inputs())

    # ------------------------------------------------------------ IoBus
    def io_read(self, addr: int, cycle: int) -> int:
        while cycle >= self.boundary - RTL_CYCLE_LAG:
            self.close_step()
        return self.board.io_read(addr, cycle)

    def io_write(self, addr: int, value: int, cycle: int) -> None:
        while cycle >= self.boundary - RTL_CYCLE_LAG:
            self.close_step()
        self.board.io_write(addr, value, cycle)


def run_session_iss(session: CosimSession, words: Sequence[int]) -> dict:
    """Run ``session`` to its end with the ISS executing ``words`` (1024 words)."""
    board = Board(clk_hz=session.clk_hz)
    bus = _SteppedBus(session, board)
    iss = Iss(list(words), bus)
    instructions = 0
    resets = 0
    in_reset = False
    wall0 = time.perf_counter()
    try:
        while True:
            if not board.keys & 1:                  # KEY0 down: hold SCOMP in reset
                if not in_reset:
                    instructions += iss.instructions
                    resets += 1
                    in_reset = True
                iss.reset()
                board.reset()
                bus.boundary = 0                    # so this step closes at once...
                bus.close_step()                    # ...and the next one ends step_cycles after release
                continue
            in_reset = False
            end = bus.boundary
            iss.run_until(end - RTL_CYCLE_LAG)
            if bus.boundary == end:                 # no IO past the boundary closed it already
                bus.close_step()
    except _RunEnded:
        pass
    except KeyboardInterrupt:
        session.finish(cycles=session.cycle, wall_s=time.perf_counter() - wall0, engine="iss",
                       extra={"instructions": instructions + iss.instructions})
        raise
    wall = time.perf_counter() - wall0
    instructions += iss.instructions
    return session.finish(cycles=session.cycle, wall_s=wall, engine="iss",
                          extra={"instructions": instructions, "resets": resets,
                                 "instructions_per_s": round(instructions / wall) if wall > 0 else None,
                                 "halted": iss.halted, "pc": iss.pc})
