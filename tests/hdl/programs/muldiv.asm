; DIV: the LPM positive remainder, a = q*d + r with 0 <= r < |d|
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
