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
