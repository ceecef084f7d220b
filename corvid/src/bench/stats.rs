//! Percentiles of latency samples.

use serde::Serialize;

/// N, min, p50, p90, p99, p99.9, max of a set of samples (ns).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Summary {
    /// Samples.
    pub n: usize,
    /// Smallest.
    pub min: u64,
    /// Median.
    pub p50: u64,
    /// 90th percentile.
    pub p90: u64,
    /// 99th percentile.
    pub p99: u64,
    /// 99.9th percentile.
    pub p999: u64,
    /// Largest.
    pub max: u64,
}

/// Nearest-rank percentile of sorted samples; `per_mille` is the percentile times ten (integer
/// arithmetic: `0.999 * 1000.0` is not 999 in floating point).
fn rank(sorted: &[u64], per_mille: usize) -> u64 {
    if sorted.is_empty() {
        return 0;
    }
    let idx = (per_mille * sorted.len()).div_ceil(1000);
    sorted[idx.clamp(1, sorted.len()) - 1]
}

/// Summarises `samples` (sorts them in place).
pub fn summarize(samples: &mut [u64]) -> Summary {
    samples.sort_unstable();
    Summary {
        n: samples.len(),
        min: samples.first().copied().unwrap_or(0),
        p50: rank(samples, 500),
        p90: rank(samples, 900),
        p99: rank(samples, 990),
        p999: rank(samples, 999),
        max: samples.last().copied().unwrap_or(0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_percentiles() {
        let mut v: Vec<u64> = (1..=1000).rev().collect();
        let s = summarize(&mut v);
        assert_eq!(
            (s.n, s.min, s.p50, s.p90, s.p99, s.p999, s.max),
            (1000, 1, 500, 900, 990, 999, 1000)
        );
        assert_eq!(summarize(&mut []).p99, 0);
        assert_eq!(summarize(&mut [7]).p50, 7);
    }
}
