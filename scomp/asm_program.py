"""What the assembler returns: the :class:`Program`, its symbols and listing
rows, and :class:`AsmErrors` (every error of one assembly)."""
from __future__ import annotations

from dataclasses import dataclass, field

from scomp import mif
from scomp.errors import UserError

__all__ = ["AsmErrors", "ListingLine", "Program", "Symbol"]


class AsmErrors(UserError):
    """All the errors of one assembly, each ``FILE:LINE: message``."""

    def __init__(self, filename: str, messages: list[str]) -> None:
        self.filename = filename
        self.messages = messages
        n = len(messages)
        head = f"{n} error{'s' if n != 1 else ''} in {filename}, no output written"
        super().__init__("\n".join([head, *messages]))


@dataclass(frozen=True)
class Symbol:
    name: str       # as first written
    value: int      # a label's address, or an EQU's value (-32768..65535)
    kind: str       # "label" or "equ"
    line: int       # where it is defined


@dataclass(frozen=True)
class ListingLine:
    line: int             # 1-based source line
    addr: int | None      # the word's address, if the line makes a word
    word: int | None
    text: str             # the source line as written (no newline)


@dataclass
class Program:
    """An assembled program."""

    filename: str
    words: list[int]                    # 1024 words, unused ones 0 (NOP)
    used: set[int]                      # addresses that hold a word from the source
    symbols: dict[str, int]             # name (as first written) -> value
    symbol_table: list[Symbol]
    listing: list[ListingLine]
    labels: dict[int, list[str]] = field(default_factory=dict)   # address -> label names
    sources: dict[int, str] = field(default_factory=dict)        # address -> the raw source line
    lines: dict[int, int] = field(default_factory=dict)          # address -> source line number
    board: str | None = None                                     # declared board profile
    warnings: list[str] = field(default_factory=list)            # "FILE:LINE: warning: ..."
    working_encoding: bool = False                               # LOADX..LOADI as opcode<<10|operand

    def value(self, name: str) -> int:
        """A symbol's value, looked up case-insensitively (KeyError if absent)."""
        key = name.upper()
        for s in self.symbol_table:
            if s.name.upper() == key:
                return s.value
        raise KeyError(name)

    def mif_comments(self) -> dict[int, str]:
        """Per used address, the raw source line of its word (as SCASM writes it)."""
        return {a: self.sources.get(a, "") for a in sorted(self.used)}

    def mif_text(self) -> str:
        return mif.format_mif(self.words, self.used, self.mif_comments(), board=self.board)
