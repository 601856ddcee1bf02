//! The exact distributions the report's statistics and histograms come from (value →
//! count maps, nearest-rank percentiles).

use super::*;

/// An exact distribution: value → count.
#[derive(Clone, Debug, Default)]
pub(super) struct Dist {
    pub(super) m: BTreeMap<u64, u64>,
    pub(super) n: u64,
    sum: u128,
}

impl Dist {
    pub(super) fn add(&mut self, v: u64) {
        *self.m.entry(v).or_default() += 1;
        self.n += 1;
        self.sum += v as u128;
    }

    fn rank(&self, r: u64) -> u64 {
        let mut seen = 0;
        for (&v, &c) in &self.m {
            seen += c;
            if seen >= r {
                return v;
            }
        }
        0
    }

    fn percentile(&self, p: f64) -> u64 {
        if self.n == 0 {
            return 0;
        }
        let r = ((p / 100.0) * self.n as f64).ceil().max(1.0) as u64;
        self.rank(r.min(self.n))
    }

    pub(super) fn stats(&self) -> Stats {
        if self.n == 0 {
            return Stats::default();
        }
        Stats {
            count: self.n,
            min: *self.m.keys().next().unwrap_or(&0),
            mean: self.sum as f64 / self.n as f64,
            p50: self.percentile(50.0),
            p99: self.percentile(99.0),
            max: *self.m.keys().next_back().unwrap_or(&0),
        }
    }

    pub(super) fn histogram(&self, bin: Option<u64>) -> Histogram {
        let (Some((&min, _)), Some((&max, _))) = (self.m.iter().next(), self.m.iter().next_back())
        else {
            return Histogram {
                bin_cycles: bin.unwrap_or(1).max(1),
                bins: Vec::new(),
            };
        };
        let w = bin.unwrap_or_else(|| (max - min + 1).div_ceil(20)).max(1);
        let lo0 = min / w * w;
        let nb = (max / w - min / w + 1) as usize;
        let mut bins: Vec<Bin> = (0..nb)
            .map(|i| Bin {
                lo: lo0 + i as u64 * w,
                hi: lo0 + (i as u64 + 1) * w,
                count: 0,
            })
            .collect();
        for (&v, &c) in &self.m {
            bins[((v - lo0) / w) as usize].count += c;
        }
        Histogram {
            bin_cycles: w,
            bins,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank() {
        let mut d = Dist::default();
        for v in [1, 2, 3, 4, 5, 6, 7, 8, 9, 10] {
            d.add(v);
        }
        assert_eq!(d.percentile(50.0), 5);
        assert_eq!(d.percentile(99.0), 10);
        assert_eq!(d.percentile(10.0), 1);
        assert_eq!(d.percentile(11.0), 2);
    }
}
