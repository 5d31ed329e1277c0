; KEY0 in the middle of a running program (reset_timing)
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
