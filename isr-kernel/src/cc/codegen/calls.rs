//! Calls: live registers spilled, then the arguments pushed last to first so that they are
//! the words right under the return address (reference §3.3), direct and indirect calls.

use super::*;

impl FnGen<'_> {
    pub(super) fn call(&mut self, callee: &Callee, args: &[TExpr], ret: &Type, want: bool) -> CG<Option<V>> {
        self.calls = true;
        // An indirect callee that itself calls is evaluated first, into a frame word.
        let mut temp = None;
        if let Callee::Indirect(f) = callee {
            if f.has_call() {
                let v = self.value(f)?;
                self.extra_frame += 1;
                let slot = (self.frame_base + self.extra_frame) as i32;
                let r = self.r(v)?;
                let dst = self.lv_operand(&self.frame_lv(slot))?;
                self.e("STI", format!("{r},{dst}"));
                self.regs.free(v);
                temp = Some(slot);
            }
        }
        // Everything live is pushed *below* the arguments (reference §3.3: arguments are
        // the words right under the return address).
        self.regs.spill_all(&mut self.out);
        for a in args.iter().rev() {
            let v = self.value(a)?;
            let r = self.r(v)?;
            self.e(if self.regs.kind(v) == K::Float { "PUSHF" } else { "PUSH" }, r);
            self.regs.free(v);
        }
        match callee {
            Callee::Direct(s) => self.e("CALL", s),
            Callee::Indirect(f) => {
                match temp {
                    Some(slot) => {
                        let src = self.lv_operand(&self.frame_lv(slot))?;
                        self.e("LDI", format!("{src},AR0"));
                    }
                    None => {
                        let v = self.value(f)?;
                        let r = self.r(v)?;
                        self.e("LDI", format!("{r},AR0"));
                        self.regs.free(v);
                    }
                }
                self.e("CALLU", "AR0");
            }
        }
        if !args.is_empty() {
            self.e("SUBI", format!("{},SP", args.len()));
        }
        if ret.is_void() {
            return Ok(None);
        }
        let v = self.regs.claim(0, kind_of(ret));
        if want {
            Ok(Some(v))
        } else {
            self.regs.free(v);
            Ok(None)
        }
    }
}
