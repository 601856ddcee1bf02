* sqrt.asm -- rts40: double sqrt(double x)  (math.h; c40emu runtime library)
*
* C-callable, stack convention: x at *-SP(1) on entry (the caller pushed it, CALL pushed the
* return address); result in R0 (a single-precision value: mantissa bits 7-0 zero).
* Uses R0-R3, R10, R11, AR0, ST (flags) and two stack words above SP; preserves the rest.
*   x <= 0 -> 0.0   (x < 0: what TI's rts40 returned on the seed's C40, report 5.4.1 Case 9;
*                    no error indication)
*
* Method: x = m * 2^e with m in [1,2); x' = m * 2^p, p = e mod 2 (so x' in [1,4)),
* h = floor(e/2), sqrt(x) = sqrt(x') * 2^h.
*   y0 = RSQRF(x')                         (8 valid bits in this emulator's RSQRF)
*   y <- y + y*(1 - x'*y*y)/2   twice        (Newton for 1/sqrt, ~2^-23)
*   s0 = RND(x' * y)
*   s  = RND(s0 + (x' - s0*s0) * y / 2)      (one correction with the remainder; s0*s0 is
*                                            the exact product cut to 32 bits)
*   result = s with exponent e_s + h (in range for every single x > 0).
* Accuracy (tests/runtime/sqrt.rs, exact reference): max error 0.5021 ulp over 200 000
* positive singles of every exponent (99.90 % correctly rounded).
* Cost: 50 instructions per call including CALL and RETS (x > 0).

        .global _sqrt

        .text
_sqrt:
        LDI     SP,AR0
        LDF     *-AR0(1),R0     ; x
        BLE     SQRT_ZERO       ; x <= 0 -> 0.0
        PUSHF   R0
        POP     R2              ; single image of x
        LDI     R2,R10
        ASH     -24,R10         ; e
        LDI     R10,R11
        AND     1,R11           ; p = e mod 2
        ASH     -1,R10          ; h = floor(e/2)
        LSH     8,R2
        LSH     -8,R2           ; fraction of x, exponent field 0
        LSH     24,R11
        OR      R11,R2          ; exponent field p
        PUSH    R2
        POPF    R0              ; x' in [1,4)

        RSQRF   R0,R1           ; y0
        MPYF3   R1,R0,R2        ; x'*y
        MPYF    R1,R2           ; x'*y*y
        SUBRF   1.0,R2          ; 1 - x'*y*y
        MPYF    R1,R2
        MPYF    0.5,R2          ; y*(1 - x'*y*y)/2
        ADDF    R2,R1           ; y1
        MPYF3   R1,R0,R2
        MPYF    R1,R2
        SUBRF   1.0,R2
        MPYF    R1,R2
        MPYF    0.5,R2
        ADDF    R2,R1           ; y2

        MPYF3   R1,R0,R2        ; x'*y
        RND     R2              ; s0
        MPYF3   R2,R2,R3        ; s0*s0
        SUBRF   R0,R3           ; x' - s0*s0
        MPYF    R1,R3
        MPYF    0.5,R3          ; (x' - s0*s0)*y/2
        ADDF    R3,R2
        RND     R2              ; s in [1,2]

        PUSHF   R2
        POP     R3              ; image of s
        LDI     R3,R11
        ASH     -24,R11         ; e_s (0 or 1)
        ADDI    R10,R11         ; + h
        LSH     8,R3
        LSH     -8,R3
        LSH     24,R11
        OR      R11,R3
        PUSH    R3
        POPF    R0              ; s * 2^h
        RETS

SQRT_ZERO:
        LDF     0.0,R0
        RETS

        .end
