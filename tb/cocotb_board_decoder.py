"""cocotb bench: rtl/io_decoder.vhd selects exactly the right register for all 256 addresses.

The expected map is the ISS's table (:data:`scomp.devices.IO_NAMES`), so the
RTL and the ISS cannot drift apart. Run by tests/test_board_decoder.py.
"""
from __future__ import annotations

import cocotb
from cocotb.triggers import Timer

from scomp.devices import IO_NAMES

#: the decoder's scalar select ports by IO register name (DISTi are bits of cs_dist_o)
PORTS = {
    "SWITCHES": "cs_switches_o", "LEDS": "cs_leds_o", "TIMER": "cs_timer_o", "XIO": "cs_xio_o",
    "SEVENSEG": "cs_sevenseg_o", "SEVENSEG2": "cs_sevenseg2_o", "LCD": "cs_lcd_o", "GLED": "cs_gled_o",
    "LCDA": "cs_lcda_o", "LPOSLOW": "cs_lposlow_o", "LPOSHIGH": "cs_lposhigh_o", "LVEL": "cs_lvel_o",
    "LVELCMD": "cs_lvelcmd_o", "RPOSLOW": "cs_rposlow_o", "RPOSHIGH": "cs_rposhigh_o", "RVEL": "cs_rvel_o",
    "RVELCMD": "cs_rvelcmd_o", "SONAREN": "cs_sonaren_o",
}


def selected(dut) -> set[str]:
    """The names whose select is high."""
    on = {name for name, port in PORTS.items() if getattr(dut, port).value == 1}
    dist = dut.cs_dist_o.value.to_unsigned()
    on |= {f"DIST{i}" for i in range(8) if dist >> i & 1}
    return on


@cocotb.test()
async def every_address(dut):
    """Each of the 256 addresses, with the strobe low and high, in a scrambled order
    (so a select that does not drop when the address changes is caught too)."""
    by_addr = {addr: name for name, addr in IO_NAMES.items()}
    assert set(by_addr.values()) == set(PORTS) | {f"DIST{i}" for i in range(8)}
    order = [(a * 97 + 13) % 256 for a in range(256)]          # a permutation of 0..255
    for addr in order:
        dut.io_addr_i.value = addr
        dut.io_cycle_i.value = 0
        await Timer(1, unit="ns")
        assert selected(dut) == set(), f"address {addr:#04x}: a select is high without IO_CYCLE"
        dut.io_cycle_i.value = 1
        await Timer(1, unit="ns")
        want = {by_addr[addr]} if addr in by_addr else set()
        assert selected(dut) == want, f"address {addr:#04x}: selects {selected(dut) or 'none'}, want {want or 'none'}"
    # the strobe staying high while the address moves (the decoder must follow)
    dut.io_cycle_i.value = 1
    for addr in (0x00, 0xA8, 0xAF, 0x08, 0x09, 0xB2, 0x7F):
        dut.io_addr_i.value = addr
        await Timer(1, unit="ns")
        want = {by_addr[addr]} if addr in by_addr else set()
        assert selected(dut) == want, f"address {addr:#04x} with the strobe held: {selected(dut)}"
    dut.io_cycle_i.value = 0
    await Timer(1, unit="ns")
    assert selected(dut) == set()
