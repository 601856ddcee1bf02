//! The C40's comm-port boot table: what `Load_And_Run_File_LIA --load comm-boot` makes of a
//! COFF executable and streams through the LIA into comm port 1, where the C40's on-chip
//! boot loader (`c40_emulator::chip::bootrom`, really executed) takes it.
//!
//! Format, 32-bit words (C4x guide §10.3, PDF p.282: "the program is loaded at the address
//! found in the fifth word of the data stream", the first word of a memory boot being the
//! memory width; a comm port delivers 32-bit words, so its stream has no width word — as
//! Helios' `tload.c` sends it, "Raw 'C40 bootstrap consists of: Global Bus memory control
//! word, Local Bus memory control word, Block size, Address, the bootstrap, End of blocks
//! word (0x0000 0000), Interrupt vector pointer, Trap vector pointer, Local memory address
//! for dummy IACK instruction"; Ariel's boot files end the same way):
//!
//! | word | contents |
//! |---|---|
//! | 1 | GMCR (global memory interface control, written to 0x100000) |
//! | 2 | LMCR (local, 0x100004) |
//! | 3, 4, … | block: size n ≥ 1, destination, n data words; repeated |
//! | | 0: the end of the blocks |
//! | | IVTP, TVTP, the address of the loader's dummy IACK |
//!
//! The program starts at the first block's destination [I: every Helios and Ariel stream
//! begins its code there]; so the table starts with the block that begins at the COFF
//! entry point (the entry's section is split there), then every section in file order
//! (the split one's head in its place). The trailer is NetAPI's ([`NETAPI_TRAILER`]:
//! LSI's `IVTP_ADDR`, `TVTP_ADDR`, `IACK_ADDR`, reference `c4x-memory-interface.md` §5).
//! Word numbers in errors count from 1, as the guide counts.
//!
//! Not modelled: LSI's own boot monitor (`boot.out`), which the real NetAPI boots first and
//! then feeds the COFF sections through (its protocol is not public); here the program
//! itself is the boot loader's table, as TI's hex conversion utility would make one.

use super::MemCntrlRegs;
use std::fmt;

/// The boot table's trailer: what the loader puts in IVTP and TVTP and where it makes its
/// dummy IACK read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Trailer {
    pub ivtp: u32,
    pub tvtp: u32,
    pub iack: u32,
}

/// NetAPI's trailer values (LSI's C44LIB.H "DSP specific values" for its COFF loader:
/// `IVTP_ADDR 0x2ff800L`, `TVTP_ADDR 0x2ff800L`, `IACK_ADDR 0x300000L`).
pub const NETAPI_TRAILER: Trailer = Trailer { ivtp: 0x002F_F800, tvtp: 0x002F_F800, iack: 0x0030_0000 };

/// The lowest address a block may load to: 0x0–0xFFF is the boot-loader ROM (the guide:
/// "cannot load the source program to any location below 0000 1000h").
pub const LOWEST_LOAD: u32 = 0x1000;

/// One block: `words` go to `addr`, `addr + 1`, ….
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Block {
    pub addr: u32,
    pub words: Vec<u32>,
}

/// A boot table, parsed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BootTable {
    pub regs: MemCntrlRegs,
    pub blocks: Vec<Block>,
    pub trailer: Trailer,
}

/// What is wrong with a boot table, and at which word (1-based).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BootTableError {
    pub word: usize,
    /// The word's value, when the table has that word.
    pub value: Option<u32>,
    pub message: String,
}

impl fmt::Display for BootTableError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.value {
            Some(v) => write!(f, "boot table word {} (0x{v:08X}): {}", self.word, self.message),
            None => write!(f, "boot table word {} (past its end): {}", self.word, self.message),
        }
    }
}

impl std::error::Error for BootTableError {}

impl BootTable {
    /// The table for loaded words `sections` (`(address, words)`, file order) whose
    /// program starts at `entry`: the block beginning at `entry` first (its section split
    /// there), then every section in file order (the split one's head in its place).
    /// Error: `entry` is in no section.
    pub fn from_sections(
        sections: &[(u32, &[u32])],
        entry: u32,
        regs: MemCntrlRegs,
        trailer: Trailer,
    ) -> Result<BootTable, String> {
        let holds = |a: u32, w: &[u32]| entry.wrapping_sub(a) < w.len() as u32;
        let Some(k) = sections.iter().position(|&(a, w)| holds(a, w)) else {
            return Err(format!(
                "the entry point 0x{entry:08X} is in no loaded section: the boot loader starts the program at its first block"
            ));
        };
        let (a, w) = sections[k];
        let split = (entry - a) as usize;
        let mut blocks = vec![Block { addr: entry, words: w[split..].to_vec() }];
        for (i, &(a, w)) in sections.iter().enumerate() {
            let w = if i == k { &w[..split] } else { w };
            if !w.is_empty() {
                blocks.push(Block { addr: a, words: w.to_vec() });
            }
        }
        Ok(BootTable { regs, blocks, trailer })
    }

    /// Where the boot loader starts the program: the first block's destination.
    pub fn entry(&self) -> Option<u32> {
        self.blocks.first().map(|b| b.addr)
    }

    /// Words the table loads into memory.
    pub fn loaded_words(&self) -> usize {
        self.blocks.iter().map(|b| b.words.len()).sum()
    }

    /// The words to stream.
    pub fn to_words(&self) -> Vec<u32> {
        let mut v = Vec::with_capacity(6 + 2 * self.blocks.len() + self.loaded_words());
        v.push(self.regs.gmcr);
        v.push(self.regs.lmcr);
        for b in &self.blocks {
            v.push(b.words.len() as u32);
            v.push(b.addr);
            v.extend_from_slice(&b.words);
        }
        v.extend([0, self.trailer.ivtp, self.trailer.tvtp, self.trailer.iack]);
        v
    }

    /// Read a table back, checking it as the boot loader would take it and against the
    /// memory the processor has (`covers(addr, words)`: the netapi.cfg memory map): every
    /// error names the word where it went wrong.
    pub fn parse(words: &[u32], covers: impl Fn(u32, u64) -> bool) -> Result<BootTable, BootTableError> {
        let at = |i: usize| words.get(i).copied();
        let err = |i: usize, message: String| BootTableError { word: i + 1, value: at(i), message };
        let need = |i: usize, what: &str| -> Result<u32, BootTableError> {
            at(i).ok_or_else(|| err(i, format!("the table ends where the boot loader reads {what}")))
        };
        let gmcr = need(0, "GMCR")?;
        let lmcr = need(1, "LMCR")?;
        let mut blocks = Vec::new();
        let mut i = 2;
        loop {
            let n = need(i, &format!("block {}'s size (0 ends the blocks)", blocks.len() + 1))?;
            if n == 0 {
                if blocks.is_empty() {
                    return Err(err(i, "the first block's size is 0: the table loads nothing and gives the program no start".into()));
                }
                break;
            }
            let k = blocks.len() + 1;
            let addr = need(i + 1, &format!("block {k}'s destination"))?;
            let left = words.len().saturating_sub(i + 2);
            if n as usize > left {
                return Err(err(
                    i,
                    format!("block {k}'s size {n} is more than the {left} words left in the table (a corrupt size, or the table is cut short)"),
                ));
            }
            if addr < LOWEST_LOAD || addr as u64 + n as u64 > 1 << 32 {
                return Err(err(
                    i + 1,
                    format!("block {k} ({n} words) would load into the boot-loader ROM (below 0x{LOWEST_LOAD:X}) or past the address space"),
                ));
            }
            if !covers(addr, n as u64) {
                return Err(err(i + 1, format!("block {k} (0x{addr:08X}, {n} words) lies outside the processor's memory map")));
            }
            blocks.push(Block { addr, words: words[i + 2..i + 2 + n as usize].to_vec() });
            i += 2 + n as usize;
        }
        let ivtp = need(i + 1, "IVTP")?;
        let tvtp = need(i + 2, "TVTP")?;
        let iack = need(i + 3, "the dummy IACK's address")?;
        if !covers(iack, 1) {
            return Err(err(i + 3, "the dummy IACK's address lies outside the processor's memory map".into()));
        }
        if words.len() > i + 4 {
            return Err(err(
                i + 4,
                format!("{} words follow the trailer: the boot loader stops reading after the IACK address", words.len() - (i + 4)),
            ));
        }
        Ok(BootTable { regs: MemCntrlRegs { gmcr, lmcr }, blocks, trailer: Trailer { ivtp, tvtp, iack } })
    }
}

/// What word `n` (1-based) of `words` is, read as a boot table: "word 7 = 0x… (block 1's
/// data word 3)". A table that does not parse up to `n` is described as far as it goes.
pub fn describe_word(words: &[u32], n: usize) -> String {
    let value = words.get(n.wrapping_sub(1)).map_or("past the end".to_string(), |v| format!("0x{v:08X}"));
    let role = role_of(words, n.saturating_sub(1));
    format!("word {n} = {value}, {role}")
}

fn role_of(words: &[u32], i: usize) -> String {
    match i {
        0 => return "GMCR".into(),
        1 => return "LMCR".into(),
        _ => {}
    }
    let mut at = 2;
    let mut k = 1;
    loop {
        let Some(&size) = words.get(at) else { return "past the table's end".into() };
        if i == at {
            return if size == 0 { "the end of the blocks".into() } else { format!("block {k}'s size") };
        }
        if size == 0 {
            return match i - at {
                1 => "IVTP".into(),
                2 => "TVTP".into(),
                3 => "the dummy IACK's address".into(),
                _ => "past the trailer".into(),
            };
        }
        if i == at + 1 {
            return format!("block {k}'s destination");
        }
        let end = at + 2 + size as usize;
        if i < end {
            return format!("block {k}'s data word {} of {size}", i - at - 1);
        }
        at = end;
        k += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entry_block_first_and_round_trip() {
        let text = [1, 2, 3, 4];
        let data = [9];
        let regs = MemCntrlRegs { gmcr: 0x11, lmcr: 0x22 };
        let t = BootTable::from_sections(&[(0x8000_0000, &text), (0x30_0000, &data)], 0x8000_0002, regs, NETAPI_TRAILER).unwrap();
        assert_eq!(t.entry(), Some(0x8000_0002));
        let w = t.to_words();
        assert_eq!(
            w,
            [0x11, 0x22, 2, 0x8000_0002, 3, 4, 2, 0x8000_0000, 1, 2, 1, 0x30_0000, 9, 0, 0x2F_F800, 0x2F_F800, 0x30_0000]
        );
        assert_eq!(BootTable::parse(&w, |_, _| true).unwrap(), t);
        assert!(BootTable::from_sections(&[(0x8000_0000, &text)], 0x8000_0004, regs, NETAPI_TRAILER).is_err());
        assert_eq!(describe_word(&w, 2), "word 2 = 0x00000022, LMCR");
        assert_eq!(describe_word(&w, 6), "word 6 = 0x00000004, block 1's data word 2 of 2");
        assert_eq!(describe_word(&w, 8), "word 8 = 0x80000000, block 2's destination");
        assert_eq!(describe_word(&w, 14), "word 14 = 0x00000000, the end of the blocks");
        assert_eq!(describe_word(&w, 17), "word 17 = 0x00300000, the dummy IACK's address");
    }
}
