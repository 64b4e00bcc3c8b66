//! The convolution integral of one sample interval, `∫ e^{λ_c(t₂−τ)} h(τ) dτ` over
//! the smooth pieces of the road inside it, for every channel at once: adaptive
//! Gauss–Kronrod (the quadrature route) or the exact convolution of h's quintic
//! Hermite interpolant (the stepping route), with their caches of exponentials and
//! weights ([`Work`]).

use super::cmul;
use crate::hermite;
use num_complex::Complex64 as C;
use road::Passage;

/// Bisection depth limit of the adaptive quadrature.
pub(super) const MAX_DEPTH: u32 = 40;
/// Gauss–Kronrod pieces one response may evaluate in all. The depth limit alone does
/// not bound the work: where the excitation carries round-off noise above the
/// tolerance floor on a whole support, every branch would bisect down to
/// `MAX_DEPTH` (2⁴⁰ pieces). Past this budget (about 0.1–0.3 s of work) pieces are
/// accepted as they are and counted in [`Response::unconverged`](super::Response::unconverged).
pub(super) const MAX_PIECES: usize = 200_000;
/// Accept a Gauss–Kronrod piece when |K15 − G7| ≤ REL_TOL · ∫|h| over it.
pub(super) const REL_TOL: f64 = 1e-13;
/// … or when |K15 − G7| ≤ ABS_TOL · max|h_w| · (b − a).
pub(super) const ABS_TOL: f64 = 1e-14;

/// Stepping route: accept a piece when the estimated error of its integral (from the
/// midpoint, [`crate::hermite`]) is ≤ STEP_TOL · ∫|h| over it (+ the floor below);
/// the two halves when the estimate divided by 2⁶ (their error, ℓ⁷ scaling) is.
pub(super) const STEP_TOL: f64 = 1e-11;
/// … with a floor of STEP_FLOOR · max|h| · ℓ (where h crosses zero ∫|h| is small, not
/// the response: the error that matters is relative to the road's scale).
pub(super) const STEP_FLOOR: f64 = 1e-13;

/// Slots of the direct-mapped cache of stepping weights.
pub(super) const WSLOTS: usize = 64;

/// Stepping weights for one piece length, channel-padded.
pub(super) struct StepWeights<const P: usize> {
    pub(super) key: u64,
    pub(super) re: [[f64; P]; 6],
    pub(super) im: [[f64; P]; 6],
    pub(super) full_re: [f64; P],
    pub(super) full_im: [f64; P],
}

/// Cached exponentials of one half-length, channel-padded (zeros past the channels).
pub(super) struct ExpTable<const P: usize> {
    pub(super) half: f64,
    /// e^{λ_c·half·(1 − x_g)} at the 15 nodes: real parts at `[g][c]`.
    pub(super) re: [[f64; P]; 15],
    /// … and imaginary parts.
    pub(super) im: [[f64; P]; 15],
    /// The same at the 11 nodes of Gauss–Kronrod 5/11.
    pub(super) re11: [[f64; P]; 11],
    pub(super) im11: [[f64; P]; 11],
    /// e^{λ_c·2·half}.
    pub(super) full_re: [f64; P],
    pub(super) full_im: [f64; P],
}

/// Workspace for one response evaluation, over `P` padded channels.
pub(super) struct Work<'a, const P: usize> {
    pub(super) passage: &'a Passage,
    /// λ_c, real and imaginary parts, zero past the channels.
    pub(super) lr: [f64; P],
    pub(super) li: [f64; P],
    /// Number of channels.
    pub(super) nc: usize,
    /// Per excitation group, the tyre whose excitation it integrates.
    pub(super) rep: Vec<usize>,
    pub(super) nodes: [(f64, f64, f64); 15],
    pub(super) nodes11: [(f64, f64, f64); 11],
    pub(super) tables: Vec<ExpTable<P>>,
    pub(super) unconverged: usize,
    /// Gauss–Kronrod pieces still allowed ([`MAX_PIECES`] at the start).
    pub(super) budget: usize,
    /// Per excitation group, an estimate of max |h| over its quadrature pieces (m).
    pub(super) hscale: Vec<f64>,
    /// Road evaluations so far.
    pub(super) evals: usize,
    /// Stepping route, per group: the last piece end evaluated (time, value, whether
    /// it is the plain right-continuous value at that time, reusable for the output).
    pub(super) last: Vec<(f64, road::Excitation, bool)>,
    /// Stepping route, per group: max |h| seen so far, from [`height_scale`](super::height_scale) on (m),
    /// for the tolerance floor.
    pub(super) hmax: Vec<f64>,
    /// Stepping weights, direct-mapped by the exact bits of the piece length.
    pub(super) wcache: Vec<StepWeights<P>>,
}

/// Cached exponentials are reused for an interval length within 1e-9 relative of the
/// cached one (uniform sample grids jitter by a few ulp of t), with a Taylor correction
/// in λ·δ, |λ·δ| ≲ 1e-10, so the result stays exact to round-off.
pub(super) fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

/// e^{x} for |x| ≲ 1e-8 to round-off: 1 + x + x²/2.
#[inline]
pub(super) fn exp_small(x: C) -> C {
    1.0 + x * (1.0 + 0.5 * x)
}

impl<const P: usize> Work<'_, P> {
    pub(super) fn lambda(&self, c: usize) -> C {
        C::new(self.lr[c], self.li[c])
    }

    /// Index of a table for a length within [`close`] of `half`, and δ = half − its half.
    pub(super) fn table(&mut self, half: f64) -> (usize, f64) {
        if let Some(k) = self.tables.iter().position(|t| close(t.half, half)) {
            return (k, half - self.tables[k].half);
        }
        let mut t = ExpTable {
            half,
            re: [[0.0; P]; 15],
            im: [[0.0; P]; 15],
            re11: [[0.0; P]; 11],
            im11: [[0.0; P]; 11],
            full_re: [0.0; P],
            full_im: [0.0; P],
        };
        for c in 0..self.nc {
            let l = self.lambda(c);
            for (g, &(x, _, _)) in self.nodes.iter().enumerate() {
                let e = (l * (half * (1.0 - x))).exp();
                (t.re[g][c], t.im[g][c]) = (e.re, e.im);
            }
            for (g, &(x, _, _)) in self.nodes11.iter().enumerate() {
                let e = (l * (half * (1.0 - x))).exp();
                (t.re11[g][c], t.im11[g][c]) = (e.re, e.im);
            }
            let e = (l * (2.0 * half)).exp();
            (t.full_re[c], t.full_im[c]) = (e.re, e.im);
        }
        if self.tables.len() >= 16 {
            self.tables.remove(0);
        }
        self.tables.push(t);
        (self.tables.len() - 1, 0.0)
    }

    /// One Gauss–Kronrod rule with `Q` nodes on [mid − half, mid + half] for every
    /// channel: K (real, imaginary parts, with the first-order correction for the
    /// table's length offset δ), the error estimate max_c |K − G|₁ and Σ|w_K h|·half
    /// (≈ ∫|h|). The tolerance is relative to that ∫|h|, with a floor at round-off of h
    /// itself (h is computed with an absolute error ~ε·R near an obstacle's edge,
    /// where h → 0).
    #[inline(always)]
    pub(super) fn rule<const Q: usize>(
        &self,
        w: usize,
        mid: f64,
        half: f64,
        delta: f64,
        nodes: &[(f64, f64, f64); Q],
        er: &[[f64; P]; Q],
        ei: &[[f64; P]; Q],
    ) -> ([f64; P], [f64; P], f64, f64) {
        let mut hk = [0.0; Q];
        let mut hk1 = [0.0; Q];
        let mut hd = [0.0; Q];
        let mut abs = 0.0;
        for (q, &(x, wk, wg)) in nodes.iter().enumerate() {
            let h = self.passage.excitation(w, mid + half * x).h;
            hk[q] = wk * h * half;
            hk1[q] = hk[q] * (1.0 - x);
            hd[q] = (wk - wg) * h * half;
            abs += hk[q].abs();
        }
        // K (kr, ki), its first moment in (1 − x) for the length offset δ, and K − G
        // (dr, di), each for all channels at once.
        let (mut kr, mut ki) = ([0.0; P], [0.0; P]);
        let (mut k1r, mut k1i) = ([0.0; P], [0.0; P]);
        let (mut dr, mut di) = ([0.0; P], [0.0; P]);
        if delta == 0.0 {
            for q in 0..Q {
                for c in 0..P {
                    kr[c] += er[q][c] * hk[q];
                    ki[c] += ei[q][c] * hk[q];
                    dr[c] += er[q][c] * hd[q];
                    di[c] += ei[q][c] * hd[q];
                }
            }
        } else {
            for q in 0..Q {
                for c in 0..P {
                    kr[c] += er[q][c] * hk[q];
                    ki[c] += ei[q][c] * hk[q];
                    k1r[c] += er[q][c] * hk1[q];
                    k1i[c] += ei[q][c] * hk1[q];
                    dr[c] += er[q][c] * hd[q];
                    di[c] += ei[q][c] * hd[q];
                }
            }
            // First-order correction of the kernel for the table's length offset δ:
            // e^{λ(half+δ)(1−x)} = e^{λ half (1−x)}(1 + λδ(1−x) + O((λδ)²)).
            for c in 0..P {
                let (ar, ai) = (self.lr[c] * delta, self.li[c] * delta);
                kr[c] += ar * k1r[c] - ai * k1i[c];
                ki[c] += ar * k1i[c] + ai * k1r[c];
            }
        }
        // |re| + |im| (≤ √2 × the modulus): as good a test and no hypot.
        let err = (0..P).fold(0.0f64, |m, c| m.max(dr[c].abs() + di[c].abs()));
        (kr, ki, err, abs)
    }

    /// ∫_a^b e^{λ_c(b−τ)} h_g(τ) dτ for every channel, added into (`or`, `oi`) (after
    /// they are multiplied by e^{λ_c(b−a)}: they hold the integral from an earlier start).
    pub(super) fn integrate(
        &mut self,
        g: usize,
        a: f64,
        b: f64,
        depth: u32,
        or: &mut [f64; P],
        oi: &mut [f64; P],
    ) {
        let w = self.rep[g];
        let half = 0.5 * (b - a);
        let mid = 0.5 * (a + b);
        let (ti, delta) = self.table(half);
        let t = &self.tables[ti];
        // Gauss–Kronrod 5/11 first; 7/15 on the same piece where 5/11 does not converge.
        let scale = ABS_TOL * self.hscale[g] * (b - a);
        let (mut kr, mut ki, mut err, abs) =
            self.rule(w, mid, half, delta, &self.nodes11, &t.re11, &t.im11);
        let mut evals = 11;
        let mut tol = REL_TOL * abs + scale;
        if err > tol {
            let abs;
            (kr, ki, err, abs) = self.rule(w, mid, half, delta, &self.nodes, &t.re, &t.im);
            evals += 15;
            tol = REL_TOL * abs + scale;
        }
        self.evals += evals;
        self.budget = self.budget.saturating_sub(1);
        if err <= tol
            || depth >= MAX_DEPTH
            || self.budget == 0
            || half.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater)
        {
            if err > tol {
                self.unconverged += 1;
            }
            let t = &self.tables[ti];
            let (mut fr, mut fi) = (t.full_re, t.full_im);
            if delta != 0.0 {
                for c in 0..self.nc {
                    let f = C::new(fr[c], fi[c]) * exp_small(self.lambda(c) * (2.0 * delta));
                    (fr[c], fi[c]) = (f.re, f.im);
                }
            }
            cmul(or, oi, &fr, &fi);
            for c in 0..P {
                or[c] += kr[c];
                oi[c] += ki[c];
            }
            return;
        }
        self.integrate(g, a, mid, depth + 1, or, oi);
        self.integrate(g, mid, b, depth + 1, or, oi);
    }

    /// The stepping route on [lo, hi] ⊂ a smooth piece of group g (`at_start`: lo is the
    /// piece's start, `at_end`: hi its end, where the one-sided values are taken); the
    /// result ∫_lo^hi e^{λ(hi−τ)} h dτ goes into (or, oi), which start at zero.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn step_piece(
        &mut self,
        g: usize,
        lo: f64,
        hi: f64,
        at_start: bool,
        at_end: bool,
        or: &mut [f64; P],
        oi: &mut [f64; P],
    ) {
        let w = self.rep[g];
        let ea = match self.last[g] {
            (t, e, plain) if t == lo && (plain || !at_start) => e,
            _ => {
                self.evals += 1;
                if at_start {
                    self.passage.excitation_after(w, lo)
                } else {
                    self.passage.excitation(w, lo)
                }
            }
        };
        self.evals += 1;
        let eb = if at_end {
            self.passage.excitation_before(w, hi)
        } else {
            self.passage.excitation(w, hi)
        };
        self.last[g] = (hi, eb, !at_end);
        self.step(g, lo, ea, hi, eb, 0, or, oi);
    }

    /// The stepping weights for a piece of length `len` (s), from the cache.
    pub(super) fn step_weights(&mut self, len: f64) -> usize {
        let bits = len.to_bits();
        let s = (bits.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 58) as usize % WSLOTS;
        if self.wcache[s].key != bits {
            let e = &mut self.wcache[s];
            e.key = bits;
            for c in 0..self.nc {
                let l = C::new(self.lr[c], self.li[c]);
                let w = hermite::weights(l, len);
                for i in 0..6 {
                    (e.re[i][c], e.im[i][c]) = (w[i].re, w[i].im);
                }
                let f = (l * len).exp();
                (e.full_re[c], e.full_im[c]) = (f.re, f.im);
            }
        }
        s
    }

    /// (or, oi) ← e^{λℓ}(or, oi) + ∫ e^{λ(b−s)} p(s) ds, p the quintic Hermite
    /// interpolant of the end data d over a piece of length ℓ.
    #[inline]
    pub(super) fn step_apply(
        &mut self,
        len: f64,
        d: &[f64; 6],
        or: &mut [f64; P],
        oi: &mut [f64; P],
    ) {
        let k = self.step_weights(len);
        let e = &self.wcache[k];
        cmul(or, oi, &e.full_re, &e.full_im);
        for i in 0..6 {
            for c in 0..P {
                or[c] += e.re[i][c] * d[i];
                oi[c] += e.im[i][c] * d[i];
            }
        }
    }

    /// The stepping route on [a, b] (inside one smooth piece of group g), with the
    /// one-sided end values `ea` (τ → a⁺) and `eb` (τ → b⁻); see [`Route::Stepping`](super::Route::Stepping).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn step(
        &mut self,
        g: usize,
        a: f64,
        ea: road::Excitation,
        b: f64,
        eb: road::Excitation,
        depth: u32,
        or: &mut [f64; P],
        oi: &mut [f64; P],
    ) {
        let len = b - a;
        let mid = 0.5 * (a + b);
        let em = self.passage.excitation(self.rep[g], mid);
        self.evals += 1;
        let d = [ea.h, ea.hd, ea.hdd, eb.h, eb.hd, eb.hdd];
        let est = hermite::MIDPOINT_TO_INTEGRAL * len * (em.h - hermite::midpoint(&d, len)).abs();
        let hm = ea.h.abs().max(eb.h.abs()).max(em.h.abs());
        self.hmax[g] = self.hmax[g].max(hm);
        let abs = len * (ea.h.abs() + 4.0 * em.h.abs() + eb.h.abs()) / 6.0;
        let tol = STEP_TOL * abs + STEP_FLOOR * self.hmax[g] * len;
        // The budget bounds the bisections only: a long record has one piece per sample
        // interval and group, however many.
        if depth > 0 {
            self.budget = self.budget.saturating_sub(1);
        }
        if est <= tol {
            self.step_apply(len, &d, or, oi);
            return;
        }
        // The halves: their error is ≈ est/2⁶ (ℓ⁷ per piece, two pieces).
        let fine = est / 64.0;
        let half = mid - a;
        if fine <= tol
            || depth >= MAX_DEPTH
            || self.budget == 0
            || half.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater)
        {
            if fine > tol {
                self.unconverged += 1;
            }
            let dm = [em.h, em.hd, em.hdd];
            self.step_apply(half, &[d[0], d[1], d[2], dm[0], dm[1], dm[2]], or, oi);
            self.step_apply(b - mid, &[dm[0], dm[1], dm[2], d[3], d[4], d[5]], or, oi);
            return;
        }
        self.step(g, a, ea, mid, em, depth + 1, or, oi);
        self.step(g, mid, em, b, eb, depth + 1, or, oi);
    }
}
