//! The t coefficients of eq. (11), the constants K_ji,r and L_ji,r of eq. (13), and the
//! modal route that computes the same residues from eigenvectors.
//!
//! # Paper's route (in σ = s/ρ)
//! With the monic `D̂(σ) = D̃(σ)/D̃_14 = ∏_r (σ² + p̃_r σ + r̃_r)`, `p̃ = p/ρ`, `r̃ = r/ρ²`,
//! eq. (11) gives the quotients `t̃_r(σ) = D̂(σ)/(σ² + p̃_r σ + r̃_r)` (degree 12), formed
//! as the product of the other six factors: the division itself leaves the remainder of
//! the interpolated D̂ against its factors (≈ 2e-8 relative for the reference set,
//! reported), which (13) would amplify by its condition number. Eq. (13) is then the 14×14 linear system
//! `Σ_r K̃_r σ t̃_r(σ) + L̃_r t̃_r(σ) = Ñ_ji(σ)/D̃_14`, power by power, whose matrix does not
//! depend on (j, i): one LU serves all 49 right-hand sides. Back in s:
//! `(S⁻¹)_ji = Σ_r (K_ji,r s + L_ji,r)/(s² + p_r s + r_r)` with `K = K̃/ρ`, `L = L̃`.
//! In the paper's notation `(S⁻¹)_ji = (−1)^(j+i) D_ji/D`, so its K, L are ours times (−1)^(j+i).
//!
//! # Analytic solution of (13)
//! The monomial system above is ill-conditioned when the roots spread over a decade (for
//! the reference set its condition number is ≈ 2e7 even in σ; its residues agree with the
//! modal route to ≈ 3e-10 and the partial fractions with D_ji/D to ≈ 7e-11, the
//! interpolation error of the cofactor coefficients amplified). The paper solves (13)
//! analytically (its ref. 14): evaluating (12) at a root
//! s_r of factor r kills every term but r, since every other t_k contains that factor:
//! `K_r s_r + L_r = N_ji(s_r) / t_r(s_r)`, `t_r(s_r) = A_14 ∏_{k≠r}(s_r² + p_k s_r + r_k)`.
//! With N_ji(s_r) = adj S(s_r)_ji from explicit 6×6 minors of the exact matrix (not the
//! interpolated polynomial) this is accurate to round-off; it is what the response uses.
//!
//! # Modal route
//! With the state matrix A = [[0, I], [−M⁻¹K, −M⁻¹B]] = X Λ X⁻¹, `(sI − A)⁻¹`'s
//! upper-right block is `P(s)⁻¹ M`, so the residue at root λ_k is
//! `Res_k P⁻¹ = x_k y_k M⁻¹` (x_k: position half of column k of X; y_k: velocity half of
//! row k of X⁻¹). Then `Res_λ (S⁻¹)_ji = Res_λ P⁻¹_ji m_ii` and a pair gives
//! `K = R_a + R_b`, `L = −(R_a s_b + R_b s_a)`. At a simple root this equals the
//! symmetric `v vᵀ / (vᵀ P'(λ) v)`, `P' = 2λM + B`; the dual basis is what keeps close
//! and repeated roots accurate (see [`modal_route`]).

use crate::Linear7Error;
use crate::assemble::{Matrices, N};
use crate::determinant::{Determinants, SMatrix, adjugate_minors};
use crate::linalg::Lu;
use crate::poly;
use crate::roots::Quadratic;
use num_complex::Complex64 as C;

/// K_ji,r and L_ji,r for all (j, i, r), plus diagnostics of the route that produced them.
#[derive(Debug, Clone, PartialEq)]
pub struct Residues {
    /// `k[(j*7 + i)*nq + r]` = K_ji,r (unit of (S⁻¹)_ji times s).
    pub k: Vec<f64>,
    /// `l[(j*7 + i)*nq + r]` = L_ji,r (unit of (S⁻¹)_ji times s²).
    pub l: Vec<f64>,
    /// Number of quadratic factors (7).
    pub nq: usize,
    /// Largest |remainder| of eq. (11) relative to the largest coefficient of D̂.
    pub division_remainder: f64,
    /// 1-norm condition number of the (scaled) matrix of eq. (13); NaN for the modal route.
    pub condition: f64,
}

impl Residues {
    /// K_ji,r.
    #[must_use]
    pub fn k(&self, j: usize, i: usize, r: usize) -> f64 {
        self.k[(j * N + i) * self.nq + r]
    }

    /// L_ji,r.
    #[must_use]
    pub fn l(&self, j: usize, i: usize, r: usize) -> f64 {
        self.l[(j * N + i) * self.nq + r]
    }

    /// Residue of (S⁻¹)_ji at root `root` (0 or 1) of quadratic `r`:
    /// `(K s_a + L)/(s_a − s_b)`.
    #[must_use]
    pub fn residue(&self, quads: &[Quadratic], j: usize, i: usize, r: usize, root: usize) -> C {
        let q = &quads[r];
        let (a, b) = (q.roots[root], q.roots[1 - root]);
        (self.k(j, i, r) * a + self.l(j, i, r)) / (a - b)
    }

    /// Σ_r (K s + L)/(s² + p s + r) = (S⁻¹)_ji(s) at a complex s.
    #[must_use]
    pub fn eval(&self, quads: &[Quadratic], j: usize, i: usize, s: C) -> C {
        let mut acc = C::new(0.0, 0.0);
        for (r, q) in quads.iter().enumerate() {
            acc += (self.k(j, i, r) * s + self.l(j, i, r)) / (s * s + q.p * s + q.r);
        }
        acc
    }
}

/// The paper's route: eqs. (11) and (13) in σ, one LU for all 49 (j, i).
pub fn paper_route(dets: &Determinants, quads: &[Quadratic]) -> Result<Residues, Linear7Error> {
    let rho = dets.rho;
    let nq = quads.len();
    let lead = dets.d[14];
    let dhat: Vec<f64> = dets.d.iter().map(|v| v / lead).collect();
    let dscale = dhat.iter().map(|v| v.abs()).fold(0.0, f64::max);
    let mut rem_max = 0.0f64;
    let mut ts = Vec::with_capacity(nq);
    for (r, q) in quads.iter().enumerate() {
        // The division of (11) is kept as a diagnostic of how well the interpolated
        // D̂ matches its factors; t_r itself is the product of the other six
        // factors, exactly what D̂/(σ² + p̃_r σ + r̃_r) is in exact arithmetic, but
        // consistent with the factors to round-off where the quotient inherits the
        // interpolation error of D̂ (remainder ≈ 2e-8 for the reference set,
        // amplified by the condition number of (13) to ≈ 3e-5 in K, L).
        let (_, rem) = poly::div_quadratic(&dhat, q.p / rho, q.r / (rho * rho));
        rem_max = rem_max.max(rem[0].abs().max(rem[1].abs()) / dscale);
        let mut t = vec![1.0];
        for (k, qk) in quads.iter().enumerate() {
            if k != r {
                t = poly::mul(&t, &[qk.r / (rho * rho), qk.p / rho, 1.0]);
            }
        }
        ts.push(t);
    }
    let n = 2 * nq;
    if n != 14 {
        return Err(Linear7Error::Singular {
            stage: "residues (13): expected 7 quadratic factors",
        });
    }
    let mut t = vec![0.0; n * n];
    for m in 0..n {
        for (r, tr) in ts.iter().enumerate() {
            t[m * n + 2 * r] = if m >= 1 && m - 1 < tr.len() {
                tr[m - 1]
            } else {
                0.0
            };
            t[m * n + 2 * r + 1] = if m < tr.len() { tr[m] } else { 0.0 };
        }
    }
    let norm1 = |a: &[f64]| -> f64 {
        (0..n)
            .map(|j| (0..n).map(|i| a[i * n + j].abs()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    let lu = Lu::new(t.clone(), n);
    if lu.pivot_ratio == 0.0 {
        return Err(Linear7Error::Singular {
            stage: "residues (13)",
        });
    }
    let condition = norm1(&t) * norm1(&lu.inverse());
    let mut kv = vec![0.0; N * N * nq];
    let mut lv = vec![0.0; N * N * nq];
    let mut rhs = vec![0.0; n];
    for ji in 0..N * N {
        for (m, v) in rhs.iter_mut().enumerate() {
            *v = dets.adj[ji][m] / lead;
        }
        lu.solve(&mut rhs);
        for r in 0..nq {
            kv[ji * nq + r] = rhs[2 * r] / rho;
            lv[ji * nq + r] = rhs[2 * r + 1];
        }
    }
    Ok(Residues {
        k: kv,
        l: lv,
        nq,
        division_remainder: rem_max,
        condition,
    })
}

/// The analytic solution of (13): (12) evaluated at the roots (see the module docs).
#[must_use]
pub fn analytic_route(smat: &SMatrix, rho: f64, lead: f64, quads: &[Quadratic]) -> Residues {
    let nq = quads.len();
    let mut kv = vec![0.0; N * N * nq];
    let mut lv = vec![0.0; N * N * nq];
    for (r, q) in quads.iter().enumerate() {
        let n_roots = if q.overdamped() { 2 } else { 1 };
        let mut res = [vec![C::new(0.0, 0.0); N * N], vec![C::new(0.0, 0.0); N * N]];
        for root in 0..n_roots {
            let (sa, sb) = (q.roots[root], q.roots[1 - root]);
            let adj = adjugate_minors(&smat.eval_scaled(sa / rho, rho));
            // adj S(s) = ρ¹² adj S̃(σ); D'(s_a) = A_14 (s_a − s_b) ∏_{k≠r} q_k(s_a).
            let mut dprime = C::new(lead, 0.0) * (sa - sb);
            for (k, qk) in quads.iter().enumerate() {
                if k != r {
                    dprime *= sa * sa + qk.p * sa + qk.r;
                }
            }
            let f = rho.powi(12);
            for ji in 0..N * N {
                res[root][ji] = adj[ji] * f / dprime;
            }
        }
        let (a, b) = (q.roots[0], q.roots[1]);
        for ji in 0..N * N {
            let (ra, rb) = if q.overdamped() {
                (res[0][ji], res[1][ji])
            } else {
                (res[0][ji], res[0][ji].conj())
            };
            kv[ji * nq + r] = (ra + rb).re;
            lv[ji * nq + r] = (-(ra * b + rb * a)).re;
        }
    }
    Residues {
        k: kv,
        l: lv,
        nq,
        division_remainder: 0.0,
        condition: f64::NAN,
    }
}

/// Defect check only: roots closer than this (relative) have their vectors made
/// mutually orthogonal in the form that separates distinct roots before `vᵀP'(λ)v` is
/// tested (a second vector of a defective root has no component of its own left).
const ORTHOGONALISE_WITHIN: f64 = 1e-2;
/// Defect check only: roots with a neighbour closer than this (relative) get their
/// vector refined by inverse iteration on P first.
const INVERSE_ITERATION_BELOW: f64 = 1e-8;

/// The modal route from the state-matrix eigenvectors. `vals[k]`, `vecs[k]`: eigenpair
/// k from [`crate::roots::eigen`]; `index[k]` = (quadratic, root) of eigenpair k, as
/// returned by [`crate::roots::quadratic_factors`].
///
/// The residues are `Res_k P⁻¹ = x_k y_k M⁻¹` from the full eigenvector basis
/// X = (x_k) and the rows y_k of X⁻¹ (velocity half), not from each vector alone: the
/// eigensolver mixes the vectors of close roots by ≈ ε‖A‖/gap, and with the dual basis
/// that mixing cancels in every sum over the cluster (X Λ X⁻¹ stays A to round-off),
/// where a per-vector normalisation `v vᵀ/(vᵀP'(λ)v)` kept it (up to 4e-8 of S⁻¹ at
/// separations 1e-9 … 1e-6). Before that:
/// * every vector with a neighbour closer than [`crate::roots::MODAL_SWITCH`] is replaced
///   by the vector of smallest residual ‖Ax − λx‖ for its λ (faer's vectors of a close
///   pair are computed with a division by the root difference; their residual reaches
///   1e-5 of ‖x‖ at separations ≈ 1e-11);
/// * a real root gets a real vector (phase of its largest component removed, real
///   part), so that its residue is real on its own;
/// * roots closer than 1e-12 (relative, numerically one repeated root) get an
///   orthonormal basis of the span of their vectors (real for real roots), refined by
///   subspace iteration, since the eigensolver's vectors there may be nearly parallel.
///
/// A root whose vector, made orthogonal to the vectors of the same (or a close) root in
/// the form `v_aᵀ((λ_a + λ_b)M + B)v_b`, has `vᵀP'(λ)v ≈ 0` is defective
/// ([`Linear7Error::DefectiveRoot`]): a Jordan chain, which partial fractions with
/// simple poles cannot represent.
pub fn modal_route(
    mats: &Matrices,
    quads: &[Quadratic],
    vals: &[C],
    vecs: &[Vec<C>],
    index: &[(usize, usize)],
) -> Result<Residues, Linear7Error> {
    let nq = quads.len();
    // Residue matrices of (S⁻¹) at every root, [quad][root][j*7+i].
    let mut res = vec![[vec![C::new(0.0, 0.0); N * N], vec![C::new(0.0, 0.0); N * N]]; nq];
    let form = |u: &[C], l: C, v: &[C]| -> C {
        let mut acc = C::new(0.0, 0.0);
        for i in 0..N {
            for j in 0..N {
                acc += u[i] * (l * mats.m[i][j] + mats.b[i][j]) * v[j];
            }
        }
        acc
    };
    let norm_m = mats.m.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
    let norm_b = mats.b.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
    let dual = DualBasis::new(mats, quads, vals, vecs, index);
    // The eigenvectors the residues use, with their roots: (quad, root, λ, v).
    let mut done: Vec<(usize, usize, C, Vec<C>)> = Vec::new();
    for (k, &(q, root)) in index.iter().enumerate() {
        if root == 1 && !quads[q].overdamped() {
            continue; // the lower root of a complex pair: its residue is the conjugate
        }
        let lam = quads[q].roots[root];
        let mut v: Vec<C> = vecs[k][..N].to_vec();
        // For a complex pair the eigensolver may give λ̄'s vector for the polished λ's
        // partner; choose v or v̄ so that P(λ)v is smallest.
        let resid = |v: &[C]| -> f64 {
            (0..N)
                .map(|i| {
                    (0..N)
                        .map(|j| {
                            (mats.m[i][j] * lam * lam + mats.b[i][j] * lam + mats.k[i][j]) * v[j]
                        })
                        .sum::<C>()
                        .norm()
                })
                .sum()
        };
        let vc: Vec<C> = v.iter().map(|x| x.conj()).collect();
        if resid(&vc) < resid(&v) {
            v = vc;
        }
        // A root with a very close neighbour: the eigensolver's vector is computed with
        // a division by the (tiny) root difference; inverse iteration on P restores it.
        let gap = quads
            .iter()
            .enumerate()
            .flat_map(|(qq, f)| [(qq, 0), (qq, 1)].map(|(qq, rr)| (qq, rr, f.roots[rr])))
            .filter(|&(qq, rr, _)| (qq, rr) != (q, root))
            .map(|(_, _, l)| (l - lam).norm() / lam.norm())
            .fold(f64::INFINITY, f64::min);
        if gap < INVERSE_ITERATION_BELOW {
            inverse_iteration(mats, lam, gap, &mut v);
        }
        let before: f64 = v.iter().map(|x| x.norm_sqr()).sum();
        for (_, _, la, va) in &done {
            if (*la - lam).norm() <= ORTHOGONALISE_WITHIN * lam.norm() {
                let c = form(va, *la + lam, &v) / form(va, *la + *la, va);
                for i in 0..N {
                    v[i] -= c * va[i];
                }
            }
        }
        let den = form(&v, lam + lam, &v);
        let vn: f64 = v.iter().map(|x| x.norm_sqr()).sum();
        // Defective: no vector of its own left after the orthogonalisation (‖v‖ fell by
        // more than 1e-6), or vᵀP'v ≈ 0 (a Jordan chain's eigenvector).
        let pivot = den.norm() / (vn * (2.0 * lam.norm() * norm_m + norm_b));
        let pivot = if vn <= 1e-12 * before { 0.0 } else { pivot };
        if pivot.is_nan() || pivot < 1e-9 {
            return Err(Linear7Error::DefectiveRoot {
                mode: q,
                re: lam.re,
                im: lam.im,
                pivot,
            });
        }
        dual.residue(q, lam, &mut res[q][root]);
        done.push((q, root, lam, v));
    }
    let mut kv = vec![0.0; N * N * nq];
    let mut lv = vec![0.0; N * N * nq];
    for (r, q) in quads.iter().enumerate() {
        let (a, b) = (q.roots[0], q.roots[1]);
        for ji in 0..N * N {
            let (ra, rb) = if q.overdamped() {
                (res[r][0][ji], res[r][1][ji])
            } else {
                // Use the upper root's residue and its conjugate: exactly real K, L.
                (res[r][0][ji], res[r][0][ji].conj())
            };
            kv[ji * nq + r] = (ra + rb).re;
            lv[ji * nq + r] = (-(ra * b + rb * a)).re;
        }
    }
    Ok(Residues {
        k: kv,
        l: lv,
        nq,
        division_remainder: 0.0,
        condition: f64::NAN,
    })
}

/// Residues of P⁻¹ from the full eigenvector basis X of the state matrix and its
/// inverse Y = X⁻¹: `Res_k P⁻¹ = X[..7, k] · Y[k, 7..] · M⁻¹`.
struct DualBasis {
    /// Eigenvector columns, `x[k]` the 14-vector of eigenpair k.
    x: Vec<Vec<C>>,
    /// Rows of Y·[0; M⁻¹] restricted to the inputs: `w[k][i]` = Σ_l Y[k, 7 + l] M⁻¹[l, i].
    w: Vec<[C; N]>,
    /// The quadratic factor each eigenpair belongs to.
    owner: Vec<usize>,
    m_diag: [f64; N],
}

impl DualBasis {
    fn new(
        mats: &Matrices,
        quads: &[Quadratic],
        vals: &[C],
        vecs: &[Vec<C>],
        index: &[(usize, usize)],
    ) -> DualBasis {
        let n2 = 2 * N;
        let a = crate::roots::state_matrix(mats);
        let mut vecs = vecs.to_vec();
        let real: Vec<bool> = index.iter().map(|&(q, _)| quads[q].overdamped()).collect();
        // A real root's value is the real part (as in the quadratic factors).
        let vals: Vec<C> = vals
            .iter()
            .zip(&real)
            .map(|(&l, &r)| if r { C::new(l.re, 0.0) } else { l })
            .collect();
        let gap_of = |k: usize| {
            vals.iter()
                .enumerate()
                .filter(|&(j, _)| j != k)
                .map(|(_, &l)| (l - vals[k]).norm() / vals[k].norm())
                .fold(f64::INFINITY, f64::min)
        };

        for (k, v) in vecs.iter_mut().enumerate() {
            // A close root's vector is computed by the eigensolver with a division by
            // the root difference (residual ‖Ax − λx‖ up to 1e-5 of ‖A‖‖x‖ at gaps ≈
            // 1e-11). It is replaced by the vector of smallest residual for the same λ
            // (the smallest right singular vector of A − λI), so that each pair (λ, x)
            // stays consistent at round-off: plain inverse iteration would converge to
            // the exact root's eigenvector, and a close pair's λ may differ from the
            // exact root by κ·ε‖A‖ (4e-10 measured at gaps ≈ 4e-4), which the
            // quadratic factors' pole keeps.
            if gap_of(k) < crate::roots::MODAL_SWITCH {
                refine(&a, vals[k], 1e-15, true, v);
            }
        }
        // Real roots get real vectors, so that each real root's residue is real on its
        // own (not only summed over a repeated root's eigenspace). Roots closer than
        // NUMERICALLY_REPEATED cannot be told apart (their vectors are any basis of the
        // eigenspace): they get a real orthonormal basis of the span of their vectors'
        // real and imaginary parts. Any other real root's vector is an eigenvector up
        // to a phase: the phase that makes its largest component real, then the real part.
        let mut done = vec![false; vals.len()];
        for k in 0..vals.len() {
            if done[k] {
                continue;
            }
            let cluster: Vec<usize> = (0..vals.len())
                .filter(|&j| {
                    real[j] == real[k]
                        && (vals[j] - vals[k]).norm() <= NUMERICALLY_REPEATED * vals[k].norm()
                })
                .collect();
            cluster.iter().for_each(|&j| done[j] = true);
            if cluster.len() == 1 && !real[k] {
                continue;
            }
            if cluster.len() == 1 {
                let v = &mut vecs[k];
                let big = v
                    .iter()
                    .copied()
                    .max_by(|a, b| a.norm().total_cmp(&b.norm()))
                    .unwrap_or(C::new(1.0, 0.0));
                let phase = big.conj() / big.norm();
                v.iter_mut().for_each(|x| *x = C::new((*x * phase).re, 0.0));
                continue;
            }
            let mut cand: Vec<Vec<C>> = Vec::new();
            for &j in &cluster {
                if real[k] {
                    let big = vecs[j]
                        .iter()
                        .copied()
                        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
                        .unwrap_or(C::new(1.0, 0.0));
                    let phase = big.conj() / big.norm();
                    cand.push(
                        vecs[j]
                            .iter()
                            .map(|x| C::new((x * phase).re, 0.0))
                            .collect(),
                    );
                    cand.push(
                        vecs[j]
                            .iter()
                            .map(|x| C::new((x * phase).im, 0.0))
                            .collect(),
                    );
                } else {
                    cand.push(vecs[j].clone());
                }
            }
            let mut basis = orthonormal(cand, cluster.len());
            if cluster.len() > 1 {
                // The eigensolver's vectors of a repeated root may be nearly parallel:
                // subspace iteration (inverse iteration on each, re-orthonormalised)
                // makes the basis span the eigenspace to round-off.
                for _ in 0..2 {
                    for b in &mut basis {
                        refine(&a, vals[k], 1e-8, false, b);
                    }
                    basis = orthonormal(basis, cluster.len());
                }
            }
            for (&j, b) in cluster.iter().zip(basis) {
                vecs[j] = b;
            }
        }
        let mut xm = vec![C::new(0.0, 0.0); n2 * n2];
        for (k, v) in vecs.iter().enumerate() {
            for i in 0..n2 {
                xm[i * n2 + k] = v[i];
            }
        }
        let y = Lu::new(xm, n2).inverse();
        let flat: Vec<f64> = mats.m.iter().flatten().copied().collect();
        let minv = Lu::new(flat, N).inverse();
        let w = (0..n2)
            .map(|k| {
                std::array::from_fn(|i| {
                    (0..N)
                        .map(|l| y[k * n2 + N + l] * minv[l * N + i])
                        .sum::<C>()
                })
            })
            .collect();
        DualBasis {
            x: vecs,
            w,
            owner: index.iter().map(|&(q, _)| q).collect(),
            m_diag: std::array::from_fn(|i| mats.m[i][i]),
        }
    }

    /// The residue of (S⁻¹) at root `lam` of quadratic `q`, from the eigenpair of that
    /// quadratic whose vector belongs to `lam` (not to its conjugate: the pairing of a
    /// close cluster's upper and lower roots into factors may cross).
    fn residue(&self, q: usize, lam: C, out: &mut [C]) {
        let mut best = (f64::INFINITY, 0);
        for (k, &o) in self.owner.iter().enumerate() {
            if o != q {
                continue;
            }
            // The eigenvalue x_k belongs to: velocity half = λ × position half.
            let (mut num, mut den) = (C::new(0.0, 0.0), 0.0);
            for i in 0..N {
                num += self.x[k][N + i] * self.x[k][i].conj();
                den += self.x[k][i].norm_sqr();
            }
            let d = (num / den - lam).norm();
            if d < best.0 {
                best = (d, k);
            }
        }
        let k = best.1;
        for j in 0..N {
            for i in 0..N {
                out[j * N + i] = self.x[k][j] * self.w[k][i] * self.m_diag[i];
            }
        }
    }
}

/// Relative distance below which two roots count as one repeated root: the order of
/// the eigenvalues' own round-off ε‖A‖/|λ| (1e-13 … 5e-13 for the reference sets).
const NUMERICALLY_REPEATED: f64 = 1e-12;

/// The first `m` vectors of a pivoted Gram–Schmidt orthonormalisation of `cand`
/// (each step takes the remaining candidate of largest norm).
fn orthonormal(mut cand: Vec<Vec<C>>, m: usize) -> Vec<Vec<C>> {
    let norm2 = |v: &[C]| v.iter().map(|x| x.norm_sqr()).sum::<f64>();
    let mut out = Vec::with_capacity(m);
    while out.len() < m && !cand.is_empty() {
        let best = (0..cand.len())
            .max_by(|&a, &b| norm2(&cand[a]).total_cmp(&norm2(&cand[b])))
            .unwrap_or(0);
        let mut b = cand.swap_remove(best);
        let nb = norm2(&b).sqrt();
        if nb > 0.0 {
            b.iter_mut().for_each(|x| *x /= nb);
        }
        for c in &mut cand {
            let d: C = b.iter().zip(c.iter()).map(|(x, y)| x.conj() * y).sum();
            c.iter_mut().zip(&b).for_each(|(x, y)| *x -= d * y);
        }
        out.push(b);
    }
    out
}

/// Three steps of inverse iteration on the state matrix with the shift
/// σ = λ(1 + offset·e^{iπ/4}) (real for a real root), normalised each step:
/// * `singular`: x ← ((A − σI)ᴴ(A − σI))⁻¹x, which converges to the smallest right
///   singular vector of A − σI, the vector of smallest residual for λ (with `offset`
///   at round-off);
/// * otherwise x ← (A − σI)⁻¹x, which converges to the eigenvectors of the roots
///   nearest σ (with `offset` = 1e-8, a repeated root's eigenspace, by a
///   well-conditioned solve).
fn refine(a: &[f64], lam: C, offset: f64, singular: bool, x: &mut [C]) {
    let n2 = 2 * N;
    let dir = if lam.im == 0.0 {
        C::new(1.0, 0.0)
    } else {
        C::new(0.5f64.sqrt(), 0.5f64.sqrt())
    };
    let shift = lam * (1.0 + offset * dir);
    let mut m: Vec<C> = a.iter().map(|&v| C::new(v, 0.0)).collect();
    for i in 0..n2 {
        m[i * n2 + i] -= shift;
    }
    // The adjoint (A − σI)ᴴ, for the smallest-singular-vector iteration.
    let mh: Vec<C> = (0..n2 * n2)
        .map(|ij| m[(ij % n2) * n2 + ij / n2].conj())
        .collect();
    let lu = Lu::new(m, n2);
    let luh = Lu::new(mh, n2);
    if lu.pivot_ratio == 0.0 || luh.pivot_ratio == 0.0 {
        return;
    }
    for _ in 0..3 {
        if singular {
            luh.solve(x);
        }
        lu.solve(x);
        let n = x.iter().map(|v| v.norm_sqr()).sum::<f64>().sqrt();
        if !(n > 0.0 && n.is_finite()) {
            return;
        }
        for v in x.iter_mut() {
            *v /= n;
        }
    }
}

/// Three steps of inverse iteration v ← P(λ + δ)⁻¹ v, normalised, with the shift
/// δ = λ·max(1e-3·gap, 1e-12)·e^{iπ/4} (real for a real root; gap: relative distance to
/// the nearest other root): each step damps the other roots' components by ≈ δ/distance; for an exactly
/// repeated semisimple root the vector stays in its eigenspace, cleaned of the rest.
fn inverse_iteration(mats: &Matrices, lam: C, gap: f64, v: &mut [C]) {
    // A real root keeps a real shift (and so a real vector).
    let dir = if lam.im == 0.0 {
        C::new(1.0, 0.0)
    } else {
        C::new(0.5f64.sqrt(), 0.5f64.sqrt())
    };
    let shift = lam * (1.0 + (1e-3 * gap).max(1e-12) * dir);
    let mut a = Vec::with_capacity(N * N);
    for i in 0..N {
        for j in 0..N {
            a.push(mats.m[i][j] * shift * shift + mats.b[i][j] * shift + mats.k[i][j]);
        }
    }
    let lu = Lu::new(a, N);
    if lu.pivot_ratio == 0.0 {
        return;
    }
    for _ in 0..3 {
        lu.solve(v);
        let n = v.iter().map(|x| x.norm_sqr()).sum::<f64>().sqrt();
        if !(n > 0.0 && n.is_finite()) {
            return;
        }
        for x in v.iter_mut() {
            *x /= n;
        }
    }
}

/// Largest difference between two residue sets, per (j, i) relative to
/// `√(max_r |Res P⁻¹_jj| · max_r |Res P⁻¹_ii|)` (the Cauchy–Schwarz bound of a rank-one
/// symmetric residue), in terms of the residues of P⁻¹ = S⁻¹ diag(M)⁻¹.
#[must_use]
pub fn difference(a: &Residues, b: &Residues, quads: &[Quadratic], mats: &Matrices) -> f64 {
    let nq = quads.len();
    let res = |x: &Residues, j: usize, i: usize, r: usize, root: usize| -> C {
        x.residue(quads, j, i, r, root) / mats.m[i][i]
    };
    let diag: Vec<f64> = (0..N)
        .map(|j| {
            (0..nq)
                .flat_map(|r| [0, 1].map(|root| res(a, j, j, r, root).norm()))
                .fold(0.0, f64::max)
        })
        .collect();
    let mut worst = 0.0f64;
    for j in 0..N {
        for i in 0..N {
            let scale = (diag[j] * diag[i]).sqrt();
            for r in 0..nq {
                for root in 0..2 {
                    let d = (res(a, j, i, r, root) - res(b, j, i, r, root)).norm();
                    worst = worst.max(d / scale);
                }
            }
        }
    }
    worst
}
