"""Read a DE2 7-segment digit the way a person does: segment pins -> character.

A digit's pins are 7 bits, ACTIVE LOW (0 = segment lit), bit 6 = g .. bit 0 = a
(the DE2's HEX0..HEX7 wiring). The segments::

     aaa
    f   b
    f   b
     ggg
    e   c
    e   c
     ddd

:func:`decode` gives ``0-9``, ``A-F`` (upper case, as the ISS's ``hex`` string;
the digit itself shows a lower-case ``b`` and ``d``), or ``" "`` for a dark digit.
Any other pattern, or a pin that is not 0/1, raises :class:`SegmentError`:
it is reported, never guessed.

Pure Python (no cocotb): usable by tests and by :mod:`tb.models.board_view`.
"""
from __future__ import annotations

__all__ = ["BLANK", "SEGMENT_BITS", "LIT", "SegmentError", "pattern_of", "decode"]

#: bit index of each segment on the pins
SEGMENT_BITS: dict[str, int] = {s: i for i, s in enumerate("abcdefg")}

#: the lit segments of each character (the DE2 demo's hex font)
LIT: dict[str, str] = {
    "0": "abcdef", "1": "bc", "2": "abdeg", "3": "abcdg",
    "4": "bcfg", "5": "acdfg", "6": "acdefg", "7": "abc",
    "8": "abcdefg", "9": "abcdfg", "A": "abcefg", "B": "cdefg",
    "C": "adef", "D": "bcdeg", "E": "adefg", "F": "aefg",
    " ": "",
}


def pattern_of(char: str) -> int:
    """The 7-bit active-low pin pattern that shows ``char`` (0-9, A-F, space)."""
    lit = LIT[char.upper()]
    return 0x7F & ~sum(1 << SEGMENT_BITS[s] for s in lit)


BLANK = pattern_of(" ")  # 0x7F: every segment dark
_DECODE: dict[int, str] = {pattern_of(c): c for c in LIT}


class SegmentError(ValueError):
    """A digit's pins show no character of the hex font (or are not 0/1)."""


def _as_int(pins: object) -> int:
    """``pins`` as a 7-bit int: an int, a string of 0/1, or a cocotb LogicArray."""
    if isinstance(pins, int):
        value = pins
    else:
        text = str(pins).strip()
        if len(text) != 7 or any(ch not in "01" for ch in text):
            raise SegmentError(f"segment pins {text!r} are not 7 defined bits")
        value = int(text, 2)
    if not 0 <= value <= 0x7F:
        raise SegmentError(f"segment pins {value:#x} do not fit 7 bits")
    return value


def decode(pins: object) -> str:
    """The character one digit shows (``0-9A-F`` or ``" "``); SegmentError otherwise."""
    value = _as_int(pins)
    try:
        return _DECODE[value]
    except KeyError:
        lit = "".join(s for s, i in SEGMENT_BITS.items() if not value >> i & 1) or "none"
        raise SegmentError(f"segment pattern {value:07b} (lit: {lit}) is no hex digit") from None


