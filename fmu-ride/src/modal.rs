//! Modal analysis, Eqs 4.4-4.7: eigenvalues of the dynamic matrix D, natural and damped
//! frequencies, damping ratios, complex mode shapes and the dominant coordinate of each mode.

use crate::assembly::{Coord, LinearModel};
use nalgebra::{Complex, DMatrix, DVector};
use std::f64::consts::PI;

/// One mode of vibration.
#[derive(Debug, Clone)]
pub struct Mode {
    /// Eigenvalue lambda = alpha + j beta (upper half plane).
    pub lambda: Complex<f64>,
    /// Natural frequency |lambda| / 2 pi, Hz (Eq 4.6).
    pub f_n: f64,
    /// Damped frequency beta / 2 pi, Hz (Eq 4.6).
    pub f_d: f64,
    /// Damping ratio -alpha / |lambda| (Eq 4.7).
    pub zeta: f64,
    /// Complex mode shape (displacements), normalised to unit largest component.
    pub shape: DVector<Complex<f64>>,
    /// Share of the modal kinetic energy in each coordinate (sums to 1).
    pub energy: Vec<f64>,
    /// Coordinate with the largest energy share.
    pub dominant: Coord,
}

/// The dynamic matrix D of Eq 4.5, state {q', q}.
pub fn dynamic_matrix(m: &LinearModel) -> Result<DMatrix<f64>, String> {
    let n = m.n();
    let minv = m.m.clone().try_inverse().ok_or("mass matrix is singular")?;
    let mut d = DMatrix::zeros(2 * n, 2 * n);
    d.view_mut((0, 0), (n, n)).copy_from(&(-&minv * &m.c));
    d.view_mut((0, n), (n, n)).copy_from(&(-&minv * &m.k));
    d.view_mut((n, 0), (n, n)).fill_with_identity();
    Ok(d)
}

/// All oscillatory modes, sorted by natural frequency. An overdamped mode (real eigenvalue pair) is
/// reported with f_d = 0 and zeta from the pair.
pub fn modes(m: &LinearModel) -> Result<Vec<Mode>, String> {
    let n = m.n();
    let d = dynamic_matrix(m)?;
    let eig = d.complex_eigenvalues();
    let mut lambdas: Vec<Complex<f64>> = eig.iter().copied().filter(|l| l.im > 1e-9 * l.norm().max(1.0)).collect();
    let mut reals: Vec<f64> = eig.iter().filter(|l| l.im.abs() <= 1e-9 * l.norm().max(1.0)).map(|l| l.re).collect();
    reals.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    if lambdas.len() + reals.len() / 2 != n {
        return Err(format!("modal analysis: found {} oscillatory modes and {} real eigenvalues for {n} DOF", lambdas.len(), reals.len()));
    }
    let mut out = Vec::with_capacity(n);
    for l in lambdas.drain(..) {
        out.push(mode_of(m, l, l.norm() / (2.0 * PI), l.im / (2.0 * PI), -l.re / l.norm()));
    }
    // Overdamped pairs: neighbouring real roots a, b give f_n = sqrt(ab), zeta = -(a+b)/(2 sqrt(ab)).
    for pair in reals.chunks(2) {
        if let [a, b] = pair {
            let wn = (a * b).abs().sqrt();
            out.push(mode_of(m, Complex::new(*a, 0.0), wn / (2.0 * PI), 0.0, -(a + b) / (2.0 * wn)));
        }
    }
    out.sort_by(|a, b| a.f_n.partial_cmp(&b.f_n).unwrap_or(std::cmp::Ordering::Equal));
    Ok(out)
}

fn mode_of(m: &LinearModel, lambda: Complex<f64>, f_n: f64, f_d: f64, zeta: f64) -> Mode {
    let n = m.n();
    let cm = |a: &DMatrix<f64>| a.map(|x| Complex::new(x, 0.0));
    let z = cm(&m.m) * (lambda * lambda) + cm(&m.c) * lambda + cm(&m.k);
    // Mode shape: the null vector of (lambda^2 M + lambda C + K), the right singular vector of the
    // smallest singular value.
    let svd = z.svd(false, true);
    let vt = svd.v_t.expect("v_t requested");
    let (imin, _) = svd.singular_values.iter().enumerate().fold((0, f64::INFINITY), |acc, (i, &s)| if s < acc.1 { (i, s) } else { acc });
    let mut shape: DVector<Complex<f64>> = vt.row(imin).transpose().map(|c| c.conj());
    let big = shape.iter().copied().fold(Complex::new(0.0, 0.0), |a, c| if c.norm() > a.norm() { c } else { a });
    if big.norm() > 0.0 {
        shape /= big;
    }
    let mq = cm(&m.m) * &shape;
    let total: f64 = (0..n).map(|i| (shape[i].conj() * mq[i]).re).sum();
    let energy: Vec<f64> = (0..n).map(|i| (shape[i].conj() * mq[i]).re / total).collect();
    let imax = energy.iter().enumerate().fold(0, |b, (i, &e)| if e > energy[b] { i } else { b });
    Mode { lambda, f_n, f_d, zeta, shape, energy, dominant: m.coords[imax] }
}

/// Assigns one mode to each of `labels` so that the summed energy share of the labelled
/// coordinate is largest (exact, by dynamic programming over subsets). Returns, per label, the mode
/// index. Labels not in the model are skipped (None).
pub fn assign(m: &LinearModel, modes: &[Mode], labels: &[Coord]) -> Vec<Option<usize>> {
    assign_near(m, modes, labels, &vec![f64::NAN; labels.len()], 0.0)
}

/// As [`assign`], with the score share - `weight` |ln(f_n / near)| for labels with a reference
/// frequency `near` (NaN: none): between two strongly mixed modes of similar share, the one nearer
/// the reference frequency takes the label.
pub fn assign_near(m: &LinearModel, modes: &[Mode], labels: &[Coord], near: &[f64], weight: f64) -> Vec<Option<usize>> {
    let present: Vec<(usize, usize)> = labels.iter().enumerate().filter_map(|(li, c)| m.index(*c).map(|ci| (li, ci))).collect();
    let k = present.len();
    let nm = modes.len();
    if k == 0 || nm == 0 {
        return vec![None; labels.len()];
    }
    // dp over the first i labels and a set of used modes is too big for nm > 20; nm <= 12 here.
    assert!(nm <= 20, "assignment is for small models");
    let full = 1usize << nm;
    let mut best = vec![f64::NEG_INFINITY; full];
    let mut choice = vec![usize::MAX; full];
    best[0] = 0.0;
    for mask in 0..full {
        let i = mask.count_ones() as usize;
        if i >= k || best[mask] == f64::NEG_INFINITY {
            continue;
        }
        let (li, ci) = present[i];
        for j in 0..nm {
            if mask & (1 << j) == 0 {
                let pen = if near[li].is_finite() { weight * (modes[j].f_n / near[li]).ln().abs() } else { 0.0 };
                let v = best[mask] + modes[j].energy[ci] - pen;
                let nmask = mask | (1 << j);
                if v > best[nmask] {
                    best[nmask] = v;
                    choice[nmask] = j;
                }
            }
        }
    }
    let mut mask = (0..full).filter(|m| m.count_ones() as usize == k).max_by(|a, b| best[*a].partial_cmp(&best[*b]).unwrap_or(std::cmp::Ordering::Equal)).unwrap_or(0);
    let mut picks = vec![0; k];
    for i in (0..k).rev() {
        let j = choice[mask];
        picks[i] = j;
        mask &= !(1 << j);
    }
    let mut out = vec![None; labels.len()];
    for (i, (li, _)) in present.iter().enumerate() {
        out[*li] = Some(picks[i]);
    }
    out
}
