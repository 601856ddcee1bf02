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
use super::timing::Static;
use super::{fpu, Cpu, Fault, Flow, Recorder, Stop};
use crate::bus::{AccessKind, Bus};
use crate::float::{FResult, F40};
use crate::isa::{IllegalReason, Ind, Instr, Op, PSrc, Src};
use crate::regs::{is_ext, num, St};

mod general;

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

    /// Park `f` in the CPU and return the error token.
    #[cold]
    #[inline(never)]
    pub(crate) fn fault(&mut self, f: Fault) -> Stop {
        self.cpu.fault = f;
        Stop
    }

    /// The instruction's form is not one this executor knows (only a malformed,
    /// hand-built `Instr` gets here).
    #[cold]
    pub(crate) fn illegal(&mut self) -> Stop {
        let (pc, word) = (self.pc, self.word);
        self.fault(Fault::Illegal { pc, word, reason: IllegalReason::UnknownOpcode })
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
            Instr::Tri { op, src1, src2, dst, .. } => self.triadic(op, src1, src2, dst),
            Instr::Store { op, src, dst } => {
                let v = match op {
                    Op::STF | Op::STFI => fpu::to_single(self.cpu.ext(src)),
                    Op::STI | Op::STII => self.cpu.r[(src & 31) as usize],
                    _ => return Err(self.illegal()),
                };
                self.store_to(dst, v)?;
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
                self.par_store(op, src1, src2, dst1, st_op, src3, dst2)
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
                self.par_mpy(op, add_op, [ma, mb, aa, ab], d1, d2)
            }
            Instr::Branch { op, cond, target } => self.branch(op, cond, target),
            Instr::DecBranch { op, cond, ar, target } => self.dec_branch(op, cond, ar, target),
            Instr::Trap { op, cond, n } => self.trap(op, cond, n),
            Instr::Return { op, cond } => self.ret(op, cond),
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
            Instr::Plain { op } => self.plain(op),
        }
    }

    #[inline(always)]
    fn put_val_noflags(&mut self, dst: u8, v: Val) {
        match v {
            Val::I(i) => self.put_i_noflags(dst, i),
            Val::F(f) => self.cpu.set_ext(dst, f),
        }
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

    // ------------------------------------------------------------------ parallel

    /// `OP … ∥ STx src3, dst2`. All sources (the store data register included) are read
    /// before any result is written. The operation's register operand (`src1`, bits
    /// 21-19) is its *second* operand: SUBI3/SUBF3 compute `ind − reg`, ASH3/LSH3 shift
    /// the indirect operand by the register count (MAME `subi3sti`: `SUBI(dreg, src2,
    /// src1)`, `subf3stf`, `ash3sti`; binutils prints `ash3 R0, *+AR0(1), R0` with the
    /// count first). LDF/LDI in parallel set no flags (MAME `ldfstf`, `ldisti`).
    #[allow(clippy::too_many_arguments)]
    fn par_store(
        &mut self,
        op: Op,
        src1: Option<u8>,
        src2: Ind,
        dst1: u8,
        st_op: Op,
        src3: u8,
        dst2: Ind,
    ) -> Result<Flow, Stop> {
        use Op::*;
        let data = match st_op {
            STF => fpu::to_single(self.cpu.ext(src3)),
            STI => self.cpu.r[(src3 & 31) as usize],
            _ => return Err(self.illegal()),
        };
        let float = matches!(op, ABSF | ADDF3 | FLOAT | LDF | MPYF3 | NEGF | SUBF3 | TOIEEE);
        let (ra, wa) = self.cpu.indirect_pair(src2, dst2);
        let w = self.load(ra)?;
        let reg = src1.map(|r| r & 31);
        match op {
            LDI => self.put_i_noflags(dst1, w),
            LDF => self.cpu.set_ext(dst1, fpu::from_single(w)),
            ABSI | NEGI | NOT => {
                let res = self.unary_i(op, w);
                self.put_i(dst1, res);
            }
            ADDI3 | AND3 | ASH3 | LSH3 | MPYI3 | OR3 | SUBI3 | XOR3 => {
                let b = reg.map_or(0, |r| self.cpu.r[r as usize]);
                let res = self.int_op(op, w, b);
                self.put_i(dst1, res);
            }
            FIX => {
                let (v, f) = fpu::fix(fpu::from_single(w));
                self.put_i(dst1, IRes { v, f, m: F_FIX });
            }
            FLOAT => self.put_f(dst1, fpu::float_int(w), F_LOAD),
            FRIEEE => self.put_f(dst1, fpu::frieee(w), F_C4X),
            _ if float => {
                let x = fpu::from_single(w);
                let b = reg.map_or(F40::ZERO, |r| self.cpu.ext(r));
                let (r, m) = match op {
                    ABSF => (fpu::absf(x), F_ABSF),
                    NEGF => (fpu::negf(x), F_NEGF),
                    ADDF3 => (fpu::addf(x, b), F_ARITH),
                    MPYF3 => (fpu::mpyf(x, b), F_ARITH),
                    SUBF3 => (fpu::subf(x, b), F_ARITH),
                    _ => {
                        // TOIEEE
                        let (iw, f) = fpu::toieee(x);
                        (FResult { value: fpu::from_single(iw), flags: f }, F_C4X)
                    }
                };
                self.put_f(dst1, r, m);
            }
            _ => return Err(self.illegal()),
        }
        self.store(wa, data)?;
        Ok(Flow::NEXT)
    }

    /// `MPYx3 ma, mb, d1 ∥ ADDx3/SUBx3 aa, ab, d2` (assembler operand order, as decoded):
    /// d1 ← ma × mb, d2 ← ab + aa or ab − aa. All operands are read before either result
    /// is written. The two indirect operands are the word's src3 (bits 15-8) and src4
    /// (bits 7-0); both addresses are formed from the unmodified ARs, src3 is decoded
    /// first and its AR update is the one kept if both use the same AR (MAME
    /// `mpyaddf_0..3`: `INDIRECT_1_DEF(op >> 8)` then `INDIRECT_1(op)`). Flags: the
    /// multiply's, then the add's, so N, Z, V, UF end as the add/subtract's and LV/LUF
    /// latch from both [UNVERIFIED: the parallel pages' status lists were not reachable].
    #[inline(never)]
    fn par_mpy(
        &mut self,
        op: Op,
        add_op: Op,
        srcs: [PSrc; 4],
        d1: u8,
        d2: u8,
    ) -> Result<Flow, Stop> {
        match mac_spec(op, add_op, srcs, d1, d2) {
            Some(spec) => {
                self.mac_step(&spec)?;
                Ok(Flow::NEXT)
            }
            None => self.par_mpy_other(op, add_op, srcs, d1, d2),
        }
    }

    /// One MPYx3 ∥ ADDx3/SUBx3 of the decoded shapes: the two indirect operands are the
    /// word's src3 (bits 15-8) and src4 (bits 7-0); both addresses are formed from the
    /// unmodified ARs, src3 first, and src3's AR update is the one kept when both use the
    /// same AR (MAME `mpyaddf_0..3`: `INDIRECT_1_DEF(op >> 8)` then `INDIRECT_1(op)`).
    /// All operands are read before either result is written. Shared by the single-step
    /// path and the RPTS repeat path, so both have the same semantics.
    #[inline(always)]
    pub(crate) fn mac_step(&mut self, m: &MacSpec) -> Result<(), Stop> {
        let (a3, a4) = self.cpu.indirect_pair(m.i3, m.i4);
        let w3 = self.load(a3)?;
        let w4 = self.load(a4)?;
        if m.fext {
            // The decoded case (registers R0–R7, d1 ∈ R0/R1, d2 ∈ R2/R3): raw 40-bit
            // register accesses, both results, then one ST update equal to applying the
            // multiply's flags and then the add's.
            let (r1, r2, d1, d2) = (m.r1 as usize & 31, m.r2 as usize & 31, m.d1 as usize & 31, m.d2 as usize & 31);
            let y1 = F40 { exp: self.cpu.exp[r1], man: self.cpu.r[r1] };
            let y2 = F40 { exp: self.cpu.exp[r2], man: self.cpu.r[r2] };
            let (p, s) = mac_core_f(m, w3, w4, y1, y2);
            self.cpu.r[d1] = p.value.man;
            self.cpu.exp[d1] = p.value.exp;
            self.cpu.r[d2] = s.value.man;
            self.cpu.exp[d2] = s.value.exp;
            let st = self.st();
            self.cpu.r[num::ST as usize] = mac_st(st, p.flags, s.flags);
        } else if m.float {
            let (y1, y2) = (self.cpu.ext(m.r1), self.cpu.ext(m.r2));
            let (p, s) = mac_core_f(m, w3, w4, y1, y2);
            self.put_f(m.d1, p, F_ARITH);
            self.put_f(m.d2, s, F_ARITH);
        } else {
            let (y1, y2) = (self.ireg(m.r1), self.ireg(m.r2));
            let v = match m.p {
                0 => [w4, w3, y2, y1],
                1 => [w3, y1, y2, w4],
                2 => [y2, y1, w4, w3],
                _ => [w3, y1, w4, y2],
            };
            self.mpy_add_i(v, m.sub, m.d1, m.d2);
        }
        Ok(())
    }

    /// Up to `budget` RPTS repetitions of a float [`MacSpec`] whose registers are all
    /// extended (the decoded case), stopping after the last pass (RC decremented below
    /// 0: RM cleared) or at a fault. Each repetition is [`Ctx::mac_step`]'s semantics and
    /// writes the same state, with the arrangement (P) a compile-time constant and ST/RC
    /// kept in locals between passes (nothing else changes them during RPTS: no interrupt
    /// is taken and the instruction writes only R0–R3 and ARs). Returns the repetitions
    /// done and whether the repeat finished.
    ///
    /// Each repetition is also scheduled through the pipeline (`tim`, no fetch); the loop
    /// stops before a repetition that would start at or after `limit_t` (internal time).
    pub(crate) fn mac_repeat_f(
        &mut self,
        m: &MacSpec,
        budget: u64,
        tim: &Static,
        limit_t: u64,
    ) -> (u64, Result<bool, Stop>) {
        let r = match m.p {
            0 => self.mac_repeat_f_p::<0>(m, budget, tim, limit_t),
            1 => self.mac_repeat_f_p::<1>(m, budget, tim, limit_t),
            2 => self.mac_repeat_f_p::<2>(m, budget, tim, limit_t),
            _ => self.mac_repeat_f_p::<3>(m, budget, tim, limit_t),
        };
        self.cpu.pipe.rep_stop();
        r
    }

    #[inline(always)]
    fn mac_repeat_f_p<const P: u8>(
        &mut self,
        m: &MacSpec,
        budget: u64,
        tim: &Static,
        limit_t: u64,
    ) -> (u64, Result<bool, Stop>) {
        let (d1, d2) = (m.d1 & 31, m.d2 & 31);
        let (r1, r2) = (m.r1 & 31, m.r2 & 31);
        // Which register operand each result lands in (d2 is written after d1).
        let sub = m.sub;
        let mut st = self.st();
        let mut rc = self.cpu.r[num::RC as usize];
        let mut k = 0u64;
        // Timing in loop locals: `tf` with the repetitions since `k0` in the steady
        // state; `kmax` bounds the loop by the budget and the cycle limit.
        let mut tf = self.cpu.pipe.rep_fast();
        let mut k0 = 0u64;
        let mut kmax = tf.kmax(0, budget, limit_t);
        while k < kmax {
            let (a3, a4) = self.cpu.indirect_pair(m.i3, m.i4);
            // Timing: the two reads classified here (the steady state compares them with
            // the previous repetition's), then loaded without the per-access notes.
            let c3 = match tf.class(a3, 0) {
                Some(c) => c,
                None => self.cpu.pipe.classify_slow(&mut tf, self.bus, a3, AccessKind::Read, 0),
            };
            let c4 = match tf.class(a4, 1) {
                Some(c) => c,
                None => self.cpu.pipe.classify_slow(&mut tf, self.bus, a4, AccessKind::Read, 1),
            };
            let w3 = match self.load_untimed(a3) {
                Ok(w) => w,
                Err(e) => {
                    self.cpu.pipe.rep_fast_done(tf, k - k0);
                    return (k, Err(e));
                }
            };
            let w4 = match self.load_untimed(a4) {
                Ok(w) => w,
                Err(e) => {
                    self.cpu.pipe.rep_fast_done(tf, k - k0);
                    return (k, Err(e));
                }
            };
            let y1 = F40 { exp: self.cpu.exp[r1 as usize], man: self.cpu.r[r1 as usize] };
            let y2 = F40 { exp: self.cpu.exp[r2 as usize], man: self.cpu.r[r2 as usize] };
            let (p, s) = mac_core_f_p(P, sub, w3, w4, y1, y2);
            // d1, d2 are extended registers (checked by `float_ext`): plain 40-bit writes.
            self.cpu.r[d1 as usize] = p.value.man;
            self.cpu.exp[d1 as usize] = p.value.exp;
            self.cpu.r[d2 as usize] = s.value.man;
            self.cpu.exp[d2 as usize] = s.value.exp;
            st = mac_st(st, p.flags, s.flags);
            if !tf.steady(c3, c4) {
                self.cpu.pipe.rep_slow(&mut tf, k - k0, tim, c3, c4);
                k0 = k + 1;
                kmax = tf.kmax(k + 1, budget, limit_t);
            }
            k += 1;
            rc = rc.wrapping_sub(1);
            self.cpu.r[num::RC as usize] = rc;
            if (rc as i32) < 0 {
                st &= !St::RM.bits();
                self.cpu.r[num::ST as usize] = st;
                self.cpu.pipe.rep_fast_done(tf, k - k0);
                return (k, Ok(true));
            }
            self.cpu.r[num::ST as usize] = st;
        }
        self.cpu.pipe.rep_fast_done(tf, k - k0);
        (k, Ok(false))
    }

    #[inline(always)]
    fn ireg(&self, r: u8) -> u32 {
        self.cpu.r[(r & 31) as usize]
    }

    /// d1 ← ma × mb, d2 ← ab ± aa (float), multiply flags then add flags.
    #[inline(always)]
    fn mpy_add_f(&mut self, [ma, mb, aa, ab]: [F40; 4], sub: bool, d1: u8, d2: u8) {
        let p = fpu::mpyf(ma, mb);
        let s = if sub { fpu::subf(ab, aa) } else { fpu::addf(ab, aa) };
        let (d1, d2) = (d1 & 31, d2 & 31);
        if is_ext(d1) && is_ext(d2) {
            // The decoded case (d1 ∈ R0/R1, d2 ∈ R2/R3): both results, then one ST update
            // equal to applying the multiply's flags and then the add's.
            self.cpu.r[d1 as usize] = p.value.man;
            self.cpu.exp[d1 as usize] = p.value.exp;
            self.cpu.r[d2 as usize] = s.value.man;
            self.cpu.exp[d2 as usize] = s.value.exp;
            let latch = |f: u32| (((f & V) << 4) | ((f & UF) << 2)) & F_ARITH;
            let st = self.st();
            self.cpu.r[num::ST as usize] =
                (st & !NZVU) | (s.flags & NZVU) | latch(p.flags) | latch(s.flags);
        } else {
            self.put_f(d1, p, F_ARITH);
            self.put_f(d2, s, F_ARITH);
        }
    }

    /// Integer form (MPYI3 ∥ ADDI3/SUBI3), with OVM.
    #[inline(always)]
    fn mpy_add_i(&mut self, [ma, mb, aa, ab]: [u32; 4], sub: bool, d1: u8, d2: u8) {
        let ovm = self.ovm();
        let p = alu::mpyi(ma, mb, ovm);
        let s = if sub { alu::sub(ab, aa, 0, ovm) } else { alu::add(ab, aa, 0, ovm) };
        self.put_i(d1, p);
        self.put_i(d2, s);
    }

    /// Any other operand shape or op (only from hand-built instructions): every indirect
    /// address formed first, the first indirect's update written last, reads in order.
    #[cold]
    #[inline(never)]
    fn par_mpy_other(
        &mut self,
        op: Op,
        add_op: Op,
        srcs: [PSrc; 4],
        d1: u8,
        d2: u8,
    ) -> Result<Flow, Stop> {
        use Op::*;
        let float = match op {
            MPYF3 | MPYF => true,
            MPYI3 | MPYI => false,
            _ => return Err(self.illegal()),
        };
        let sub = match add_op {
            ADDF3 | ADDI3 | ADDF | ADDI => false,
            SUBF3 | SUBI3 | SUBF | SUBI => true,
            _ => return Err(self.illegal()),
        };
        let mut addr = [0u32; 4];
        let mut upd = [(0usize, 0u32); 4];
        let mut n = 0;
        for (k, s) in srcs.iter().enumerate() {
            if let PSrc::Ind(ind) = *s {
                let (a, new) = self.cpu.indirect(ind);
                addr[k] = a;
                // Only a modifying mode writes its AR back (see `Cpu::indirect_pair`).
                if super::addressing::modifies_ar(ind.mode) {
                    upd[n] = ((num::AR0 + (ind.ar & 7)) as usize, new);
                    n += 1;
                }
            }
        }
        for &(reg, new) in upd[..n].iter().rev() {
            self.cpu.r[reg] = new;
        }
        let mut w = [0u32; 4];
        for (k, s) in srcs.iter().enumerate() {
            w[k] = match *s {
                PSrc::Reg(r) => self.cpu.r[(r & 31) as usize],
                PSrc::Ind(_) => self.load(addr[k])?,
            };
        }
        if float {
            let mut v = [F40::ZERO; 4];
            for (k, s) in srcs.iter().enumerate() {
                v[k] = match *s {
                    PSrc::Reg(r) => self.cpu.ext(r),
                    PSrc::Ind(_) => fpu::from_single(w[k]),
                };
            }
            self.mpy_add_f(v, sub, d1, d2);
        } else {
            self.mpy_add_i(w, sub, d1, d2);
        }
        Ok(Flow::NEXT)
    }
}

/// A decoded-shape parallel multiply-add, resolved once (the RPTS path reuses it for
/// every repetition).
#[derive(Clone, Copy, Debug)]
pub(crate) struct MacSpec {
    float: bool,
    /// Float and every register operand extended (the decoded case): raw 40-bit
    /// register reads/writes suffice.
    fext: bool,
    sub: bool,
    /// P field (operand arrangement), 0–3.
    p: u8,
    i3: Ind,
    i4: Ind,
    r1: u8,
    r2: u8,
    d1: u8,
    d2: u8,
}

impl MacSpec {
    /// Float form with every register operand extended (what the decoder produces).
    #[inline(always)]
    pub(crate) fn float_ext(&self) -> bool {
        self.fext
    }
}

/// Float MAC of one repetition: (product → d1, sum/difference → d2) from the loaded
/// words of src3/src4 and the register operands src1/src2, arranged per P.
#[inline(always)]
fn mac_core_f(m: &MacSpec, w3: u32, w4: u32, y1: F40, y2: F40) -> (FResult, FResult) {
    mac_core_f_p(m.p, m.sub, w3, w4, y1, y2)
}

/// [`mac_core_f`] with the arrangement `p` as a parameter that the RPTS path passes as a
/// constant (one specialised loop per P).
#[inline(always)]
fn mac_core_f_p(p: u8, sub: bool, w3: u32, w4: u32, y1: F40, y2: F40) -> (FResult, FResult) {
    let (x3, x4) = (fpu::from_single(w3), fpu::from_single(w4));
    // [ma, mb, aa, ab] per P (decoder's shapes).
    let [ma, mb, aa, ab] = match p {
        0 => [x4, x3, y2, y1],
        1 => [x3, y1, y2, x4],
        2 => [y2, y1, x4, x3],
        _ => [x3, y1, x4, y2],
    };
    let prod = fpu::mpyf(ma, mb);
    let sum = if sub { fpu::subf(ab, aa) } else { fpu::addf(ab, aa) };
    (prod, sum)
}

/// ST after a float MPY ∥ ADD: the add's N Z V UF, LV/LUF latched from both.
#[inline(always)]
fn mac_st(st: u32, pf: u32, sf: u32) -> u32 {
    let f = pf | sf; // latching is OR-linear: latch(pf) | latch(sf) = latch(pf | sf)
    (st & !NZVU) | (sf & NZVU) | ((f & V) << 4) | ((f & UF) << 2)
}

/// Recognise the decoder's four operand shapes of `MPYx3 ∥ ADDx3/SUBx3` (see
/// `decode`: per P, which of ma/mb/aa/ab are src1–src4).
#[inline(always)]
pub(crate) fn mac_spec(op: Op, add_op: Op, srcs: [PSrc; 4], d1: u8, d2: u8) -> Option<MacSpec> {
    use Op::*;
    let float = match op {
        MPYF3 => true,
        MPYI3 => false,
        _ => return None,
    };
    let sub = match (float, add_op) {
        (true, ADDF3) | (false, ADDI3) => false,
        (true, SUBF3) | (false, SUBI3) => true,
        _ => return None,
    };
    let (p, i3, i4, r1, r2) = match srcs {
        // P=0: ma = src4, mb = src3, aa = src2, ab = src1.
        [PSrc::Ind(i4), PSrc::Ind(i3), PSrc::Reg(r2), PSrc::Reg(r1)] => (0, i3, i4, r1, r2),
        // P=1: ma = src3, mb = src1, aa = src2, ab = src4.
        [PSrc::Ind(i3), PSrc::Reg(r1), PSrc::Reg(r2), PSrc::Ind(i4)] => (1, i3, i4, r1, r2),
        // P=2: ma = src2, mb = src1, aa = src4, ab = src3.
        [PSrc::Reg(r2), PSrc::Reg(r1), PSrc::Ind(i4), PSrc::Ind(i3)] => (2, i3, i4, r1, r2),
        // P=3: ma = src3, mb = src1, aa = src4, ab = src2.
        [PSrc::Ind(i3), PSrc::Reg(r1), PSrc::Ind(i4), PSrc::Reg(r2)] => (3, i3, i4, r1, r2),
        _ => return None,
    };
    let fext = float && is_ext(r1 & 31) && is_ext(r2 & 31) && is_ext(d1 & 31) && is_ext(d2 & 31);
    Some(MacSpec { float, fext, sub, p, i3, i4, r1, r2, d1, d2 })
}

/// An operand value read for an instruction that may be integer or float.
#[derive(Clone, Copy, Debug)]
enum Val {
    I(u32),
    F(F40),
}


