//! Conversions between int, unsigned and float (`FLOAT`, `FIX` with the truncation fix-up,
//! the 2^31/2^32 adjustments; the doc of [`super`] gives the sequences).

use super::*;

impl FnGen<'_> {
    pub(super) fn convert(&mut self, v: V, c: Conv) -> CG<V> {
        match c {
            Conv::IntToFloat { unsigned } => {
                let r = self.r(v)?;
                self.e("FLOAT", format!("{r},{r}"));
                self.regs.set_kind(v, K::Float);
                if unsigned {
                    // A set top bit read as negative: add 2^32 (exact in 40 bits).
                    let l = self.fs.label();
                    let two32 = self.fs.consts.operand(Entry::Float(0x2000_0000));
                    self.e("BGE", &l);
                    self.e("ADDF", format!("{two32},{r}"));
                    self.label(&l);
                }
                Ok(v)
            }
            Conv::FloatToInt { unsigned } => {
                let d = self.alloc(K::Int)?;
                let t = self.alloc(K::Float)?;
                let rx = self.r(v)?;
                let rd = self.r(d)?;
                let rt = self.r(t)?;
                let lend = self.fs.label();
                if unsigned {
                    let lsigned = self.fs.label();
                    let two31 = self.fs.consts.operand(Entry::Float(0x1F00_0000));
                    self.e("CMPF", format!("{two31},{rx}"));
                    self.e("BLT", &lsigned);
                    self.e("SUBF", format!("{two31},{rx}"));
                    self.e("FIX", format!("{rx},{rd}"));
                    let top = self.fs.consts.operand(Entry::Int(0x8000_0000));
                    self.e("ADDI", format!("{top},{rd}"));
                    self.e("B", &lend);
                    self.label(&lsigned);
                }
                self.e("FIX", format!("{rx},{rd}"));
                self.e("BGE", &lend);
                self.e("FLOAT", format!("{rd},{rt}"));
                self.e("CMPF", format!("{rt},{rx}"));
                self.e("BEQ", &lend);
                self.e("ADDI", format!("1,{rd}"));
                self.label(&lend);
                self.regs.free(t);
                self.regs.free(v);
                Ok(d)
            }
        }
    }
}
