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
