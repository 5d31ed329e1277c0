"""rtl/scomp.vhd instruction by instruction, in lock-step with the ISS, and
its .mif reader, through the cocotb runner (coroutines in tb/benches/scomp.py).

Each case is a small SCASM program whose comments carry the spec's expected
values, checked on the RTL and on the ISS:

* ``; expect ac=&H000C pc=label clocks=3`` after the instruction on that line
  executes; ``a/b/c`` lists the values of its 1st, 2nd, 3rd execution, and
  the instruction must run exactly that many times. Keys: ac, pc, clocks,
  halt, depth (return-stack entries), lo, hi, remai (the last four on the
  ISS only; the RTL shows them through later instructions).
* ``; never``: the instruction must not execute.
* ``; final=v`` on a line with a word: that memory word at the end.

Every instruction's clock count is measured in the RTL and compared with
the opcode table and the ISS; memory is compared word by word at the end.
"""
from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from scomp import isa
from scomp.asm import assemble, parse_number
from scomp.iss import Iss
from scomp.mif import format_mif, parse_mif
from tb.tools import bench_rtl
from tb.simulators import ghdl
from tb.models.programs import TestDevice

TOP = "scomp_tb"
BUILD = "scomp_tb"

MEMORY = """
        LOAD  a          ; expect ac=&H1234 clocks=3
        STORE b          ; expect ac=&H1234 clocks=4
        LOAD  zero       ; expect ac=0
        LOAD  b          ; expect ac=&H1234
        ILOAD pa         ; expect ac=&H1234 clocks=4
        LOADI m1         ; LOADI = LOAD (2011) ; expect ac=&HFFFF clocks=3
        ISTORE pfar      ; expect ac=&HFFFF clocks=5
        LOAD  zero
        ILOAD pfar       ; expect ac=&HFFFF
        LOAD  five
        ISTORE pall      ; expect clocks=5
        JUMP  done       ; expect pc=done
done:   JUMP  done       ; expect halt=1/1/1 clocks=3/3/3 pc=done/done/done
a:      DW &H1234
b:      DW 0             ; final=&H1234
zero:   DW 0
m1:     DW -1
five:   DW 5
pa:     DW a
pfar:   DW &HFD00        ; 0xFD00 mod 1024 = 0x100
pall:   DW &HFFFF        ; 0x3FF
        ORG &H100
c:      DW 7             ; final=&HFFFF
        ORG &H3FF
top:    DW 0             ; final=5
"""

ALU = """
        LOAD  big        ; expect ac=&H7FFF
        ADD   one        ; expect ac=&H8000 clocks=3
        ADD   big        ; expect ac=&HFFFF
        ADD   one        ; expect ac=0
        SUB   one        ; expect ac=&HFFFF clocks=3
        SUB   minus1     ; expect ac=0
        SUB   big        ; expect ac=&H8001
        SUB   min        ; expect ac=1
        ADDI  -1         ; expect ac=0 clocks=3
        ADDI  -512       ; expect ac=&HFE00
        ADDI  511        ; expect ac=&HFFFF
        ADDI  1          ; expect ac=0
        LOAD  big
        ADDI  1          ; expect ac=&H8000
        ADDI  -1         ; expect ac=&H7FFF
        LOAD  p1         ; expect ac=&HF0F0
        AND   p2         ; expect ac=&HF000 clocks=3
        OR    p3         ; expect ac=&HF00F clocks=3
        XOR   p2         ; expect ac=&H0F0F clocks=3
        XOR   p1         ; expect ac=&HFFFF
        AND   min        ; expect ac=&H8000
        OR    one        ; expect ac=&H8001
        AND   zero       ; expect ac=0
        OR    zero       ; expect ac=0
        XOR   minus1     ; expect ac=&HFFFF
here:   JUMP  here
big:    DW &H7FFF
one:    DW 1
minus1: DW -1
min:    DW &H8000
zero:   DW 0
p1:     DW &HF0F0
p2:     DW &HFF00
p3:     DW &H000F
"""

JUMPS = """
        LOAD  neg        ; expect ac=&H8000
        JNEG  j1         ; expect pc=j1 clocks=3
        JUMP  fail       ; never
j1:     JPOS  fail       ; expect pc=n1 clocks=3
n1:     JZERO fail       ; expect pc=n2 clocks=3
n2:     LOAD  zero
        JNEG  fail       ; expect pc=n3
n3:     JPOS  fail       ; expect pc=n4
n4:     JZERO j2         ; expect pc=j2
        JUMP  fail       ; never
j2:     LOAD  maxpos
        JNEG  fail
        JZERO fail
        JPOS  j3         ; expect pc=j3
        JUMP  fail       ; never
j3:     LOAD  minus1
        JPOS  fail
        JZERO fail
        JNEG  j4         ; expect pc=j4
        JUMP  fail       ; never
j4:     LOAD  one
        JPOS  j5         ; expect pc=j5
        JUMP  fail       ; never
j5:     JUMP  done       ; expect pc=done clocks=3
fail:   JUMP  fail       ; never
done:   JUMP  done       ; expect halt=1/1/1
neg:    DW &H8000
zero:   DW 0
maxpos: DW &H7FFF
minus1: DW &HFFFF
one:    DW 1
"""

# The 8-entry shift-register stack: 9 nested CALLs (the oldest return address
# falls off), 9 RETURNs (the last one takes the bottom entry, which is kept and
# repeats: r2 is returned to twice), all entries 0 at configuration, a CALL at
# 0x3FF pushes 0.
STACK = """
start:  LOAD  pass       ; expect ac=0/1
        JPOS  second
        LOAD  one
        STORE pass
        CALL  c2         ; expect pc=c2 top=r1 bottom=0 clocks=3
r1:     JUMP  fail       ; never
c2:     CALL  c3         ; expect top=r2 bottom=0
r2:     LOAD  visits     ; expect ac=0/1
        ADDI  1
        STORE visits
        ADDI  -2
        JZERO out
        RETURN           ; expect pc=r2 top=r2 bottom=r2 clocks=3
c3:     CALL  c4
r3:     RETURN           ; expect pc=r2 top=r2 bottom=r2
c4:     CALL  c5
r4:     RETURN           ; expect pc=r3
c5:     CALL  c6
r5:     RETURN           ; expect pc=r4
c6:     CALL  c7
r6:     RETURN           ; expect pc=r5
c7:     CALL  c8
r7:     RETURN           ; expect pc=r6
c8:     CALL  c9         ; expect top=r8 bottom=r1
r8:     RETURN           ; expect pc=r7
c9:     CALL  leaf       ; expect top=r9 bottom=r2
r9:     RETURN           ; expect pc=r8 bottom=r2
leaf:   RETURN           ; expect pc=r9 top=r8 bottom=r2 clocks=3
out:    JUMP  last       ; expect pc=&H3FF
sub:    RETURN           ; expect pc=0
second: JUMP  done
done:   JUMP  done       ; expect halt=1/1/1
fail:   JUMP  fail       ; never
pass:   DW 0             ; final=1
visits: DW 0             ; final=2
one:    DW 1
        ORG &H3FF
last:   CALL  sub        ; expect pc=sub top=0 bottom=r2
"""

IO = """
        IN    &HF0       ; expect ac=&HF000 clocks=3
        IN    &HF7       ; expect ac=&HF007
        LOAD  v
        OUT   &HF3       ; expect ac=&H1234 clocks=4
        LOAD  zero
        IN    &HF3       ; expect ac=&H1234
        IN    &HE0       ; expect ac=3
        IN    &HE0       ; expect ac=4
        IN    &H55       ; nobody answers: the OR bus reads 0 ; expect ac=0
        LOAD  v
        OUT   &H40       ; expect ac=&H1234
        IN    &H40       ; expect ac=0
        LOAD  v
        DW    &H4BF3     ; IN with IR[9:8] = 3: port 0xF3 ; expect ac=&H1234
        LOAD  m2
        DW    &H4EF1     ; OUT with IR[9:8] = 2: port 0xF1 ; expect ac=&HFFFE
        LOAD  zero
        IN    &HF1       ; expect ac=&HFFFE
        IN    &HE0       ; expect ac=9
done:   JUMP  done
v:      DW &H1234
zero:   DW 0
m2:     DW -2
"""

# DIV: the LPM positive remainder, a = q*d + r with 0 <= r < |d|
MULDIV = """
        LOAD  m3
        MULT  k1000      ; expect ac=&HFFFD lo=&HF448 hi=&HFFFF clocks=3
        MLO              ; expect ac=&HF448 clocks=3
        MHI              ; expect ac=&HFFFF clocks=3
        LOAD  min
        MULT  min        ; expect lo=0 hi=&H4000
        MHI              ; expect ac=&H4000
        MLO              ; expect ac=0
        LOAD  max
        MULT  minus1     ; expect lo=&H8001 hi=&HFFFF
        MLO              ; expect ac=&H8001
        MHI              ; expect ac=&HFFFF
        LOAD  max
        MULT  max        ; expect lo=1 hi=&H3FFF
        MULT  zero       ; expect lo=0 hi=0
        LOAD  min
        MULT  one        ; expect lo=&H8000 hi=&HFFFF
        LOAD  seven
        DIV   two        ; 7/2 = 3 r 1 ; expect ac=3 remai=1 clocks=3
        DREM             ; expect ac=1 clocks=3
        LOAD  m7
        DIV   two        ; -7/2 = -4 r 1 ; expect ac=&HFFFC remai=1
        DREM             ; expect ac=1
        LOAD  seven
        DIV   mtwo       ; 7/-2 = -3 r 1 ; expect ac=&HFFFD remai=1
        LOAD  m7
        DIV   mtwo       ; -7/-2 = 4 r 1 ; expect ac=4 remai=1
        LOAD  v1234
        DIV   zero       ; /0: 0xFFFF, REMAI = AC ; expect ac=&HFFFF remai=&H1234
        DREM             ; expect ac=&H1234
        LOAD  min
        DIV   minus1     ; expect ac=&H8000 remai=0
        DREM             ; expect ac=0
        LOAD  min
        DIV   max        ; -32768 = -2 * 32767 + 32766 ; expect ac=&HFFFE remai=&H7FFE
        LOAD  minus1
        DIV   min        ; -1 = 1 * -32768 + 32767 ; expect ac=1 remai=&H7FFF
        LOAD  max
        DIV   min        ; expect ac=0 remai=&H7FFF
        LOAD  minus1
        DIV   ten        ; -1 = -1 * 10 + 9 ; expect ac=&HFFFF remai=9
        LOAD  five
        DIV   ten        ; expect ac=0 remai=5
        LOAD  zero
        DIV   zero       ; expect ac=&HFFFF remai=0
        LOAD  minus1
        DIV   one        ; expect ac=&HFFFF remai=0
        MLO              ; LO of the last MULT ; expect ac=&H8000
done:   JUMP  done
k1000:  DW 1000
min:    DW &H8000
max:    DW &H7FFF
minus1: DW -1
zero:   DW 0
one:    DW 1
two:    DW 2
mtwo:   DW -2
five:   DW 5
seven:  DW 7
m7:     DW -7
m3:     DW -3
ten:    DW 10
v1234:  DW &H1234
"""

SHIFTS = """
        LOAD  v          ; expect ac=&H8421
        SHIFT 4          ; expect ac=&H4210 clocks=3
        SHIFT -4         ; expect ac=&H0421
        LOAD  min
        SHIFT -15        ; expect ac=1
        SHIFT 15         ; expect ac=&H8000
        SHIFT &B10000    ; right 0 ; expect ac=&H8000
        SHIFT 0          ; expect ac=&H8000
        DW    &H33F1     ; SHIFT, IR[9:5] set, right 1 ; expect ac=&H4000
        DW    &H33EF     ; SHIFT, IR[9:5] set, left 15 ; expect ac=0
        LOAD  v
        SHIFT2 r3        ; M[x][4] = 0: right ; expect ac=&H1084 clocks=3
        SHIFT2 l3        ; M[x][4] = 1: left ; expect ac=&H8420
        SHIFT2 g5        ; expect ac=&H0421
        SHIFT2 l0        ; expect ac=&H0421
        SHIFT2 l15       ; expect ac=&H8000
        SHIFT2 r15       ; expect ac=1
        LOAD  v
        SHIFT3 r1        ; expect ac=&HC210 clocks=3
        SHIFT3 l4        ; expect ac=&H210C
        SHIFT3 r0        ; expect ac=&H210C
        SHIFT3 l15       ; expect ac=&H1086
        SHIFT3 gl8       ; expect ac=&H8610
        SHIFT3 r15       ; expect ac=&H0C21
done:   JUMP  done
v:      DW &H8421
min:    DW &H8000
r3:     DW &H0003
l3:     DW &H0013
g5:     DW &HFFE5
l0:     DW &H0010
r1:     DW &H0001
l4:     DW &H0014
r0:     DW &H0000
l15:    DW &H001F
gl8:    DW &HFFF8
r15:    DW &H000F
"""

# XREG/YREG and their six instructions (the working encoding, opcode << 10)
XY = """
        LOAD  max        ; expect ac=&H7FFF
        STOREX           ; expect x=&H7FFF ac=&H7FFF clocks=3
        INCX             ; expect x=&H8000 ac=&H7FFF clocks=3
        LOAD  minus1
        STOREY           ; expect y=&HFFFF clocks=3
        INCY             ; expect y=0 clocks=3
        LOADX            ; expect ac=&H8000 clocks=3
        LOADY            ; expect ac=0 clocks=3
        INCY
        LOADY            ; expect ac=1
        LOADX            ; expect ac=&H8000
        LOADI max        ; LOADI = LOAD ; expect ac=&H7FFF clocks=3
        DW    &H5AAA     ; STOREX with a field ; expect x=&H7FFF
        DW    &H6155     ; INCX with a field ; expect x=&H8000
done:   JUMP  done
max:    DW &H7FFF
minus1: DW -1
"""

SELFMOD = """
        LOAD  newi
        STORE slot       ; expect clocks=4
slot:   NOP              ; ADDI 77 once stored ; expect ac=&H349A clocks=3
        LOAD  newj
        ISTORE pslot2
slot2:  NOP              ; expect pc=&H040
        JUMP  fail       ; never
fail:   JUMP  fail       ; never
newi:   DW &H344D        ; ADDI 77
newj:   DW &H1440        ; JUMP &H040
pslot2: DW slot2
        ORG &H40
done:   JUMP  done       ; expect halt=1/1/1
"""

# KEY0 keeps memory, IR, XREG, YREG, LO, HI, REMAI and the stack; clears PC, AC
RESET = """
start:  LOAD  pass       ; expect ac=0/1
        JPOS  second
        LOAD  one
        STORE pass
        LOAD  m3
        STOREX           ; expect x=&HFFFD
        LOAD  seven
        STOREY           ; expect y=7
        LOAD  m3
        MULT  k1000      ; expect lo=&HF448 hi=&HFFFF
        LOAD  m7
        DIV   two        ; expect ac=&HFFFC remai=1
        CALL  halt1      ; expect top=back
back:   JUMP  done
halt1:  JUMP  halt1      ; expect halt=1/1/1
second: LOADX            ; expect ac=&HFFFD
        LOADY            ; expect ac=7
        MLO              ; expect ac=&HF448
        MHI              ; expect ac=&HFFFF
        DREM             ; expect ac=1
        RETURN           ; the stack survived KEY0 ; expect pc=back
done:   JUMP  done       ; expect halt=1/1/1
pass:   DW 0             ; final=1
one:    DW 1
m3:     DW -3
m7:     DW -7
seven:  DW 7
two:    DW 2
k1000:  DW 1000
"""


def _nop_reserved() -> str:
    """NOP and every reserved opcode (garbage in the operand): 2 clocks, no
    effect; operand-less instructions ignore their operand field."""
    lines = ["        LOAD  k42", "        NOP              ; expect ac=42 clocks=2 pc=2"]
    addr = 2
    for code in range(64):
        if code in isa.BY_CODE:
            continue
        word = isa.encode(code, (code * 37) & 0x3FF)
        addr += 1
        lines.append(f"        DW &H{word:04X}       ; expect ac=42 clocks=2 pc={addr}")
    mlo = isa.encode(isa.BY_NAME["MLO"].code, 0x2AA)
    ret = isa.encode(isa.BY_NAME["RETURN"].code, 0x155)
    lines += [f"        DW &H{mlo:04X}       ; MLO with a non-zero field ; expect ac=0 clocks=3",
              "        CALL  sub",
              "done:   JUMP  done       ; expect halt=1/1/1",
              f"sub:    DW &H{ret:04X}       ; RETURN with a non-zero field ; expect pc=done",
              "k42:    DW 42"]
    return "\n".join(lines) + "\n"


CASES: dict[str, dict] = {
    "memory": {"source": MEMORY},
    "alu": {"source": ALU, "halt_repeats": 0},
    "jumps": {"source": JUMPS},
    "stack": {"source": STACK},
    "io": {"source": IO, "halt_repeats": 0},
    "muldiv": {"source": MULDIV, "halt_repeats": 0},
    "shifts": {"source": SHIFTS, "halt_repeats": 0},
    "xy": {"source": XY, "halt_repeats": 0},
    "nop_reserved": {"source": _nop_reserved()},
    "selfmod": {"source": SELFMOD},
    "reset": {"source": RESET, "reset_on_halt": 1, "reset_mid": 1, "reset_clocks": 4},
}

IO_TIMING = """
        LOAD  k85
        OUT   &HF2
        IN    &HF2
        IN    &H77
        OUT   &H40
        IN    &HE0
        NOP
        LOAD  m1
        OUT   &HF5
        STORE x
        IN    &HF5
        ILOAD px
        ISTORE px
        DW    &H4BF2     ; IN &HF2 with IR[9:8] set
        OUT   &HF0
        IN    &H00
done:   JUMP  done
x:      DW 0
px:     DW x
k85:    DW 85
m1:     DW -1
"""

# KEY0 in the middle of a running program (reset_timing)
RESET_RUN = """
start:  LOAD  cnt
        ADDI  1
        STORE cnt
        OUT   &HF1
        IN    &HF1
        STOREX
        INCX
        LOADX
        CALL  sub
        MULT  cnt
        DIV   cnt
        ISTORE pcnt2
        JUMP  start
sub:    RETURN
cnt:    DW 0
cnt2:   DW 0
pcnt2:  DW cnt2
"""

_EXPECT_RE = re.compile(r";\s*expect\b(?P<body>[^;]*)", re.IGNORECASE)
_FINAL_RE = re.compile(r";\s*final\s*=\s*(?P<v>\S+)", re.IGNORECASE)
_NEVER_RE = re.compile(r";\s*never\b", re.IGNORECASE)
_KEYS = ("ac", "pc", "clocks", "halt", "top", "bottom", "x", "y", "lo", "hi", "remai")


def _value(prog, token: str) -> int:
    n = parse_number(token)
    if n is not None:
        return n.value & 0xFFFF
    return prog.value(token)


def build_case(name: str, source: str, **options) -> dict:
    """Assemble ``source`` and collect its ``; expect`` / ``; final`` / ``; never`` notes."""
    prog = assemble(source, f"{name}.asm", working_encoding=True)
    addr_of_line = {line: addr for addr, line in prog.lines.items()}
    expect: dict[str, list[dict[str, int]]] = {}
    final: dict[str, int] = {}
    for lineno, text in enumerate(source.splitlines(), start=1):
        addr = addr_of_line.get(lineno)
        m = _EXPECT_RE.search(text)
        if m:
            assert addr is not None, f"{name}:{lineno}: '; expect' on a line without an instruction"
            per_run: list[dict[str, int]] = []
            for item in m.group("body").split():
                key, _, values = item.partition("=")
                assert key in _KEYS, f"{name}:{lineno}: unknown key {key!r}"
                for i, v in enumerate(values.split("/")):
                    while len(per_run) <= i:
                        per_run.append({})
                    per_run[i][key] = _value(prog, v)
            if len(per_run) > 1:                      # a key given once holds for every run
                for key in per_run[0]:
                    if all(key not in r for r in per_run[1:]):
                        for r in per_run[1:]:
                            r[key] = per_run[0][key]
            expect[str(addr)] = per_run
        if _NEVER_RE.search(text):
            expect[str(addr)] = []
        f = _FINAL_RE.search(text)
        if f:
            final[str(addr)] = _value(prog, f.group("v"))
    return {"name": name, "words": prog.words, "expect": expect, "final": final, **options}


def _case_dir(name: str) -> Path:
    d = ghdl.build_dir(BUILD) / "cases"
    d.mkdir(parents=True, exist_ok=True)
    return d


def _write_case(case: dict) -> tuple[Path, Path]:
    d = _case_dir(case["name"])
    mif = d / f"{case['name']}.mif"
    js = d / f"{case['name']}.json"
    mif.write_text(format_mif(case["words"]))
    js.write_text(json.dumps(case))
    return mif, js


def _build() -> None:
    ghdl.build(BUILD, TOP, ghdl.rtl(*bench_rtl.SCOMP_FILES, "tb/scomp_tb.vhd"), quiet=True)


def _run(case: dict, testcase: str, mif: Path | None = None) -> None:
    _build()
    mif_path, js = _write_case(case)
    ghdl.run(BUILD, TOP, "tb.benches.scomp", testcase=testcase,
             parameters={"MEM_INIT_FILE": str(mif or mif_path)},
             extra_env={"SCOMP_CASE": str(js)}, stop_time="20ms", quiet=True)


# ----------------------------------------------------------------- pure Python
@pytest.mark.parametrize("name", sorted(CASES))
def test_case_expectations_hold_on_the_iss(name: str) -> None:
    """The spec values written in the cases, on the ISS alone (no GHDL): a
    disagreement here is an ISS bug (or a wrong case), told apart from an RTL bug."""
    opts = dict(CASES[name])
    case = build_case(name, opts.pop("source"), **opts)
    iss = Iss(case["words"], TestDevice())
    runs: dict[int, int] = {}
    resets, after = int(case.get("reset_on_halt", 0)), 0
    for _ in range(5000):
        pc = iss.pc
        iss.step()
        k = runs.get(pc, 0)
        runs[pc] = k + 1
        checks = case["expect"].get(str(pc))
        if checks is not None:
            assert k < len(checks), f"0x{pc:03X} ran {k + 1} times"
            have = {"ac": iss.ac, "pc": iss.pc, "lo": iss.lo, "hi": iss.hi, "remai": iss.remai,
                    "halt": int(iss.halted), "x": iss.xreg, "y": iss.yreg,
                    "top": iss.stack[0], "bottom": iss.stack[-1]}
            for key, v in checks[k].items():
                if key != "clocks":
                    assert have[key] == v, f"0x{pc:03X} run {k + 1}: {key} 0x{have[key]:X}, spec 0x{v:X}"
        if iss.halted:
            after += 1
            if after > int(case.get("halt_repeats", 2)):
                if resets == 0:
                    break
                resets, after = resets - 1, 0
                iss.reset()
    else:
        pytest.fail("did not halt")
    for a, checks in case["expect"].items():
        assert runs.get(int(a), 0) == len(checks), f"0x{int(a):03X} ran {runs.get(int(a), 0)} times"
    for a, v in case["final"].items():
        assert iss.mem[int(a)] == v


# ------------------------------------------------------------------- RTL benches
@pytest.mark.simulator_required
@pytest.mark.parametrize("name", sorted(CASES))
def test_scomp_runner(name: str) -> None:
    opts = dict(CASES[name])
    _run(build_case(name, opts.pop("source"), **opts), "run_case")


@pytest.mark.simulator_required
def test_scomp_io_timing_runner() -> None:
    _run(build_case("io_timing", IO_TIMING, cycles=170, min_io=10), "io_bus_timing")


@pytest.mark.simulator_required
@pytest.mark.parametrize("hold", [1, 3])
def test_scomp_reset_timing_runner(hold: int) -> None:
    """KEY0 held 1 or 3 clocks from the DECODE clock of an instruction (so it
    is abandoned before any write, strobe or register load): PC = AC = 0, no
    strobes and no FETCH while held; one RESET clock; IR kept; memory kept."""
    _run(build_case(f"reset_run_{hold}", RESET_RUN, reset_after=[5, 17, 30, 3], reset_clocks=hold,
                    reset_mid=1, after=60), "reset_timing")


# .mif forms the VHDL reader must accept: (text, the words it gives)
_MIF_HEX = """\
-- Altera Memory Initialization File (MIF), written by hand
% a block comment
  spanning lines, with ; and : inside %
WIDTH=16;   DEPTH = 1024 ;
address_radix = hex;
DATA_RADIX = HEX;
CONTENT BEGIN
    [000..3FF] : 1111;   -- default
    000 : 4803;          -- one word
    001 : a 1B 2c3d;     -- three consecutive words (lower case too)
    [010..015] : 00AA 00BB;  -- a pattern repeated over a range
    3ff : FFFF;
    [100..101] : 0;
END;
"""
_MIF_DEC = """\
DEPTH = 1024; WIDTH = 16; ADDRESS_RADIX = UNS; DATA_RADIX = DEC;
CONTENT
BEGIN
  0 : -1;
  1 : -32768;
  2 : 32767;
  [10..12] : 65535;
  1023 : 1234;
END;
"""
_MIF_BIN = """\
DEPTH = 512; WIDTH = 16; ADDRESS_RADIX = OCT; DATA_RADIX = BIN;
CONTENT BEGIN
  17 : 1000000000000001;
  [20..21] : 101;
  777 : 1111111111111111;
END;
"""


def _words(pairs: dict[int, int], default: int = 0) -> list[int]:
    w = [default] * isa.MEM_WORDS
    for a, v in pairs.items():
        w[a] = v
    return w


MIF_FORMS = {
    "hex": (_MIF_HEX, _words({0: 0x4803, 1: 0xA, 2: 0x1B, 3: 0x2C3D, 0x10: 0xAA, 0x11: 0xBB, 0x12: 0xAA,
                              0x13: 0xBB, 0x14: 0xAA, 0x15: 0xBB, 0x3FF: 0xFFFF, 0x100: 0, 0x101: 0}, 0x1111)),
    "dec": (_MIF_DEC, _words({0: 0xFFFF, 1: 0x8000, 2: 0x7FFF, 10: 0xFFFF, 11: 0xFFFF, 12: 0xFFFF, 1023: 1234})),
    "bin": (_MIF_BIN, _words({0o17: 0x8001, 0o20: 5, 0o21: 5, 0o777: 0xFFFF})),
}


@pytest.mark.parametrize("form", sorted(MIF_FORMS))
def test_mif_forms_agree_with_the_python_reader(form: str) -> None:
    text, words = MIF_FORMS[form]
    if form == "bin":       # scomp.mif insists on DEPTH = 1024; the VHDL reader takes a smaller one
        text = text.replace("DEPTH = 512", "DEPTH = 1024")
    assert parse_mif(text, f"{form}.mif") == words


@pytest.mark.simulator_required
@pytest.mark.parametrize("form", sorted(MIF_FORMS))
def test_scomp_mif_reader_runner(form: str) -> None:
    text, words = MIF_FORMS[form]
    mif = _case_dir(form) / f"form_{form}.mif"
    mif.write_text(text)
    _run({"name": f"mif_{form}", "words": words}, "memory_image", mif=mif)


# malformed .mif files: the simulation stops with a message naming file and line
MIF_ERRORS = {
    "missing": (None, "cannot open the memory initialisation file"),
    "syntax": ("DEPTH = 1024;\nWIDTH = 16;\nCONTENT BEGIN\n 000 4803;\nEND;\n", ":4: ':' expected"),
    "value": ("WIDTH = 16;\nCONTENT BEGIN\n 000 : 1FFFF;\nEND;\n", ":3: value '1FFFF' is out of range"),
    "address": ("CONTENT BEGIN\n 400 : 0001;\nEND;\n", ":2: address '400' is out of range"),
    "width": ("WIDTH = 8;\nCONTENT BEGIN\nEND;\n", ":1: WIDTH = 8 but the memory is 16 bits wide"),
    "digit": ("DATA_RADIX = BIN;\nCONTENT BEGIN\n 0 : 102;\nEND;\n", ":3: value '102' is not a base-2 number"),
    "no_end": ("CONTENT BEGIN\n 0 : 1;\n", "END; not found"),
    "radix": ("DATA_RADIX = HEXA;\nCONTENT BEGIN\nEND;\n", ":1: DATA_RADIX must be HEX, UNS, DEC, BIN or OCT"),
    "comment": ("% never closed\nCONTENT BEGIN\nEND;\n", ":1: a % comment is not closed"),
}


@pytest.mark.simulator_required
@pytest.mark.parametrize("kind", sorted(MIF_ERRORS))
def test_scomp_mif_errors_stop_the_simulation(kind: str, tmp_path: Path) -> None:
    text, message = MIF_ERRORS[kind]
    path = tmp_path / f"bad_{kind}.mif"
    if text is not None:
        path.write_text(text)
    result = bench_rtl.run_bench(path, cycles=10)
    out = result.stdout + result.stderr
    assert result.returncode != 0, out
    assert message in out, out
    assert str(path) in out, out
