"""cocotb side of the co-simulation (runs inside GHDL; pytest never imports it).

The session (the plant, scoring, outputs) runs in the parent process
(:mod:`tb.cosim.rtl_engine`, which explains the link and why). This coroutine
connects to it through the Unix socket named in ``$SCOMP_COSIM``, applies the
inputs it sends to ``board_sim``'s ports, lets GHDL run one plant step on its
own (the clock is generated in VHDL, so no Python runs per clock or per bus
cycle), sends back the board's outputs, and so on until the parent says the
run has ended.

Python's share of each 5 ms step is what keeps GHDL waiting, so each step is
a raw GPI timed callback (:class:`_PlantSteps`, one trigger for the whole
run: an ``await Timer`` per step resumes the coroutine through cocotb's
scheduler, measured 10-40 us a step against 0-5 us), the ports are read and
written through cocotb's raw GPI handles (``handle._handle``: a
``.value`` read builds a LogicArray and a write re-checks the range, 2-3 us
each; the raw calls are what those do underneath, with the same write action
as ``COCOTB_TRUST_INERTIAL_WRITES=1``), an input port is written only when its
value changes, and the display is read, decoded and sent only when board_sim's
count of display changes (``view_changes_o``) moved since the last sample (the
session records a view only when it changes, so not sending an unchanged one
is the same).
"""
from __future__ import annotations

import json
import os
import socket
import time

import cocotb
from cocotb import simulator
from cocotb.triggers import GPITrigger, Timer
from cocotb.utils import get_sim_steps, get_sim_time

from tb.cosim.rtl_engine import END, END_INFO, FROM_SIM, OUTPUTS, TO_SIM, VIEW, VIEW_LEN, recv_exact

#: cocotb's write action for a plain (inertial) deposit, as ``handle.value = v`` uses it
_DEPOSIT = 0

#: the input ports in the order of rtl_engine.TO_SIM (after its "ended" flag)
_INPUT_PORTS = ("lcount_i", "rcount_i", *(f"echo{i}_ticks_i" for i in range(8)), "key_i", "sw_i", "di_i")
#: the output ports read at the end of every step (rtl_engine.FROM_SIM after its kind;
#: the two PWMs as duty and direction, turned into signed drives)
_OUTPUT_PORTS = ("lvelcmd_o", "rvelcmd_o", "lpwm_duty_o", "lpwm_dir_o", "rpwm_duty_o", "rpwm_dir_o",
                 "lvel_o", "rvel_o", "sonaren_o", "sonar_sel_o", "sonar_phase_o", "sonar_active_o",
                 "sonar_pings_o")


class _Inputs:
    """The board's input ports, each written only when its value changes."""

    def __init__(self, dut) -> None:
        self.handles = [getattr(dut, n)._handle for n in _INPUT_PORTS]
        self.last: list[int | None] = [None] * len(_INPUT_PORTS)

    def apply(self, values) -> None:
        last = self.last
        for i, v in enumerate(values):
            if last[i] != v:
                self.handles[i].set_signal_val_int(_DEPOSIT, v)
                last[i] = v


class _View:
    """read_view(dut) when the display changed since the last call, else None
    (board_sim counts the changes of its display ports in view_changes_o)."""

    def __init__(self, dut) -> None:
        from tb.models.board_view import read_view

        self.dut = dut
        self.read_view = read_view
        self.changes = dut.view_changes_o._handle.get_signal_val_binstr
        self.last: str | None = None

    def changed(self) -> dict | None:
        n = self.changes()
        if n == self.last:
            return None
        self.last = n
        return self.read_view(self.dut)


class _PlantSteps(GPITrigger):
    """Fires when ``step()`` returns False: until then it is called every
    ``step_ns`` of simulated time from a raw GPI timed callback, outside the
    scheduler (as cocotb's own Timer registers its callback). An exception in
    ``step()`` ends the steps and is raised by :meth:`result`."""

    def __init__(self, step_ns: int, step) -> None:
        super().__init__()
        self._sim_steps = get_sim_steps(step_ns, "ns")
        self._step_fn = step
        self.error: BaseException | None = None

    def _prime(self) -> None:
        self._cbhdl = simulator.register_timed_callback(self._sim_steps, self._tick)

    def _tick(self) -> None:
        try:
            more = self._step_fn()
        except BaseException as e:      # raised in the coroutine by result()
            self.error = e
            more = False
        if more:
            self._cbhdl = simulator.register_timed_callback(self._sim_steps, self._tick)
        else:
            self._cbhdl = None
            self._react()

    def _unprime(self) -> None:
        if self._cbhdl is not None:
            self._cbhdl.deregister()
            self._cbhdl = None

    def result(self) -> None:
        if self.error is not None:
            raise self.error


@cocotb.test()
async def cosim(dut):
    try:
        await _cosim(dut)
    finally:
        # end on a Timer, never right after an edge of the VHDL clock, even on
        # failure: otherwise GHDL 2.0 can keep simulating until --stop-time
        await Timer(1, unit="ns")


async def _cosim(dut):
    cfg = json.loads(os.environ["SCOMP_COSIM"])
    step_ns, view_every = int(cfg["step_ns"]), int(cfg["view_every"])
    link = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    link.connect(cfg["link"])
    with link:
        inputs = _Inputs(dut)
        view = _View(dut)
        (lvelcmd, rvelcmd, lduty, ldir, rduty, rdir, lvel, rvel, sonaren, sel, phase, active,
         pings) = (getattr(dut, n)._handle.get_signal_val_binstr for n in _OUTPUT_PORTS)
        send, to_sim, from_sim = link.sendall, TO_SIM, FROM_SIM
        wall0 = time.perf_counter()
        msg = to_sim.unpack(recv_exact(link, to_sim.size))
        inputs.apply(msg[1:])
        state = {"step": 0, "wall": 0.0, "sim_ns": 0.0}

        def step() -> bool:
            """The end of a plant step: outputs to the session, the next inputs on the board."""
            n = state["step"]
            # raw words (BoardOutputs takes them; int() refuses a metavalue, as to_signed() did)
            ld, rd = int(lduty(), 2), int(rduty(), 2)
            outputs = (int(lvelcmd(), 2), int(rvelcmd(), 2),
                       -ld if ldir() == "1" else ld, -rd if rdir() == "1" else rd,
                       int(lvel(), 2), int(rvel(), 2), int(sonaren(), 2), int(sel(), 2),
                       int(phase(), 2), 1 if active() == "1" else 0, int(pings(), 2))
            shown = view.changed() if n % view_every == 0 else None
            if shown is None:
                send(from_sim.pack(OUTPUTS, *outputs))
            else:
                data = json.dumps(shown).encode()
                send(from_sim.pack(VIEW, *outputs) + VIEW_LEN.pack(len(data)) + data)
            state["step"] = n + 1
            msg = to_sim.unpack(recv_exact(link, to_sim.size))    # sent while GHDL ran this step
            if msg[0]:                                             # the run ended with this step
                state["wall"] = time.perf_counter() - wall0
                state["sim_ns"] = get_sim_time("ns")
                return False
            inputs.apply(msg[1:])
            return True

        steps = _PlantSteps(step_ns, step)
        await steps
        steps.result()
        send(from_sim.pack(END, *([0] * (len(_OUTPUT_PORTS) - 2))) + END_INFO.pack(state["sim_ns"], state["wall"]))
