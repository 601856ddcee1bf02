//! Per-instruction semantics (reference `c4x-cpu.md` §7; TMS320C4x User's Guide ch. 13).
//!
//! Flag application (reference §2.2, C4x guide §14.2, PDF p.417): an instruction's
//! flags are written only if its destination is R0–R11, or ST.SET_COND = 1 and the
//! destination is any other primary register except ST; compares/tests (CMPF, CMPF3,
//! CMPI, CMPI3, TSTB, TSTB3) always. Within that, each instruction changes only the
//! flags it affects (its `mask`), and LV/LUF latch whenever V/UF are produced set.
//! Never touching flags: stores, branches, LDA, LDPK, LDE, LDM, LDIcond/LDFcond, RPTx,
//! PUSH/PUSHF, SUBC, LDEP/LDPE, the loads of LDx∥STx / LDx∥LDx (MAME `ldfstf`,
//! `ldisti`).

use super::alu::{self, IRes, C, LUF, LV, N, NZVU, UF, V};
use super::{fpu, Cpu, Fault, Flow, Recorder, Stop};
use crate::bus::Bus;
use crate::float::{FResult, F40};
use crate::isa::{IllegalReason, Instr, Op, Src};
use crate::regs::{is_ext, num, St};

mod general;
mod parallel;
mod pre;

use parallel::{mac_spec, Mac};
pub(crate) use pre::Pre;

// Affected flags per float instruction (reference §7.6 table; LV/LUF in a mask = that
// latch is set when V/UF is produced).
/// ADDF/SUBF/SUBRF/MPYF/CMPF and their triadic forms: LUF ↑, LV ↑, UF N Z V; C —.
const F_ARITH: u32 = NZVU | LV | LUF;
/// RND: LUF ↑, LV ↑, UF, N, V; **Z unaffected** (C3UGm p.660–661; gotcha 7).
const F_RND: u32 = N | V | UF | LV | LUF;
/// NEGF: LV ↑, UF N Z V; LUF — (reference §7.6).
const F_NEGF: u32 = NZVU | LV;
/// ABSF: LV ↑, UF (0) N Z V (reference §7.6).
const F_ABSF: u32 = NZVU | LV;
/// NORM: LUF ↑, UF N Z, V (0) (C3UGm p.640).
const F_NORM: u32 = NZVU | LUF;
/// LDF/LDFI/POPF/FLOAT: N Z, V = 0, UF = 0, no latch.
const F_LOAD: u32 = NZVU;
/// FIX: LV ↑, N Z V, UF = 0 (C3UG p.557).
const F_FIX: u32 = NZVU | LV;
/// RCPF/RSQRF/TOIEEE/FRIEEE (C4x): N Z V UF as crate::float defines them, latching both
/// [UNVERIFIED: the C4x pages' status lists were not reachable].
const F_C4X: u32 = NZVU | LV | LUF;

/// Execution context of one instruction.
pub(crate) struct Ctx<'a, B, R> {
    pub cpu: &'a mut Cpu,
    pub bus: &'a mut B,
    pub rec: &'a mut R,
    /// Address of the instruction.
    pub pc: u32,
    pub word: u32,
}

impl<B: Bus, R: Recorder> Ctx<'_, B, R> {
    // ------------------------------------------------------------------ memory

    /// A data read, timed by the pipeline (plain memory by the fast path).
    #[inline(always)]
    pub(crate) fn load(&mut self, addr: u32) -> Result<u32, Stop> {
        match self.cpu.pipe.read(self.bus, addr) {
            Ok(v) => {
                self.rec.read(addr, v);
                Ok(v)
            }
            Err(_) => Err(self.fault(Fault::Bus { pc: self.pc, addr, write: false })),
        }
    }

    /// [`Ctx::load`] without the timing note (the caller classified the access).
    #[inline(always)]
    pub(crate) fn load_untimed(&mut self, addr: u32) -> Result<u32, Stop> {
        match self.bus.read(addr) {
            Ok(v) => {
                self.rec.read(addr, v);
                Ok(v)
            }
            Err(_) => Err(self.fault(Fault::Bus { pc: self.pc, addr, write: false })),
        }
    }

    /// A data write, as [`Ctx::load`].
    #[inline(always)]
    pub(crate) fn store(&mut self, addr: u32, v: u32) -> Result<(), Stop> {
        match self.cpu.pipe.write(self.bus, addr, v) {
            Ok(()) => {
                self.rec.write(addr, v);
                Ok(())
            }
            Err(_) => Err(self.fault(Fault::Bus { pc: self.pc, addr, write: true })),
        }
    }

    /// Park `f` in the CPU and return the error token. (Only the CPU pointer goes to the
    /// cold code, so the context itself never needs a memory image on the hot path.)
    #[inline(always)]
    pub(crate) fn fault(&mut self, f: Fault) -> Stop {
        park(self.cpu, f)
    }

    /// The instruction's form is not one this executor knows (only a malformed,
    /// hand-built `Instr` gets here).
    #[inline(always)]
    pub(crate) fn illegal(&mut self) -> Stop {
        park_illegal(self.cpu, self.pc, self.word)
    }

    /// A second context on the same machine, for the out-of-line forms: their calls take
    /// this copy's address, so the execute loop's own context is never address-taken and
    /// stays in registers (when any call took it, the context was rebuilt in memory for
    /// every instruction).
    #[inline(always)]
    pub(crate) fn re(&mut self) -> Ctx<'_, B, R> {
        Ctx { cpu: &mut *self.cpu, bus: &mut *self.bus, rec: &mut *self.rec, pc: self.pc, word: self.word }
    }

    // ------------------------------------------------------------------ operands

    /// Effective address of a memory operand (performing its AR update), or `None` for
    /// register/immediate operands.
    #[inline(always)]
    fn ea(&mut self, src: Src) -> Option<u32> {
        match src {
            Src::Direct(off) => Some(self.cpu.direct_address(off)),
            Src::Ind(ind) => Some(self.cpu.indirect_update(ind)),
            _ => None,
        }
    }

    /// Integer source operand.
    #[inline(always)]
    fn read_i(&mut self, src: Src) -> Result<u32, Stop> {
        match src {
            Src::Reg(r) => Ok(self.cpu.r[(r & 31) as usize]),
            Src::Direct(off) => {
                let a = self.cpu.direct_address(off);
                self.load(a)
            }
            Src::Ind(ind) => {
                let a = self.cpu.indirect_update(ind);
                self.load(a)
            }
            Src::Imm(v) => Ok(v),
            Src::FImm(f) => Ok(fpu::to_single(f)),
        }
    }

    /// Float source operand (memory words are singles; an integer immediate, which the
    /// decoder never gives a float instruction, reads as a single too).
    #[inline(always)]
    fn read_f(&mut self, src: Src) -> Result<F40, Stop> {
        match src {
            Src::Reg(r) => Ok(self.cpu.ext(r)),
            Src::FImm(f) => Ok(f),
            Src::Imm(v) => Ok(fpu::from_single(v)),
            mem => {
                let w = self.read_i(mem)?;
                Ok(fpu::from_single(w))
            }
        }
    }

    #[inline(always)]
    fn read_ind(&mut self, a: u32, float: bool) -> Result<Val, Stop> {
        let w = self.load(a)?;
        Ok(if float { Val::F(fpu::from_single(w)) } else { Val::I(w) })
    }

    // ------------------------------------------------------------------ results

    #[inline(always)]
    fn st(&self) -> u32 {
        self.cpu.r[num::ST as usize]
    }

    #[inline(always)]
    fn ovm(&self) -> bool {
        self.st() & St::OVM.bits() != 0
    }

    #[inline(always)]
    fn carry(&self) -> u32 {
        self.st() & C
    }

    /// Does a write to `dst` update the flags (§2.2)?
    #[inline(always)]
    fn flags_for(&self, dst: u8) -> bool {
        is_ext(dst) || (self.st() & St::SET_COND.bits() != 0 && dst != num::ST)
    }

    /// Apply the flags of `mask` (C V Z N UF) from the produced flags `f`; latch LV from V
    /// and LUF from UF where `mask` holds LV / LUF (latches are only ever set).
    #[inline(always)]
    fn apply_flags(&mut self, f: u32, mask: u32) {
        let st = self.st();
        let m5 = mask & 0x1F;
        let fm = f & m5;
        let latch = (((fm & V) << 4) | ((fm & UF) << 2)) & mask;
        self.cpu.r[num::ST as usize] = (st & !m5) | fm | latch;
    }

    /// Integer result to `dst` (bits 31-0; an R register keeps its exponent), then flags.
    #[inline(always)]
    fn put_i(&mut self, dst: u8, res: IRes) {
        let dst = dst & 31;
        self.cpu.set_reg(dst, res.v);
        if self.flags_for(dst) {
            self.apply_flags(res.f, res.m);
        }
    }

    /// Integer write without flags.
    #[inline(always)]
    fn put_i_noflags(&mut self, dst: u8, v: u32) {
        self.cpu.set_reg(dst & 31, v);
    }

    /// Float result to `dst` (all 40 bits), then the flags in `mask`.
    #[inline(always)]
    fn put_f(&mut self, dst: u8, res: FResult, mask: u32) {
        let dst = dst & 31;
        self.cpu.set_ext(dst, res.value);
        if self.flags_for(dst) {
            self.apply_flags(res.flags, mask);
        }
    }

    /// LDF-style flags of a loaded float: N = sign bit, Z = exponent −128, V = 0, UF = 0
    /// (reference §7.6 LDF row; MAME `OR_NZF`).
    #[inline(always)]
    fn load_flags(v: F40) -> u32 {
        ((v.man >> 28) & N) | (((v.exp == -128) as u32) << 2)
    }

    // ------------------------------------------------------------------ dispatch

    #[inline(always)]
    pub(crate) fn exec(&mut self, instr: &Instr) -> Result<Flow, Stop> {
        match *instr {
            Instr::Gen { op, src, dst } => self.general(op, src, dst),
            Instr::Tri { op, src1, src2, dst, .. } => self.re().triadic(op, src1, src2, dst),
            Instr::Store { op, src, dst } => {
                match op {
                    Op::STF | Op::STFI => self.stf(src & 31, dst)?,
                    Op::STI | Op::STII => self.sti(src & 31, dst)?,
                    _ => return Err(self.illegal()),
                }
                Ok(Flow::NEXT)
            }
            Instr::StoreImm { imm, dst } => {
                self.store_to(dst, imm)?;
                Ok(Flow::NEXT)
            }
            Instr::CondLoad { op, cond, src, dst } => {
                // The operand is read, and any AR updated, whatever the condition;
                // no flags (reference §7.4, gotcha 4).
                let c = super::condition(cond, self.st());
                match op {
                    Op::LDFcond | Op::LDF => {
                        let v = self.read_f(src)?;
                        if c {
                            self.cpu.set_ext(dst, v);
                        }
                    }
                    Op::LDIcond | Op::LDI => {
                        let v = self.read_i(src)?;
                        if c {
                            self.put_i_noflags(dst, v);
                        }
                    }
                    _ => return Err(self.illegal()),
                }
                Ok(Flow::NEXT)
            }
            Instr::ParStore { op, src1, src2, dst1, st_op, src3, dst2 } => {
                self.re().par_store(op, src1, src2, dst1, st_op, src3, dst2)
            }
            Instr::ParLoad { op, src_a, dst_a, src_b, dst_b } => {
                let float = match op {
                    Op::LDF => true,
                    Op::LDI => false,
                    _ => return Err(self.illegal()),
                };
                // B (bits 15-8 → 21-19) is decoded first: its AR update is the one kept
                // when both use the same AR, and A is written last, so A wins when both
                // load the same register (MAME `ldfldf`/`ldildi`; the hardware rule for
                // colliding destinations is [UNVERIFIED], reference gotcha 17).
                let (b, a) = self.cpu.indirect_pair(src_b, src_a);
                let vb = self.read_ind(b, float)?;
                let va = self.read_ind(a, float)?;
                self.put_val_noflags(dst_b, vb);
                self.put_val_noflags(dst_a, va);
                Ok(Flow::NEXT)
            }
            Instr::ParStore2 { op, src_a, dst_a, src_b, dst_b } => {
                let (va, vb) = match op {
                    Op::STF => (
                        fpu::to_single(self.cpu.ext(src_a)),
                        fpu::to_single(self.cpu.ext(src_b)),
                    ),
                    Op::STI => (self.cpu.r[(src_a & 31) as usize], self.cpu.r[(src_b & 31) as usize]),
                    _ => return Err(self.illegal()),
                };
                // As LDx∥LDx: B's address (bits 15-8) is formed first and its AR update
                // kept; B is written first, A last (MAME `stfstf`/`stisti`).
                let (b, a) = self.cpu.indirect_pair(dst_b, dst_a);
                self.store(b, vb)?;
                self.store(a, va)?;
                Ok(Flow::NEXT)
            }
            Instr::ParMpy { op, add_op, ma, mb, aa, ab, d1, d2 } => {
                self.re().par_mpy(op, add_op, [ma, mb, aa, ab], d1, d2)
            }
            Instr::Branch { op, cond, target } => self.branch(op, cond, target),
            Instr::DecBranch { op, cond, ar, target } => self.dec_branch(op, cond, ar, target),
            Instr::Trap { op, cond, n } => self.re().trap(op, cond, n),
            Instr::Return { op, cond } => self.re().ret(op, cond),
            Instr::Ldep { ex, dst } => {
                // LDEP ex, dst: expansion register 0 = IVTP, any other = TVTP (BU-H note
                // "IVTP is 0 and TVTP is 1"; HEL-D); no flags [UNVERIFIED flags].
                let v = if ex == 0 { self.cpu.ivtp } else { self.cpu.tvtp };
                self.put_i_noflags(dst, v);
                Ok(Flow::NEXT)
            }
            Instr::Ldpe { src, ex } => {
                let v = self.cpu.r[(src & 31) as usize];
                if ex == 0 {
                    self.cpu.ivtp = v;
                } else {
                    self.cpu.tvtp = v;
                }
                Ok(Flow::NEXT)
            }
            Instr::Plain { op } => self.re().plain(op),
        }
    }

    #[inline(always)]
    fn put_val_noflags(&mut self, dst: u8, v: Val) {
        match v {
            Val::I(i) => self.put_i_noflags(dst, i),
            Val::F(f) => self.cpu.set_ext(dst, f),
        }
    }

    /// STF/STFI `r, dst`: the register's single-precision image.
    #[inline(always)]
    fn stf(&mut self, r: u8, dst: Src) -> Result<(), Stop> {
        let v = fpu::to_single(self.cpu.ext(r));
        self.store_to(dst, v)
    }

    /// STI/STII `r, dst`: bits 31-0.
    #[inline(always)]
    fn sti(&mut self, r: u8, dst: Src) -> Result<(), Stop> {
        let v = self.cpu.r[r as usize];
        self.store_to(dst, v)
    }

    /// A store destination: direct or indirect memory (the decoder gives nothing else;
    /// a register destination is written as a register, an immediate one ignored).
    #[inline(always)]
    fn store_to(&mut self, dst: Src, v: u32) -> Result<(), Stop> {
        match dst {
            Src::Reg(r) => {
                self.put_i_noflags(r, v);
                Ok(())
            }
            Src::Imm(_) | Src::FImm(_) => Ok(()),
            mem => match self.ea(mem) {
                Some(a) => self.store(a, v),
                None => Ok(()),
            },
        }
    }

    /// NOP, IDLE, IDLE2, SWI, SIGI (C3x form).
    fn plain(&mut self, op: Op) -> Result<Flow, Stop> {
        match op {
            Op::NOP | Op::SIGI => Ok(Flow::NEXT),
            // IDLE: ST.GIE ← 1, then wait for an interrupt (MAME `idle`; the C3x IDLE
            // page sets GIE [UNVERIFIED for the C4x: timing reference Q15]). IDLE2 (clock
            // stop) is treated alike.
            Op::IDLE | Op::IDLE2 => {
                self.cpu.r[num::ST as usize] |= St::GIE.bits();
                Ok(Flow::IDLE)
            }
            // SWI: reserved for the emulator (XDS) — modelled as a breakpoint that stops
            // the run with PC on it [UNVERIFIED: no vector documented in the reference].
            Op::SWI => Ok(Flow::SWI),
            _ => Err(self.illegal()),
        }
    }

    /// Binary integer operation `a OP b`: `a` is the destination (2-operand) or src1
    /// (triadic, the byte at bits 15-8), `b` the source / src2 (reference §4.3, gotcha 13).
    #[inline(always)]
    fn int_op(&self, op: Op, a: u32, b: u32) -> IRes {
        use Op::*;
        let ovm = self.ovm();
        match op {
            ADDI | ADDI3 => alu::add(a, b, 0, ovm),
            ADDC | ADDC3 => alu::add(a, b, self.carry(), ovm),
            SUBI | SUBI3 => alu::sub(a, b, 0, ovm),
            SUBB | SUBB3 => alu::sub(a, b, self.carry(), ovm),
            SUBRI => alu::sub(b, a, 0, ovm),
            SUBRB => alu::sub(b, a, self.carry(), ovm),
            CMPI | CMPI3 => alu::sub(a, b, 0, false),
            AND | AND3 => alu::logic(a & b),
            TSTB | TSTB3 => alu::logic(a & b),
            ANDN | ANDN3 => alu::logic(a & !b),
            OR | OR3 => alu::logic(a | b),
            XOR | XOR3 => alu::logic(a ^ b),
            ASH | ASH3 => alu::ash(a, b),
            LSH | LSH3 => alu::lsh(a, b),
            MPYI | MPYI3 => alu::mpyi(a, b, ovm),
            MPYSHI | MPYSHI3 => alu::mpyshi(a, b),
            MPYUHI | MPYUHI3 => alu::mpyuhi(a, b),
            // Not a binary integer op (only reachable from a malformed Instr): leave the
            // destination's value and the flags as they are.
            _ => IRes { v: a, f: 0, m: 0 },
        }
    }

    // ------------------------------------------------------------------ 3-operand

    /// `OP3 src2, src1, dst` computes `dst ← src1 OP src2` (reference §4.3). Memory
    /// operands are formed (and their ARs updated) before register operands are read, so
    /// a register operand naming the same AR sees the updated value (MAME `*_indreg`).
    fn triadic(&mut self, op: Op, src1: Src, src2: Src, dst: u8) -> Result<Flow, Stop> {
        use Op::*;
        let float = matches!(op, ADDF3 | SUBF3 | MPYF3 | CMPF3);
        let (v1, v2) = self.read2(src1, src2, float)?;
        match (v1, v2) {
            (Val::I(a), Val::I(b)) => {
                let res = self.int_op(op, a, b);
                if matches!(op, CMPI3 | TSTB3) {
                    self.apply_flags(res.f, res.m);
                } else if res.m == 0 {
                    return Err(self.illegal());
                } else {
                    self.put_i(dst, res);
                }
            }
            (Val::F(a), Val::F(b)) => match op {
                ADDF3 => self.put_f(dst, fpu::addf(a, b), F_ARITH),
                SUBF3 => self.put_f(dst, fpu::subf(a, b), F_ARITH),
                MPYF3 => self.put_f(dst, fpu::mpyf(a, b), F_ARITH),
                _ => self.apply_flags(fpu::cmpf(a, b), F_ARITH),
            },
            _ => return Err(self.illegal()),
        }
        Ok(Flow::NEXT)
    }

    /// Read two source operands of a triadic instruction.
    #[inline(always)]
    fn read2(&mut self, s1: Src, s2: Src, float: bool) -> Result<(Val, Val), Stop> {
        if let (Src::Ind(i1), Src::Ind(i2)) = (s1, s2) {
            let (a1, a2) = self.cpu.indirect_pair(i1, i2);
            let v1 = self.read_ind(a1, float)?;
            let v2 = self.read_ind(a2, float)?;
            return Ok((v1, v2));
        }
        let reg_first = matches!(s1, Src::Reg(_)) && !matches!(s2, Src::Reg(_));
        if reg_first {
            let v2 = self.read_val(s2, float)?;
            let v1 = self.read_val(s1, float)?;
            Ok((v1, v2))
        } else {
            let v1 = self.read_val(s1, float)?;
            let v2 = self.read_val(s2, float)?;
            Ok((v1, v2))
        }
    }

    #[inline(always)]
    fn read_val(&mut self, s: Src, float: bool) -> Result<Val, Stop> {
        Ok(if float { Val::F(self.read_f(s)?) } else { Val::I(self.read_i(s)?) })
    }
}

/// An operand value read for an instruction that may be integer or float.
#[derive(Clone, Copy, Debug)]
enum Val {
    I(u32),
    F(F40),
}

/// [`Ctx::fault`]'s cold half.
#[cold]
#[inline(never)]
fn park(cpu: &mut Cpu, f: Fault) -> Stop {
    cpu.fault = f;
    Stop
}

/// [`Ctx::illegal`]'s cold half.
#[cold]
#[inline(never)]
fn park_illegal(cpu: &mut Cpu, pc: u32, word: u32) -> Stop {
    park(cpu, Fault::Illegal { pc, word, reason: IllegalReason::UnknownOpcode })
}
