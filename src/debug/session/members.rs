//! Struct/union members at a stop: what `? state.a`, `disp state`, `wa state` show of an
//! object member by member, and the type a member path has (its default format, and how
//! `set state.a.x = 0` stores its value). The layouts come from the COFF structure records
//! (`c40_loader::coff::layout`; cl30 -g's `.stag`/`.member`/`.eos`, SPRU035's symbolic
//! debugging directives).

use c40_loader::coff::{Field, Layout};

use super::super::expr::{self, Val};
use super::super::show::{self, Fmt};
use super::{no_memory, Chip, Session};

/// The default format of a word of COFF type `typ`: a pointer unsigned, an untyped word
/// (or a struct's) signed.
pub(super) fn coff_fmt(typ: u16) -> Fmt {
    if (typ >> 4) & 3 == 1 {
        return Fmt::Unsigned;
    }
    match Fmt::for_type(typ & 0xF) {
        Fmt::All => Fmt::Dec,
        f => f,
    }
}

impl Session {
    /// `e` as a member path alone (`state.a`, `pts[1].y`): its address and layout; `Ok(None)`
    /// when `e` is no member path; an error names the member and the tag, or the bounds.
    pub(super) fn member_at(&self, chip: &Chip, e: &str) -> Result<Option<(u32, Layout)>, String> {
        let view = self.view(chip);
        let Some((base, steps)) = expr::member_path(e.trim(), &view) else { return Ok(None) };
        if let Some((a, l)) = view.local(&base) {
            let Some(layout) = l.layout.as_deref() else { return Ok(None) };
            return layout.find(&base, &steps).map(|(off, m)| Some((a.wrapping_add(off), m.clone())));
        }
        match self.prog.member(&base, &steps) {
            Some(r) => r.map(|(a, l)| Some((a, l.clone()))),
            None => Ok(None),
        }
    }

    /// The COFF type of `e` when it is a member path to a scalar (an array's element type
    /// for an element).
    pub(super) fn member_type(&self, chip: &Chip, e: &str) -> Option<u16> {
        match self.member_at(chip, e) {
            Ok(Some((_, Layout::Scalar { typ }))) => Some(typ),
            _ => None,
        }
    }

    /// `e` as an object shown member by member: a struct/union global by name, or a member
    /// path to a struct, a union or an array. Its address and fields.
    pub(super) fn aggregate(&self, chip: &Chip, e: &str) -> Result<Option<(u32, Vec<Field>)>, String> {
        if let Some((a, l)) = self.view(chip).local(e.trim()) {
            return Ok(l.layout.as_ref().map(|x| (a, x.fields())));
        }
        if let Some(s) = self.prog.lookup(e.trim()) {
            return Ok(s.fields.clone().map(|f| (s.addr, f)));
        }
        Ok(match self.member_at(chip, e)? {
            Some((_, Layout::Scalar { .. })) | None => None,
            Some((addr, l)) => Some((addr, l.fields())),
        })
    }

    /// One line per field, `NAME.a.x = 0.125`, `NAME.w[0..3] = 1.5 -0.03125 4.0`, each by
    /// its type (`fmt` overrides).
    pub(super) fn field_lines(&self, chip: &Chip, name: &str, base: u32, fields: &[Field], fmt: Option<Fmt>) -> Result<Vec<String>, String> {
        let mut out = Vec::new();
        for x in fields {
            let f = fmt.unwrap_or_else(|| coff_fmt(x.typ));
            let mut vals = Vec::new();
            for k in 0..x.count {
                let at = base.wrapping_add(x.offset).wrapping_add(k);
                vals.push(show::value(Val::word(chip.peek(at).ok_or_else(|| no_memory(at))?), f));
            }
            let sep = if x.path.starts_with('[') || x.path.is_empty() { "" } else { "." };
            out.push(match x.count {
                1 => format!("{name}{sep}{} = {}", x.path, vals[0]),
                n => format!("{name}{sep}{}[0..{n}] = {}", x.path, vals.join(" ")),
            });
        }
        Ok(out)
    }

    /// What `? e` and the watch window show: `e = value`, or for an object shown member by
    /// member (no format given) a line per field.
    pub(super) fn value_lines(&self, chip: &Chip, e: &str, f: Option<Fmt>) -> Result<Vec<String>, String> {
        if f.is_none() {
            if let Some((addr, fields)) = self.aggregate(chip, e)? {
                return self.field_lines(chip, e.trim(), addr, &fields, None);
            }
        }
        let v = expr::eval(e, &self.view(chip))?;
        Ok(vec![format!("{e} = {}", show::value(v, f.unwrap_or(self.fmt_of(chip, e))))])
    }
}
