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
