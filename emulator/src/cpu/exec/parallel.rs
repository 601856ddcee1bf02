//! The parallel forms: `OP ∥ STx`, `MPYx3 ∥ ADDx3/SUBx3` and its RPTS fast path
//! (C4x User's Guide ch. 13, the parallel instruction pages; reference `c4x-cpu.md` §4.4).

use super::{Ctx, Pre, F_ABSF, F_ARITH, F_C4X, F_FIX, F_LOAD, F_NEGF};
use crate::bus::{AccessKind, Bus};
use crate::cpu::alu::{self, IRes, NZVU, UF, V};
use crate::cpu::timing::Static;
use crate::cpu::{fpu, Flow, Recorder, Stop};
use crate::float::{FResult, F40};
use crate::isa::{Ind, Op, PSrc};
use crate::regs::{is_ext, num, St};

impl<B: Bus, R: Recorder> Ctx<'_, B, R> {
    /// `OP … ∥ STx src3, dst2`. All sources (the store data register included) are read
    /// before any result is written. The operation's register operand (`src1`, bits
    /// 21-19) is its *second* operand: SUBI3/SUBF3 compute `ind − reg`, ASH3/LSH3 shift
    /// the indirect operand by the register count (MAME `subi3sti`: `SUBI(dreg, src2,
    /// src1)`, `subf3stf`, `ash3sti`; binutils prints `ash3 R0, *+AR0(1), R0` with the
    /// count first). LDF/LDI in parallel set no flags (MAME `ldfstf`, `ldisti`).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn par_store(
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
    pub(super) fn par_mpy(
        &mut self,
        op: Op,
        add_op: Op,
        srcs: [PSrc; 4],
        d1: u8,
        d2: u8,
    ) -> Result<Flow, Stop> {
        match mac_spec(op, add_op, srcs, d1, d2) {
            Some(spec) => {
                self.mac_once(&spec)?;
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
    pub(crate) fn mac_once(&mut self, m: &Mac) -> Result<(), Stop> {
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

    /// Up to `budget` RPTS repetitions of a float [`Mac`] whose registers are all
    /// extended (the decoded case), stopping after the last pass (RC decremented below
    /// 0: RM cleared) or at a fault. Each repetition is [`Ctx::mac_once`]'s semantics and
    /// writes the same state, with the arrangement (P) a compile-time constant and ST/RC
    /// kept in locals between passes (nothing else changes them during RPTS: no interrupt
    /// is taken and the instruction writes only R0–R3 and ARs). Returns the repetitions
    /// done and whether the repeat finished.
    ///
    /// Each repetition is also scheduled through the pipeline (`tim`, no fetch); the loop
    /// stops before a repetition that would start at or after `limit_t` (internal time).
    pub(crate) fn mac_repeat_f(
        &mut self,
        pre: &Pre,
        budget: u64,
        tim: &Static,
        limit_t: u64,
    ) -> (u64, Result<bool, Stop>) {
        // Only a MAC passes `Pre::float_ext`; anything else does no repetition here, and
        // the execute loop then runs it one repetition at a time.
        let Pre::Mac(m) = pre else { return (0, Ok(false)) };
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
        m: &Mac,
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
                if crate::cpu::addressing::modifies_ar(ind.mode) {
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
pub(crate) struct Mac {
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

impl Mac {
    /// Float form with every register operand extended (what the decoder produces).
    #[inline(always)]
    pub(crate) fn float_ext(&self) -> bool {
        self.fext
    }
}

/// Float MAC of one repetition: (product → d1, sum/difference → d2) from the loaded
/// words of src3/src4 and the register operands src1/src2, arranged per P.
#[inline(always)]
fn mac_core_f(m: &Mac, w3: u32, w4: u32, y1: F40, y2: F40) -> (FResult, FResult) {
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
pub(crate) fn mac_spec(op: Op, add_op: Op, srcs: [PSrc; 4], d1: u8, d2: u8) -> Option<Mac> {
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
    Some(Mac { float, fext, sub, p, i3, i4, r1, r2, d1, d2 })
}
