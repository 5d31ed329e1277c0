; XREG/YREG and their six instructions (the working encoding, opcode << 10)
        LOAD  max        ; expect ac=&H7FFF
        STOREX           ; expect x=&H7FFF ac=&H7FFF clocks=3
        INCX             ; expect x=&H8000 ac=&H7FFF clocks=3
        LOAD  minus1
        STOREY           ; expect y=&HFFFF clocks=3
        INCY             ; expect y=0 clocks=3
        LOADX            ; expect ac=&H8000 clocks=3
        LOADY            ; expect ac=0 clocks=3
        INCY
        LOADY            ; expect ac=1
        LOADX            ; expect ac=&H8000
        LOADI max        ; LOADI = LOAD ; expect ac=&H7FFF clocks=3
        DW    &H5AAA     ; STOREX with a field ; expect x=&H7FFF
        DW    &H6155     ; INCX with a field ; expect x=&H8000
done:   JUMP  done
max:    DW &H7FFF
minus1: DW -1
