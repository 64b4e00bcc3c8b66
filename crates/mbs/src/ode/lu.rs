//! Dense LU factorisation with partial pivoting, in place, without allocation
//! after construction (the iteration matrix `I − hγJ` of the implicit method
//! is factored many times during a run).
//!
//! Hand-written rather than faer on measurement (`cargo bench -p mbs --bench lu`,
//! one factorisation + one solve of a half-size Newton matrix, faer's in-place
//! partial-pivoting LU with its scratch allocated outside the loop; three runs on
//! the shared 2-core machine, 17 Dec, medians hand / faer): n = 47 (the stiff
//! chain, the 29-body trolleybus) 22.2 / 18.9 µs, 12.1 / 11.8 µs, 15.2 / 16.6 µs —
//! a tie within the machine's noise; n = 7 (the 7-DOF sample) 0.41 / 1.21 µs,
//! 0.240 / 0.670 µs, 0.241 / 0.631 µs — 2.6–3× faster by hand. faer is no better at
//! the integrators' sizes and slower for small systems, and keeping this code keeps
//! the implicit integrators' results bit for bit.

/// `P A = L U` of an `n × n` matrix stored column-major; `L` has a unit
/// diagonal and is stored below it, `U` on and above it.
#[derive(Debug, Clone)]
pub struct Lu {
    n: usize,
    a: Vec<f64>,
    piv: Vec<usize>,
}

/// The matrix was exactly singular (a zero pivot).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Singular;

impl Lu {
    /// Storage for an `n × n` factorisation.
    pub fn new(n: usize) -> Self {
        Self {
            n,
            a: vec![0.0; n * n],
            piv: vec![0; n],
        }
    }

    /// Factors `I − s·J` where `jac` is column-major `n × n` (a
    /// `DMatrix::as_slice()`).
    pub fn factor_shifted(&mut self, s: f64, jac: &[f64]) -> Result<(), Singular> {
        let n = self.n;
        for (dst, &src) in self.a.iter_mut().zip(jac) {
            *dst = -s * src;
        }
        for i in 0..n {
            self.a[i + i * n] += 1.0;
        }
        self.factor_in_place()
    }

    /// Factors the matrix filled through [`Lu::matrix_mut`], in place.
    pub fn factor_in_place(&mut self) -> Result<(), Singular> {
        let n = self.n;
        let a = &mut self.a;
        for k in 0..n {
            // Partial pivoting: largest magnitude in column k at or below k.
            let col = &a[k * n..(k + 1) * n];
            let mut p = k;
            let mut best = col[k].abs();
            for (i, v) in col.iter().enumerate().skip(k + 1) {
                if v.abs() > best {
                    best = v.abs();
                    p = i;
                }
            }
            if best == 0.0 || !best.is_finite() {
                return Err(Singular);
            }
            self.piv[k] = p;
            if p != k {
                for j in 0..n {
                    a.swap(k + j * n, p + j * n);
                }
            }
            let inv = 1.0 / a[k + k * n];
            for v in &mut a[k * n + k + 1..(k + 1) * n] {
                *v *= inv;
            }
            let (left, right) = a.split_at_mut((k + 1) * n);
            let lcol = &left[k * n + k + 1..(k + 1) * n];
            for colj in right.chunks_exact_mut(n) {
                let akj = colj[k];
                if akj != 0.0 {
                    for (x, &l) in colj[k + 1..].iter_mut().zip(lcol) {
                        *x -= l * akj;
                    }
                }
            }
        }
        Ok(())
    }

    /// The matrix storage (column-major), to fill before
    /// [`Lu::factor_in_place`].
    pub fn matrix_mut(&mut self) -> &mut [f64] {
        &mut self.a
    }

    /// Overwrites `b` with `A⁻¹ b`.
    pub fn solve(&self, b: &mut [f64]) {
        let n = self.n;
        let a = &self.a;
        for k in 0..n {
            b.swap(k, self.piv[k]);
        }
        for k in 0..n {
            let bk = b[k];
            if bk != 0.0 {
                for (x, &l) in b[k + 1..].iter_mut().zip(&a[k * n + k + 1..(k + 1) * n]) {
                    *x -= l * bk;
                }
            }
        }
        for k in (0..n).rev() {
            b[k] /= a[k + k * n];
            let bk = b[k];
            if bk != 0.0 {
                for (x, &u) in b[..k].iter_mut().zip(&a[k * n..k * n + k]) {
                    *x -= u * bk;
                }
            }
        }
    }
}

/// The Newton matrix `I − sJ` of the implicit method, factored either in
/// full or — when `J` has the block form `[[0, I], [A, B]]` of a
/// second-order system `q' = v, v' = a(q, v)` written in first order
/// (detected exactly) — through the half-size matrix `I − sB − s²A`:
/// `(I − sJ)(Δq, Δv) = (r_q, r_v)` ⇔ `(I − sB − s²A) Δv = r_v + sA r_q`,
/// `Δq = r_q + s Δv`. That is 8× less factorisation work and 2× less per
/// solve.
#[derive(Debug, Clone)]
pub(crate) struct NewtonMatrix {
    n: usize,
    full: Lu,
    half: Lu,
    /// `Some(m)`: the second-order block form with `m = n/2`.
    split: Option<usize>,
    s: f64,
    tmp: Vec<f64>,
}

impl NewtonMatrix {
    pub(crate) fn new(n: usize) -> Self {
        Self {
            n,
            full: Lu::new(n),
            half: Lu::new(n / 2),
            split: None,
            s: 0.0,
            tmp: vec![0.0; n / 2],
        }
    }

    /// Whether the current factorisation uses the half-size form.
    #[cfg(test)]
    pub(crate) fn is_split(&self) -> bool {
        self.split.is_some()
    }

    /// Detects the block form of `jac` (column-major `n × n`): rows
    /// `0..m` equal `[0, I]` exactly.
    fn detect(&mut self, jac: &[f64]) {
        let n = self.n;
        self.split = None;
        if n == 0 || !n.is_multiple_of(2) {
            return;
        }
        let m = n / 2;
        for j in 0..n {
            for i in 0..m {
                let expected = if j == m + i { 1.0 } else { 0.0 };
                if jac[i + j * n] != expected {
                    return;
                }
            }
        }
        self.split = Some(m);
    }

    /// Factors `I − s·J`.
    pub(crate) fn factor(&mut self, s: f64, jac: &[f64]) -> Result<(), Singular> {
        self.detect(jac);
        self.s = s;
        let n = self.n;
        match self.split {
            None => self.full.factor_shifted(s, jac),
            Some(m) => {
                let a = self.half.matrix_mut();
                for j in 0..m {
                    for i in 0..m {
                        let b_ij = jac[(m + i) + (m + j) * n];
                        let a_ij = jac[(m + i) + j * n];
                        a[i + j * m] = -s * b_ij - s * s * a_ij;
                    }
                    a[j + j * m] += 1.0;
                }
                self.half.factor_in_place()
            }
        }
    }

    /// Overwrites `b` with `(I − sJ)⁻¹ b`; `jac` must be the matrix of the
    /// last [`NewtonMatrix::factor`].
    pub(crate) fn solve(&mut self, jac: &[f64], b: &mut [f64]) {
        let n = self.n;
        match self.split {
            None => self.full.solve(b),
            Some(m) => {
                let s = self.s;
                let (rq, rv) = b.split_at_mut(m);
                // tmp = r_v + s A r_q, A = J[m.., ..m] (column-major).
                self.tmp.copy_from_slice(rv);
                for (j, &q) in rq.iter().enumerate() {
                    let sq = s * q;
                    if sq != 0.0 {
                        let col = &jac[j * n + m..(j + 1) * n];
                        for (t, &a) in self.tmp.iter_mut().zip(col) {
                            *t += a * sq;
                        }
                    }
                }
                self.half.solve(&mut self.tmp);
                rv.copy_from_slice(&self.tmp);
                for (q, &v) in rq.iter_mut().zip(rv.iter()) {
                    *q += s * v;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_against_nalgebra_lu() {
        // A small non-symmetric matrix that needs pivoting (zero top-left
        // entry after the shift); the reference is nalgebra's own LU.
        let n = 4;
        let j = nalgebra::DMatrix::from_row_slice(
            n,
            n,
            &[
                1.0, 2.0, -1.0, 0.5, //
                3.0, -4.0, 2.0, 1.0, //
                0.0, 1.0, 5.0, -2.0, //
                2.0, 0.0, 1.0, 3.0,
            ],
        );
        let s = 1.0;
        let mut lu = Lu::new(n);
        lu.factor_shifted(s, j.as_slice()).expect("regular");
        let m = nalgebra::DMatrix::<f64>::identity(n, n) - &j * s;
        let rhs = nalgebra::DVector::from_vec(vec![1.0, -2.0, 0.5, 4.0]);
        let reference = m.clone().lu().solve(&rhs).expect("regular");
        let mut x = rhs.as_slice().to_vec();
        lu.solve(&mut x);
        for (a, b) in x.iter().zip(reference.iter()) {
            // Both are backward-stable solves of a well-conditioned 4×4
            // system: agreement to a few hundred ulp.
            assert!((a - b).abs() <= 1e-13 * (1.0 + b.abs()), "{a} vs {b}");
        }
    }

    #[test]
    fn split_form_matches_the_full_solve() {
        // A second-order system's Jacobian [[0, I], [A, B]] with random-ish
        // A, B: the half-size solve must agree with the full LU solve.
        let m = 3;
        let n = 2 * m;
        let mut j = nalgebra::DMatrix::<f64>::zeros(n, n);
        for i in 0..m {
            j[(i, m + i)] = 1.0;
            for k in 0..m {
                j[(m + i, k)] =
                    -(((i * 7 + k * 3) % 5) as f64) * 100.0 - if i == k { 500.0 } else { 0.0 };
                j[(m + i, m + k)] =
                    -(((i + 2 * k) % 3) as f64) * 2.0 - if i == k { 10.0 } else { 0.0 };
            }
        }
        let s = 0.01;
        let mut nm = NewtonMatrix::new(n);
        nm.factor(s, j.as_slice()).expect("regular");
        assert!(nm.is_split());
        let mut full = Lu::new(n);
        full.factor_shifted(s, j.as_slice()).expect("regular");
        let rhs = [1.0, -2.0, 0.5, 4.0, 0.25, -1.5];
        let mut x = rhs;
        nm.solve(j.as_slice(), &mut x);
        let mut y = rhs;
        full.solve(&mut y);
        for (a, b) in x.iter().zip(&y) {
            // Two backward-stable solves of a well-conditioned system.
            assert!((a - b).abs() <= 1e-12 * (1.0 + b.abs()), "{a} vs {b}");
        }
        // A general matrix is not split.
        j[(0, 0)] = 1e-3;
        nm.factor(s, j.as_slice()).expect("regular");
        assert!(!nm.is_split());
    }

    #[test]
    fn reports_singular() {
        // I − 1·I = 0 is singular.
        let j = nalgebra::DMatrix::<f64>::identity(3, 3);
        let mut lu = Lu::new(3);
        assert_eq!(lu.factor_shifted(1.0, j.as_slice()), Err(Singular));
    }
}
