"""Run a co-simulation session with the instruction-set simulator instead of the RTL.

The same :class:`tb.cosim_core.CosimSession` protocol as the RTL engine: each
plant step the board's inputs are set from the session, the ISS runs exactly
``session.step_cycles`` clocks (on an absolute grid, so an instruction that
ends a few clocks past a step boundary does not make the steps drift), and
the board's outputs go back to the session.

KEY0 (bit 0 of the keys, active low) is SCOMP's reset: while it is held the
ISS and the board's output registers are held in reset and no instruction
runs; when it is released the program starts again from address 0 with its
memory as it was (the RTL does the same).  The board clock keeps running, so
``cycles`` in the result counts every clock of the run, as the RTL's does.
"""
from __future__ import annotations

import time
from typing import Sequence

from scomp.devices import Board
from scomp.iss import Iss
from tb.cosim_core import BoardOutputs, CosimSession


def run_session_iss(session: CosimSession, words: Sequence[int]) -> dict:
    """Run ``session`` to its end with the ISS executing ``words`` (1024 words)."""
    board = Board(clk_hz=session.clk_hz)
    iss = Iss(list(words), board)
    step = session.step_cycles
    target = 0                    # the ISS's cycle count (since its last reset) to run to
    instructions = 0
    resets = 0
    in_reset = False
    wall0 = time.perf_counter()
    try:
        while True:
            inp = session.inputs()
            board.switches = inp.switches
            board.keys = inp.keys
            board.dist = list(inp.dist)
            board.lpos = inp.lpos
            board.rpos = inp.rpos
            board.lvel = inp.lvel
            board.rvel = inp.rvel
            if not inp.keys & 1:                    # KEY0 down: hold SCOMP in reset
                if not in_reset:
                    instructions += iss.instructions
                    resets += 1
                    in_reset = True
                iss.reset()
                board.reset()
                target = 0
            else:
                in_reset = False
                target += step
                iss.run_until(target)
            out = BoardOutputs(board.lvelcmd, board.rvelcmd, board.sonaren,
                               board.view() if session.wants_view() else None)
            if not session.advance(out):
                break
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
