//! Statistics the campaign tables need: Wilson score intervals for regime
//! probabilities, the Kaplan-Meier estimate for times with right-censored
//! runs (deceleration not ended, or still irregular, at the horizon), and
//! sample quantiles. Pure functions, tested against published values.

/// The 95% two-sided standard normal quantile.
pub const Z95: f64 = 1.959_963_984_540_054;

/// The Wilson score interval for `count` successes in `n` trials at the
/// normal quantile `z` (1.96 for 95%). Returns `(low, high)`; `(0, 1)` for
/// `n = 0`. Unlike the Wald interval it stays inside [0, 1] and keeps its
/// coverage near 0 and 1, where regime probabilities often are.
pub fn wilson_interval(count: u64, n: u64, z: f64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (k, n) = (count as f64, n as f64);
    let p = k / n;
    let z2 = z * z;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = z / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    // At k = 0 (k = n) the lower (upper) bound is exactly 0 (1); the
    // formula gives it only to rounding (3.5e-18).
    let low = if count == 0 { 0.0 } else { (centre - half).max(0.0) };
    let high = if count as f64 == n { 1.0 } else { (centre + half).min(1.0) };
    (low, high)
}

/// One step of a Kaplan-Meier curve: the survival probability just after `t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurvivalStep {
    /// Event time.
    pub t: f64,
    /// Runs still at risk just before `t`.
    pub at_risk: usize,
    /// Events at `t`.
    pub events: usize,
    /// S(t) just after `t`.
    pub survival: f64,
}

/// The Kaplan-Meier estimate of S(t) = P(T > t) from `(time, observed)`
/// pairs, `observed = false` for a run censored at `time` (the event had
/// not happened by then). Censored runs at an event time count as at risk
/// there (the usual convention).
pub fn kaplan_meier(data: &[(f64, bool)]) -> Vec<SurvivalStep> {
    let mut sorted: Vec<(f64, bool)> = data.iter().copied().filter(|(t, _)| t.is_finite()).collect();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0).then(b.1.cmp(&a.1)));
    let mut at_risk = sorted.len();
    let mut survival = 1.0;
    let mut steps = Vec::new();
    let mut i = 0;
    while i < sorted.len() {
        let t = sorted[i].0;
        let (mut events, mut leaving) = (0, 0);
        while i < sorted.len() && sorted[i].0 == t {
            events += sorted[i].1 as usize;
            leaving += 1;
            i += 1;
        }
        if events > 0 {
            survival *= 1.0 - events as f64 / at_risk as f64;
            steps.push(SurvivalStep { t, at_risk, events, survival });
        }
        at_risk -= leaving;
    }
    steps
}

/// The Kaplan-Meier median: the first time S(t) <= 1/2, or `None` when the
/// curve never gets there (too many runs censored).
pub fn kaplan_meier_median(steps: &[SurvivalStep]) -> Option<f64> {
    steps.iter().find(|s| s.survival <= 0.5).map(|s| s.t)
}

/// The sample quantile at probability `p` of sorted values, with linear
/// interpolation between order statistics (type 7 of Hyndman & Fan, the
/// default of R, NumPy and pandas). `None` for no values.
pub fn quantile_sorted(sorted: &[f64], p: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let h = (sorted.len() - 1) as f64 * p.clamp(0.0, 1.0);
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    Some(sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo]))
}

/// The distribution of the number of successes among independent trials
/// of probabilities `p` (the Poisson binomial): `pmf[k]` = P(k successes),
/// by the exact recursion over the trials.
pub fn poisson_binomial(p: &[f64]) -> Vec<f64> {
    let mut pmf = vec![1.0];
    for &q in p {
        let mut next = vec![0.0; pmf.len() + 1];
        for (k, &w) in pmf.iter().enumerate() {
            next[k] += w * (1.0 - q);
            next[k + 1] += w * q;
        }
        pmf = next;
    }
    pmf
}

/// The smallest k with P(X <= k) >= `level` under `pmf` (a quantile of a
/// count; a hair of slack absorbs the recursion's rounding).
pub fn count_quantile(pmf: &[f64], level: f64) -> usize {
    let mut cdf = 0.0;
    for (k, w) in pmf.iter().enumerate() {
        cdf += w;
        if cdf >= level - 1e-12 {
            return k;
        }
    }
    pmf.len().saturating_sub(1)
}

/// The 95% interval of a sum of probabilities, each estimated from
/// `count` of `n` runs: the Agresti-Coull estimate of each (the count and
/// n with z^2/2 and z^2 added, which keeps a width where a count is 0 or
/// n) and the normal interval of their sum, clamped to [0, objects].
/// Returns (sum of the plain estimates, low, high).
pub fn sum_interval(counts: &[(u64, u64)]) -> (f64, f64, f64) {
    let z2 = Z95 * Z95;
    let mut sum = 0.0;
    let mut variance = 0.0;
    for &(count, n) in counts.iter().filter(|(_, n)| *n > 0) {
        sum += count as f64 / n as f64;
        let n_tilde = n as f64 + z2;
        let p = (count as f64 + z2 / 2.0) / n_tilde;
        variance += p * (1.0 - p) / n_tilde;
    }
    let half = Z95 * variance.sqrt();
    let objects = counts.iter().filter(|(_, n)| *n > 0).count() as f64;
    (sum, (sum - half).max(0.0), (sum + half).min(objects))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_poisson_binomial_is_the_binomial_for_equal_odds_and_exact_otherwise() {
        // Equal odds: Binomial(4, 0.3).
        let pmf = poisson_binomial(&[0.3; 4]);
        let binomial = [0.2401, 0.4116, 0.2646, 0.0756, 0.0081];
        for (a, b) in pmf.iter().zip(binomial) {
            assert!((a - b).abs() < 1e-12, "{pmf:?}");
        }
        // Two trials of 0.5 and 0.1, by hand: 0.45, 0.5, 0.05.
        let pmf = poisson_binomial(&[0.5, 0.1]);
        assert!(
            (pmf[0] - 0.45).abs() < 1e-15 && (pmf[1] - 0.5).abs() < 1e-15 && (pmf[2] - 0.05).abs() < 1e-15
        );
        assert_eq!(count_quantile(&pmf, 0.025), 0);
        assert_eq!(count_quantile(&pmf, 0.45), 0);
        assert_eq!(count_quantile(&pmf, 0.975), 2);
        assert_eq!(count_quantile(&pmf, 0.9), 1);
        // Certain outcomes give a point.
        let pmf = poisson_binomial(&[1.0, 1.0, 0.0]);
        assert_eq!((count_quantile(&pmf, 0.025), count_quantile(&pmf, 0.975)), (2, 2));
    }

    #[test]
    fn a_sum_of_estimated_probabilities_has_the_agresti_coull_width() {
        // One object, 50 of 100: p~ = (50 + 1.92)/(103.84) = 0.5, half =
        // 1.96 sqrt(0.25/103.84) = 0.0962 (Agresti and Coull 1998).
        let (sum, low, high) = sum_interval(&[(50, 100)]);
        assert_eq!(sum, 0.5);
        assert!((high - 0.5 - 0.0962).abs() < 1e-4 && (0.5 - low - 0.0962).abs() < 1e-4, "{low} {high}");
        // Independent objects: variances add; none in the regime keeps a width.
        let (sum, low, high) = sum_interval(&[(0, 20), (0, 20), (0, 0)]);
        assert_eq!((sum, low), (0.0, 0.0));
        let p = (1.92073 / 23.8415_f64).min(1.0);
        let expected = 1.959964 * (2.0 * p * (1.0 - p) / 23.8415).sqrt();
        assert!((high - expected).abs() < 1e-4, "{high} {expected}");
        assert!(high <= 2.0);
    }

    #[test]
    fn wilson_matches_published_intervals() {
        // Newcombe (1998), Statistics in Medicine 17:857, table I, 95%:
        // 81/263 -> (0.2553, 0.3662); 15/148 -> (0.0624, 0.1605);
        // 0/20 -> (0, 0.1611); 1/29 -> (0.0061, 0.1718).
        let cases = [
            (81, 263, 0.2553, 0.3662),
            (15, 148, 0.0624, 0.1605),
            (0, 20, 0.0, 0.1611),
            (1, 29, 0.0061, 0.1718),
        ];
        for (k, n, lo, hi) in cases {
            let (l, h) = wilson_interval(k, n, Z95);
            assert!((l - lo).abs() < 5e-5 && (h - hi).abs() < 5e-5, "{k}/{n}: ({l:.4}, {h:.4})");
        }
        assert_eq!(wilson_interval(0, 0, Z95), (0.0, 1.0));
        let (l, h) = wilson_interval(20, 20, Z95);
        assert!((h - 1.0).abs() < 1e-12 && (l - 0.8389).abs() < 5e-5);
    }

    #[test]
    fn kaplan_meier_by_hand() {
        // Times 1, 2+, 3, 3, 4+, 5 (+ = censored), worked by hand:
        // t = 1: 6 at risk, 1 event -> 5/6;
        // t = 3: 4 at risk (1 left at 1, one censored at 2), 2 events -> 5/6 * 2/4 = 5/12;
        // t = 5: 1 at risk (4+ censored), 1 event -> 0.
        let data = [(1.0, true), (2.0, false), (3.0, true), (3.0, true), (4.0, false), (5.0, true)];
        let km = kaplan_meier(&data);
        assert_eq!(km.len(), 3);
        assert_eq!((km[0].t, km[0].at_risk, km[0].events), (1.0, 6, 1));
        assert!((km[0].survival - 5.0 / 6.0).abs() < 1e-15);
        assert_eq!((km[1].t, km[1].at_risk, km[1].events), (3.0, 4, 2));
        assert!((km[1].survival - 5.0 / 12.0).abs() < 1e-15);
        assert_eq!((km[2].at_risk, km[2].survival), (1, 0.0));
        assert_eq!(kaplan_meier_median(&km), Some(3.0));
        // All censored: no events, no median.
        let km = kaplan_meier(&[(1.0, false), (2.0, false)]);
        assert!(km.is_empty() && kaplan_meier_median(&km).is_none());
        // Without censoring it is the empirical survival function.
        let km = kaplan_meier(&[(2.0, true), (1.0, true), (4.0, true), (3.0, true)]);
        let s: Vec<f64> = km.iter().map(|s| s.survival).collect();
        assert_eq!(s, vec![0.75, 0.5, 0.25, 0.0]);
    }

    #[test]
    fn quantiles_interpolate_like_numpy() {
        // numpy.quantile([1, 2, 3, 4, 10], [0, 0.25, 0.5, 0.9, 1]) = [1, 2, 3, 7.6, 10].
        let v = [1.0, 2.0, 3.0, 4.0, 10.0];
        let q: Vec<f64> =
            [0.0, 0.25, 0.5, 0.9, 1.0].iter().map(|&p| quantile_sorted(&v, p).unwrap()).collect();
        assert_eq!(q[..3], [1.0, 2.0, 3.0]);
        assert!((q[3] - 7.6).abs() < 1e-12 && q[4] == 10.0);
        assert_eq!(quantile_sorted(&[], 0.5), None);
    }

    #[test]
    fn kaplan_meier_leaves_out_nan_and_infinite_times_without_a_panic() {
        let with_nan = kaplan_meier(&[(3.0, true), (f64::NAN, true), (1.0, true), (f64::INFINITY, false)]);
        assert_eq!(with_nan, kaplan_meier(&[(3.0, true), (1.0, true)]));
        assert_eq!(with_nan.last().map(|s| s.survival), Some(0.0));
    }

    #[test]
    fn a_zero_or_full_count_has_an_exact_bound() {
        for n in [1, 7, 8, 320, 1792] {
            assert_eq!(wilson_interval(0, n, Z95).0, 0.0, "n = {n}");
            assert_eq!(wilson_interval(n, n, Z95).1, 1.0, "n = {n}");
            assert!(wilson_interval(0, n, Z95).1 > 0.0 && wilson_interval(n, n, Z95).0 < 1.0);
        }
    }
}
