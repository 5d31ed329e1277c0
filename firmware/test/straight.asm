; straight.asm -- test firmware: drive straight beside a wall.
; Sonars 0, 2, 3 and 5 on at reset; on KEY2 both wheels get the speed on
; SW6..SW0 (32 = 126 mm/s when the switches read 0) and keep it for ever.
; SEVENSEG shows DIST5 (right side), SEVENSEG2 DIST0 (left side), both
; refreshed continuously; the LCD (ASCII_EN) shows KEY2 until started, then FRWD.
SWITCHES:   EQU &H00
XIO:        EQU &H03
SEVENSEG:   EQU &H04
SEVENSEG2:  EQU &H05
LCDA:       EQU &H08
LVELCMD:    EQU &H83
RVELCMD:    EQU &H8B
DIST0:      EQU &HA8
DIST5:      EQU &HAD
SONAREN:    EQU &HB2

            ORG     0
            LOAD    Sonars
            OUT     SONAREN
            LOADI   1
            OUT     LCDA            ; KEY2
Wait:       IN      XIO
            AND     KEY2bit
            JPOS    Wait
            IN      SWITCHES
            AND     SpeedMask
            JPOS    Go
            LOADI   32
Go:         OUT     LVELCMD
            OUT     RVELCMD
            LOADI   4
            OUT     LCDA            ; FRWD
Show:       IN      DIST5
            OUT     SEVENSEG
            IN      DIST0
            OUT     SEVENSEG2
            JUMP    Show

Sonars:     DW      &B00101101
KEY2bit:    DW      &B010
SpeedMask:  DW      &H007F
