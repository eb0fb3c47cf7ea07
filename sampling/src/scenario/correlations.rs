//! Correlated inputs: rank correlations imposed on a sample's unit
//! coordinates by Iman and Conover's reordering (Iman and Conover 1982, "A
//! distribution-free approach to inducing rank correlation among input
//! variables", Commun. Statist. B 11:311).
//!
//! Each correlated coordinate's values stay the ones drawn; only which run
//! gets which value changes. So every marginal is kept exactly (a Latin
//! hypercube stays one stratum per point in every coordinate), and the
//! numbers drawn through their quantile functions, which are monotone, get
//! the same ranks. The reordering follows the ranks of a matrix of normal
//! scores (van der Waerden's, Phi^-1(i / (n + 1)), each column in a
//! random order) transformed to have the target correlation: with E the
//! scores' sample correlation (E = Q Q^T) and C the target (C = P P^T),
//! `X (P Q^-1)^T` has sample correlation C exactly. The target on normal
//! scores is `2 sin(pi rho_s / 6)`, the Pearson correlation of a bivariate
//! normal whose Spearman correlation is rho_s, so the sample's Spearman
//! correlation comes out near rho_s.

use nalgebra::DMatrix;
use rand_chacha::ChaCha20Rng;

use crate::distribution::normal_quantile;
use crate::seeds::uniform01;

/// One imposed correlation: two coordinates and their Spearman target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Pair {
    pub(super) a: usize,
    pub(super) b: usize,
    pub(super) spearman: f64,
}

/// The coordinates the pairs involve, ascending.
fn involved(pairs: &[Pair]) -> Vec<usize> {
    let mut c: Vec<usize> = pairs.iter().flat_map(|p| [p.a, p.b]).collect();
    c.sort_unstable();
    c.dedup();
    c
}

/// The target correlation of the normal scores over the involved
/// coordinates (in [`involved`]'s order): 1 on the diagonal, `2 sin(pi
/// rho_s / 6)` for each pair, 0 elsewhere (a pair not given is held
/// independent).
pub(super) fn target(pairs: &[Pair]) -> DMatrix<f64> {
    let coords = involved(pairs);
    let k = coords.len();
    let at = |c: usize| coords.iter().position(|x| *x == c).expect("involved");
    let mut m = DMatrix::<f64>::identity(k, k);
    for p in pairs {
        let r = 2.0 * (std::f64::consts::PI * p.spearman / 6.0).sin();
        let (i, j) = (at(p.a), at(p.b));
        m[(i, j)] = r;
        m[(j, i)] = r;
    }
    m
}

/// Whether the pairs' target is positive definite (so that it is a
/// correlation matrix at all).
pub(super) fn is_positive_definite(pairs: &[Pair]) -> bool {
    nalgebra::Cholesky::new(target(pairs)).is_some()
}

/// Reorders the values of the involved coordinates of `columns` (one
/// vector per coordinate, a value per point) so that their rank
/// correlations follow `pairs`, drawing the scores' orders from `rng`.
pub(super) fn impose(columns: &mut [Vec<f64>], pairs: &[Pair], rng: &mut ChaCha20Rng) {
    let coords = involved(pairs);
    let n = columns.first().map_or(0, Vec::len);
    let k = coords.len();
    if pairs.is_empty() || n < k + 2 {
        return;
    }
    let scores: Vec<f64> = (1..=n).map(|i| normal_quantile(i as f64 / (n + 1) as f64)).collect();
    let mut x = DMatrix::<f64>::zeros(n, k);
    for j in 0..k {
        let mut column = scores.clone();
        for i in (1..n).rev() {
            let s = ((uniform01(rng) * (i + 1) as f64) as usize).min(i);
            column.swap(i, s);
        }
        x.set_column(j, &nalgebra::DVector::from_vec(column));
    }
    // Their sample correlation (the scores have mean 0 by symmetry).
    let norms: Vec<f64> = (0..k).map(|j| x.column(j).norm()).collect();
    let mut e = x.transpose() * &x;
    for i in 0..k {
        for j in 0..k {
            e[(i, j)] /= norms[i] * norms[j];
        }
    }
    let (Some(q), Some(p)) = (nalgebra::Cholesky::new(e), nalgebra::Cholesky::new(target(pairs))) else {
        return;
    };
    let q_inverse = q.l().try_inverse().expect("a Cholesky factor is invertible");
    let transformed = x * (p.l() * q_inverse).transpose();
    for (j, &c) in coords.iter().enumerate() {
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| transformed[(a, j)].total_cmp(&transformed[(b, j)]).then(a.cmp(&b)));
        let mut values = columns[c].clone();
        values.sort_by(f64::total_cmp);
        for (rank, &point) in order.iter().enumerate() {
            columns[c][point] = values[rank];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seeds::stream;

    fn ranks(x: &[f64]) -> Vec<f64> {
        let mut order: Vec<usize> = (0..x.len()).collect();
        order.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
        let mut r = vec![0.0; x.len()];
        for (rank, &i) in order.iter().enumerate() {
            r[i] = rank as f64;
        }
        r
    }

    fn spearman(a: &[f64], b: &[f64]) -> f64 {
        let (ra, rb) = (ranks(a), ranks(b));
        let n = a.len() as f64;
        let m = (n - 1.0) / 2.0;
        let cov: f64 = ra.iter().zip(&rb).map(|(x, y)| (x - m) * (y - m)).sum();
        let var: f64 = ra.iter().map(|x| (x - m).powi(2)).sum();
        cov / var
    }

    #[test]
    fn the_targets_are_met_and_every_marginal_kept() {
        let mut rng = stream(5, 1);
        let n = 2000;
        let mut columns: Vec<Vec<f64>> =
            (0..4).map(|_| (0..n).map(|_| uniform01(&mut rng)).collect()).collect();
        let before = columns.clone();
        let pairs = [Pair { a: 0, b: 2, spearman: 0.7 }, Pair { a: 2, b: 3, spearman: -0.4 }];
        impose(&mut columns, &pairs, &mut rng);
        assert!((spearman(&columns[0], &columns[2]) - 0.7).abs() < 0.02);
        assert!((spearman(&columns[2], &columns[3]) + 0.4).abs() < 0.02);
        // A pair not asked for is held independent.
        assert!(spearman(&columns[0], &columns[3]).abs() < 0.03);
        // Coordinate 1 untouched; the others the same values, reordered.
        assert_eq!(columns[1], before[1]);
        for c in [0, 2, 3] {
            let (mut a, mut b) = (columns[c].clone(), before[c].clone());
            a.sort_by(f64::total_cmp);
            b.sort_by(f64::total_cmp);
            assert_eq!(a, b, "coordinate {c}'s marginal");
        }
    }

    #[test]
    fn an_impossible_set_of_correlations_is_not_positive_definite() {
        let ok = [Pair { a: 0, b: 1, spearman: 0.6 }, Pair { a: 1, b: 2, spearman: 0.6 }];
        assert!(is_positive_definite(&ok));
        // Strongly with b, a and c cannot be held independent of each other
        // (a pair not given is held at 0), let alone opposed.
        let strong = [Pair { a: 0, b: 1, spearman: 0.9 }, Pair { a: 1, b: 2, spearman: 0.9 }];
        assert!(!is_positive_definite(&strong));
        let bad = [ok[0], ok[1], Pair { a: 0, b: 2, spearman: -0.9 }];
        assert!(!is_positive_definite(&bad));
    }
}
