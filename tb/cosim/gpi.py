"""The co-simulation's only use of cocotb internals (runs inside the simulator).

Why: Python's share of each plant step keeps GHDL waiting, and the public API
costs more per step than the whole rest of the step's Python:

* :class:`PlantSteps` calls a function every ``step_ns`` of simulated time from
  a GPI timed callback, outside the scheduler (a :class:`cocotb.triggers.GPITrigger`
  subclass with ``_prime``/``_unprime``/``_react``, as cocotb's own Timer is built);
  ``await Timer(...)`` per step resumes the coroutine through the scheduler.
* :func:`reader`/:func:`writer` use the GPI handle under a cocotb handle
  (``handle._handle``): ``handle.value`` builds a LogicArray per read and a
  write re-checks the range; these are the calls those make underneath, with the
  write action of ``COCOTB_TRUST_INERTIAL_WRITES=1`` (a plain deposit).

The public route, measured on the demo's Right Wall (docs/waves.md): see
:data:`PUBLIC_ROUTE_COST`. cocotb is pinned to 2.1.x (pyproject.toml);
tests/unit/test_cosim_core.py::test_gpi_internals_canary fails loudly if the
internals used here change.
"""
from __future__ import annotations

from typing import Callable

from cocotb import simulator
from cocotb.triggers import GPITrigger
from cocotb.utils import get_sim_steps

#: what the public route (await Timer per step, handle.value reads and writes) cost on
#: the demo's Right Wall against this module, measured (docs/waves.md)
PUBLIC_ROUTE_COST = "see docs/waves.md"

#: cocotb's write action for a plain (inertial) deposit, as ``handle.value = v`` uses it
DEPOSIT = 0

#: the GPI handle methods used, checked by the canary test
GPI_METHODS = ("get_signal_val_binstr", "set_signal_val_int")
#: the GPITrigger hooks overridden or called, checked by the canary test
TRIGGER_HOOKS = ("_prime", "_unprime", "_react")


def reader(handle) -> Callable[[], int]:
    """A function returning the signal's value as an unsigned integer (ValueError on a metavalue)."""
    get = handle._handle.get_signal_val_binstr
    return lambda: int(get(), 2)


def writer(handle) -> Callable[[int], None]:
    """A function depositing an integer on the signal (the write happens in this time step)."""
    put = handle._handle.set_signal_val_int
    return lambda v: put(DEPOSIT, v)


class PlantSteps(GPITrigger):
    """Fires when ``step()`` returns False: until then it is called every
    ``step_ns`` of simulated time from a GPI timed callback, outside the
    scheduler. An exception in ``step()`` ends the steps and is raised by :meth:`result`."""

    def __init__(self, step_ns: int, step: Callable[[], bool]) -> None:
        super().__init__()
        self._sim_steps = get_sim_steps(step_ns, "ns")
        self._step_fn = step
        self._cbhdl = None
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
