//! The pseudo-inertia matrix of a body from its 10 standard parameters.
//!
//! For a rigid body of density `rho` with points `r` in the joint frame, the
//! pseudo-inertia is `J = int [r; 1] [r; 1]^T rho dV = [[Sigma, h], [h^T, m]]` with
//! `Sigma = int r r^T rho dV = 0.5 tr(I) 1 - I` (`I` the rotational inertia about the
//! frame origin), `h = m c` the first moment and `m` the mass. A parameter vector is
//! that of a physically realisable rigid body (a non-negative mass distribution) if and
//! only if `J` is positive semidefinite (Wensing, Kim & Slotine, "Linear matrix
//! inequalities for physically consistent inertial parameter identification", IEEE
//! RA-L 2017). This implies `m >= 0`, the triangle inequalities on the principal moments
//! about the centre of mass, and more (the density-realisability of `I` given `c`).

use figaroh_codegen::model::StdParams as Params;
use nalgebra::Matrix4;

/// The 4x4 pseudo-inertia `[[0.5 tr(I) 1 - I, h], [h^T, m]]`.
pub fn pseudo_inertia(p: &Params) -> Matrix4<f64> {
    let mut j = Matrix4::zeros();
    for r in 0..4 {
        for c in 0..4 {
            j[(r, c)] = (0..10).map(|k| PSEUDO_COEFF[r][c][k] * p[k]).sum();
        }
    }
    j
}

/// The smallest eigenvalue of the pseudo-inertia (>= 0 for a physical body).
pub fn min_pseudo_inertia_eigenvalue(p: &Params) -> f64 {
    pseudo_inertia(p)
        .symmetric_eigenvalues()
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min)
}

/// `J[r][c]` as a linear function of the parameters: `J[r][c] = sum_k COEFF[r][c][k] p[k]`.
/// `Sigma_xx = (-Ixx + Iyy + Izz) / 2`, `Sigma_xy = -Ixy`, and so on.
pub(super) const PSEUDO_COEFF: [[[f64; 10]; 4]; 4] = {
    let mut c = [[[0.0; 10]; 4]; 4];
    // Diagonal of Sigma: indices of Ixx, Iyy, Izz are 4, 6, 9.
    let diag = [4, 6, 9];
    let mut a = 0;
    while a < 3 {
        let mut b = 0;
        while b < 3 {
            c[a][a][diag[b]] = if a == b { -0.5 } else { 0.5 };
            b += 1;
        }
        a += 1;
    }
    // Off-diagonal of Sigma: -Ixy (5), -Ixz (7), -Iyz (8).
    c[0][1][5] = -1.0;
    c[1][0][5] = -1.0;
    c[0][2][7] = -1.0;
    c[2][0][7] = -1.0;
    c[1][2][8] = -1.0;
    c[2][1][8] = -1.0;
    // First moment and mass.
    c[0][3][1] = 1.0;
    c[3][0][1] = 1.0;
    c[1][3][2] = 1.0;
    c[3][1][2] = 1.0;
    c[2][3][3] = 1.0;
    c[3][2][3] = 1.0;
    c[3][3][0] = 1.0;
    c
};

#[cfg(test)]
mod tests {
    use super::*;
    use figaroh_codegen::model::Inertia;

    /// A solid box of mass m and sides (a, b, c) centred at `com`: its second moment
    /// about the centre is `diag(a^2, b^2, c^2) m / 12`, so the pseudo-inertia is
    /// `[[m (diag/12 + c c^T), m c], [m c^T, m]]` (by hand), positive definite.
    #[test]
    fn box_pseudo_inertia_by_hand() {
        let (m, a, b, c) = (2.0, 0.3, 0.2, 0.1);
        let com = [0.1, -0.2, 0.05];
        let icom = [
            [m * (b * b + c * c) / 12.0, 0.0, 0.0],
            [0.0, m * (a * a + c * c) / 12.0, 0.0],
            [0.0, 0.0, m * (a * a + b * b) / 12.0],
        ];
        let p = Inertia {
            mass: m,
            com,
            inertia_com: icom,
        }
        .to_params();
        let j = pseudo_inertia(&p);
        let d = [a * a / 12.0, b * b / 12.0, c * c / 12.0];
        for r in 0..3 {
            for s in 0..3 {
                let want = m * (if r == s { d[r] } else { 0.0 } + com[r] * com[s]);
                assert!((j[(r, s)] - want).abs() < 1e-15, "{r}{s}");
            }
            assert!((j[(r, 3)] - m * com[r]).abs() < 1e-15);
        }
        assert_eq!(j[(3, 3)], m);
        assert!(min_pseudo_inertia_eigenvalue(&p) > 0.0);
    }

    /// Moments that break the triangle inequality (a rod "thinner than nothing") give
    /// a negative eigenvalue; a point mass gives a rank-one `J` (eigenvalue 0).
    #[test]
    fn impossible_and_degenerate_bodies() {
        let bad = Inertia {
            mass: 1.0,
            com: [0.0; 3],
            inertia_com: [[0.01, 0.0, 0.0], [0.0, 0.01, 0.0], [0.0, 0.0, 0.05]],
        };
        assert!(min_pseudo_inertia_eigenvalue(&bad.to_params()) < 0.0);
        let point = Inertia {
            mass: 3.0,
            com: [0.2, 0.1, -0.4],
            inertia_com: [[0.0; 3]; 3],
        };
        assert!(min_pseudo_inertia_eigenvalue(&point.to_params()).abs() < 1e-14);
    }
}
