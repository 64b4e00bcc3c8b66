//! Solving a model on a road: the [`System`] (model, road, evaluation data
//! and hybrid contact state) and what is done with it.
//!
//! * [`system`] — the right-hand side `y' = f(t, y)`, generalised forces,
//!   outputs and the tyre events (hybrid state).
//! * [`jacobian`] — the element-assembled state Jacobian for the implicit
//!   integrators.
//! * [`simulate`] — time integration with events and road breakpoints.
//! * [`statics`] — static equilibrium.
//! * [`linearisation`] — M, B, K about an operating point.
//! * [`frequency`] — the linearisation with its road input and outputs, and
//!   its harmonic (frequency) response.
//! * [`modes`] — eigenvalues, frequencies, damping ratios and mode shapes.

pub mod events;
pub mod frequency;
pub mod jacobian;
pub mod linearisation;
pub mod modes;
pub mod simulate;
pub mod statics;
pub mod system;

pub use system::System;
