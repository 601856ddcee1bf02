//! The general 2-operand forms `OP src, dst` (C4x User's Guide ch. 13, each
//! instruction's page; reference `c4x-cpu.md` §7.3–7.8).
//!
//! One arm per operation, each reading its own operand: a single dispatch on the
//! operation, each arm with its own branch history. (Reading the operand once ahead of
//! a dispatch by operand kind was tried: 6 % more host instructions in `general` on the
//! printed SDOF run.)

use super::{Ctx, F_ABSF, F_ARITH, F_C4X, F_FIX, F_LOAD, F_NEGF, F_NORM, F_RND};
use crate::bus::{AccessKind, Bus};
use crate::cpu::alu::{self, IRes};
use crate::cpu::{fpu, Fault, Flow, Recorder, Stop};
use crate::float::{FResult, F40};
use crate::isa::{Op, Src};
use crate::regs::{num, St};

impl<B: Bus, R: Recorder> Ctx<'_, B, R> {
    /// The operations of straight-line compiled code (LDF, LDI, ADDF/SUBF/MPYF, CMPI,
    /// PUSH/POP[F], ADDI/SUBI: ≈ 90 % of the general-form instructions of the SDOF ISR),
    /// expanded into the execute loop; the rest is [`Ctx::general_other`], out of line.
    /// (Out of line, every general-form instruction paid the call, the spill of the
    /// context and the operand, and a six-register prologue.)
    #[inline(always)]
    pub(super) fn general(&mut self, op: Op, src: Src, dst: u8) -> Result<Flow, Stop> {
        use Op::*;
        let d = dst & 31;
        match op {
            LDF | LDFI => self.ldf(src, d)?,
            LDI | LDII => self.ldi(src, d)?,
            ADDF => self.addf(src, d)?,
            SUBF => self.subf(src, d)?,
            MPYF => self.mpyf(src, d)?,
            SUBRF => {
                let b = self.read_f(src)?;
                let a = self.cpu.ext(d);
                self.put_f(d, fpu::subf(b, a), F_ARITH);
            }
            CMPI => self.cmpi(src, d)?,
            ADDI => self.addi(src, d)?,
            SUBI => self.subi(src, d)?,
            PUSH => self.push_r(d)?,
            PUSHF => self.pushf_r(d)?,
            POP => self.pop_r(d)?,
            POPF => self.popf_r(d)?,
            _ => return self.re().general_other(op, src, dst),
        }
        Ok(Flow::NEXT)
    }

    // One method per hot operation, shared by the dispatch above and the decode cache's
    // pre-resolved forms (`exec::pre`), so both run the same semantics.

    /// LDF/LDFI: a copy; N, Z from the value, V = 0, UF = 0, no latch (reference §7.6).
    #[inline(always)]
    pub(super) fn ldf(&mut self, src: Src, d: u8) -> Result<(), Stop> {
        let b = self.read_f(src)?;
        self.put_f(d, FResult { value: b, flags: Self::load_flags(b) }, F_LOAD);
        Ok(())
    }

    /// LDI/LDII: N, Z, V = 0 (reference §7.4).
    #[inline(always)]
    pub(super) fn ldi(&mut self, src: Src, d: u8) -> Result<(), Stop> {
        let b = self.read_i(src)?;
        self.put_i(d, alu::logic(b));
        Ok(())
    }

    /// ADDF/SUBF/MPYF: dst ← dst op src, the arithmetic flags (reference §7.6).
    #[inline(always)]
    fn arith_f(&mut self, src: Src, d: u8, op: impl Fn(F40, F40) -> FResult) -> Result<(), Stop> {
        let b = self.read_f(src)?;
        let a = self.cpu.ext(d);
        self.put_f(d, op(a, b), F_ARITH);
        Ok(())
    }

    #[inline(always)]
    pub(super) fn addf(&mut self, src: Src, d: u8) -> Result<(), Stop> {
        self.arith_f(src, d, fpu::addf)
    }

    #[inline(always)]
    pub(super) fn subf(&mut self, src: Src, d: u8) -> Result<(), Stop> {
        self.arith_f(src, d, fpu::subf)
    }

    #[inline(always)]
    pub(super) fn mpyf(&mut self, src: Src, d: u8) -> Result<(), Stop> {
        self.arith_f(src, d, fpu::mpyf)
    }

    /// CMPI: the flags of dst − src, no write, no overflow mode.
    #[inline(always)]
    pub(super) fn cmpi(&mut self, src: Src, d: u8) -> Result<(), Stop> {
        let b = self.read_i(src)?;
        let r = alu::sub(self.cpu.r[d as usize], b, 0, false);
        self.apply_flags(r.f, r.m);
        Ok(())
    }

    #[inline(always)]
    pub(super) fn addi(&mut self, src: Src, d: u8) -> Result<(), Stop> {
        let b = self.read_i(src)?;
        let r = alu::add(self.cpu.r[d as usize], b, 0, self.ovm());
        self.put_i(d, r);
        Ok(())
    }

    #[inline(always)]
    pub(super) fn subi(&mut self, src: Src, d: u8) -> Result<(), Stop> {
        let b = self.read_i(src)?;
        let r = alu::sub(self.cpu.r[d as usize], b, 0, self.ovm());
        self.put_i(d, r);
        Ok(())
    }

    // Stack (reference §7.4): push pre-increments SP, pop post-decrements.

    #[inline(always)]
    pub(super) fn push_r(&mut self, r: u8) -> Result<(), Stop> {
        let v = self.cpu.r[r as usize];
        self.push(v)
    }

    #[inline(always)]
    pub(super) fn pushf_r(&mut self, r: u8) -> Result<(), Stop> {
        let v = fpu::to_single(self.cpu.ext(r));
        self.push(v)
    }

    /// POP: flags as LDI.
    #[inline(always)]
    pub(super) fn pop_r(&mut self, d: u8) -> Result<(), Stop> {
        let v = self.pop()?;
        self.put_i(d, alu::logic(v));
        Ok(())
    }

    /// POPF: flags as LDF.
    #[inline(always)]
    pub(super) fn popf_r(&mut self, d: u8) -> Result<(), Stop> {
        let w = self.pop()?;
        let v = fpu::from_single(w);
        self.put_f(d, FResult { value: v, flags: Self::load_flags(v) }, F_LOAD);
        Ok(())
    }

    /// The other general-form operations (see [`Ctx::general`]).
    #[inline(never)]
    fn general_other(&mut self, op: Op, src: Src, dst: u8) -> Result<Flow, Stop> {
        use Op::*;
        let d = dst & 31;
        match op {
            // Integer arithmetic/logic `OP src, dst`: dst ← dst OP src. One arm per
            // operation (a single dispatch on `op`, each with its own branch history).
            AND => {
                let b = self.read_i(src)?;
                let r = alu::logic(self.cpu.r[d as usize] & b);
                self.put_i(d, r);
            }
            OR => {
                let b = self.read_i(src)?;
                let r = alu::logic(self.cpu.r[d as usize] | b);
                self.put_i(d, r);
            }
            SIGI => {
                // SIGI (C4x `SIGI src, dst`): treated as an interlocked load
                // [UNVERIFIED: reference §7.4].
                let b = self.read_i(src)?;
                self.put_i(d, alu::logic(b));
            }
            ADDC | SUBB | SUBRI | SUBRB | ANDN | XOR | ASH | LSH | MPYI | MPYSHI | MPYUHI => {
                let b = self.read_i(src)?;
                let a = self.cpu.r[d as usize];
                let res = self.int_op(op, a, b);
                self.put_i(d, res);
            }
            TSTB => {
                let b = self.read_i(src)?;
                let a = self.cpu.r[d as usize];
                let res = alu::logic(a & b);
                self.apply_flags(res.f, res.m);
            }
            ABSI | NEGI | NEGB | NOT => {
                let b = self.read_i(src)?;
                let res = self.unary_i(op, b);
                self.put_i(d, res);
            }
            LB0 | LB1 | LB2 | LB3 | LBU0 | LBU1 | LBU2 | LBU3 | LH0 | LH1 | LHU0 | LHU1 | LWL0
            | LWL1 | LWL2 | LWL3 | LWR0 | LWR1 | LWR2 | LWR3 | MB0 | MB1 | MB2 | MB3 | MH0
            | MH1 | MH2 | MH3 => {
                let b = self.read_i(src)?;
                let a = self.cpu.r[d as usize];
                let v = partial_load(op, a, b);
                // Flags as LDI [UNVERIFIED, reference §7.5].
                self.put_i(d, alu::logic(v));
            }
            SUBC => {
                let b = self.read_i(src)?;
                let a = self.cpu.r[d as usize];
                self.put_i_noflags(d, alu::subc(a, b));
            }
            ROL | ROLC | ROR | RORC => {
                let a = self.cpu.r[d as usize];
                let c = self.carry();
                let res = match op {
                    ROL => alu::rol(a),
                    ROR => alu::ror(a),
                    ROLC => alu::rolc(a, c),
                    _ => alu::rorc(a, c),
                };
                self.put_i(d, res);
            }
            // Float `OP src, dst`.
            CMPF => {
                let b = self.read_f(src)?;
                let a = self.cpu.ext(d);
                self.apply_flags(fpu::cmpf(a, b), F_ARITH);
            }
            ABSF | NEGF | NORM | RND | RCPF | RSQRF | FRIEEE => {
                let r = if op == FRIEEE {
                    // FRIEEE reads a raw IEEE-754 word (memory operand only).
                    let w = self.read_i(src)?;
                    fpu::frieee(w)
                } else {
                    let b = self.read_f(src)?;
                    self.unary_f(op, b)
                };
                let mask = match op {
                    RND => F_RND,
                    NEGF => F_NEGF,
                    ABSF => F_ABSF,
                    NORM => F_NORM,
                    _ => F_C4X,
                };
                self.put_f(d, r, mask);
            }
            TOIEEE => {
                let b = self.read_f(src)?;
                let (w, f) = fpu::toieee(b);
                // The IEEE word sits in the register as a single image, so STF stores it
                // unchanged [UNVERIFIED: register format of the TOIEEE result].
                self.put_f(d, FResult { value: fpu::from_single(w), flags: f }, F_C4X);
            }
            LDE => {
                // Exponent only; a new exponent of −128 (zero) clears the mantissa (MAME
                // `lde`). No flags.
                let b = self.read_f(src)?;
                let a = self.cpu.ext(d);
                let man = if b.exp == -128 { 0 } else { a.man };
                self.cpu.set_ext(d, F40 { exp: b.exp, man });
            }
            LDM => {
                // Mantissa only (a memory single gives bits 23-0 → mantissa 31-8, the
                // float operand conversion) [UNVERIFIED, reference §7.4]. No flags.
                let b = self.read_f(src)?;
                let a = self.cpu.ext(d);
                self.cpu.set_ext(d, F40 { exp: a.exp, man: b.man });
            }
            FIX => {
                let b = self.read_f(src)?;
                let (v, f) = fpu::fix(b);
                self.put_i(d, IRes { v, f, m: F_FIX });
            }
            FLOAT => {
                let b = self.read_i(src)?;
                self.put_f(d, fpu::float_int(b), F_LOAD);
            }
            // NOP: with an indirect operand the AR update still happens; no access
            // (C3x guide NOP page "ARn is modified if src is indirect"; reference §7.8).
            NOP => {
                if let Src::Ind(ind) = src {
                    self.cpu.indirect_update(ind);
                }
            }
            // IACK: dummy read of the operand address with the IACK pin asserted.
            IACK => {
                if let Some(a) = self.ea(src) {
                    self.cpu.pipe.note(self.bus, a, AccessKind::Iack);
                    if self.bus.iack(a).is_err() {
                        return Err(self.fault(Fault::Bus { pc: self.pc, addr: a, write: false }));
                    }
                    self.rec.read(a, 0);
                }
            }
            // RPTS src: RC ← src, RS = RE = pc+1, RM ← 1; the next instruction runs RC+1
            // times, fetched once (reference §7.7, C3x guide p.186).
            RPTS => {
                let v = self.read_i(src)?;
                let next = self.pc.wrapping_add(1);
                self.cpu.r[num::RC as usize] = v;
                self.cpu.r[num::RS as usize] = next;
                self.cpu.r[num::RE as usize] = next;
                self.cpu.r[num::ST as usize] |= St::RM.bits();
                return Ok(Flow::RPTS_START);
            }
            // LDA (C4x): address register ← src, no flags.
            LDA => {
                let v = self.read_i(src)?;
                self.put_i_noflags(d, v);
            }
            // LDPK (C4x): DP ← 16-bit immediate, no flags.
            LDPK => {
                let v = self.read_i(src)?;
                self.cpu.r[num::DP as usize] = v & 0xFFFF;
            }
            // LDHI (C4x): dst ← imm16 << 16 (the decoder shifts); flags as LDI
            // [UNVERIFIED: reference §7.4].
            LDHI => {
                let v = self.read_i(src)?;
                self.put_i(d, alu::logic(v));
            }
            IDLE | IDLE2 | SWI => return self.plain(op),
            _ => return Err(self.illegal()),
        }
        Ok(Flow::NEXT)
    }

    /// Unary integer operation on the source `b`.
    #[inline(always)]
    pub(super) fn unary_i(&self, op: Op, b: u32) -> IRes {
        use Op::*;
        let ovm = self.ovm();
        match op {
            ABSI => alu::absi(b, ovm),
            NEGI => alu::sub(0, b, 0, ovm),
            NEGB => alu::sub(0, b, self.carry(), ovm),
            NOT => alu::logic(!b),
            // LDI, LDII, SIGI (C4x `SIGI src, dst`: treated as an interlocked load
            // [UNVERIFIED: reference §7.4]).
            _ => alu::logic(b),
        }
    }
    /// Unary float operation.
    #[inline(always)]
    fn unary_f(&self, op: Op, b: F40) -> FResult {
        use Op::*;
        match op {
            ABSF => fpu::absf(b),
            NEGF => fpu::negf(b),
            NORM => fpu::norm(b),
            RND => fpu::rnd(b),
            RCPF => fpu::rcpf(b),
            RSQRF => fpu::rsqrf(b),
            // LDF, LDFI: a copy; N, Z from the value, V = 0, UF = 0.
            _ => FResult { value: b, flags: Self::load_flags(b) },
        }
    }
}

/// LB/LBU/LH/LHU/LWL/LWR/MB/MH: the selector is in the mnemonic.
#[inline(always)]
fn partial_load(op: Op, dst: u32, src: u32) -> u32 {
    use Op::*;
    match op {
        LB0 => alu::lb(src, 0),
        LB1 => alu::lb(src, 1),
        LB2 => alu::lb(src, 2),
        LB3 => alu::lb(src, 3),
        LBU0 => alu::lbu(src, 0),
        LBU1 => alu::lbu(src, 1),
        LBU2 => alu::lbu(src, 2),
        LBU3 => alu::lbu(src, 3),
        LH0 => alu::lh(src, 0),
        LH1 => alu::lh(src, 1),
        LHU0 => alu::lhu(src, 0),
        LHU1 => alu::lhu(src, 1),
        LWL0 => alu::lwl(dst, src, 0),
        LWL1 => alu::lwl(dst, src, 1),
        LWL2 => alu::lwl(dst, src, 2),
        LWL3 => alu::lwl(dst, src, 3),
        LWR0 => alu::lwr(dst, src, 0),
        LWR1 => alu::lwr(dst, src, 1),
        LWR2 => alu::lwr(dst, src, 2),
        LWR3 => alu::lwr(dst, src, 3),
        MB0 => alu::mb(dst, src, 0),
        MB1 => alu::mb(dst, src, 1),
        MB2 => alu::mb(dst, src, 2),
        MB3 => alu::mb(dst, src, 3),
        MH0 => alu::mh(dst, src, 0),
        MH1 => alu::mh(dst, src, 1),
        MH2 => alu::mh(dst, src, 2),
        _ => alu::mh(dst, src, 3),
    }
}
