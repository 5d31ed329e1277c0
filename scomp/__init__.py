"""SCOMP toolchain: the opcode table, assembler, disassembler, .mif files and the ISS."""
from __future__ import annotations

from pathlib import Path

__version__ = "0.1.0"

#: The repository root (the package is installed editable, so rtl/, courses/ ... sit beside it).
ROOT = Path(__file__).resolve().parent.parent
