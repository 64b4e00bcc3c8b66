//! Dense LU factorisation with partial pivoting, in place, without allocation
//! after construction (the iteration matrix `I − hγJ` of the implicit method
//! is factored many times during a run).

/// `P A = L U` of an `n × n` matrix stored column-major; `L` has a unit
/// diagonal and is stored below it, `U` on and above it.
#[derive(Debug, Clone)]
pub(crate) struct Lu {
    n: usize,
    a: Vec<f64>,
    piv: Vec<usize>,
}

/// The matrix was exactly singular (a zero pivot).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Singular;

impl Lu {
    /// Storage for an `n × n` factorisation.
    pub(crate) fn new(n: usize) -> Self {
        Self {
            n,
            a: vec![0.0; n * n],
            piv: vec![0; n],
        }
    }

    /// Factors `I − s·J` where `jac` is column-major `n × n` (a
    /// `DMatrix::as_slice()`).
    pub(crate) fn factor_shifted(&mut self, s: f64, jac: &[f64]) -> Result<(), Singular> {
        let n = self.n;
        for (dst, &src) in self.a.iter_mut().zip(jac) {
            *dst = -s * src;
        }
        for i in 0..n {
            self.a[i + i * n] += 1.0;
        }
        self.factor_in_place()
    }

    fn factor_in_place(&mut self) -> Result<(), Singular> {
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

    /// Overwrites `b` with `A⁻¹ b`.
    pub(crate) fn solve(&self, b: &mut [f64]) {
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
    fn reports_singular() {
        // I − 1·I = 0 is singular.
        let j = nalgebra::DMatrix::<f64>::identity(3, 3);
        let mut lu = Lu::new(3);
        assert_eq!(lu.factor_shifted(1.0, j.as_slice()), Err(Singular));
    }
}
