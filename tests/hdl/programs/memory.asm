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
