//! Modes of the 29-body model linearised about its static equilibrium, damped
//! ([`Trolleybus::modes`]) and undamped ([`Trolleybus::undamped_modes`]), each
//! with its kinetic-energy content: the car body's bounce, pitch and roll shares
//! and the coordinate that dominates it.

use mbs::System;

use crate::error::TrolleybusError;
use crate::model::Trolleybus;
use crate::seven;

/// One mode of the linearised model with its body-motion content.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyMode {
    /// Undamped natural frequency |λ|/2π (Hz).
    pub frequency: f64,
    /// Damped frequency Im λ/2π (Hz); 0 for an overdamped (real) mode.
    pub damped_frequency: f64,
    /// Damping ratio −Re λ/|λ| (–).
    pub damping_ratio: f64,
    /// Share of the mode's kinetic energy (under M) in the sprung-mass bounce,
    /// pitch and roll: [z, θ, φ] of the car body's free joint.
    pub body_share: [f64; 3],
    /// The joint coordinate with the largest share of the mode's kinetic
    /// energy (a name of [`Trolleybus::coordinate_names`], e.g.
    /// `front_half_axle_left.z`).
    pub dominant: String,
}

/// Relative margin within which two coordinates' energy parts count as equal when
/// the mode is named. Symmetric parts of the model share a mode exactly (the four
/// rear damper rods carry 0.25 each of the modes at 24.92 and 508.25 Hz), and
/// rounding then separates them by 5e-10 to 6e-10 of the part (measured), so the
/// largest would be picked by rounding. The smallest genuine difference between
/// two leading parts in the reference vehicle is 1.3e-5 (its left-right asymmetry,
/// measured over all 42 modes), two decades above this margin; rounding is three
/// below it.
const DOMINANT_TIE: f64 = 1e-6;

/// A mode's kinetic-energy content from its per-coordinate parts under M
/// (`parts[i]` = v̄_i (M v)_i, reduced coordinates): the shares of the car body's
/// z, θ, φ (`body`) and the name of the coordinate with the largest part. Parts
/// within [`DOMINANT_TIE`] of the largest are a tie, named by the first of them in
/// coordinate order, so the name does not depend on the eigensolver's rounding.
fn energy_content(
    parts: &[f64],
    body: [Option<usize>; 3],
    keep: &[usize],
    names: &[String],
) -> ([f64; 3], String) {
    let total: f64 = parts.iter().sum();
    let share = |i: Option<usize>| i.map_or(0.0, |i| parts[i] / total);
    let largest = parts.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let top = parts
        .iter()
        .position(|&p| p >= largest - DOMINANT_TIE * largest.abs())
        .unwrap_or(0);
    (
        [share(body[0]), share(body[1]), share(body[2])],
        names.get(keep[top]).cloned().unwrap_or_default(),
    )
}

/// A linearisation without the free wheel spins.
struct Reduced {
    lin: mbs::Linearization,
    /// Positions of the car body's z, θ, φ in it.
    body: [Option<usize>; 3],
    /// Full coordinate index of each reduced one.
    keep: Vec<usize>,
}

impl Reduced {
    /// A mode of this linearisation: its frequency, damped frequency and damping
    /// ratio as given, its content from the per-coordinate energy parts.
    fn body_mode(
        &self,
        names: &[String],
        (f, fd, zeta): (f64, f64, f64),
        parts: &[f64],
    ) -> BodyMode {
        let (body_share, dominant) = energy_content(parts, self.body, &self.keep, names);
        BodyMode {
            frequency: f,
            damped_frequency: fd,
            damping_ratio: zeta,
            body_share,
            dominant,
        }
    }
}

impl Trolleybus {
    /// The linearisation about static equilibrium without the free wheel
    /// spins, and the positions of the car body's z, θ, φ in it.
    fn reduced_linearization(&self) -> Result<Reduced, TrolleybusError> {
        let mut sys = System::flat_shared(self.model.clone());
        let lin = mbs::linearize(&mut sys, &self.equilibrium.q)?;
        // Remove the free spins (zero stiffness, no coupling of interest).
        let keep: Vec<usize> = (0..lin.m.nrows())
            .filter(|k| !self.spin_coordinates.contains(k))
            .collect();
        let reduced = lin.select(&keep);
        let pos = |c: Option<usize>| c.and_then(|c| keep.iter().position(|&k| k == c));
        let body = [
            pos(self.model.coordinate_index("car_body", 2)),
            pos(self.model.coordinate_index("car_body", 4)),
            pos(self.model.coordinate_index("car_body", 3)),
        ];
        Ok(Reduced {
            lin: reduced,
            body,
            keep,
        })
    }

    /// Modes of the damped model linearised about its static equilibrium
    /// (eigenvalues λ of the state matrix of M q̈ + B q̇ + K q = 0), with their
    /// sprung-mass content, sorted by undamped natural frequency |λ|/2π; one
    /// entry per complex pair or real eigenvalue, free spins and rigid-body
    /// (|λ| < 1e-3 Hz) modes left out.
    ///
    /// These are the modes to compare with `linear7`'s quadratic factors (also
    /// |λ|/2π and −Re λ/|λ|). Damping cannot be left out here: each damper acts
    /// through a 3 kg rod and its 1.5e6 N/m top eye, so without the damper the
    /// rod is free on its eye (≈ 113 Hz) and the wheel hop loses the
    /// damper-eye path (about 8.5 Hz undamped against ≈ 10.2 Hz with the
    /// nonlinear dampers' tangent); see [`Self::undamped_modes`].
    ///
    /// # Errors
    /// `mbs` linearisation errors.
    pub fn modes(&self) -> Result<Vec<BodyMode>, TrolleybusError> {
        let red = self.reduced_linearization()?;
        let names = self.model.coordinate_names();
        let modal = mbs::modal_analysis(&red.lin)?;
        let m_red = &red.lin.m;
        Ok(modal
            .iter()
            .filter(|m| m.frequency >= 1e-3)
            .map(|m| {
                let v = &m.shape;
                // Kinetic-energy share under M of the complex shape: Re(v̄_i (M v)_i) / Re(vᴴ M v).
                let mv: Vec<nalgebra::Complex<f64>> = (0..v.len())
                    .map(|i| (0..v.len()).map(|j| v[j] * m_red[(i, j)]).sum())
                    .collect();
                let parts: Vec<f64> = (0..v.len()).map(|i| (v[i].conj() * mv[i]).re).collect();
                red.body_mode(
                    names,
                    (m.frequency, m.damped_frequency, m.damping_ratio),
                    &parts,
                )
            })
            .collect())
    }

    /// Undamped modes `K v = ω² M v` of the same linearisation (B left out),
    /// sorted by frequency, with their sprung-mass content; `damped_frequency`
    /// equals `frequency` and `damping_ratio` is 0. The counterpart of the
    /// 7-DOF lumping's undamped modes ([`crate::seven::modes_7`]).
    ///
    /// # Errors
    /// `mbs` linearisation errors.
    pub fn undamped_modes(&self) -> Result<Vec<BodyMode>, TrolleybusError> {
        let red = self.reduced_linearization()?;
        let names = self.model.coordinate_names();
        let (freqs, shapes) = seven::generalized_modes(&red.lin.m, &red.lin.k)?;
        Ok(freqs
            .iter()
            .enumerate()
            .map(|(c, &f)| {
                let v = shapes.column(c);
                let mv = &red.lin.m * v;
                let parts: Vec<f64> = (0..v.len()).map(|i| v[i] * mv[i]).collect();
                red.body_mode(names, (f, f, 0.0), &parts)
            })
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(n: usize) -> Vec<String> {
        (0..n).map(|i| format!("c{i}")).collect()
    }

    #[test]
    fn parts_equal_to_rounding_are_named_by_the_first_coordinate() {
        let keep: Vec<usize> = (0..5).collect();
        let names = names(5);
        // Four equal parts of 0.25 perturbed by 6e-10 of themselves (the rounding
        // measured on the trolleybus's rod modes), the largest in every position:
        // the name is always the first of the four.
        for bump in 1..5 {
            let mut parts = vec![1e-9, 0.25, 0.25, 0.25, 0.25];
            parts[bump] *= 1.0 + 6e-10;
            let (_, dominant) = energy_content(&parts, [None; 3], &keep, &names);
            assert_eq!(dominant, "c1", "largest at {bump}");
        }
    }

    #[test]
    fn a_genuine_difference_names_the_largest_part() {
        let keep: Vec<usize> = (0..3).collect();
        let names = names(3);
        // 1.3e-5 apart: the smallest genuine gap between two leading parts in the
        // reference vehicle's modes.
        let parts = [0.2150560, 0.2150560 * (1.0 + 1.3e-5), 0.2];
        let (_, dominant) = energy_content(&parts, [None; 3], &keep, &names);
        assert_eq!(dominant, "c1");
        // Body shares are the body coordinates' parts over the total.
        let (share, _) = energy_content(&[1.0, 3.0, 0.0], [Some(1), None, Some(0)], &keep, &names);
        assert!(
            (share[0] - 0.75).abs() < 1e-15
                && share[1].abs() < 1e-15
                && (share[2] - 0.25).abs() < 1e-15
        );
    }
}
