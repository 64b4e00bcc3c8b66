//! Small dense LU factorisation with partial pivoting, real or complex, used for the
//! 7×7 polynomial-matrix evaluations and the 14×14 system of eq. (13).
//! (faer is used for the eigenvalue problem; these systems are tiny and hot: on
//! real 7 × 7 systems a hand-written LU factor + solve measured 2.6–3× faster than
//! faer's in-place partial-pivoting LU, 0.24 against 0.63–0.67 µs median,
//! `cargo bench -p mbs --bench lu`, 17 Dec; the 14 × 14 complex system was not
//! measured.)

use num_complex::Complex64;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Scalar field for [`Lu`].
pub trait Scalar:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// 0.
    fn zero() -> Self;
    /// 1.
    fn one() -> Self;
    /// Magnitude used for pivoting.
    fn magnitude(self) -> f64;
}

impl Scalar for f64 {
    fn zero() -> Self {
        0.0
    }
    fn one() -> Self {
        1.0
    }
    fn magnitude(self) -> f64 {
        self.abs()
    }
}

impl Scalar for Complex64 {
    fn zero() -> Self {
        Complex64::new(0.0, 0.0)
    }
    fn one() -> Self {
        Complex64::new(1.0, 0.0)
    }
    fn magnitude(self) -> f64 {
        self.norm()
    }
}

/// LU factors P·A = L·U of an n×n matrix, stored row-major in one buffer.
#[derive(Debug, Clone)]
pub struct Lu<T> {
    n: usize,
    a: Vec<T>,
    perm: Vec<usize>,
    odd: bool,
    /// Smallest |pivot| / largest |pivot|: a cheap singularity indicator.
    pub pivot_ratio: f64,
}

impl<T: Scalar> Lu<T> {
    /// Factorises the row-major n×n matrix `a`. Exactly zero pivots are kept (the
    /// determinant is then zero and [`Lu::solve`] must not be used; see `pivot_ratio`).
    #[must_use]
    pub fn new(mut a: Vec<T>, n: usize) -> Lu<T> {
        let mut perm: Vec<usize> = (0..n).collect();
        let mut odd = false;
        let (mut pmin, mut pmax) = (f64::INFINITY, 0.0f64);
        for k in 0..n {
            let mut p = k;
            let mut best = a[k * n + k].magnitude();
            for i in k + 1..n {
                let v = a[i * n + k].magnitude();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            if p != k {
                for j in 0..n {
                    a.swap(k * n + j, p * n + j);
                }
                perm.swap(k, p);
                odd = !odd;
            }
            pmin = pmin.min(best);
            pmax = pmax.max(best);
            let piv = a[k * n + k];
            if best == 0.0 {
                continue;
            }
            for i in k + 1..n {
                let l = a[i * n + k] / piv;
                a[i * n + k] = l;
                for j in k + 1..n {
                    let u = a[k * n + j];
                    a[i * n + j] = a[i * n + j] - l * u;
                }
            }
        }
        let pivot_ratio = if pmax > 0.0 { pmin / pmax } else { 0.0 };
        Lu {
            n,
            a,
            perm,
            odd,
            pivot_ratio,
        }
    }

    /// det(A).
    #[must_use]
    pub fn det(&self) -> T {
        let mut d = T::one();
        for k in 0..self.n {
            d = d * self.a[k * self.n + k];
        }
        if self.odd { -d } else { d }
    }

    /// Solves A·x = b in place.
    pub fn solve(&self, b: &mut [T]) {
        let n = self.n;
        let mut x: Vec<T> = (0..n).map(|i| b[self.perm[i]]).collect();
        for i in 0..n {
            for j in 0..i {
                let l = self.a[i * n + j];
                x[i] = x[i] - l * x[j];
            }
        }
        for i in (0..n).rev() {
            for j in i + 1..n {
                let u = self.a[i * n + j];
                x[i] = x[i] - u * x[j];
            }
            x[i] = x[i] / self.a[i * n + i];
        }
        b[..n].copy_from_slice(&x);
    }

    /// A⁻¹, row-major.
    #[must_use]
    pub fn inverse(&self) -> Vec<T> {
        let n = self.n;
        let mut inv = vec![T::zero(); n * n];
        let mut col = vec![T::zero(); n];
        for j in 0..n {
            col.iter_mut().for_each(|c| *c = T::zero());
            col[j] = T::one();
            self.solve(&mut col);
            for i in 0..n {
                inv[i * n + j] = col[i];
            }
        }
        inv
    }
}

/// det of a row-major n×n matrix.
#[must_use]
pub fn det<T: Scalar>(a: Vec<T>, n: usize) -> T {
    Lu::new(a, n).det()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solve_and_det_of_a_known_matrix() {
        // A = [[2,1],[1,3]]: det 5, A⁻¹ = [[3,-1],[-1,2]]/5. Tolerance: a few ε.
        let lu = Lu::new(vec![2.0, 1.0, 1.0, 3.0], 2);
        assert!((lu.det() - 5.0).abs() < 1e-14);
        let inv = lu.inverse();
        let want = [0.6, -0.2, -0.2, 0.4];
        for (a, b) in inv.iter().zip(want) {
            assert!((a - b).abs() < 1e-15);
        }
        // Pivoting: [[0,1],[1,0]] has det −1.
        assert!((det(vec![0.0, 1.0, 1.0, 0.0], 2) + 1.0).abs() < 1e-15);
    }
}
