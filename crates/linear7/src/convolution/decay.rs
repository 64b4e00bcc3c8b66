//! Free decay between samples off the road's support: the factors e^{λ_c·Δt} per
//! distinct step, cached by the exact bits of Δt ([`Decay`]).

use super::interval::{close, exp_small};
use num_complex::Complex64 as C;

/// Decay factors e^{λ_c·dt} per distinct step dt, in a small direct-mapped cache
/// keyed by the exact bits of dt: a uniform grid t_n = n·Δ has steps that differ by a
/// few ulp of t and take a dozen distinct values, which alternate from step to step.
pub(super) struct Decay<const P: usize> {
    pub(super) lr: [f64; P],
    pub(super) li: [f64; P],
    pub(super) nc: usize,
    /// The step of the last full exponential and its factors; other steps within
    /// [`close`] of it get a Taylor correction in λ·(dt − base).
    pub(super) base: f64,
    pub(super) base_re: [f64; P],
    pub(super) base_im: [f64; P],
    pub(super) keys: [u64; 16],
    /// Factors per slot; slot [`IDENTITY`] holds 1 (a step dt ≤ 0).
    pub(super) re: [[f64; P]; 17],
    pub(super) im: [[f64; P]; 17],
}

/// The slot of [`Decay`] that holds e^0 = 1.
const IDENTITY: usize = 16;

impl<const P: usize> Decay<P> {
    pub(super) fn new(lr: [f64; P], li: [f64; P], nc: usize) -> Self {
        Decay {
            lr,
            li,
            nc,
            base: f64::NAN,
            base_re: [0.0; P],
            base_im: [0.0; P],
            // NaN bits: never a step (steps are finite).
            keys: [f64::NAN.to_bits(); 16],
            re: std::array::from_fn(|s| [if s == IDENTITY { 1.0 } else { 0.0 }; P]),
            im: [[0.0; P]; 17],
        }
    }

    /// The slot for a step dt ([`IDENTITY`] for dt ≤ 0) and whether it holds dt's
    /// factors already (else [`Decay::fill`] must be called first).
    #[inline]
    pub(super) fn find(&self, dt: f64) -> (usize, bool) {
        if dt.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return (IDENTITY, true);
        }
        let bits = dt.to_bits();
        let s = (bits.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 60) as usize;
        (s, self.keys[s] == bits)
    }

    /// The slot holding the factors for a step dt, filled if needed.
    #[inline]
    pub(super) fn slot(&mut self, dt: f64) -> usize {
        let (s, hit) = self.find(dt);
        if !hit {
            self.fill(s, dt);
        }
        s
    }

    #[cold]
    pub(super) fn fill(&mut self, s: usize, dt: f64) {
        if !close(dt, self.base) {
            self.base = dt;
            for c in 0..self.nc {
                let e = (C::new(self.lr[c], self.li[c]) * dt).exp();
                (self.base_re[c], self.base_im[c]) = (e.re, e.im);
            }
        }
        let delta = dt - self.base;
        for c in 0..self.nc {
            let mut e = C::new(self.base_re[c], self.base_im[c]);
            if delta != 0.0 {
                e *= exp_small(C::new(self.lr[c], self.li[c]) * delta);
            }
            (self.re[s][c], self.im[s][c]) = (e.re, e.im);
        }
        self.keys[s] = dt.to_bits();
    }
}
