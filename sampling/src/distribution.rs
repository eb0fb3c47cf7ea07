//! Distributions of uncertain numbers, each with the two ways a design uses
//! it: a draw from a run's stream (plain Monte Carlo and factorial designs),
//! and the quantile of a unit coordinate (Latin hypercube, Sobol', Saltelli).

use rand_chacha::ChaCha20Rng;
use rand_distr::{Distribution as _, LogNormal, Normal, Uniform};
use serde::Deserialize;

use crate::seeds::uniform01;

/// The parameters of a normal distribution.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NormalSpec {
    /// Mean.
    pub mean: f64,
    /// Standard deviation (> 0).
    pub sd: f64,
}

/// A normal distribution truncated to [min, max].
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TruncatedNormalSpec {
    /// Mean of the untruncated normal.
    pub mean: f64,
    /// Standard deviation of the untruncated normal (> 0).
    pub sd: f64,
    /// Lower bound.
    pub min: f64,
    /// Upper bound (> min).
    pub max: f64,
}

/// A lognormal distribution: `ln x ~ N(ln median, sigma^2)`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LognormalSpec {
    /// Median (> 0).
    pub median: f64,
    /// Standard deviation of ln x (> 0).
    pub sigma: f64,
}

/// A distribution of one number.
#[derive(Clone, Debug, PartialEq)]
pub enum Distribution {
    /// Uniform on [a, b].
    Uniform(f64, f64),
    /// Normal.
    Normal(NormalSpec),
    /// Truncated normal.
    TruncatedNormal(TruncatedNormalSpec),
    /// Lognormal.
    Lognormal(LognormalSpec),
    /// Log-uniform on [a, b], 0 < a < b.
    LogUniform(f64, f64),
    /// One of the values, each equally likely.
    Choice(Vec<f64>),
}

impl Distribution {
    /// Why the parameters are impossible, if they are.
    pub fn check(&self) -> Result<(), String> {
        let finite = |xs: &[f64]| xs.iter().all(|x| x.is_finite());
        match self {
            Distribution::Uniform(a, b) if !(finite(&[*a, *b]) && a < b) => {
                Err(format!("uniform needs finite a < b, got [{a}, {b}]"))
            }
            Distribution::Normal(n) if !(finite(&[n.mean, n.sd]) && n.sd > 0.0) => {
                Err(format!("normal needs a finite mean and sd > 0, got mean {} sd {}", n.mean, n.sd))
            }
            Distribution::TruncatedNormal(t)
                if !(finite(&[t.mean, t.sd, t.min, t.max]) && t.sd > 0.0 && t.min < t.max) =>
            {
                Err(format!(
                    "truncated_normal needs sd > 0 and min < max, got sd {} min {} max {}",
                    t.sd, t.min, t.max
                ))
            }
            Distribution::TruncatedNormal(t) if truncated_mass(t) == 0.0 => Err(format!(
                "truncated_normal's interval [{}, {}] lies so far from its mean {} (sd {}) that it holds none of the normal's mass in double precision (below 1e-300): give a uniform, or an interval nearer the mean",
                t.min, t.max, t.mean, t.sd
            )),
            Distribution::Lognormal(l)
                if !(finite(&[l.median, l.sigma]) && l.median > 0.0 && l.sigma > 0.0) =>
            {
                Err(format!("lognormal needs median > 0 and sigma > 0, got {} and {}", l.median, l.sigma))
            }
            Distribution::LogUniform(a, b) if !(finite(&[*a, *b]) && *a > 0.0 && a < b) => {
                Err(format!("log_uniform needs 0 < a < b, got [{a}, {b}]"))
            }
            Distribution::Choice(v) if v.is_empty() || !finite(v) => {
                Err("choice needs at least one finite value".into())
            }
            _ => Ok(()),
        }
    }

    /// A draw from `rng` (rand_distr's samplers; the truncated normal by
    /// rejection from the normal, the log-uniform as exp of a uniform).
    pub fn draw(&self, rng: &mut ChaCha20Rng) -> f64 {
        match self {
            Distribution::Uniform(a, b) => Uniform::new_inclusive(*a, *b).expect("checked").sample(rng),
            Distribution::Normal(n) => Normal::new(n.mean, n.sd).expect("checked").sample(rng),
            Distribution::TruncatedNormal(t) => {
                let normal = Normal::new(t.mean, t.sd).expect("checked");
                // Rejection while the interval holds a fair share of the mass;
                // the quantile method where it is far in a tail.
                let mass = truncated_mass(t);
                if mass > 0.05 {
                    loop {
                        let x = normal.sample(rng);
                        if (t.min..=t.max).contains(&x) {
                            return x;
                        }
                    }
                }
                self.quantile(uniform01(rng))
            }
            Distribution::Lognormal(l) => {
                LogNormal::new(l.median.ln(), l.sigma).expect("checked").sample(rng)
            }
            Distribution::LogUniform(a, b) => {
                Uniform::new_inclusive(a.ln(), b.ln()).expect("checked").sample(rng).exp()
            }
            Distribution::Choice(v) => v[(uniform01(rng) * v.len() as f64) as usize % v.len()],
        }
    }

    /// The value at probability `u` in [0, 1) (the inverse of the CDF).
    pub fn quantile(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        match self {
            Distribution::Uniform(a, b) => a + (b - a) * u,
            Distribution::Normal(n) => n.mean + n.sd * normal_quantile(u),
            Distribution::TruncatedNormal(t) if t.min > t.mean => {
                // Above the mean, the CDF is 1 less a tail that rounds away
                // (at 8 sd it is 6e-16, an ulp of 1): the mirror image in
                // the lower tail, where the CDF keeps its digits.
                let mirrored = TruncatedNormalSpec { mean: -t.mean, sd: t.sd, min: -t.max, max: -t.min };
                -Distribution::TruncatedNormal(mirrored).quantile(1.0 - u)
            }
            Distribution::TruncatedNormal(t) => {
                let lo = normal_cdf((t.min - t.mean) / t.sd);
                let hi = normal_cdf((t.max - t.mean) / t.sd);
                (t.mean + t.sd * normal_quantile(lo + (hi - lo) * u)).clamp(t.min, t.max)
            }
            Distribution::Lognormal(l) => l.median * (l.sigma * normal_quantile(u)).exp(),
            Distribution::LogUniform(a, b) => (a.ln() + (b.ln() - a.ln()) * u).exp(),
            Distribution::Choice(v) => v[((u * v.len() as f64) as usize).min(v.len() - 1)],
        }
    }
}

/// The normal's mass in a truncated normal's interval, from the nearer
/// tail (so that it keeps its digits on either side of the mean).
fn truncated_mass(t: &TruncatedNormalSpec) -> f64 {
    let (a, b) = ((t.min - t.mean) / t.sd, (t.max - t.mean) / t.sd);
    if a > 0.0 { normal_cdf(-a) - normal_cdf(-b) } else { normal_cdf(b) - normal_cdf(a) }
}

/// The standard normal CDF, from libm's erfc (accurate in both tails).
pub fn normal_cdf(x: f64) -> f64 {
    0.5 * libm::erfc(-x / std::f64::consts::SQRT_2)
}

#[allow(clippy::excessive_precision)] // Acklam's published coefficients
/// The standard normal quantile: Acklam's rational approximation (relative
/// error 1.2e-9) refined by one Halley step on [`normal_cdf`], which brings
/// it to double precision. Infinite at 0 and 1.
pub fn normal_quantile(p: f64) -> f64 {
    if p <= 0.0 {
        return f64::NEG_INFINITY;
    }
    if p >= 1.0 {
        return f64::INFINITY;
    }
    const A: [f64; 6] = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.383577518672690e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e1,
        1.615858368580409e2,
        -1.556989798598866e2,
        6.680131188771972e1,
        -1.328068155288572e1,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    const D: [f64; 4] = [7.784695709041462e-3, 3.224671290700398e-1, 2.445134137142996, 3.754408661907416];
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    let x = if p < 0.02425 {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - 0.02425 {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    };
    // One Halley step.
    let e = normal_cdf(x) - p;
    let u = e * (2.0 * std::f64::consts::PI).sqrt() * (x * x / 2.0).exp();
    x - u / (1.0 + x * u / 2.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seeds::stream;

    fn moments(d: &Distribution, n: usize, seed: u64) -> (f64, f64) {
        let mut rng = stream(seed, 7);
        let xs: Vec<f64> = (0..n).map(|_| d.draw(&mut rng)).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        (mean, var)
    }

    /// Sample mean and variance within 5 standard errors of the theory.
    fn assert_moments(d: Distribution, mean: f64, var: f64, kurtosis_excess: f64) {
        let n = 100_000;
        let (m, v) = moments(&d, n, 42);
        let se_mean = (var / n as f64).sqrt();
        let se_var = var * ((2.0 + kurtosis_excess) / n as f64).sqrt();
        assert!((m - mean).abs() < 5.0 * se_mean, "{d:?}: mean {m} vs {mean}");
        assert!((v - var).abs() < 5.0 * se_var, "{d:?}: variance {v} vs {var}");
        // The quantile transform of a fine grid has the same moments.
        let k = 200_000;
        let qs: Vec<f64> = (0..k).map(|i| d.quantile((i as f64 + 0.5) / k as f64)).collect();
        let qm = qs.iter().sum::<f64>() / k as f64;
        let qv = qs.iter().map(|x| (x - qm).powi(2)).sum::<f64>() / k as f64;
        assert!((qm - mean).abs() < 1e-3 * var.sqrt(), "{d:?}: quantile mean {qm}");
        assert!((qv / var - 1.0).abs() < 2e-2, "{d:?}: quantile variance {qv} vs {var}");
    }

    #[test]
    fn uniform_moments() {
        assert_moments(Distribution::Uniform(2.0, 5.0), 3.5, 9.0 / 12.0, -1.2);
    }

    #[test]
    fn normal_moments() {
        assert_moments(Distribution::Normal(NormalSpec { mean: 10.0, sd: 2.0 }), 10.0, 4.0, 0.0);
    }

    #[test]
    fn lognormal_moments() {
        // median e^mu, sigma 0.5: mean e^(mu + s^2/2), var (e^(s^2) - 1) e^(2 mu + s^2).
        let (median, s): (f64, f64) = (20.0, 0.5);
        let mean = median * (s * s / 2.0).exp();
        let var = ((s * s).exp() - 1.0) * median * median * (s * s).exp();
        let kurt = (4.0 * s * s).exp() + 2.0 * (3.0 * s * s).exp() + 3.0 * (2.0 * s * s).exp() - 6.0;
        assert_moments(Distribution::Lognormal(LognormalSpec { median, sigma: s }), mean, var, kurt);
    }

    #[test]
    fn log_uniform_moments() {
        // On [a, b]: mean (b - a)/ln(b/a), E[x^2] = (b^2 - a^2)/(2 ln(b/a)).
        let (a, b): (f64, f64) = (1.0, 100.0);
        let l = (b / a).ln();
        let mean = (b - a) / l;
        let var = (b * b - a * a) / (2.0 * l) - mean * mean;
        assert_moments(Distribution::LogUniform(a, b), mean, var, 3.0);
    }

    #[test]
    fn truncated_normal_moments() {
        // Symmetric truncation at +-1 sd: mean 0, variance 1 - 2 phi(1)/(2 Phi(1) - 1).
        let phi1 = (-0.5f64).exp() / (2.0 * std::f64::consts::PI).sqrt();
        let var = 1.0 - 2.0 * phi1 / (2.0 * normal_cdf(1.0) - 1.0);
        let d =
            Distribution::TruncatedNormal(TruncatedNormalSpec { mean: 0.0, sd: 1.0, min: -1.0, max: 1.0 });
        assert_moments(d, 0.0, var, -1.0);
        // Far in a tail: every draw inside the bounds.
        let tail =
            Distribution::TruncatedNormal(TruncatedNormalSpec { mean: 0.0, sd: 1.0, min: 4.0, max: 5.0 });
        let mut rng = stream(3, 3);
        assert!((0..1000).map(|_| tail.draw(&mut rng)).all(|x| (4.0..=5.0).contains(&x)));
        // Far in the upper tail, where the CDF is 1 less an ulp: on [8, 9]
        // the median m holds half the mass above 8 (Q(m) = Q(8) / 2, Q
        // the upper tail), and the mean is (phi(8) - phi(9)) / (Q(8) -
        // Q(9)) = 8.121. It gave 9.0 and 8.0 exactly, and draws repeated.
        let far =
            Distribution::TruncatedNormal(TruncatedNormalSpec { mean: 0.0, sd: 1.0, min: 8.0, max: 9.0 });
        let median = far.quantile(0.5);
        let q = |z: f64| normal_cdf(-z);
        let half = (q(median) - q(9.0)) / (q(8.0) - q(9.0));
        assert!((half - 0.5).abs() < 1e-9, "median {median}: {half} of the mass above it");
        let mut rng = stream(3, 4);
        let draws: Vec<f64> = (0..4000).map(|_| far.draw(&mut rng)).collect();
        let mean = draws.iter().sum::<f64>() / draws.len() as f64;
        let phi = |z: f64| (-0.5 * z * z).exp() / (2.0 * std::f64::consts::PI).sqrt();
        let exact = (phi(8.0) - phi(9.0)) / (q(8.0) - q(9.0));
        assert!((mean - exact).abs() < 0.006, "mean {mean} against {exact} (its standard error 0.002)");
        assert!(draws.iter().all(|x| (8.0..9.0).contains(x)));
        // Mirrored: the same on the other side of the mean.
        let low =
            Distribution::TruncatedNormal(TruncatedNormalSpec { mean: 0.0, sd: 1.0, min: -9.0, max: -8.0 });
        for u in [0.01, 0.5, 0.93] {
            assert!((low.quantile(u) + far.quantile(1.0 - u)).abs() < 1e-12, "u {u}");
        }
        // An interval with no mass in double precision is refused.
        let none =
            Distribution::TruncatedNormal(TruncatedNormalSpec { mean: 0.0, sd: 1e-3, min: 50.0, max: 51.0 });
        assert!(none.check().unwrap_err().contains("holds none of the normal's mass"));
    }

    #[test]
    fn choice_is_uniform_over_its_values() {
        assert_moments(Distribution::Choice(vec![1.0, 2.0, 3.0, 4.0]), 2.5, 1.25, -1.36);
    }

    #[test]
    fn normal_quantile_matches_published_values() {
        // Phi^-1(0.975) = 1.959963984540054; Phi^-1(0.001) = -3.090232306167814.
        assert!((normal_quantile(0.975) - 1.959_963_984_540_054).abs() < 1e-13);
        assert!((normal_quantile(0.001) + 3.090_232_306_167_814).abs() < 1e-12);
        assert_eq!(normal_quantile(0.5), 0.0);
        for p in [1e-12, 1e-6, 0.01, 0.3, 0.7, 0.99, 1.0 - 1e-9] {
            assert!((normal_cdf(normal_quantile(p)) / p - 1.0).abs() < 1e-12, "p {p}");
        }
    }

    #[test]
    fn impossible_parameters_are_named() {
        assert!(Distribution::Uniform(3.0, 1.0).check().unwrap_err().contains("a < b"));
        assert!(Distribution::LogUniform(0.0, 1.0).check().unwrap_err().contains("0 < a"));
        let n = Distribution::Normal(NormalSpec { mean: 0.0, sd: -1.0 });
        assert!(n.check().unwrap_err().contains("sd > 0"));
        assert!(Distribution::Choice(vec![]).check().is_err());
    }
}
