//! Physically consistent identification (issue 6): every body's standard parameters,
//! physically real, from the same data as the base parameters.
//!
//! Base parameters fit the data but do not give back each body's mass and inertia, and
//! a plain least-squares fit can return a negative mass or an impossible inertia. Here
//! the *standard* parameters `phi` (all columns of the full regressor, extras such as
//! friction riding along) solve the convex program
//!
//! ```text
//! minimise   sum_j w_j^2 ||tau_j - W_j phi||^2 + alpha ||phi - phi_ref||^2
//! subject to J_b(phi) >= 0 (PSD)             for every body b (pseudo-inertia)
//!            m_lo <= m_b <= m_hi              (optional, per body)
//!            sum_b m_b = M                    (optional)
//!            m_b c_lo <= h_b <= m_b c_hi      (optional centre-of-mass box)
//!            Ia, fv, fs >= 0
//! ```
//!
//! with `J_b = [[0.5 tr(I) 1 - I, h], [h^T, m]]` ([`pseudo_inertia`]), the exact
//! condition for a physically realisable rigid body (Wensing et al. 2017), rather than
//! FIGAROH's `v^T I v > eps` for 2000 sampled directions, which is offered too
//! ([`Formulation::Sampled`]) for comparison. `phi_ref` is the URDF's (CAD) values.
//!
//! The data term is reduced to `||R phi - z||^2` by the per-joint QR compression of
//! [`crate::solve::LsProblem`] before clarabel sees it, so the conic program has
//! `p + 1` variables whatever the number of samples. clarabel's PSD cone calls a few
//! BLAS/LAPACK routines; `figaroh-lapack` provides them in Rust (no system library).

mod config;
mod ellipsoid;
mod inertia;
mod problem;
pub(crate) mod psd;
mod urdf;

pub use config::{ComBox, EntropicWeight, PhysicalConfig, PhysicalConfigExt, TotalMass};
pub use ellipsoid::{
    body_ellipsoids, collision_points, Ellipsoid, EllipsoidSource, COLLISION_MARGIN,
    KINEMATIC_MARGIN,
};
pub use inertia::{min_pseudo_inertia_eigenvalue, pseudo_inertia};
pub use problem::{
    entropic_divergence, solve_physical, solve_physical_base, BodyReport, ConstraintReport,
    EllipsoidReport, Formulation, PhysicalOptions, PhysicalSolution, PhysicalStatus, Prior,
    DEFAULT_ENTROPIC_WEIGHT, PLAUSIBLE_MARGIN,
};
pub use urdf::{urdf_with_bodies, UrdfBody};

/// An invalid input to [`solve_physical`], or a solver that could not start.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PhysicalError {
    /// The parameter layout does not fit the problem.
    #[error("parameter layout: {0}")]
    Layout(String),
    /// An option out of its range.
    #[error("physical identification option: {0}")]
    Option(String),
    /// The least-squares data.
    #[error(transparent)]
    Solve(#[from] crate::solve::SolveError),
    /// clarabel refused the problem (its error, as a value).
    #[error("clarabel: {0}")]
    Solver(#[from] clarabel::solver::SolverError),
}
