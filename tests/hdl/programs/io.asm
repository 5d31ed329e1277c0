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
