//! Exact distributions of the ISR cycle counts the chip measures on every run (service
//! and response, see [`super::IsrStats`]), so that a run without a trace still gives the
//! service percentiles and the count of responses over the sample period. The budget
//! report (`c40_traces::budget`) gets the same numbers from its event stream, at the cost
//! of stepping every instruction; both use nearest-rank percentiles of the same values.

use std::collections::BTreeMap;

/// Values below this are counted in a flat table (one add per ISR): 2.6 periods of the
/// seed's 4 kHz DM (6250 H1 cycles). Larger ones, rare, go to a map.
const FLAT: usize = 1 << 14;

/// An exact distribution of cycle counts: value → count.
#[derive(Clone, Debug, Default)]
pub struct CycleDist {
    /// Counts of the values below [`FLAT`] (allocated at the first value).
    flat: Vec<u64>,
    big: BTreeMap<u64, u64>,
    n: u64,
}

impl CycleDist {
    #[inline]
    pub(crate) fn add(&mut self, v: u64) {
        self.n += 1;
        if v < FLAT as u64 {
            if self.flat.is_empty() {
                self.flat = vec![0; FLAT];
            }
            self.flat[v as usize] += 1;
        } else {
            *self.big.entry(v).or_default() += 1;
        }
    }

    /// Values counted.
    pub fn count(&self) -> u64 {
        self.n
    }

    /// The values in increasing order, each with its count.
    fn iter(&self) -> impl Iterator<Item = (u64, u64)> + '_ {
        let flat = self.flat.iter().enumerate().filter(|(_, &c)| c > 0).map(|(v, &c)| (v as u64, c));
        flat.chain(self.big.iter().map(|(&v, &c)| (v, c)))
    }

    /// The nearest-rank `p`-th percentile (`p` in (0, 100]): the smallest value with at
    /// least ⌈p/100 · n⌉ values at or below it (at least the first); `None` when empty.
    pub fn percentile(&self, p: f64) -> Option<u64> {
        if self.n == 0 {
            return None;
        }
        let r = (((p / 100.0) * self.n as f64).ceil().max(1.0) as u64).min(self.n);
        let mut seen = 0;
        self.iter().find(|&(_, c)| {
            seen += c;
            seen >= r
        })
        .map(|(v, _)| v)
    }

    /// How many values exceed `limit`.
    pub fn count_above(&self, limit: u64) -> u64 {
        self.iter().filter(|&(v, _)| v > limit).map(|(_, c)| c).sum()
    }
}

/// The distributions of one vector's invocations that returned.
#[derive(Clone, Debug, Default)]
pub struct IsrDist {
    /// First instruction → end of the RETI (H1 cycles).
    pub service: CycleDist,
    /// Request → end of the RETI: latency + service.
    pub response: CycleDist,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn of(vals: &[u64]) -> CycleDist {
        let mut d = CycleDist::default();
        for &v in vals {
            d.add(v);
        }
        d
    }

    #[test]
    fn nearest_rank_percentiles_by_hand() {
        // Five values: p50 is the 3rd (⌈2.5⌉), p99 the 5th (⌈4.95⌉), p1 the 1st.
        let d = of(&[40, 10, 30, 20, 50]);
        assert_eq!(d.percentile(50.0), Some(30));
        assert_eq!(d.percentile(99.0), Some(50));
        assert_eq!(d.percentile(1.0), Some(10));
        assert_eq!(d.percentile(100.0), Some(50));
        assert_eq!(CycleDist::default().percentile(99.0), None);
        // 200 values 1..=200: p99 is the 198th smallest.
        let d = of(&(1..=200).rev().collect::<Vec<_>>());
        assert_eq!(d.percentile(99.0), Some(198));
        assert_eq!(d.count(), 200);
    }

    #[test]
    fn values_past_the_flat_table_keep_their_order() {
        let big = FLAT as u64;
        let d = of(&[big + 5, 3, big, 3, u64::MAX]);
        assert_eq!(d.percentile(20.0), Some(3));
        assert_eq!(d.percentile(40.0), Some(3));
        assert_eq!(d.percentile(60.0), Some(big));
        assert_eq!(d.percentile(80.0), Some(big + 5));
        assert_eq!(d.percentile(100.0), Some(u64::MAX));
        assert_eq!(d.count_above(3), 3);
        assert_eq!(d.count_above(big), 2);
        assert_eq!(d.count_above(u64::MAX), 0);
    }

    #[test]
    fn count_above_a_period() {
        // 6250 cycles per 4 kHz sample: 6250 itself is not over.
        let d = of(&[6249, 6250, 6251, 9000, 100]);
        assert_eq!(d.count_above(6250), 2);
    }
}
