//! Modal report: undamped and damped natural frequencies, damping ratios, mode shapes.
//!
//! One mode per quadratic factor `s² + p s + r` of D(s): undamped frequency
//! `ω/2π = √r/2π`, damped `Ω/2π` (0 for an overdamped pair), damping ratio `ζ = β/ω`.
//! The shape is the q-part of the eigenvector at the upper root (the slower root of an
//! overdamped pair), i.e. the column φ of the rank-one residue, normalised so that its
//! largest component, rotations counted at a 1 m lever, is real and equal to 1.

use crate::assemble::{COORDINATE_NAMES, N};
use crate::roots::Quadratic;
use num_complex::Complex64 as C;

/// One mode of the damped system.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// Undamped natural frequency ω/2π (Hz).
    pub undamped_hz: f64,
    /// Damped natural frequency Ω/2π (Hz); 0 for an overdamped pair.
    pub damped_hz: f64,
    /// Damping ratio ζ = β/ω (–); > 1 for an overdamped pair.
    pub damping_ratio: f64,
    /// The root s (1/s): upper root of a complex pair, slower root of a real pair.
    pub root: C,
    /// True for a pair of real roots.
    pub overdamped: bool,
    /// Shape over [φ, θ, z, z1, z2, z3, φ3] (rad, m), largest component 1.
    pub shape: [C; N],
    /// Name of the coordinate with the largest shape component.
    pub dominant: &'static str,
}

/// Builds the report from the quadratic factors and the channel shape vectors
/// (`shape[r]` for quadratic r).
#[must_use]
pub fn report(quads: &[Quadratic], shapes: &[[C; N]]) -> Vec<Mode> {
    quads
        .iter()
        .zip(shapes)
        .map(|(q, s)| {
            let (k, _) = s
                .iter()
                .enumerate()
                .map(|(k, v)| (k, v.norm()))
                .fold((0, -1.0), |a, b| if b.1 > a.1 { b } else { a });
            let pivot = s[k];
            let shape = s.map(|v| if pivot.norm() > 0.0 { v / pivot } else { v });
            let tau = std::f64::consts::TAU;
            Mode {
                undamped_hz: q.omega / tau,
                damped_hz: q.omega_d / tau,
                damping_ratio: q.damping_ratio(),
                root: q.roots[0],
                overdamped: q.overdamped(),
                shape,
                dominant: COORDINATE_NAMES[k],
            }
        })
        .collect()
}
