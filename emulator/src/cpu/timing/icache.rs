//! The C4x's 128-word instruction cache (ST CE/CF/CC; rule `icache`).

// ------------------------------------------------------------------ instruction cache

/// The C4x instruction cache (see [`RuleId::ICache`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct ICache {
    /// Segment addresses (pc >> 5); `u32::MAX` = never loaded.
    pub(super) tag: [u32; 4],
    /// Present bits, bit w = word w of the segment.
    pub(super) present: [u32; 4],
    /// LRU stack: `lru[0]` most recently used segment … `lru[3]` least.
    pub(super) lru: [u8; 4],
}

impl Default for ICache {
    fn default() -> Self {
        ICache { tag: [u32::MAX; 4], present: [0; 4], lru: [0, 1, 2, 3] }
    }
}

impl ICache {
    /// Fetch of external word `pc` with the cache enabled: true on a hit. Updates
    /// contents and LRU order unless `frozen`.
    #[inline(always)]
    pub(super) fn fetch(&mut self, pc: u32, frozen: bool) -> bool {
        let seg = pc >> 5;
        let bit = 1u32 << (pc & 31);
        let m = self.lru[0] as usize & 3;
        if self.tag[m] == seg && self.present[m] & bit != 0 {
            return true;
        }
        self.fetch_slow(seg, bit, frozen)
    }

    #[inline(never)]
    pub(super) fn fetch_slow(&mut self, seg: u32, bit: u32, frozen: bool) -> bool {
        let hit_seg = (0..4).find(|&s| self.tag[s] == seg);
        match hit_seg {
            Some(s) if self.present[s] & bit != 0 => {
                if !frozen {
                    self.touch(s as u8);
                }
                true
            }
            Some(s) => {
                // Word (subsegment) miss.
                if !frozen {
                    self.present[s] |= bit;
                    self.touch(s as u8);
                }
                false
            }
            None => {
                // Segment miss: the LRU segment is replaced.
                if !frozen {
                    let s = self.lru[3] as usize & 3;
                    self.tag[s] = seg;
                    self.present[s] = bit;
                    self.touch(s as u8);
                }
                false
            }
        }
    }

    pub(super) fn touch(&mut self, s: u8) {
        let pos = self.lru.iter().position(|&x| x == s).unwrap_or(3);
        let mut k = pos;
        while k > 0 {
            self.lru[k] = self.lru[k - 1];
            k -= 1;
        }
        self.lru[0] = s;
    }

    /// ST.CC: every present bit cleared.
    pub(crate) fn clear(&mut self) {
        self.present = [0; 4];
    }

    /// Words present (tests, debuggers).
    pub(crate) fn words(&self) -> u32 {
        self.present.iter().map(|p| p.count_ones()).sum()
    }
}

