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
//! smooth piece is integrated by adaptive Gauss–Kronrod: 5/11 first, 7/15 on the same
//! piece where |K11 − G5| is above the tolerance, bisected until |K − G| ≤ 1e-13 of the
//! piece's ∫|h| (the Kronrod value is far more accurate than that estimate of the Gauss
//! error). On a 1 kHz grid over smooth obstacles nearly every piece converges with 5/11
//! (11 road evaluations instead of 15).
//!
//! # Long roads: the stepping route
//! The state is propagated exactly from one sample to the next either way; what
//! differs is how `∫_{t₁}^{t₂} e^{λ_c(t₂−τ)} h(τ) dτ` over a piece is evaluated. On a
//! random road or a long table ([`Route::Auto`] when a support holds at least
//! [`STEPPING_MIN_SAMPLES`] samples) the quadrature's 11–15 road evaluations per
//! interval are replaced by the quintic Hermite interpolant of h from (h, ḣ, ḧ) at the
//! interval ends (shared with the neighbours and with the output) and an exact
//! convolution of that quintic with every kernel ([`crate::hermite`]): one new end
//! evaluation and one midpoint evaluation (the error check) per interval and group.
//! Error of a piece ≤ ‖h⁽⁶⁾‖ℓ⁷/100 800 (zero where h is a polynomial of degree ≤ 5 in t,
//! e.g. a PCHIP table at constant speed); it is estimated from the midpoint,
//! `(64/140) ℓ |h(m) − p(m)|`, and the piece is accepted when that is ≤ 1e-11 of its
//! ∫|h| (+ 1e-13 · max|h| · ℓ), its two halves (error ≈ estimate/2⁶) when that is,
//! else bisected. Measured: 3e-12 of each coordinate's peak against RK4 on an ISO 8608
//! class C road at 60 km/h, 1 kHz (`tests/random_road.rs`).
//!
//! # Cost
//! Tyres that see the same excitation ([`Passage::same_excitation`]: same offset, same
//! covering profiles, e.g. both tyres of a rear twin under obstacles that span it) form
//! one group: one quadrature per group, with the β_cw of its tyres summed. Samples whose
//! interval meets no piece and that lie on no support form runs of pure free decay,
//! handled by a tight loop over blocks of samples (decay factors e^{λ_c Δt} from a small
//! cache keyed by the exact step, then one fused output map; nothing is called inside a
//! block, so the states stay in registers); only the other samples look at the tyres. States,
//! λ_c and output maps are stored split into real and imaginary parts, channel by
//! channel, so that both loops vectorise.

use crate::Linear7Error;
use crate::assemble::N;
use crate::quadrature;
use num_complex::Complex64 as C;
use road::{Passage, Times};
use std::ops::ControlFlow;

mod decay;
mod interval;

use decay::Decay;
use interval::{MAX_PIECES, StepWeights, WSLOTS, Work};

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
    /// Output maps, channel-padded for the time loop (see [`Maps`]).
    maps: Box<Maps>,
}

/// Channels the time loop handles (2N = 14 roots at most, rounded up to a multiple
/// of 8): states, λ and input weights are stored channel-padded with zeros.
const LANES: usize = 16;

/// Output maps of the time loop, rows per channel c (zero for padding channels), with
/// a_k = w_c φ_c λ_c^k: `q[0][c][j]` = Re a_0j and `q[1][c][j]` = −Im a_0j (7 coordinates
/// and a zero, so the inner loop vectorises), so that q = Σ_c `q[0][c]`·Re η_c plus
/// `q[1][c]`·Im η_c; `all[0][c][7k + j]` = Re a_kj, `all[1][c][7k + j]` = −Im a_kj for
/// k = 0, 1, 2 (21 values and a zero): q and the η-parts of q̇ and q̈ in one pass.
#[derive(Debug, Clone, PartialEq)]
struct Maps {
    q: [[[f64; 8]; LANES]; 2],
    all: [[[f64; 22]; LANES]; 2],
}

impl Kernel {
    /// Builds the channels from residue matrices of P⁻¹: `res[c]` is R_c (row-major,
    /// `res[c][j*7+i]`) at root `lambda[c]` with weight `weight[c]`; `gk`, `gb` per tyre.
    ///
    /// # Errors
    /// [`Linear7Error::BadLayout`] for more than 16 channels (a 7-DOF model has 14
    /// roots), for `weight` or `res` not one per root, or `gk` and `gb` not one per
    /// tyre each.
    pub fn new(
        lambda: Vec<C>,
        weight: Vec<f64>,
        res: &[Vec<C>],
        gk: &[[f64; N]],
        gb: &[[f64; N]],
    ) -> Result<Kernel, Linear7Error> {
        let bad = |field: &str, reason: String| {
            Err(Linear7Error::BadLayout {
                field: field.into(),
                reason,
            })
        };
        let n = lambda.len();
        if n > LANES {
            return bad("lambda", format!("{n} channels, at most {LANES}"));
        }
        if weight.len() != n {
            return bad("weight", format!("{} weights for {n} roots", weight.len()));
        }
        if res.len() != n || res.iter().any(|r| r.len() != N * N) {
            return bad(
                "res",
                format!("one {N}×{N} residue per root ({n}) expected"),
            );
        }
        if gk.len() != gb.len() {
            return bad("gb", format!("{} rows for {} of gk", gb.len(), gk.len()));
        }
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
        let mut maps = Box::new(Maps {
            q: [[[0.0; 8]; LANES]; 2],
            all: [[[0.0; 22]; LANES]; 2],
        });
        for (c, ((f, &w), &l)) in phi.iter().zip(&weight).zip(&lambda).enumerate() {
            for j in 0..N {
                let mut a = w * f[j];
                (maps.q[0][c][j], maps.q[1][c][j]) = (a.re, -a.im);
                for k in 0..3 {
                    (maps.all[0][c][N * k + j], maps.all[1][c][N * k + j]) = (a.re, -a.im);
                    a *= l;
                }
            }
        }
        Ok(Kernel {
            lambda,
            weight,
            phi,
            beta,
            rank1_residual: rank1,
            maps,
        })
    }
}

/// Σ_c `re[c]·x[c] + im[c]·y[c]` over the first P channels (one output map).
#[inline(always)]
fn map<const P: usize>(
    re: &[[f64; 8]; LANES],
    im: &[[f64; 8]; LANES],
    x: &[f64; P],
    y: &[f64; P],
) -> [f64; N] {
    let mut acc = [0.0; 8];
    for c in 0..P {
        for j in 0..8 {
            acc[j] += re[c][j] * x[c] + im[c][j] * y[c];
        }
    }
    std::array::from_fn(|j| acc[j])
}

/// q and the η-parts of q̇, q̈ at once (the `all` rows of [`Maps`]).
#[inline(always)]
fn map_all<const P: usize>(
    re: &[[f64; 22]; LANES],
    im: &[[f64; 22]; LANES],
    x: &[f64; P],
    y: &[f64; P],
) -> [f64; 22] {
    let mut acc = [0.0; 22];
    for c in 0..P {
        for j in 0..22 {
            acc[j] += re[c][j] * x[c] + im[c][j] * y[c];
        }
    }
    acc
}

/// (x, y) ← (a, b)·(x, y) lane by lane (complex product, split real/imaginary parts).
#[inline(always)]
fn cmul<const P: usize>(x: &mut [f64; P], y: &mut [f64; P], a: &[f64; P], b: &[f64; P]) {
    for c in 0..P {
        let (u, v) = (x[c], y[c]);
        x[c] = a[c] * u - b[c] * v;
        y[c] = a[c] * v + b[c] * u;
    }
}

/// The time response at the sample times. `Response::default()` is an empty
/// response, to be filled (and refilled, reusing its buffers) by [`response_into`].
#[derive(Debug, Clone, Default, PartialEq)]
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
    /// Road evaluations ([`Passage::excitation`] and its one-sided forms) the response
    /// made, for cost accounting (one per excitation group, not per tyre).
    pub road_evaluations: usize,
}

/// How the convolution integrals over the road's support are evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Route {
    /// [`Route::Stepping`] on supports that hold at least [`STEPPING_MIN_SAMPLES`]
    /// sample times (a long road compared with the output step), [`Route::Quadrature`]
    /// on the others (short obstacles: the paper's track).
    #[default]
    Auto,
    /// Adaptive Gauss–Kronrod 5/11, 7/15 on every piece (≈ 11–15 road evaluations per
    /// sample interval and excitation group); error ≲ 1e-13 of the piece's ∫|h|.
    Quadrature,
    /// Quintic Hermite interpolation of h from (h, ḣ, ḧ) at the piece ends, integrated
    /// against the kernels exactly ([`crate::hermite`]), one midpoint evaluation as an
    /// error check: 2 road evaluations per sample interval and excitation group.
    Stepping,
}

/// [`Route::Auto`] steps a support when at least this many sample times lie on it.
pub const STEPPING_MIN_SAMPLES: usize = 64;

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

/// Splits each tyre's support (clipped to t ≥ 0) at its breakpoints into smooth pieces,
/// each flagged true when the stepping route takes it (see [`Route`]).
fn pieces(passage: &Passage, w: usize, times: Times<'_>, route: Route) -> Vec<(f64, f64, bool)> {
    let bps = passage.breakpoints(w);
    let mut out = Vec::new();
    for &(t0, t1) in passage.support_times(w) {
        let lo = t0.max(0.0);
        if t1.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
            continue;
        }
        let stepping = match route {
            Route::Quadrature => false,
            Route::Stepping => true,
            Route::Auto => {
                let n = times.partition_point(|t| t <= t1) - times.partition_point(|t| t < lo);
                n >= STEPPING_MIN_SAMPLES
            }
        };
        let mut a = lo;
        let start = bps.partition_point(|&b| b <= lo);
        for &b in &bps[start..] {
            if b >= t1 {
                break;
            }
            out.push((a, b, stepping));
            a = b;
        }
        out.push((a, t1, stepping));
    }
    out
}

/// max |h| over 17 points of each quadrature piece (pieces unbounded above: their
/// first 10 s) and over 65 points spread over the span of the stepping pieces (one
/// sample per piece would cost as much as the route itself on a fine table).
fn height_scale(passage: &Passage, w: usize, pieces: &[(f64, f64, bool)]) -> f64 {
    let mut m = 0.0f64;
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &(a, b, stepping) in pieces {
        let b = if b.is_finite() { b } else { a + 10.0 };
        if stepping {
            (lo, hi) = (lo.min(a), hi.max(b));
            continue;
        }
        for k in 0..=16 {
            let t = a + (b - a) * k as f64 / 16.0;
            m = m.max(passage.excitation(w, t).h.abs());
        }
    }
    if hi > lo {
        for k in 0..=64 {
            let t = lo + (hi - lo) * k as f64 / 64.0;
            m = m.max(passage.excitation(w, t).h.abs());
        }
    }
    m
}

/// Response of the kernel to the passage at the sorted times (s, ≥ 0), from rest at t = 0.
/// `times`: a slice or a [`Times`] grid (a uniform grid is never held in memory).
pub fn response<'t>(
    kernel: &Kernel,
    passage: &Passage,
    times: impl Into<Times<'t>>,
    derivatives: bool,
) -> Result<Response, Linear7Error> {
    let mut out = Response::default();
    response_into(kernel, passage, times, derivatives, &mut out)?;
    Ok(out)
}

/// As [`response`], written into `out`, whose buffers are cleared and reused (no
/// allocation once they are large enough: the loop of a sweep or an optimisation).
/// On error `out` is left unchanged.
pub fn response_into<'t>(
    kernel: &Kernel,
    passage: &Passage,
    times: impl Into<Times<'t>>,
    derivatives: bool,
    out: &mut Response,
) -> Result<(), Linear7Error> {
    response_into_route(kernel, passage, times, derivatives, Route::Auto, out)
}

/// As [`response_into`], with the route over the road's support chosen explicitly.
pub fn response_into_route<'t>(
    kernel: &Kernel,
    passage: &Passage,
    times: impl Into<Times<'t>>,
    derivatives: bool,
    route: Route,
    out: &mut Response,
) -> Result<(), Linear7Error> {
    checked_run(kernel, passage, times.into(), derivatives, route, out, None)
}

/// As [`response`], handed over in blocks of at most `chunk` samples instead of
/// collected: `sink(first, block)` gets the index of the block's first sample in
/// `times` and a [`Response`] holding only that block (`t`, `q`, and with
/// `derivatives` `qd`, `qdd`; `excitation` indices count from the start of
/// `times`), whose buffers are reused for the next block. Memory is bounded by
/// the block, not by `times`; the values are those [`response`] computes, bit
/// for bit (the modal states are carried across blocks exactly as across
/// samples). `ControlFlow::Break` from the sink stops the run.
///
/// # Errors
/// As [`response`].
pub fn response_blocks<'t>(
    kernel: &Kernel,
    passage: &Passage,
    times: impl Into<Times<'t>>,
    derivatives: bool,
    chunk: usize,
    sink: &mut dyn FnMut(usize, &Response) -> ControlFlow<()>,
) -> Result<(), Linear7Error> {
    let times = times.into();
    let mut out = Response::default();
    let mut flush = Flush {
        chunk: chunk.max(1),
        start: 0,
        times,
        sink,
        stopped: false,
    };
    checked_run(
        kernel,
        passage,
        times,
        derivatives,
        Route::Auto,
        &mut out,
        Some(&mut flush),
    )
}

/// Streaming state of [`response_blocks`].
struct Flush<'a, 'b> {
    chunk: usize,
    /// Index of the first sample not yet handed over.
    start: usize,
    times: Times<'a>,
    sink: &'b mut dyn FnMut(usize, &Response) -> ControlFlow<()>,
    stopped: bool,
}

impl Flush<'_, '_> {
    /// Samples that still fit in the current block.
    fn room(&self, resp: &Response) -> usize {
        self.chunk.saturating_sub(resp.q.len()).max(1)
    }

    /// Hands the block over once it is full (or, with `all`, whatever it holds),
    /// then empties it. Returns whether the sink asked to stop.
    fn maybe(&mut self, resp: &mut Response, all: bool) -> bool {
        let len = resp.q.len();
        if len == 0 || (!all && len < self.chunk) {
            return self.stopped;
        }
        resp.t.clear();
        resp.t
            .extend(self.times.range(self.start, self.start + len).iter());
        if (self.sink)(self.start, resp).is_break() {
            self.stopped = true;
        }
        self.start += len;
        for v in [&mut resp.q, &mut resp.qd, &mut resp.qdd] {
            v.clear();
        }
        resp.excitation.iter_mut().for_each(Vec::clear);
        self.stopped
    }
}

fn checked_run(
    kernel: &Kernel,
    passage: &Passage,
    times: Times<'_>,
    derivatives: bool,
    route: Route,
    out: &mut Response,
    flush: Option<&mut Flush<'_, '_>>,
) -> Result<(), Linear7Error> {
    let nw = kernel.beta.len();
    if passage.tyres().len() != nw {
        return Err(Linear7Error::TyreCount {
            expected: nw,
            got: passage.tyres().len(),
        });
    }
    let mut last = 0.0;
    for (index, time) in times.iter().enumerate() {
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
    // Exactly 7 channels when every mode is underdamped; 7..14 otherwise.
    match kernel.lambda.len() {
        0..=7 => run::<7>(kernel, passage, times, derivatives, route, out, flush),
        8 => run::<8>(kernel, passage, times, derivatives, route, out, flush),
        9 | 10 => run::<10>(kernel, passage, times, derivatives, route, out, flush),
        11 | 12 => run::<12>(kernel, passage, times, derivatives, route, out, flush),
        13 | 14 => run::<14>(kernel, passage, times, derivatives, route, out, flush),
        _ => run::<16>(kernel, passage, times, derivatives, route, out, flush),
    }
    Ok(())
}

/// Samples per block of the free-decay loop: within a block nothing is called, so the
/// states stay in registers; outputs are built on the stack and appended per block.
const BLOCK: usize = 32;

/// Buffers of [`free_run`], made once per response and overwritten by every block.
struct Blocks<const P: usize> {
    slots: [u8; BLOCK],
    states: [([f64; P], [f64; P]); BLOCK],
    all: [[f64; 22]; BLOCK],
    q: [[f64; N]; BLOCK],
}

/// Pure free decay over `times` (no piece meets their intervals, h = ḣ = 0 there).
#[inline(never)]
fn free_run<const P: usize>(
    times: Times<'_>,
    t_prev: &mut f64,
    er: &mut [f64; P],
    ei: &mut [f64; P],
    decay: &mut Decay<P>,
    m: &Maps,
    resp: &mut Response,
    derivatives: bool,
    buf: &mut Blocks<P>,
) {
    let (mut xr, mut xi) = (*er, *ei);
    let Blocks {
        slots,
        states,
        all,
        q,
    } = buf;
    let mut i = 0;
    while i < times.len() {
        // Up to BLOCK samples whose factors are all in the cache at once: a block ends
        // before a step that would overwrite a slot the block already uses.
        let mut len = 0;
        let mut used = 0u32;
        while len < BLOCK && i + len < times.len() {
            let t = times.get(i + len);
            let (s, hit) = decay.find(t - *t_prev);
            if !hit {
                if used & (1 << s) != 0 {
                    break;
                }
                decay.fill(s, t - *t_prev);
            }
            used |= 1 << s;
            slots[len] = s as u8;
            *t_prev = t;
            len += 1;
        }
        let d = &*decay;
        let slots = &slots[..len];
        if derivatives {
            // Two passes: the states and 11 vectors of accumulators do not fit the 16
            // registers together.
            for (x, &s) in states.iter_mut().zip(slots) {
                cmul(&mut xr, &mut xi, &d.re[s as usize], &d.im[s as usize]);
                *x = (xr, xi);
            }
            let all = &mut all[..len];
            for (a, x) in all.iter_mut().zip(states.iter()) {
                *a = map_all(&m.all[0], &m.all[1], &x.0, &x.1);
            }
            resp.q.extend(
                all.iter()
                    .map(|a| -> [f64; N] { std::array::from_fn(|j| a[j]) }),
            );
            resp.qd.extend(
                all.iter()
                    .map(|a| -> [f64; N] { std::array::from_fn(|j| a[N + j]) }),
            );
            resp.qdd.extend(
                all.iter()
                    .map(|a| -> [f64; N] { std::array::from_fn(|j| a[2 * N + j]) }),
            );
        } else {
            for (y, &s) in q.iter_mut().zip(slots) {
                cmul(&mut xr, &mut xi, &d.re[s as usize], &d.im[s as usize]);
                *y = map(&m.q[0], &m.q[1], &xr, &xi);
            }
            resp.q.extend_from_slice(&q[..len]);
        }
        i += len;
    }
    (*er, *ei) = (xr, xi);
}

/// The time loop over `P ≥ nc` padded channels (inputs checked by [`response`]).
fn run<const P: usize>(
    kernel: &Kernel,
    passage: &Passage,
    times: Times<'_>,
    derivatives: bool,
    route: Route,
    resp: &mut Response,
    mut flush: Option<&mut Flush<'_, '_>>,
) {
    let nw = kernel.beta.len();
    let nc = kernel.lambda.len();
    // Tyres with identical excitation (a rear twin under profiles that span it) share
    // one quadrature, with their input weights summed.
    let mut rep: Vec<usize> = Vec::new();
    let mut members: Vec<Vec<usize>> = Vec::new();
    for w in 0..nw {
        match rep.iter().position(|&r| passage.same_excitation(r, w)) {
            Some(g) => members[g].push(w),
            None => {
                rep.push(w);
                members.push(vec![w]);
            }
        }
    }
    let ng = rep.len();
    let mut br = vec![[0.0; P]; ng];
    let mut bi = vec![[0.0; P]; ng];
    for (g, m) in members.iter().enumerate() {
        for &w in m {
            for c in 0..nc {
                br[g][c] += kernel.beta[w][c].re;
                bi[g][c] += kernel.beta[w][c].im;
            }
        }
    }
    let mut lr = [0.0; P];
    let mut li = [0.0; P];
    for (c, l) in kernel.lambda.iter().enumerate() {
        (lr[c], li[c]) = (l.re, l.im);
    }
    let pcs: Vec<Vec<(f64, f64, bool)>> = rep
        .iter()
        .map(|&w| pieces(passage, w, times, route))
        .collect();
    let mut work = Work::<P> {
        passage,
        lr,
        li,
        nc,
        hscale: rep
            .iter()
            .zip(&pcs)
            .map(|(&w, p)| height_scale(passage, w, p))
            .collect(),
        rep,
        nodes: quadrature::nodes(),
        nodes11: quadrature::nodes11(),
        tables: Vec::new(),
        unconverged: 0,
        budget: MAX_PIECES,
        evals: 0,
        last: vec![(f64::NAN, road::Excitation::default(), false); ng],
        hmax: Vec::new(),
        wcache: (0..WSLOTS)
            .map(|_| StepWeights {
                key: f64::NAN.to_bits(),
                re: [[0.0; P]; 6],
                im: [[0.0; P]; 6],
                full_re: [0.0; P],
                full_im: [0.0; P],
            })
            .collect(),
    };
    work.evals = rep_evals(&pcs);
    work.hmax.clone_from(&work.hscale);
    let ns = times.len();
    resp.t.clear();
    // Streaming: the block's times are filled in when it is handed over.
    let held = match &flush {
        Some(f) => f.chunk.min(ns),
        None => {
            resp.t.extend(times.iter());
            ns
        }
    };
    for v in [&mut resp.q, &mut resp.qd, &mut resp.qdd] {
        v.clear();
    }
    resp.q.reserve(held);
    if derivatives {
        resp.qd.reserve(held);
        resp.qdd.reserve(held);
    }
    resp.excitation.resize_with(nw, Vec::new);
    resp.excitation.truncate(nw);
    resp.excitation.iter_mut().for_each(Vec::clear);
    resp.unconverged = 0;
    resp.road_evaluations = 0;
    let m = &*kernel.maps;
    let mut decay = Decay::<P>::new(lr, li, nc);
    let mut blocks = Blocks::<P> {
        slots: [0; BLOCK],
        states: [([0.0; P], [0.0; P]); BLOCK],
        all: [[0.0; 22]; BLOCK],
        q: [[0.0; N]; BLOCK],
    };
    // η_c, real and imaginary parts.
    let (mut er, mut ei) = ([0.0; P], [0.0; P]);
    let mut cursor = vec![0usize; ng];
    let mut t_prev = 0.0;
    let mut n = 0;
    while n < ns {
        // Free decay up to the next piece of any group: no integral, h = ḣ = 0.
        let next = (0..ng)
            .filter_map(|g| pcs[g].get(cursor[g]).map(|p| p.0))
            .fold(f64::INFINITY, f64::min);
        let end = n + times.starting_at(n).partition_point(|t| t < next);
        let mut a = n;
        while a < end {
            // Streaming: no more than fits in the current block at a time (the
            // states carry over exactly, so the split changes no value).
            let b = flush.as_ref().map_or(end, |f| end.min(a + f.room(resp)));
            free_run(
                times.range(a, b),
                &mut t_prev,
                &mut er,
                &mut ei,
                &mut decay,
                m,
                resp,
                derivatives,
                &mut blocks,
            );
            a = b;
            if let Some(f) = flush.as_deref_mut()
                && f.maybe(resp, false)
            {
                return;
            }
        }
        if end == ns {
            break;
        }
        // A sample whose interval meets a piece, or that lies on a support.
        n = end;
        let t = times.get(n);
        let dt = t - t_prev;
        if dt > 0.0 {
            let k = decay.slot(dt);
            cmul(&mut er, &mut ei, &decay.re[k], &decay.im[k]);
            for g in 0..ng {
                let p = &pcs[g];
                let mut k = cursor[g];
                while k < p.len() && p[k].0 < t {
                    let lo = p[k].0.max(t_prev);
                    let hi = p[k].1.min(t);
                    if hi > lo {
                        let (mut ar, mut ai) = ([0.0; P], [0.0; P]);
                        if p[k].2 {
                            // An interval that ends a few ulp before a breakpoint takes
                            // its end value from inside the piece: the road places t by
                            // its rounded x(t), possibly already past the breakpoint.
                            let end = p[k].1;
                            let at_end =
                                hi == end || end - hi <= 16.0 * f64::EPSILON * end.abs().max(1.0);
                            work.step_piece(g, lo, hi, lo == p[k].0, at_end, &mut ar, &mut ai);
                        } else {
                            work.integrate(g, lo, hi, 0, &mut ar, &mut ai);
                        }
                        // β·∫, then carried from hi to t.
                        cmul(&mut ar, &mut ai, &br[g], &bi[g]);
                        if hi < t {
                            let (mut fr, mut fi) = ([0.0; P], [0.0; P]);
                            for c in 0..nc {
                                let f = (kernel.lambda[c] * (t - hi)).exp();
                                (fr[c], fi[c]) = (f.re, f.im);
                            }
                            cmul(&mut ar, &mut ai, &fr, &fi);
                        }
                        for c in 0..P {
                            er[c] += ar[c];
                            ei[c] += ai[c];
                        }
                    }
                    if p[k].1 <= t {
                        k += 1;
                    } else {
                        break;
                    }
                }
                cursor[g] = k;
            }
        }
        resp.q.push(map(&m.q[0], &m.q[1], &er, &ei));
        // u_c = Σ_w β_cw h_w(t), v_c = Σ_w β_cw ḣ_w(t).
        let (mut ur, mut ui, mut vr, mut vi) = ([0.0; P], [0.0; P], [0.0; P], [0.0; P]);
        for g in 0..ng {
            let k = cursor[g];
            if k < pcs[g].len() && pcs[g][k].0 <= t && t <= pcs[g][k].1 {
                let e = match work.last[g] {
                    (tl, e, true) if tl == t => e,
                    _ => {
                        work.evals += 1;
                        passage.excitation(work.rep[g], t)
                    }
                };
                for &w in &members[g] {
                    resp.excitation[w].push((n, e.h, e.hd));
                }
                if derivatives {
                    for c in 0..P {
                        ur[c] += br[g][c] * e.h;
                        ui[c] += bi[g][c] * e.h;
                        vr[c] += br[g][c] * e.hd;
                        vi[c] += bi[g][c] * e.hd;
                    }
                }
            }
        }
        if derivatives {
            // λη + u, then λ(λη + u) + v.
            let (mut xr, mut xi) = (er, ei);
            cmul(&mut xr, &mut xi, &lr, &li);
            for c in 0..P {
                xr[c] += ur[c];
                xi[c] += ui[c];
            }
            resp.qd.push(map(&m.q[0], &m.q[1], &xr, &xi));
            cmul(&mut xr, &mut xi, &lr, &li);
            for c in 0..P {
                xr[c] += vr[c];
                xi[c] += vi[c];
            }
            resp.qdd.push(map(&m.q[0], &m.q[1], &xr, &xi));
        }
        t_prev = t;
        n += 1;
        if let Some(f) = flush.as_deref_mut()
            && f.maybe(resp, false)
        {
            return;
        }
    }
    resp.unconverged = work.unconverged;
    resp.road_evaluations = work.evals;
    if let Some(f) = flush {
        f.maybe(resp, true);
    }
}

/// Road evaluations of [`height_scale`]: 17 per quadrature piece, 65 per group with
/// stepping pieces.
fn rep_evals(pcs: &[Vec<(f64, f64, bool)>]) -> usize {
    let quad = pcs.iter().flatten().filter(|p| !p.2).count() * 17;
    quad + pcs.iter().filter(|g| g.iter().any(|p| p.2)).count() * 65
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_kernel_of_the_wrong_shape_is_an_error_naming_the_argument() {
        let root = C::new(-1.0, 10.0);
        let res = vec![C::new(0.0, 0.0); N * N];
        let field = |k: Result<Kernel, Linear7Error>| match k {
            Err(Linear7Error::BadLayout { field, .. }) => field,
            other => panic!("expected BadLayout, got {other:?}"),
        };
        let (gk, gb) = ([[1.0; N]], [[0.0; N]]);
        // 17 channels: one more than the time loop's lanes.
        let many = Kernel::new(
            vec![root; 17],
            vec![2.0; 17],
            &vec![res.clone(); 17],
            &gk,
            &gb,
        );
        assert_eq!(field(many), "lambda");
        assert_eq!(
            field(Kernel::new(
                vec![root],
                vec![],
                std::slice::from_ref(&res),
                &gk,
                &gb
            )),
            "weight"
        );
        assert_eq!(
            field(Kernel::new(vec![root], vec![2.0], &[], &gk, &gb)),
            "res"
        );
        assert_eq!(
            field(Kernel::new(
                vec![root],
                vec![2.0],
                std::slice::from_ref(&res),
                &gk,
                &[]
            )),
            "gb"
        );
        // The right shape builds: one channel, one tyre.
        assert!(Kernel::new(vec![root], vec![2.0], &[res], &gk, &gb).is_ok());
    }
}
