; KEY0 keeps memory, IR, XREG, YREG, LO, HI, REMAI and the stack; clears PC, AC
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
