//! The board's plain external RAM, owned by the chip ([`super::Board::take_plain_banks`]):
//! one store for all banks and a page table over the 32-bit space, so the CPU's hot
//! path finds a word with one indexed load (no walk through the board's decoding).

use super::board::PlainBank;

/// Words per page of the table.
pub(crate) const PAGE_BITS: u32 = 12;
const PAGE_WORDS: u32 = 1 << PAGE_BITS;
/// Words per page of the fast data path (the external timing cache's page).
pub(crate) const FAST_PAGE_WORDS: u32 = 1 << 10;

/// External plain RAM.
#[derive(Clone, Debug)]
pub(crate) struct PlainMemory {
    /// Every bank's words, one after the other.
    store: Vec<u32>,
    /// Per page of the address space: 1 + the store offset of the page's first word,
    /// or 0 (no bank covers the whole page). Allocated zeroed: only the pages a bank
    /// covers are ever touched, so the table costs no resident memory elsewhere.
    page: Vec<u32>,
    /// Bank ranges (base, words, store offset), for pages a bank covers only partly.
    banks: Vec<(u32, u32, u32)>,
}

impl PlainMemory {
    pub(crate) fn new(banks: Vec<PlainBank>) -> Self {
        let mut m = PlainMemory { store: Vec::new(), page: Vec::new(), banks: Vec::new() };
        for b in banks {
            let words = b.words.len().min(u32::MAX as usize) as u32;
            if words == 0 || b.base.checked_add(words - 1).is_none() {
                continue;
            }
            let off = m.store.len() as u32;
            m.store.extend_from_slice(&b.words[..words as usize]);
            m.banks.push((b.base, words, off));
        }
        if !m.banks.is_empty() {
            m.page = vec![0; 1 << (32 - PAGE_BITS)];
            for &(base, words, off) in &m.banks {
                let first = base.div_ceil(PAGE_WORDS) as u64;
                let end = (base as u64 + words as u64) >> PAGE_BITS;
                for p in first..end {
                    m.page[p as usize] = 1 + off + ((p << PAGE_BITS) as u32 - base);
                }
            }
        }
        m
    }

    /// The word at `addr`, if a bank holds it.
    #[inline(always)]
    pub(crate) fn word(&mut self, addr: u32) -> Option<&mut u32> {
        let i = self.index(addr)?;
        self.store.get_mut(i)
    }

    #[inline(always)]
    pub(crate) fn peek(&self, addr: u32) -> Option<u32> {
        self.index(addr).and_then(|i| self.store.get(i).copied())
    }

    #[inline(always)]
    pub(crate) fn contains(&self, addr: u32) -> bool {
        self.index(addr).is_some()
    }

    /// 1 + the store index of the first word of `addr`'s 1K-word page if a bank holds
    /// the whole 4K-word table page around it, else 0 (a partly covered page keeps the
    /// slow path): the base [`super::system`]'s fast data path keeps with the page's
    /// timing, so a data access there is one tag compare and one index.
    pub(crate) fn page_base(&self, addr: u32) -> u32 {
        match self.page.get((addr >> PAGE_BITS) as usize) {
            // a covered table page maps linearly into the store (see `new`)
            Some(&e) if e != 0 => e + (addr & (PAGE_WORDS - 1) & !(FAST_PAGE_WORDS - 1)),
            _ => 0,
        }
    }

    /// The store index of the first word of `addr`'s 4K-word table page, if one bank
    /// holds the whole page (the fetch path keeps it for the page it runs in).
    pub(crate) fn table_base(&self, addr: u32) -> Option<usize> {
        match self.page.get((addr >> PAGE_BITS) as usize) {
            Some(&e) if e != 0 => Some((e - 1) as usize),
            _ => None,
        }
    }

    /// The word at store index `i` (from [`PlainMemory::page_base`]).
    #[inline(always)]
    pub(crate) fn at(&mut self, i: usize) -> Option<&mut u32> {
        self.store.get_mut(i)
    }

    #[inline(always)]
    fn index(&self, addr: u32) -> Option<usize> {
        match self.page.get((addr >> PAGE_BITS) as usize) {
            Some(&e) if e != 0 => Some((e - 1) as usize + (addr & (PAGE_WORDS - 1)) as usize),
            Some(_) => self.index_partial(addr),
            None => None,
        }
    }

    #[cold]
    fn index_partial(&self, addr: u32) -> Option<usize> {
        self.banks.iter().find_map(|&(base, words, off)| {
            let d = addr.wrapping_sub(base);
            (d < words).then_some((off + d) as usize)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn aligned_and_partial_pages() {
        let m = PlainMemory::new(vec![
            PlainBank { base: 0x30_0000, words: (0..0x1_0000).collect() },
            PlainBank { base: 0x8000_0100, words: vec![7; 0x2000] },
        ]);
        assert_eq!(m.peek(0x30_0000), Some(0));
        assert_eq!(m.peek(0x30_FFFF), Some(0xFFFF));
        assert_eq!(m.peek(0x31_0000), None);
        assert_eq!(m.peek(0x2F_FFFF), None);
        // the unaligned bank: partial first and last pages, one whole page between
        assert_eq!(m.peek(0x8000_0100), Some(7));
        assert_eq!(m.peek(0x8000_00FF), None);
        assert_eq!(m.peek(0x8000_1000), Some(7));
        assert_eq!(m.peek(0x8000_20FF), Some(7));
        assert_eq!(m.peek(0x8000_2100), None);
        // fast-path bases: whole table pages only, each 1K page its own offset
        assert_eq!(m.page_base(0x30_0000), 1);
        assert_eq!(m.page_base(0x30_0FFF), 1 + 0xC00);
        assert_eq!(m.page_base(0x30_F7FF), 1 + 0xF400);
        assert_eq!(m.page_base(0x31_0000), 0);
        assert_eq!(m.page_base(0x8000_0100), 0);
        // 0x8000_1234 is in the 1K page at 0x8000_1000, word 0x1134 of the second bank
        let b = m.page_base(0x8000_1234);
        assert_eq!(b - 1 + (0x1234 & 0x3FF), 0x1_0000 + 0x1134);
        assert_eq!(m.page_base(0x8000_1C00), 1 + 0x1_0000 + 0x1B00);
    }
}
