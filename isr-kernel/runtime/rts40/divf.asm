* divf.asm -- rts40: DIV_F40, float division for compiled code (c40emu runtime library)
*
* Contract (NOT the stack convention; what TI's compiler calls for "/" on float/double):
*   in   R0 = dividend a, R1 = divisor d   (both taken as singles: mantissa bits 7-0 of the
*        40-bit registers are ignored, as MPYF ignores them)
*   out  R0 = a / d, a single-precision value (mantissa bits 7-0 zero, so STF stores it
*        exactly)
*   uses R0-R3, R9-R11, ST (flags) and two stack words above SP (PUSHF/POP pairs);
*        all other registers are preserved.
*
* Special cases (documented choices):
*   d = 0, a > 0   -> +3.4028235e38  (0x7F7FFFFF, the largest single), as the seed saw for
*   d = 0, a < 0   -> -3.4028237e38  (0x7F800000, the most negative single)    x/0 (5.4.1)
*   d = 0, a = 0   -> 0.0
*   a = 0          -> 0.0
*   |a/d| too big  -> the same saturated values, with the quotient's sign
*   |a/d| < 2^-127 -> 0.0; also -2^-127 (not representable as a C4x single) -> 0.0
*   a = -2^128 (0x7F800000) is used as is (its magnitude 2^128 exists only as an exponent
*   sum here, so it divides exactly).
*
* Method: reciprocal + Newton, on normalised operands so no intermediate over/underflows.
*   1. Split a and d into exponent (integer, from the single image: PUSHF/POP) and
*      mantissa, and take |mantissa| (ABSF of the value with exponent 0): A, D in [1,2].
*      k = e_a - e_d.
*   2. r0 = RCPF(D)                       (8 valid bits in this emulator's RCPF)
*      r  <- r * (2 - D*r)   twice         (16, then full single: ~2^-23, MPYF reads only
*                                          the 24-bit single part of its operands)
*   3. q0 = RND(A * r)                    (a single, within ~2 ulp of A/D)
*      q  = RND(q0 + (A - q0*D) * r)      one correction with the remainder: q0*D is the
*                                          exact 48-bit product cut to 32 bits, so the
*                                          remainder is good to ~2^-31 and q comes out
*                                          correctly rounded except when A/D lies within
*                                          ~2^-30 (relative) of a rounding boundary.
*   4. result exponent = e_q + k: > 127 saturates, < -127 gives 0; else the exponent field
*      of q is replaced (exact), and the sign applied with NEGF (exact).
* Accuracy (tests/runtime/divf.rs, exact rational reference): max error 0.5055 ulp of
* single over 400 000 random pairs (99.82 % correctly rounded; every other result is the
* neighbour of a near-halfway quotient), 0.5 ulp over 12 585 mantissa/exponent edge pairs.
* Cost: 58 instructions per call including CALL and RETS (in-range operands).

        .global DIV_F40

        .text
DIV_F40:
        LDF     R1,R1           ; d == 0 ?
        BZ      DIVF_DZ
        LDF     R0,R0           ; a == 0 ?
        BZ      DIVF_ZERO

* 1. exponents and mantissas
        PUSHF   R0
        POP     R2              ; R2 = single image of a: exponent in bits 31-24
        PUSHF   R1
        POP     R3              ; R3 = single image of d
        XOR3    R2,R3,R9        ; bit 23 of R9 = sign of the quotient
        LDI     R2,R10
        ASH     -24,R10         ; e_a
        LDI     R3,R11
        ASH     -24,R11         ; e_d
        SUBI    R11,R10         ; R10 = k = e_a - e_d
        LSH     8,R2
        LSH     -8,R2           ; exponent field 0: +-1.f
        LSH     8,R3
        LSH     -8,R3
        PUSH    R2
        POPF    R0
        PUSH    R3
        POPF    R1
        ABSF    R0              ; A in [1,2]
        ABSF    R1              ; D in [1,2]

* 2. reciprocal of D
        RCPF    R1,R2           ; r0
        MPYF3   R2,R1,R3        ; D*r
        SUBRF   2.0,R3          ; 2 - D*r
        MPYF    R3,R2           ; r1 = r0*(2 - D*r0)
        MPYF3   R2,R1,R3
        SUBRF   2.0,R3
        MPYF    R3,R2           ; r2

* 3. quotient, one remainder correction
        MPYF3   R2,R0,R3        ; A*r
        RND     R3              ; q0
        MPYF3   R3,R1,R11       ; q0*D
        SUBRF   R0,R11          ; A - q0*D
        MPYF    R2,R11          ; (A - q0*D)*r
        ADDF    R11,R3          ; q0 + correction
        RND     R3              ; q in [0.5, 2]

* 4. exponent and sign
        PUSHF   R3
        POP     R2              ; image of q (positive)
        LDI     R2,R11
        ASH     -24,R11         ; e_q
        ADDI    R10,R11         ; e = e_q + k
        CMPI    127,R11
        BGT     DIVF_OVF
        CMPI    -127,R11
        BLT     DIVF_ZERO
        LSH     8,R2
        LSH     -8,R2           ; fraction bits of q
        LSH     24,R11
        OR      R11,R2          ; new exponent field
        PUSH    R2
        POPF    R0              ; |a/d|
        NEGF    R0,R1           ; -|a/d| (exact; -2^-127 underflows to 0)
        LSH     8,R9            ; N = sign of the quotient
        LDFN    R1,R0
        RETS

DIVF_OVF:
        LSH     8,R9            ; N = sign of the quotient
        BN      DIVF_NMAX
        B       DIVF_PMAX

DIVF_DZ:
        LDF     R0,R0           ; x/0: saturate with the sign of x; 0/0 = 0
        BZ      DIVF_ZERO
        BN      DIVF_NMAX
DIVF_PMAX:
        LDHI    7F7Fh,R2        ; 0x7F7FFFFF = +3.4028235e38
        OR      0FFFFh,R2
        PUSH    R2
        POPF    R0
        RETS
DIVF_NMAX:
        LDHI    7F80h,R2        ; 0x7F800000 = -3.4028237e38
        PUSH    R2
        POPF    R0
        RETS
DIVF_ZERO:
        LDF     0.0,R0
        RETS

        .end
