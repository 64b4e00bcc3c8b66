//! The dense LU of the implicit integrators (`mbs::ode::lu::Lu`, hand-written,
//! in place, no allocation) against faer's partial-pivoting LU (in place, the
//! scratch allocated once outside the timed loop), on the matrices the
//! integrators factor: `I − sB − s²A` of the half-size Newton form, n = 47 (the
//! stiff chain and the 29-body trolleybus) and n = 7 (the 7-DOF sample), one
//! factorisation plus one solve per iteration (ESDIRK and BDF solve a few times
//! per factorisation, so the factorisation dominates).

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::{MatMut, Par};
use mbs::ode::lu::Lu;

fn main() {
    // The two routes must agree before they are timed (relative 1e-10: both are
    // backward stable with partial pivoting on a well-conditioned matrix).
    for n in SIZES {
        let (a, b) = problem(n);
        let x = hand(&mut Lu::new(n), &a, &b);
        let mut f = Faer::new(n);
        let y = f.run(&a, &b).to_vec();
        let err = x
            .iter()
            .zip(&y)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
        let scale = x.iter().map(|v| v.abs()).fold(0.0, f64::max);
        assert!(err <= 1e-10 * scale, "n = {n}: {err} vs {scale}");
    }
    divan::main();
}

const SIZES: [usize; 2] = [7, 47];

/// A Newton matrix of the stiff-chain kind: `I − sB − s²A` with a tridiagonal
/// stiffness part and a full, smaller damping-coupling part, s = 1e-3.
fn problem(n: usize) -> (Vec<f64>, Vec<f64>) {
    let s = 1e-3;
    let mut a = vec![0.0; n * n];
    for j in 0..n {
        for i in 0..n {
            let k = if i == j {
                -2.0e6
            } else if i.abs_diff(j) == 1 {
                1.0e6
            } else {
                0.0
            };
            let c = -50.0 / (1.0 + i.abs_diff(j) as f64);
            a[i + j * n] = -s * c - s * s * k + if i == j { 1.0 } else { 0.0 };
        }
    }
    let b = (0..n).map(|i| (i as f64 * 0.7).sin()).collect();
    (a, b)
}

fn hand(lu: &mut Lu, a: &[f64], b: &[f64]) -> Vec<f64> {
    lu.matrix_mut().copy_from_slice(a);
    lu.factor_in_place().expect("regular");
    let mut x = b.to_vec();
    lu.solve(&mut x);
    x
}

struct Faer {
    n: usize,
    a: Vec<f64>,
    x: Vec<f64>,
    fwd: Vec<usize>,
    bwd: Vec<usize>,
    mem: MemBuffer,
}

impl Faer {
    fn new(n: usize) -> Self {
        let req = factor::lu_in_place_scratch::<usize, f64>(n, n, Par::Seq, Default::default())
            .or(solve::solve_in_place_scratch::<usize, f64>(n, 1, Par::Seq));
        Self {
            n,
            a: vec![0.0; n * n],
            x: vec![0.0; n],
            fwd: vec![0; n],
            bwd: vec![0; n],
            mem: MemBuffer::new(req),
        }
    }

    fn run(&mut self, a: &[f64], b: &[f64]) -> &[f64] {
        let n = self.n;
        self.a.copy_from_slice(a);
        self.x.copy_from_slice(b);
        let mut m = MatMut::from_column_major_slice_mut(&mut self.a, n, n);
        let (_, perm) = factor::lu_in_place(
            m.as_mut(),
            &mut self.fwd,
            &mut self.bwd,
            Par::Seq,
            MemStack::new(&mut self.mem),
            Default::default(),
        );
        let rhs = MatMut::from_column_major_slice_mut(&mut self.x, n, 1);
        solve::solve_in_place(
            m.as_ref(),
            m.as_ref(),
            perm,
            rhs,
            Par::Seq,
            MemStack::new(&mut self.mem),
        );
        &self.x
    }
}

#[divan::bench(args = SIZES, sample_count = 200)]
fn hand_written(bencher: divan::Bencher, n: usize) {
    let (a, b) = problem(n);
    let mut lu = Lu::new(n);
    let mut x = vec![0.0; n];
    bencher.bench_local(|| {
        lu.matrix_mut().copy_from_slice(&a);
        lu.factor_in_place().expect("regular");
        x.copy_from_slice(&b);
        lu.solve(&mut x);
        divan::black_box(x[0])
    });
}

#[divan::bench(args = SIZES, sample_count = 200)]
fn faer_partial_piv(bencher: divan::Bencher, n: usize) {
    let (a, b) = problem(n);
    let mut f = Faer::new(n);
    bencher.bench_local(|| divan::black_box(f.run(&a, &b)[0]));
}
