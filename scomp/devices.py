"""The DE2 board's and the AmigoBot's IO registers, for the ISS.

Behaviour: ``docs/architecture.md`` ("Board IO behaviour"), addresses:
``shared/spec/de2-io-map.md``.  The HDL (``rtl/``) implements the same; the
text layout of the LCD and the 7-segment digits lives here once
(:func:`lcd_lines`, :func:`hex_digits`, :data:`LCDA_WORDS`) so that the RTL
side can import it for its checks.

:class:`Board` implements :class:`scomp.iss.IoBus`.  A co-simulation sets the
plain input attributes (``switches``, ``keys``, ``dist``, ``lpos``, ``rpos``,
``lvel``, ``rvel``) and reads the outputs (``lvelcmd``, ``rvelcmd`` as signed
ints, ``sonaren``, ``leds``, ``gled``, ``sevenseg``, ``sevenseg2``, ``lcd``
and ``lcd_mode``), or :meth:`Board.view` for what a person sees.
"""
from __future__ import annotations

from scomp.errors import UserError

# IO addresses (IR[7:0]); names as in the 2011 firmware's EQU table.
SWITCHES = 0x00
LEDS = 0x01
TIMER = 0x02
XIO = 0x03
SEVENSEG = 0x04
SEVENSEG2 = 0x05
LCD = 0x06
GLED = 0x07
LCDA = 0x08          # the project's ASCII_EN mode of the LCD (state code -> word)
LPOSLOW = 0x80
LPOSHIGH = 0x81
LVEL = 0x82
LVELCMD = 0x83
RPOSLOW = 0x88
RPOSHIGH = 0x89
RVEL = 0x8A
RVELCMD = 0x8B
DIST0 = 0xA8         # DIST0..DIST7 = 0xA8..0xAF
SONAREN = 0xB2

IO_NAMES: dict[str, int] = {
    "SWITCHES": SWITCHES, "LEDS": LEDS, "TIMER": TIMER, "XIO": XIO,
    "SEVENSEG": SEVENSEG, "SEVENSEG2": SEVENSEG2, "LCD": LCD, "GLED": GLED, "LCDA": LCDA,
    "LPOSLOW": LPOSLOW, "LPOSHIGH": LPOSHIGH, "LVEL": LVEL, "LVELCMD": LVELCMD,
    "RPOSLOW": RPOSLOW, "RPOSHIGH": RPOSHIGH, "RVEL": RVEL, "RVELCMD": RVELCMD,
    **{f"DIST{i}": DIST0 + i for i in range(8)},
    "SONAREN": SONAREN,
}

NO_ECHO = 0xFFFF
VELCMD_LIMIT = 127
KEYS_RELEASED = 0b1111   # KEY3..KEY0, active low

#: ASCII_EN state codes -> the 4-letter word the LCD shows.
LCDA_WORDS: tuple[str, ...] = ("RDY!", "KEY2", "LEFT", "RGHT", "FRWD", "ITRN", "ADJO", "ADJI", "DONE", "STOP")
LCD_WIDTH = 16


def lcda_word(code: int) -> str:
    """The 4 characters ASCII_EN mode shows for state ``code``: a word for
    0..9, otherwise ``?`` and the low 12 bits as 3 hex digits."""
    code &= 0xFFFF
    if code < len(LCDA_WORDS):
        return LCDA_WORDS[code]
    return f"?{code & 0xFFF:03X}"


def lcd_lines(word: int, ascii_mode: bool = False) -> list[str]:
    """The two 16-character LCD lines for ``word``: the 4 characters (hex
    digits, or the ASCII_EN word) at the start of line 1, the rest blank."""
    text = lcda_word(word) if ascii_mode else f"{word & 0xFFFF:04X}"
    return [text.ljust(LCD_WIDTH), " " * LCD_WIDTH]


def hex_digits(sevenseg: int, sevenseg2: int) -> str:
    """HEX7..HEX0 as 8 upper-case hex characters (SEVENSEG2 -> HEX7..HEX4,
    SEVENSEG -> HEX3..HEX0)."""
    return f"{sevenseg2 & 0xFFFF:04X}{sevenseg & 0xFFFF:04X}"


def _signed16(v: int) -> int:
    v &= 0xFFFF
    return v - 0x10000 if v & 0x8000 else v


def clamp_velcmd(value: int) -> int:
    """A written velocity command word, as the signed value the wheel gets."""
    return max(-VELCMD_LIMIT, min(VELCMD_LIMIT, _signed16(value)))


class _Encoder:
    """One wheel's 32-bit count with the LOW-latches-HIGH rule."""

    __slots__ = ("latched", "valid")

    def __init__(self) -> None:
        self.latched = 0
        self.valid = False

    def read_low(self, count: int) -> int:
        count &= 0xFFFFFFFF
        self.latched = count >> 16
        self.valid = True
        return count & 0xFFFF

    def read_high(self, count: int) -> int:
        if self.valid:
            self.valid = False
            return self.latched
        return (count & 0xFFFFFFFF) >> 16


class Board:
    """The DE2 board plus AmigoBot registers on SCOMP's IO bus."""

    def __init__(self, clk_hz: int = 100_000, switches: int = 0) -> None:
        if clk_hz <= 0 or clk_hz % 10:
            raise UserError(f"clock frequency {clk_hz} Hz: must be a positive multiple of 10 (the 10 Hz TIMER)")
        self.clk_hz = clk_hz
        self.timer_div = clk_hz // 10
        # inputs, driven from outside
        self.switches = switches & 0xFFFF
        self.keys = KEYS_RELEASED
        self.dist: list[int] = [NO_ECHO] * 8
        self.lpos = 0
        self.rpos = 0
        self.lvel = 0
        self.rvel = 0
        self.reset()

    def reset(self) -> None:
        """KEY0: the registers SCOMP writes go back to 0; inputs are left as they are."""
        self.leds = 0
        self.gled = 0
        self.sevenseg = 0
        self.sevenseg2 = 0
        self.lcd = 0
        self.lcd_mode = "hex"        # "hex" (LCD, 0x06) or "ascii" (LCDA, 0x08)
        self.lvelcmd = 0
        self.rvelcmd = 0
        self.sonaren = 0
        self.timer_c0 = 0
        self._left = _Encoder()
        self._right = _Encoder()

    # ------------------------------------------------------------- IoBus
    def timer_value(self, cycle: int) -> int:
        """What an IN TIMER strobed in ``cycle`` reads."""
        return ((cycle - self.timer_c0) // self.timer_div) & 0xFFFF

    def io_read(self, addr: int, cycle: int) -> int:
        if addr == SWITCHES:
            return self.switches & 0xFFFF
        if addr == TIMER:
            return self.timer_value(cycle)
        if addr == XIO:
            return (self.keys >> 1) & 0b111
        if DIST0 <= addr <= DIST0 + 7:
            i = addr - DIST0
            if not (self.sonaren >> i) & 1:
                return NO_ECHO
            return self.dist[i] & 0xFFFF
        if addr == LPOSLOW:
            return self._left.read_low(self.lpos)
        if addr == LPOSHIGH:
            return self._left.read_high(self.lpos)
        if addr == RPOSLOW:
            return self._right.read_low(self.rpos)
        if addr == RPOSHIGH:
            return self._right.read_high(self.rpos)
        if addr == LVEL:
            return self.lvel & 0xFFFF
        if addr == RVEL:
            return self.rvel & 0xFFFF
        return 0   # output-only or unmapped: the bus pull-down

    def io_write(self, addr: int, value: int, cycle: int) -> None:
        value &= 0xFFFF
        if addr == LEDS:
            self.leds = value
        elif addr == TIMER:
            self.timer_c0 = cycle + 1
        elif addr == SEVENSEG:
            self.sevenseg = value
        elif addr == SEVENSEG2:
            self.sevenseg2 = value
        elif addr == LCD:
            self.lcd = value
            self.lcd_mode = "hex"
        elif addr == LCDA:
            self.lcd = value
            self.lcd_mode = "ascii"
        elif addr == GLED:
            self.gled = value & 0xFF
        elif addr == LVELCMD:
            self.lvelcmd = clamp_velcmd(value)
        elif addr == RVELCMD:
            self.rvelcmd = clamp_velcmd(value)
        elif addr == SONAREN:
            self.sonaren = value & 0xFF
        # anything else: no device latches it

    # ------------------------------------------------------------- people
    def view(self) -> dict:
        """What a person sees: LCD lines, HEX7..HEX0, red and green LEDs."""
        return {
            "lcd": lcd_lines(self.lcd, self.lcd_mode == "ascii"),
            "hex": hex_digits(self.sevenseg, self.sevenseg2),
            "ledr": self.leds,
            "ledg": self.gled,
        }
