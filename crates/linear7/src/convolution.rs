//! The time functions of eq. (19), with the convolutions evaluated exactly.
//!
//! # From (19) to modal channels
//! Eq. (19) sums, over modes k and inputs i, convolutions of `f_i/m_ii` with
//! `e^{−β_k(t−τ)} cos Ω_k(t−τ)` and `e^{−β_k(t−τ)} sin Ω_k(t−τ)`. Both are the real and
//! imaginary parts of one complex convolution with `e^{λ_k(t−τ)}`, `λ_k = −β_k + iΩ_k`,
//! since `(K s + L)/((s+β)² + Ω²) = R/(s−λ) + R̄/(s−λ̄)` with `R = (Kλ + L)/(2iΩ)`:
//! `K cos + (L − βK)/Ω sin = 2 Re(R e^{λt})`. For an overdamped pair the two real roots
//! give `e^{a t}`, `e^{b t}`, i.e. the hyperbolic kernels `e^{−βt} cosh γt`, `e^{−βt} sinh γt`.
//!
//! With `f = Σ_w (g^k_w h_w + g^b_w ḣ_w)` (eq. 20) and the residue matrices `R_c` of
//! `P(s)⁻¹ = (Ms² + Bs + K)⁻¹`, `P⁻¹(g^k + g^b s) = Σ_c R_c (g^k + g^b λ_c)/(s − λ_c)`
//! (the constant `Σ_c R_c g^b` vanishes because P⁻¹ ~ M⁻¹/s²): the ḣ term is integrated by
//! parts analytically and only h is ever integrated. A simple root has a rank-one residue
//! `R_c = φ_c ψ_cᵀ`, so each channel c carries one complex state
//! `η_c(t) = Σ_w β_cw ∫₀ᵗ e^{λ_c(t−τ)} h_w(τ) dτ`, `β_cw = ψ_c·(g^k_w + g^b_w λ_c)`, and
//!
//! * `q(t)  = Σ_c w_c Re(φ_c η_c)`,
//! * `q̇(t)  = Σ_c w_c Re(φ_c (λ_c η_c + u_c))`, `u_c = Σ_w β_cw h_w(t)`,
//! * `q̈(t)  = Σ_c w_c Re(φ_c (λ_c² η_c + λ_c u_c + v_c))`, `v_c = Σ_w β_cw ḣ_w(t)`,
//!
//! with `w_c = 2` for the upper root of a complex pair and `1` for each real root.
//!
//! # Exact evaluation
//! Between samples `η_c(t₂) = e^{λ_c(t₂−t₁)} η_c(t₁) + Σ_w β_cw ∫_{t₁}^{t₂} e^{λ_c(t₂−τ)} h_w dτ`.
//! The integral is zero outside the tyre's support (road flat): there the state is
//! propagated in closed form (free decay), whatever the length of the gap. Inside the
//! support the interval is cut at the road's breakpoints (where h, ḣ or ḧ jump) and each
//! smooth piece is integrated by adaptive Gauss–Kronrod 7/15, bisected until
//! |K15 − G7| ≤ 1e-13 of the piece's ∫|h| (the K15 value is far more accurate than that
//! estimate of the G7 error).

use crate::Linear7Error;
use crate::assemble::N;
use crate::quadrature;
use num_complex::Complex64 as C;
use road::Passage;

/// Modal channels of the response: everything (19) needs, ready for the time loop.
#[derive(Debug, Clone, PartialEq)]
pub struct Kernel {
    /// λ_c (1/s): the upper root of each complex pair, both roots of each real pair.
    pub lambda: Vec<C>,
    /// w_c: 2 for a complex pair, 1 for a real root.
    pub weight: Vec<f64>,
    /// φ_c: left factor of the rank-one residue (m or rad per N·s, …), `phi[c][j]`.
    pub phi: Vec<[C; N]>,
    /// β_cw: input weight of tyre w on channel c, `beta[w][c]`.
    pub beta: Vec<Vec<C>>,
    /// Largest ‖R_c − φ_c ψ_cᵀ‖ / ‖R_c‖ (max-norms): how rank-one the residues are.
    pub rank1_residual: f64,
    /// Output map, rows of 8 (7 coordinates + padding, so the inner loop vectorises):
    /// row 2c = w Re φ_c, row 2c+1 = −w Im φ_c, so that q = Σ_c row₂c·Re η + row₂c₊₁·Im η.
    out: Vec<[f64; 8]>,
}

impl Kernel {
    /// Builds the channels from residue matrices of P⁻¹: `res[c]` is R_c (row-major,
    /// `res[c][j*7+i]`) at root `lambda[c]` with weight `weight[c]`; `gk`, `gb` per tyre.
    #[must_use]
    pub fn new(
        lambda: Vec<C>,
        weight: Vec<f64>,
        res: &[Vec<C>],
        gk: &[[f64; N]],
        gb: &[[f64; N]],
    ) -> Kernel {
        let mut phi = Vec::with_capacity(lambda.len());
        let mut psi = Vec::with_capacity(lambda.len());
        let mut rank1 = 0.0f64;
        for r in res {
            let (mut jb, mut ib, mut best) = (0, 0, -1.0);
            for j in 0..N {
                for i in 0..N {
                    let v = r[j * N + i].norm();
                    if v > best {
                        (jb, ib, best) = (j, i, v);
                    }
                }
            }
            let f: [C; N] = std::array::from_fn(|j| r[j * N + ib]);
            let p: [C; N] = std::array::from_fn(|i| r[jb * N + i] / r[jb * N + ib]);
            for j in 0..N {
                for i in 0..N {
                    rank1 = rank1
                        .max((r[j * N + i] - f[j] * p[i]).norm() / best.max(f64::MIN_POSITIVE));
                }
            }
            phi.push(f);
            psi.push(p);
        }
        let beta = gk
            .iter()
            .zip(gb)
            .map(|(k, b)| {
                lambda
                    .iter()
                    .zip(&psi)
                    .map(|(&l, p)| (0..N).map(|i| p[i] * (k[i] + b[i] * l)).sum())
                    .collect()
            })
            .collect();
        let mut out = Vec::with_capacity(2 * phi.len());
        for (f, &w) in phi.iter().zip(&weight) {
            let mut re = [0.0; 8];
            let mut im = [0.0; 8];
            for j in 0..N {
                re[j] = w * f[j].re;
                im[j] = -w * f[j].im;
            }
            out.push(re);
            out.push(im);
        }
        Kernel {
            lambda,
            weight,
            phi,
            beta,
            rank1_residual: rank1,
            out,
        }
    }

    /// q (or q̇, q̈ for the corresponding state) from channel states.
    #[inline]
    fn output(&self, eta: &[C], q: &mut [f64; N]) {
        let mut acc = [0.0; 8];
        for (e, rows) in eta.iter().zip(self.out.chunks_exact(2)) {
            let (re, im) = (&rows[0], &rows[1]);
            for j in 0..8 {
                acc[j] += re[j] * e.re + im[j] * e.im;
            }
        }
        q.copy_from_slice(&acc[..N]);
    }
}

/// The time response at the sample times.
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    /// Sample times (s).
    pub t: Vec<f64>,
    /// q = [φ, θ, z, z1, z2, z3, φ3] (rad, m) at each time.
    pub q: Vec<[f64; N]>,
    /// q̇ (rad/s, m/s); empty if not requested.
    pub qd: Vec<[f64; N]>,
    /// q̈ (rad/s², m/s²); empty if not requested.
    pub qdd: Vec<[f64; N]>,
    /// Per tyre, (sample index, h (m), ḣ (m/s)) at the samples where the tyre is on a
    /// non-flat road (elsewhere h = ḣ = 0); sorted by sample index. See [`Response::road`].
    pub excitation: Vec<Vec<(usize, f64, f64)>>,
    /// Number of quadrature pieces that hit the bisection depth limit (0 = all converged).
    pub unconverged: usize,
}

impl Response {
    /// Road height h (m) and rate ḣ (m/s) under tyre `w` at sample `n` (0 if out of range).
    #[must_use]
    pub fn road(&self, w: usize, n: usize) -> (f64, f64) {
        let Some(v) = self.excitation.get(w) else {
            return (0.0, 0.0);
        };
        match v.binary_search_by(|e| e.0.cmp(&n)) {
            Ok(k) => (v[k].1, v[k].2),
            Err(_) => (0.0, 0.0),
        }
    }
}

/// Bisection depth limit of the adaptive quadrature.
const MAX_DEPTH: u32 = 40;
/// Gauss–Kronrod pieces one response may evaluate in all. The depth limit alone does
/// not bound the work: where the excitation carries round-off noise above the
/// tolerance floor on a whole support, every branch would bisect down to
/// `MAX_DEPTH` (2⁴⁰ pieces). Past this budget (about 0.1–0.3 s of work) pieces are
/// accepted as they are and counted in [`Response::unconverged`].
const MAX_PIECES: usize = 200_000;
/// Accept a Gauss–Kronrod piece when |K15 − G7| ≤ REL_TOL · ∫|h| over it.
const REL_TOL: f64 = 1e-13;
/// … or when |K15 − G7| ≤ ABS_TOL · max|h_w| · (b − a).
const ABS_TOL: f64 = 1e-14;

struct ExpTable {
    half: f64,
    /// e^{λ_c·half·(1 − x_g)} at `[c*15 + g]`.
    node: Vec<C>,
    /// e^{λ_c·2·half}.
    full: Vec<C>,
}

/// Workspace for one response evaluation.
struct Work<'a> {
    kernel: &'a Kernel,
    passage: &'a Passage,
    nodes: [(f64, f64, f64); 15],
    tables: Vec<ExpTable>,
    unconverged: usize,
    /// Gauss–Kronrod pieces still allowed ([`MAX_PIECES`] at the start).
    budget: usize,
    /// Per tyre, an estimate of max |h| over its support (m).
    hscale: Vec<f64>,
}

/// Cached exponentials are reused for an interval length within 1e-9 relative of the
/// cached one (uniform sample grids jitter by a few ulp of t), with a Taylor correction
/// in λ·δ, |λ·δ| ≲ 1e-10, so the result stays exact to round-off.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

/// e^{x} for |x| ≲ 1e-8 to round-off: 1 + x + x²/2.
#[inline]
fn exp_small(x: C) -> C {
    1.0 + x * (1.0 + 0.5 * x)
}

impl Work<'_> {
    /// Index of a table for a length within [`close`] of `half`, and δ = half − its half.
    fn table(&mut self, half: f64) -> (usize, f64) {
        if let Some(k) = self.tables.iter().position(|t| close(t.half, half)) {
            return (k, half - self.tables[k].half);
        }
        let nc = self.kernel.lambda.len();
        let mut node = Vec::with_capacity(nc * 15);
        let mut full = Vec::with_capacity(nc);
        for &l in &self.kernel.lambda {
            for &(x, _, _) in &self.nodes {
                node.push((l * (half * (1.0 - x))).exp());
            }
            full.push((l * (2.0 * half)).exp());
        }
        if self.tables.len() >= 16 {
            self.tables.remove(0);
        }
        self.tables.push(ExpTable { half, node, full });
        (self.tables.len() - 1, 0.0)
    }

    /// ∫_a^b e^{λ_c(b−τ)} h_w(τ) dτ for every channel, added into `out` (after `out` is
    /// multiplied by e^{λ_c(b−a)}: `out` holds the integral from an earlier start).
    fn integrate(&mut self, w: usize, a: f64, b: f64, depth: u32, out: &mut [C]) {
        let nc = self.kernel.lambda.len();
        let half = 0.5 * (b - a);
        let mid = 0.5 * (a + b);
        let mut hk = [0.0; 15];
        let mut hk1 = [0.0; 15];
        let mut hg = [0.0; 15];
        let mut abs = 0.0;
        for (g, &(x, wk, wg)) in self.nodes.iter().enumerate() {
            let h = self.passage.excitation(w, mid + half * x).h;
            hk[g] = wk * h * half;
            hk1[g] = hk[g] * (1.0 - x);
            hg[g] = wg * h * half;
            abs += (wk * h * half).abs();
        }
        let (ti, delta) = self.table(half);
        let mut err = 0.0f64;
        let mut kv = [C::new(0.0, 0.0); 32];
        let many = nc > kv.len();
        let mut kvec = if many {
            vec![C::new(0.0, 0.0); nc]
        } else {
            Vec::new()
        };
        {
            let t = &self.tables[ti];
            for c in 0..nc {
                let e = &t.node[c * 15..c * 15 + 15];
                let (mut k, mut k1, mut g) = (C::new(0.0, 0.0), C::new(0.0, 0.0), C::new(0.0, 0.0));
                for q in 0..15 {
                    k += e[q] * hk[q];
                    k1 += e[q] * hk1[q];
                    g += e[q] * hg[q];
                }
                // |re| + |im| (≤ √2 × the modulus): as good a test and no hypot.
                err = err.max((k - g).l1_norm());
                // First-order correction of the kernel for the table's length offset δ:
                // e^{λ(half+δ)(1−x)} = e^{λ half (1−x)}(1 + λδ(1−x) + O((λδ)²)).
                let k = if delta != 0.0 {
                    k + self.kernel.lambda[c] * delta * k1
                } else {
                    k
                };
                if many {
                    kvec[c] = k;
                } else {
                    kv[c] = k;
                }
            }
        }
        // Relative to the piece's ∫|h|, with a floor at round-off of h itself (h is
        // computed with an absolute error ~ε·R near an obstacle's edge, where h → 0).
        let tol = REL_TOL * abs + ABS_TOL * self.hscale[w] * (b - a);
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
            for c in 0..nc {
                let k = if many { kvec[c] } else { kv[c] };
                let full = if delta != 0.0 {
                    t.full[c] * exp_small(self.kernel.lambda[c] * (2.0 * delta))
                } else {
                    t.full[c]
                };
                out[c] = out[c] * full + k;
            }
            return;
        }
        self.integrate(w, a, mid, depth + 1, out);
        self.integrate(w, mid, b, depth + 1, out);
    }
}

/// Splits each tyre's support (clipped to t ≥ 0) at its breakpoints into smooth pieces.
fn pieces(passage: &Passage, w: usize) -> Vec<(f64, f64)> {
    let bps = passage.breakpoints(w);
    let mut out = Vec::new();
    for &(t0, t1) in passage.support_times(w) {
        let lo = t0.max(0.0);
        if t1.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
            continue;
        }
        let mut a = lo;
        let start = bps.partition_point(|&b| b <= lo);
        for &b in &bps[start..] {
            if b >= t1 {
                break;
            }
            out.push((a, b));
            a = b;
        }
        out.push((a, t1));
    }
    out
}

/// max |h| over 17 points of each piece (pieces unbounded above: their first 10 s).
fn height_scale(passage: &Passage, w: usize, pieces: &[(f64, f64)]) -> f64 {
    let mut m = 0.0f64;
    for &(a, b) in pieces {
        let b = if b.is_finite() { b } else { a + 10.0 };
        for k in 0..=16 {
            let t = a + (b - a) * k as f64 / 16.0;
            m = m.max(passage.excitation(w, t).h.abs());
        }
    }
    m
}

/// Response of the kernel to the passage at the sorted times (s, ≥ 0), from rest at t = 0.
pub fn response(
    kernel: &Kernel,
    passage: &Passage,
    times: &[f64],
    derivatives: bool,
) -> Result<Response, Linear7Error> {
    let nw = kernel.beta.len();
    if passage.tyres().len() != nw {
        return Err(Linear7Error::TyreCount {
            expected: nw,
            got: passage.tyres().len(),
        });
    }
    let mut last = 0.0;
    for (index, &time) in times.iter().enumerate() {
        let reason = if !time.is_finite() {
            "not finite"
        } else if time < 0.0 {
            "negative (the model starts from rest at t = 0)"
        } else if time < last {
            "times must be non-decreasing"
        } else {
            ""
        };
        if !reason.is_empty() {
            return Err(Linear7Error::BadTime {
                index,
                time,
                reason,
            });
        }
        last = time;
    }
    for w in 0..nw {
        let h = passage.excitation(w, 0.0).h;
        if h != 0.0 {
            return Err(Linear7Error::NotAtRest { tyre: w, h });
        }
    }
    let nc = kernel.lambda.len();
    let pcs: Vec<Vec<(f64, f64)>> = (0..nw).map(|w| pieces(passage, w)).collect();
    let mut work = Work {
        kernel,
        passage,
        nodes: quadrature::nodes(),
        tables: Vec::new(),
        unconverged: 0,
        budget: MAX_PIECES,
        hscale: (0..nw).map(|w| height_scale(passage, w, &pcs[w])).collect(),
    };
    let ns = times.len();
    let mut resp = Response {
        t: times.to_vec(),
        q: Vec::with_capacity(ns),
        qd: Vec::with_capacity(if derivatives { ns } else { 0 }),
        qdd: Vec::with_capacity(if derivatives { ns } else { 0 }),
        excitation: vec![Vec::new(); nw],
        unconverged: 0,
    };
    let mut eta = vec![C::new(0.0, 0.0); nc];
    let mut acc = vec![C::new(0.0, 0.0); nc];
    let mut u = vec![C::new(0.0, 0.0); nc];
    let mut v = vec![C::new(0.0, 0.0); nc];
    let mut tmp = vec![C::new(0.0, 0.0); nc];
    let mut decay_dt = f64::NAN;
    let mut decay = vec![C::new(1.0, 0.0); nc];
    let mut jitter = f64::NAN;
    let mut jittered = vec![C::new(1.0, 0.0); nc];
    let mut cursor = vec![0usize; nw];
    let mut t_prev = 0.0;
    for (n, &t) in times.iter().enumerate() {
        let dt = t - t_prev;
        if dt > 0.0 {
            if !close(dt, decay_dt) {
                decay_dt = dt;
                jitter = f64::NAN;
                for c in 0..nc {
                    decay[c] = (kernel.lambda[c] * dt).exp();
                }
            }
            let delta = dt - decay_dt;
            if delta != 0.0 {
                // Grid jitter takes few distinct values: cache the corrected factors.
                if delta != jitter {
                    jitter = delta;
                    for c in 0..nc {
                        jittered[c] = decay[c] * exp_small(kernel.lambda[c] * delta);
                    }
                }
                for c in 0..nc {
                    eta[c] *= jittered[c];
                }
            } else {
                for c in 0..nc {
                    eta[c] *= decay[c];
                }
            }
            for w in 0..nw {
                let p = &pcs[w];
                let mut k = cursor[w];
                while k < p.len() && p[k].0 < t {
                    let lo = p[k].0.max(t_prev);
                    let hi = p[k].1.min(t);
                    if hi > lo {
                        acc.iter_mut().for_each(|a| *a = C::new(0.0, 0.0));
                        work.integrate(w, lo, hi, 0, &mut acc);
                        for c in 0..nc {
                            let f = if hi < t {
                                (kernel.lambda[c] * (t - hi)).exp()
                            } else {
                                C::new(1.0, 0.0)
                            };
                            eta[c] += kernel.beta[w][c] * acc[c] * f;
                        }
                    }
                    if p[k].1 <= t {
                        k += 1;
                    } else {
                        break;
                    }
                }
                cursor[w] = k;
            }
        }
        let mut q = [0.0; N];
        kernel.output(&eta, &mut q);
        resp.q.push(q);
        if derivatives {
            u.iter_mut().for_each(|x| *x = C::new(0.0, 0.0));
            v.iter_mut().for_each(|x| *x = C::new(0.0, 0.0));
        }
        for w in 0..nw {
            let k = cursor[w];
            if k < pcs[w].len() && pcs[w][k].0 <= t && t <= pcs[w][k].1 {
                let e = passage.excitation(w, t);
                resp.excitation[w].push((n, e.h, e.hd));
                if derivatives {
                    for c in 0..nc {
                        u[c] += kernel.beta[w][c] * e.h;
                        v[c] += kernel.beta[w][c] * e.hd;
                    }
                }
            }
        }
        if derivatives {
            for c in 0..nc {
                tmp[c] = kernel.lambda[c] * eta[c] + u[c];
            }
            kernel.output(&tmp, &mut q);
            resp.qd.push(q);
            for c in 0..nc {
                tmp[c] = kernel.lambda[c] * tmp[c] + v[c];
            }
            kernel.output(&tmp, &mut q);
            resp.qdd.push(q);
        }
        t_prev = t;
    }
    resp.unconverged = work.unconverged;
    Ok(resp)
}
