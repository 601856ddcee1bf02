; The C40's on-chip boot loader as this emulator models it (c40emu's own code, written from
; the behaviour the TMS320C4x User's Guide describes; TI's ROM image is not public).
; Assembled and linked at address 0 this gives chip::bootrom::ROM word for word (test
; isr-kernel/tests/runtime/boot.rs, boot_rom_source_matches_the_embedded_words).
;
; Behaviour (C4x guide §10.3 "Bootloading Sequence", p.10-5 = PDF p.282; §10.4, p.10-10 =
; PDF p.287; the comm-port stream as Helios' tload.c and Ariel's boot files send it,
; reference c4x-timing-and-peripherals.md §10):
; - selected by RESETLOC(1,0) = 00, ROMEN high and IIOF0 high at reset; the reset vector at
;   0 points here [U: the vector's form, taken from the C3x];
; - IIOF(3-1), read as the IIOF flags of IIF (general-purpose inputs after reset), choose
;   the source: 1-6 a memory (Table 10-1, not reached: not modelled, the loader halts in
;   `memboot`), 0 reserved (halts too), anything else (111) the comm ports, checked in
;   the order 0 to 5; no input on any: back to the pins;
; - the comm-port stream (32-bit words, no width word): GMCR, LMCR, then blocks of
;   (size, destination, size words), a size of 0 ending them, then IVTP, TVTP and the
;   address of a dummy IACK; the program starts at the first block's destination.
; The registers the loader used are set back to their reset value (0) before it branches
; [c40emu's choice: TI's leftovers are not documented], so a program booted here starts in
; the same CPU state as one written into memory by the debugger-style load.

        .sect   "bootrom"
        .word   boot            ; reset vector
boot:
poll:   LDI     IIF,R0
        AND     4440h,R0        ; FLAG1-3: IIOF1-3 as general-purpose inputs
        CMPI    4440h,R0
        BNE     memboot         ; IIF(3-1) <> 111: a memory boot (not modelled)
        LDHI    10h,AR0
        OR      40h,AR0         ; AR0 = port 0 control, 0x100040
        LDI     6,R2
scan:   LDI     *AR0,R1
        AND     1E00h,R1        ; INPUT LEVEL, bits 12-9
        BNE     found
        ADDI    16,AR0          ; next port
        SUBI    1,R2
        BNE     scan
        BR      poll
found:  ADDI    1,AR0           ; AR0 = that port's input FIFO
        LDHI    10h,AR1         ; AR1 = 0x100000
        LDI     *AR0,R0
        STI     R0,*AR1         ; GMCR
        LDI     *AR0,R0
        STI     R0,*+AR1(4)     ; LMCR
        LDI     *AR0,R1         ; first block's size
        BEQ     trailer
        LDI     *AR0,AR2        ; its destination
        LDI     AR2,R4          ; = where the program starts
block:  LDI     R1,AR3
        SUBI    1,AR3           ; DB runs AR3 down to -1: size words
copy:   LDI     *AR0,R0
        STI     R0,*AR2++(1)
        DB      AR3,copy
        LDI     *AR0,R1         ; next block's size
        BEQ     trailer
        LDI     *AR0,AR2
        BR      block
trailer: LDI    *AR0,R0
        LDPE    R0,IVTP
        LDI     *AR0,R0
        LDPE    R0,TVTP
        LDI     *AR0,AR1
        IACK    *AR1            ; the dummy IACK at the table's address
        LDI     0,R0
        LDI     0,R1
        LDI     0,R2
        LDI     0,AR0
        LDI     0,AR1
        LDI     0,AR2
        LDI     0,AR3
        BUD     R4              ; to the first block (its address read before the slots)
        LDI     0,R4
        LDI     0,ST
        NOP
memboot: BR     memboot
        .end
