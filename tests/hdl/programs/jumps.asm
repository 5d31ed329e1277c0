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
