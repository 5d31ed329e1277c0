; The 8-entry shift-register stack: 9 nested CALLs (the oldest return address
; falls off), 9 RETURNs (the last one takes the bottom entry, which is kept and
; repeats: r2 is returned to twice), all entries 0 at configuration, a CALL at
; 0x3FF pushes 0.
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
