* divi.asm -- rts40: integer division helpers for compiled code (c40emu runtime library)
*
* Contract (NOT the stack convention; what TI's compiler calls for "/" and "%" on ints):
*   DIV_I40   R0 = R0 / R1   signed, truncating toward zero (C)
*   DIV_U40   R0 = R0 / R1   unsigned
*   DIV_U     the same entry under the name TI's v4.x compilers call (issue #17)
*   MOD_I40   R0 = R0 % R1   signed; the remainder has the dividend's sign (C)
*   MOD_U40   R0 = R0 % R1   unsigned
*   uses R0-R3, R9, RC, RS, RE, ST (flags; RM during the loop) and one stack word (an
*        internal CALL); all other registers are preserved.
* Wrap-around: INT_MIN / -1 = INT_MIN, INT_MIN % -1 = 0 (two's complement, as Rust's
* wrapping_div / wrapping_rem). Assumes ST.OVM = 0 (c_int00 clears it and compiled code
* never sets it): with OVM = 1, ABSI/NEGI of INT_MIN would saturate.
* Division by zero (documented choice, the RISC-V rule; no trap, no flag):
*   DIV_U40(x, 0) = 0xFFFFFFFF   DIV_I40(x, 0) = -1   MOD_U40(x, 0) = MOD_I40(x, 0) = x
*
* Method: restoring division, one quotient bit per step, 32 steps in an RPTB loop
* (__udivmod). The quotient bits are shifted into R0 as the dividend's bits leave it; the
* carry of each step's compare is the complement of the quotient bit, so the final NOT
* gives the quotient. Divisors >= 2^31 (unsigned) are handled separately: the quotient
* is then 0 or 1, and no partial remainder of the loop can exceed 32 bits otherwise.

        .global DIV_I40, DIV_U40, DIV_U, MOD_I40, MOD_U40

        .text
DIV_U:
DIV_U40:
        LDI     R1,R1
        BZ      DIVU_Z
        CALL    __udivmod
        RETS
DIVU_Z:
        LDI     -1,R0           ; x / 0 = 0xFFFFFFFF
        RETS

MOD_U40:
        LDI     R1,R1
        BZ      MOD_Z           ; x % 0 = x
        CALL    __udivmod
        LDI     R2,R0
MOD_Z:
        RETS

DIV_I40:
        LDI     R1,R1
        BZ      DIVU_Z          ; x / 0 = -1
        XOR3    R0,R1,R9        ; bit 31 = sign of the quotient
        ABSI    R0              ; |x| (INT_MIN stays 0x80000000 = 2^31 unsigned)
        ABSI    R1
        CALL    __udivmod
        NEGI    R0,R3
        LDI     R9,R9
        LDILT   R3,R0
        RETS

MOD_I40:
        LDI     R1,R1
        BZ      MOD_Z           ; x % 0 = x
        LDI     R0,R9           ; sign of the dividend
        ABSI    R0
        ABSI    R1
        CALL    __udivmod
        NEGI    R2,R3
        LDI     R9,R9
        LDILT   R3,R2
        LDI     R2,R0
        RETS

* __udivmod: R0 = n, R1 = d (unsigned, d != 0) -> R0 = n / d, R2 = n % d. Uses R3, RC,
* RS, RE, ST. Internal to this module.
__udivmod:
        LDI     R1,R1
        BN      UD_BIG          ; d >= 2^31
        LDI     0,R2            ; partial remainder
        LDI     31,RC           ; 32 steps
        RPTB    UD_END
        ADDC    R0,R0           ; shift the previous step's carry in, the dividend's top bit out
        ADDC    R2,R2           ; remainder = 2*remainder + that bit (< 2^32: remainder < d < 2^31)
        SUBI3   R1,R2,R3        ; remainder - d; C = borrow = NOT quotient bit
UD_END: LDIHS   R3,R2           ; no borrow: keep the difference (LDIcond leaves the flags)
        ADDC    R0,R0           ; the last step's carry
        NOT     R0              ; carries -> quotient bits
        RETS
UD_BIG:
        SUBI3   R1,R0,R2        ; n - d; C = borrow (n < d)
        LDILO   R0,R2           ; n < d: remainder n, quotient 0
        LDILO   0,R0
        LDIHS   1,R0            ; n >= d: remainder n - d, quotient 1
        RETS

        .end
