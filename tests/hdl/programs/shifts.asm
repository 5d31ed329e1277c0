        LOAD  v          ; expect ac=&H8421
        SHIFT 4          ; expect ac=&H4210 clocks=3
        SHIFT -4         ; expect ac=&H0421
        LOAD  min
        SHIFT -15        ; expect ac=1
        SHIFT 15         ; expect ac=&H8000
        SHIFT &B10000    ; right 0 ; expect ac=&H8000
        SHIFT 0          ; expect ac=&H8000
        DW    &H33F1     ; SHIFT, IR[9:5] set, right 1 ; expect ac=&H4000
        DW    &H33EF     ; SHIFT, IR[9:5] set, left 15 ; expect ac=0
        LOAD  v
        SHIFT2 r3        ; M[x][4] = 0: right ; expect ac=&H1084 clocks=3
        SHIFT2 l3        ; M[x][4] = 1: left ; expect ac=&H8420
        SHIFT2 g5        ; expect ac=&H0421
        SHIFT2 l0        ; expect ac=&H0421
        SHIFT2 l15       ; expect ac=&H8000
        SHIFT2 r15       ; expect ac=1
        LOAD  v
        SHIFT3 r1        ; expect ac=&HC210 clocks=3
        SHIFT3 l4        ; expect ac=&H210C
        SHIFT3 r0        ; expect ac=&H210C
        SHIFT3 l15       ; expect ac=&H1086
        SHIFT3 gl8       ; expect ac=&H8610
        SHIFT3 r15       ; expect ac=&H0C21
done:   JUMP  done
v:      DW &H8421
min:    DW &H8000
r3:     DW &H0003
l3:     DW &H0013
g5:     DW &HFFE5
l0:     DW &H0010
r1:     DW &H0001
l4:     DW &H0014
r0:     DW &H0000
l15:    DW &H001F
gl8:    DW &HFFF8
r15:    DW &H000F
