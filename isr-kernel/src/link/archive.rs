//! Libraries: archives of COFF objects in the standard Unix `ar` format (the System V / GNU
//! variant), standing in for TI's `rts40.lib` / `prts40.lib`.
//!
//! Layout (the `ar(5)` format as GNU binutils writes it):
//! - the global header `!<arch>\n`;
//! - members, each a 60-byte header — name[16], mtime[12], uid[6], gid[6], mode[8] (octal),
//!   size[10] (decimal, bytes), `` `\n `` — then the data, padded to an even length with `\n`;
//! - an optional first member named `/`: the symbol index, a big-endian u32 count N, N
//!   big-endian u32 byte offsets of the defining members' headers, then N NUL-terminated
//!   symbol names;
//! - an optional member named `//`: long member names, each ended by `/\n`; a member whose
//!   name is `/123` takes its name from offset 123 there. Short names are written `name/`.
//!
//! The writer makes a reproducible file (uid, gid 0, mode 644, mtime 0 unless a date was set
//! for the member with [`Archive::set_date`], as the archiver's `-u` does) with a symbol index
//! of every defined `C_EXT` symbol of every member that is a COFF object, so `-x` rereading can
//! go by the index. The reader accepts archives without an index (e.g. made by a GNU `ar`
//! that does not know TI COFF) and builds the index from the members itself.

use c40_loader::coff::{self, Coff, StorageClass, N_UNDEF};

const MAGIC: &[u8; 8] = b"!<arch>\n";
const HDR: usize = 60;

/// One member: its name and bytes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Member {
    pub name: String,
    pub data: Vec<u8>,
}

/// A parsed archive.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Archive {
    pub members: Vec<Member>,
    /// (symbol, index into `members`) in index order.
    pub index: Vec<(String, usize)>,
    /// Each member's header date (mtime, seconds since 1970; 0: none recorded), by member
    /// number; kept in step with `members` by `add`/`replace`/`delete`.
    dates: Vec<u64>,
}

/// The external symbols a COFF object defines (C_EXT with a section or absolute), which is
/// what an archive index lists.
pub fn defined_globals(c: &Coff) -> Vec<String> {
    c.symbols
        .iter()
        .filter(|s| {
            s.class == StorageClass::C_EXT && s.section != N_UNDEF && s.section >= coff::N_ABS
        })
        .map(|s| s.name.clone())
        .collect()
}

impl Archive {
    /// An archive of `members`, with the index built from the members that parse as COFF.
    pub fn from_members(members: Vec<Member>) -> Self {
        let mut index = Vec::new();
        for (i, m) in members.iter().enumerate() {
            if let Ok(c) = coff::parse(&m.data) {
                for s in defined_globals(&c) {
                    index.push((s, i));
                }
            }
        }
        let dates = vec![0; members.len()];
        Archive { members, index, dates }
    }

    /// Members of COFF objects, named `name`, given as models.
    pub fn from_objects(objects: &[(String, Coff)]) -> Result<Self, coff::WriteError> {
        let mut members = Vec::new();
        for (n, c) in objects {
            members.push(Member {
                name: n.clone(),
                data: coff::to_bytes(c)?,
            });
        }
        Ok(Self::from_members(members))
    }

    /// The first member named `name`.
    pub fn position(&self, name: &str) -> Option<usize> {
        self.members.iter().position(|m| m.name == name)
    }

    /// Add `m` at the end (the archiver's `-a`); a member of that name already there is
    /// refused, the archive unchanged.
    pub fn add(&mut self, m: Member) -> Result<(), String> {
        check_member_name(&m.name)?;
        if self.position(&m.name).is_some() {
            return Err(format!("`{}` is already a member (replace it with -r)", m.name));
        }
        self.members.push(m);
        self.dates.resize(self.members.len() - 1, 0);
        self.dates.push(0);
        self.reindex();
        Ok(())
    }

    /// Replace the member of `m`'s name in place, or add `m` at the end when there is none
    /// (the archiver's `-r`); `true` if a member was replaced.
    pub fn replace(&mut self, m: Member) -> Result<bool, String> {
        check_member_name(&m.name)?;
        let replaced = match self.position(&m.name) {
            Some(i) => {
                self.members[i] = m;
                // The old date was the old contents'.
                self.set_date(i, 0);
                true
            }
            None => {
                self.members.push(m);
                self.dates.resize(self.members.len() - 1, 0);
                self.dates.push(0);
                false
            }
        };
        self.reindex();
        Ok(replaced)
    }

    /// Delete the member `name` (the archiver's `-d`).
    pub fn delete(&mut self, name: &str) -> Result<(), String> {
        let i = self.position(name).ok_or_else(|| format!("no member `{name}`"))?;
        self.members.remove(i);
        if i < self.dates.len() {
            self.dates.remove(i);
        }
        self.reindex();
        Ok(())
    }

    /// Member `i`'s header date (seconds since 1970), 0 when none was recorded.
    pub fn date(&self, i: usize) -> u64 {
        self.dates.get(i).copied().unwrap_or(0)
    }

    /// Record `date` (seconds since 1970) in member `i`'s header; no member `i`: nothing. The
    /// header's field holds 12 decimal digits, so a later date is stored as 999999999999.
    pub fn set_date(&mut self, i: usize, date: u64) {
        if i < self.members.len() {
            self.dates.resize(self.members.len(), 0);
            self.dates[i] = date.min(999_999_999_999);
        }
    }

    /// The symbol index again after the members changed (it holds member numbers).
    fn reindex(&mut self) {
        let members = std::mem::take(&mut self.members);
        let mut dates = std::mem::take(&mut self.dates);
        dates.resize(members.len(), 0);
        *self = Self::from_members(members);
        self.dates = dates;
    }

    /// Serialize (see the module doc).
    pub fn to_bytes(&self) -> Vec<u8> {
        // Long names table.
        let mut long = Vec::new();
        let mut names = Vec::new();
        for m in &self.members {
            // A name of up to 15 bytes without '/' fits as "name/"; others go to "//".
            if m.name.len() <= 15 && !m.name.contains('/') && !m.name.is_empty() {
                names.push(format!("{}/", m.name));
            } else {
                names.push(format!("/{}", long.len()));
                long.extend_from_slice(m.name.as_bytes());
                long.extend_from_slice(b"/\n");
            }
        }
        let padded = |n: usize| n + (n & 1);
        // Index size, then member offsets.
        let mut index_body_len = 4 + 4 * self.index.len();
        for (s, _) in &self.index {
            index_body_len += s.len() + 1;
        }
        let mut off = MAGIC.len();
        if !self.index.is_empty() {
            off += HDR + padded(index_body_len);
        }
        if !long.is_empty() {
            off += HDR + padded(long.len());
        }
        let mut member_off = Vec::new();
        for m in &self.members {
            member_off.push(off);
            off += HDR + padded(m.data.len());
        }

        let mut out = Vec::with_capacity(off);
        out.extend_from_slice(MAGIC);
        let put = |out: &mut Vec<u8>, name: &str, date: u64, data: &[u8]| {
            out.extend_from_slice(
                format!(
                    "{name:<16}{:<12}{:<6}{:<6}{:<8}{:<10}`\n",
                    date,
                    0,
                    0,
                    644,
                    data.len()
                )
                .as_bytes(),
            );
            out.extend_from_slice(data);
            if data.len() & 1 == 1 {
                out.push(b'\n');
            }
        };
        if !self.index.is_empty() {
            let mut body = Vec::with_capacity(index_body_len);
            body.extend_from_slice(&(self.index.len() as u32).to_be_bytes());
            for (_, m) in &self.index {
                let o = member_off.get(*m).copied().unwrap_or(0);
                body.extend_from_slice(&(o as u32).to_be_bytes());
            }
            for (s, _) in &self.index {
                body.extend_from_slice(s.as_bytes());
                body.push(0);
            }
            put(&mut out, "/", 0, &body);
        }
        if !long.is_empty() {
            put(&mut out, "//", 0, &long);
        }
        for (i, (m, n)) in self.members.iter().zip(&names).enumerate() {
            put(&mut out, n, self.date(i), &m.data);
        }
        out
    }

    /// Whether `bytes` start like an archive.
    pub fn is_archive(bytes: &[u8]) -> bool {
        bytes.starts_with(MAGIC)
    }

    /// Parse an archive. Never panics; errors name the byte offset.
    pub fn parse(bytes: &[u8]) -> Result<Self, String> {
        if !Self::is_archive(bytes) {
            return Err("not an archive (no `!<arch>` header)".into());
        }
        let Raw { members, index, offsets, dates } = Raw::read(bytes)?;
        match index {
            Some(ix) => {
                let index = parse_index(&ix, &offsets)?;
                Ok(Archive { members, index, dates })
            }
            None => Ok(Archive { dates, ..Self::from_members(members) }),
        }
    }
}

/// A member name this format stores and reads back, and that is safe to extract as a file in
/// a directory: not empty, no `/` or `\` (the long-names table ends a name with `/`), no
/// control characters, no space at either end (short names are space-padded), not `.` or
/// `..`. Names of any length are kept, long ones in the `//` table.
pub fn check_member_name(name: &str) -> Result<(), String> {
    let bad = name.is_empty()
        || name == "."
        || name == ".."
        || name.contains(['/', '\\'])
        || name.chars().any(char::is_control)
        || name.starts_with(' ')
        || name.ends_with(' ');
    if bad {
        return Err(format!(
            "`{}` cannot be a member name (empty, `.`, `..`, a `/` or `\\`, a control character or an outer space)",
            name.escape_debug()
        ));
    }
    Ok(())
}

/// An archive's members as stored, before its symbol index is read.
struct Raw {
    members: Vec<Member>,
    /// The `/` member's bytes (the symbol index), if any.
    index: Option<Vec<u8>>,
    /// The header offset of each member.
    offsets: Vec<usize>,
    /// The header date of each member (a field that is not a decimal number: 0, unknown —
    /// only the archiver's `-u` looks at it, and then replaces such a member).
    dates: Vec<u64>,
}

impl Raw {
    fn read(bytes: &[u8]) -> Result<Raw, String> {
        let mut off = MAGIC.len();
        let mut raw = Raw { members: Vec::new(), index: None, offsets: Vec::new(), dates: Vec::new() };
        let mut long: Vec<u8> = Vec::new();
        while off < bytes.len() {
            if bytes.len() - off < HDR {
                // GNU ar pads to even length; a lone trailing newline is harmless.
                if bytes[off..].iter().all(|&b| b == b'\n') {
                    break;
                }
                return Err(format!("truncated member header at byte {off}"));
            }
            let h = &bytes[off..off + HDR];
            if &h[58..60] != b"`\n" {
                return Err(format!(
                    "bad member header at byte {off} (no `\\n terminator)"
                ));
            }
            let field =
                |a: usize, b: usize| String::from_utf8_lossy(&h[a..b]).trim_end().to_string();
            let name = field(0, 16);
            let size: usize = field(48, 58)
                .parse()
                .map_err(|_| format!("bad member size `{}` at byte {}", field(48, 58), off + 48))?;
            let start = off + HDR;
            let end = start.checked_add(size).filter(|&e| e <= bytes.len()).ok_or_else(|| {
                format!("member at byte {off} claims {size} bytes but the file has {} after its header", bytes.len() - start)
            })?;
            let data = &bytes[start..end];
            if name == "/" || name == "/SYM64/" {
                if name == "/SYM64/" {
                    return Err("64-bit symbol index (/SYM64/) is not supported".into());
                }
                raw.index = Some(data.to_vec());
            } else if name == "//" {
                long = data.to_vec();
            } else {
                raw.offsets.push(off);
                raw.dates.push(field(16, 28).parse().unwrap_or(0));
                raw.members.push(Member {
                    name: member_name(&name, &long, off)?,
                    data: data.to_vec(),
                });
            }
            off = end + (size & 1);
        }
        Ok(raw)
    }
}

/// A member's name from its header field: `/N` refers to offset N of the `//` long-names
/// table, else GNU ar ends the name with `/`.
fn member_name(name: &str, long: &[u8], off: usize) -> Result<String, String> {
    let Some(n) = name.strip_prefix('/') else {
        return Ok(name.strip_suffix('/').unwrap_or(name).to_string());
    };
    let o: usize = n
        .parse()
        .map_err(|_| format!("bad long-name reference `{name}` at byte {off}"))?;
    let rest = long.get(o..).ok_or_else(|| {
        format!("long-name offset {o} at byte {off} is outside the names table")
    })?;
    let endp = rest
        .windows(2)
        .position(|w| w == b"/\n")
        .or_else(|| rest.iter().position(|&b| b == b'\n'))
        .unwrap_or(rest.len());
    Ok(String::from_utf8_lossy(&rest[..endp]).to_string())
}

/// The symbol index (big-endian count, member header offsets, NUL-terminated names) as
/// (symbol, member number) pairs.
fn parse_index(ix: &[u8], offsets: &[usize]) -> Result<Vec<(String, usize)>, String> {
    let n = ix
        .get(0..4)
        .map(|b| u32::from_be_bytes([b[0], b[1], b[2], b[3]]) as usize)
        .ok_or("symbol index shorter than 4 bytes")?;
    if n.checked_mul(4)
        .and_then(|x| x.checked_add(4))
        .is_none_or(|need| need > ix.len())
    {
        return Err(format!(
            "symbol index claims {n} entries but has {} bytes",
            ix.len()
        ));
    }
    let mut index = Vec::new();
    let mut names = ix[4 + 4 * n..].split(|&b| b == 0);
    for k in 0..n {
        let b = &ix[4 + 4 * k..8 + 4 * k];
        let mo = u32::from_be_bytes([b[0], b[1], b[2], b[3]]) as usize;
        let name = names.next().ok_or_else(|| {
            format!("symbol index has fewer names than its {n} entries")
        })?;
        let m = offsets.iter().position(|&o| o == mo).ok_or_else(|| {
            format!(
                "symbol index entry {k} points at byte {mo}, where no member starts"
            )
        })?;
        index.push((String::from_utf8_lossy(name).to_string(), m));
    }
    Ok(index)
}

#[cfg(test)]
mod tests {
    use super::*;
    use c40_loader::coff::{styp, Section, Symbol};

    fn obj(defs: &[&str]) -> Coff {
        let mut c = Coff::new_object();
        c.sections
            .push(Section::with_data(".text", styp::TEXT, vec![1, 2]));
        for d in defs {
            c.symbols.push(Symbol::new(*d, 0, 1, StorageClass::C_EXT));
        }
        c
    }

    #[test]
    fn round_trip_with_long_names() {
        let a = Archive::from_objects(&[
            ("boot.obj".into(), obj(&["_c_int00", "c_int00"])),
            ("a_rather_long_member_name.obj".into(), obj(&["_sqrt"])),
        ])
        .unwrap();
        assert_eq!(a.index.len(), 3);
        let b = a.to_bytes();
        let back = Archive::parse(&b).unwrap();
        assert_eq!(back, a);
    }

    fn text(name: &str, t: &str) -> Member {
        Member { name: name.into(), data: t.as_bytes().to_vec() }
    }

    #[test]
    fn add_replace_delete_keep_order_and_index() {
        let mut a = Archive::default();
        a.add(text("m1.asm", "M1 .macro\n .endm\n")).unwrap();
        a.add(Member { name: "s.obj".into(), data: coff::to_bytes(&obj(&["_f"])).unwrap() }).unwrap();
        a.add(text("m2.asm", "x")).unwrap();
        let e = a.add(text("m1.asm", "again")).unwrap_err();
        assert_eq!(e, "`m1.asm` is already a member (replace it with -r)");
        // The index follows the COFF member (number 1), text members have none.
        assert_eq!(a.index, [("_f".to_string(), 1)]);
        assert!(a.replace(text("m1.asm", "new")).unwrap());
        assert!(!a.replace(text("m3.asm", "3")).unwrap());
        let names: Vec<&str> = a.members.iter().map(|m| m.name.as_str()).collect();
        assert_eq!(names, ["m1.asm", "s.obj", "m2.asm", "m3.asm"]);
        assert_eq!(a.members[0].data, b"new");
        a.delete("m1.asm").unwrap();
        assert_eq!(a.index, [("_f".to_string(), 0)]);
        assert_eq!(a.delete("nope.asm").unwrap_err(), "no member `nope.asm`");
        // What is written reads back the same, odd-length members padded.
        assert_eq!(Archive::parse(&a.to_bytes()).unwrap(), a);
        let empty = Archive::default();
        assert_eq!(empty.to_bytes(), b"!<arch>\n");
        assert_eq!(Archive::parse(b"!<arch>\n").unwrap(), empty);
    }

    #[test]
    fn a_member_date_is_written_read_back_and_dropped_on_replace() {
        let mut a = Archive::default();
        a.add(text("k.asm", "abc")).unwrap();
        a.add(text("j.asm", "d")).unwrap();
        a.set_date(1, 1_700_000_000);
        // The second header, by hand: after `!<arch>\n`, a 60-byte header and "abc\n".
        let b = a.to_bytes();
        let h2 = &b[8 + 60 + 4..8 + 60 + 4 + 60];
        assert_eq!(&h2[..28], b"j.asm/          1700000000  ");
        let back = Archive::parse(&b).unwrap();
        assert_eq!((back.date(0), back.date(1)), (0, 1_700_000_000));
        assert_eq!(back, a);
        // Deleting the first member moves the date with its member.
        let mut c = back.clone();
        c.delete("k.asm").unwrap();
        assert_eq!(c.date(0), 1_700_000_000);
        // New contents drop the old date; an out-of-range date is clamped to the field.
        assert!(c.replace(text("j.asm", "e")).unwrap());
        assert_eq!(c.date(0), 0);
        c.set_date(0, u64::MAX);
        assert_eq!(Archive::parse(&c.to_bytes()).unwrap().date(0), 999_999_999_999);
    }

    #[test]
    fn member_names_that_cannot_be_stored_or_extracted_are_refused() {
        for bad in ["", ".", "..", "a/b", "..\\x", "a\nb", " a", "a "] {
            assert!(check_member_name(bad).is_err(), "{bad:?}");
        }
        for good in ["a", "x.obj", "a_rather_long_member_name_of_many_bytes.asm", "a b"] {
            check_member_name(good).unwrap();
        }
    }

    #[test]
    fn garbage_never_panics() {
        for n in 0..200usize {
            let mut b = MAGIC.to_vec();
            b.extend((0..n).map(|i| (i * 37 % 256) as u8));
            let _ = Archive::parse(&b);
        }
    }
}
