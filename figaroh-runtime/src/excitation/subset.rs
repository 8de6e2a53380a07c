//! From the optimal weights to a number of postures: the curve over k, the plateau
//! rule, and the exchange that improves the chosen subset.
//!
//! A k-subset is measured with equal weights `1/k`, so that its criteria compare with
//! the weighted optimum `M*` (which bounds them all): its D-efficiency is
//! `O1_k / O1* = exp((log det M_k - log det M*) / n)`.
//!
//! - **Minimum**: FIGAROH's rule, `k_min = floor(n / rows per posture) + 1`.
//! - **Curve**: the candidates ranked by optimal weight (ties: lower index first);
//!   `M_k` of the top k for k from `k_min` to the cap.
//! - **Plateau rule**: the curve rises while the top candidates complete each other,
//!   peaks, then falls as candidates of smaller weight dilute the mean information.
//!   k is the smallest k whose `O1_k` reaches `plateau` (0.999 by default) times the
//!   curve's peak `O1`: the peak itself, or where the curve is flat to within 0.1%, the
//!   start of that plateau. (`O1` within 0.1% is `det` within `0.999^n`, about 2-3%
//!   for 20-30 parameters.)
//! - **Exchange** ([`exchange`], DETMAX with single excursions, Mitchell 1974): add
//!   the unchosen candidate of largest `tr(M^-1 X_b)` (or the next ones, up to five),
//!   then drop the member whose removal loses least; keep the swap only if `log det`
//!   strictly increases. No candidate is ever chosen twice, and `log det` never
//!   decreases.

use super::design::{Criteria, Information};
use nalgebra::{Cholesky, DMatrix};

/// One point of the curve.
#[derive(Clone, Copy, Debug)]
pub struct CurvePoint {
    /// Number of postures.
    pub k: usize,
    /// Criteria of the top-k with equal weights.
    pub log_det: f64,
    /// `O1` of the same.
    pub o1: f64,
    /// `O1 / O1*`.
    pub efficiency: f64,
}

/// Candidates ranked by weight (descending; ties by index).
pub(crate) fn ranked(weights: &[f64]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..weights.len()).collect();
    order.sort_by(|&a, &b| weights[b].total_cmp(&weights[a]).then(a.cmp(&b)));
    order
}

/// The equal-weight information `(1/k) sum_{i in subset} X_i`.
pub(crate) fn equal_matrix(info: &Information, subset: &[usize]) -> DMatrix<f64> {
    let w = 1.0 / subset.len() as f64;
    info.matrix(subset.iter().map(|&i| (i, w)))
}

fn log_det(m: &DMatrix<f64>) -> f64 {
    super::design::log_det(m).map_or(f64::NEG_INFINITY, |(ld, _)| ld)
}

/// `log det` of the equal-weight subset.
pub fn subset_log_det(info: &Information, subset: &[usize]) -> f64 {
    log_det(&equal_matrix(info, subset))
}

/// The curve for k in `k_min..=k_max` over `order`, against the optimum's `log det`.
pub(crate) fn curve(
    info: &Information,
    order: &[usize],
    k_min: usize,
    k_max: usize,
    optimum_log_det: f64,
) -> Vec<CurvePoint> {
    let n = info.n as f64;
    let mut sum = info.matrix(order[..k_min - 1].iter().map(|&i| (i, 1.0)));
    let mut out = Vec::new();
    for k in k_min..=k_max {
        let r = info.rt_of(order[k - 1]);
        sum.gemm(1.0, &r, &r.transpose(), 1.0);
        let ld = log_det(&(&sum / k as f64));
        out.push(CurvePoint {
            k,
            log_det: ld,
            o1: (ld / n).exp(),
            efficiency: ((ld - optimum_log_det) / n).exp(),
        });
    }
    out
}

/// Why a k was chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum KRule {
    /// The peak of the curve.
    Peak,
    /// A smaller k than the peak's, within the tolerance of it.
    Plateau,
}

/// The plateau rule on `curve` (see the module docs).
pub(crate) fn choose_k(curve: &[CurvePoint], plateau: f64, n: usize) -> (usize, KRule) {
    let peak = curve
        .iter()
        .max_by(|a, b| a.log_det.total_cmp(&b.log_det).then(b.k.cmp(&a.k)))
        .expect("a non-empty curve");
    let threshold = peak.log_det + n as f64 * plateau.ln();
    let first = curve
        .iter()
        .find(|p| p.log_det >= threshold)
        .unwrap_or(peak);
    if first.k == peak.k {
        (peak.k, KRule::Peak)
    } else {
        (first.k, KRule::Plateau)
    }
}

/// What the exchange did.
#[derive(Clone, Debug)]
pub struct Exchanged {
    /// The subset after the exchange (candidate indices, no duplicates).
    pub subset: Vec<usize>,
    /// Swaps made.
    pub swaps: usize,
    /// Equal-weight `log det` before and after.
    pub log_det_before: f64,
    /// After.
    pub log_det_after: f64,
}

/// DETMAX exchange on `subset` (equal weights; see the module docs), at most
/// `max_swaps` swaps.
pub fn exchange(info: &Information, subset: &[usize], max_swaps: usize) -> Exchanged {
    let nc = info.len();
    let mut chosen = subset.to_vec();
    let mut in_set = vec![false; nc];
    for &i in &chosen {
        in_set[i] = true;
    }
    // Sums (not means): the same argmax, and rank-r updates stay exact.
    let mut m = info.matrix(chosen.iter().map(|&i| (i, 1.0)));
    let before = subset_log_det(info, &chosen);
    let mut current = log_det(&m);
    let mut swaps = 0;
    while swaps < max_swaps && current.is_finite() {
        let Some(chol) = Cholesky::new(m.clone()) else {
            break;
        };
        let d = info.all_variances(&chol);
        let mut outside: Vec<usize> = (0..nc).filter(|&i| !in_set[i]).collect();
        outside.sort_by(|a, b| d[*b].total_cmp(&d[*a]));
        let mut improved = false;
        for &b in outside.iter().take(5) {
            let rb = info.rt_of(b);
            let mut plus = m.clone();
            plus.gemm(1.0, &rb, &rb.transpose(), 1.0);
            let Some((ld_plus, cp)) = super::design::log_det(&plus) else {
                continue;
            };
            // Loss of removing a from M+: -log det(I - R_a M+^-1 R_a^T).
            let loss = info.variances_loss(&cp, &chosen);
            let (a_pos, &a_loss) = loss
                .iter()
                .enumerate()
                .min_by(|x, y| x.1.total_cmp(y.1))
                .expect("a non-empty subset");
            let new = ld_plus - a_loss;
            if new > current + 1e-10 * current.abs().max(1.0) {
                let a = chosen[a_pos];
                // Recompute exactly from the members (no drift of rank-r downdates).
                chosen[a_pos] = b;
                in_set[a] = false;
                in_set[b] = true;
                m = info.matrix(chosen.iter().map(|&i| (i, 1.0)));
                current = log_det(&m);
                swaps += 1;
                improved = true;
                break;
            }
        }
        if !improved {
            break;
        }
    }
    let after = subset_log_det(info, &chosen);
    Exchanged {
        subset: chosen,
        swaps,
        log_det_before: before,
        log_det_after: after,
    }
}

impl Information {
    /// For each member `a`, `-log det(I - R_a M^-1 R_a^T)`, `M = L L^T`: the loss of
    /// `log det` when `a` leaves `M` (infinite when `M - X_a` is singular).
    pub fn variances_loss(&self, l: &Cholesky<f64, nalgebra::Dyn>, members: &[usize]) -> Vec<f64> {
        let r = self.rows;
        members
            .iter()
            .map(|&a| {
                let p = l
                    .l_dirty()
                    .solve_lower_triangular(&self.rt_of(a).into_owned())
                    .expect("Cholesky factor has a non-zero diagonal");
                let g = DMatrix::identity(r, r) - p.transpose() * p;
                match Cholesky::new(g) {
                    Some(c) => -2.0 * c.l_dirty().diagonal().iter().map(|x| x.ln()).sum::<f64>(),
                    None => f64::INFINITY,
                }
            })
            .collect()
    }
}

/// The criteria of the equal-weight subset.
pub(crate) fn subset_criteria(info: &Information, subset: &[usize]) -> Criteria {
    Criteria::of(&equal_matrix(info, subset))
}
