//! The PSD of generated ISO 8608 roads matches the class within a statistical
//! tolerance derived from the number of averages.
//!
//! Estimator: Welch's method, written here independently of the generator —
//! Hann-windowed segments of 256 samples at Δx = 0.1 m (segment 25.6 m, bin width
//! Δn = 1/25.6 cycles/m), 50 % overlap, mean removed, direct DFT, one-sided density
//! P(n_j) = 2·Δx·|Σ w_m x_m e^{−2πi jm/N}|² / Σ w_m². It is compared with the
//! target Gd(n) = Gd(n0)·(n/n0)^−w evaluated independently of the crate.

use road::{Iso8608Class, Profile, RandomIso8608Params, RandomRoad, Shape};

const DX: f64 = 0.1;
const SEG: usize = 256;
const SAMPLES: usize = 4096;
const SEEDS: u64 = 8;

/// Welch one-sided PSD of `x`, bins 0..SEG/2.
fn welch(x: &[f64]) -> Vec<f64> {
    let w: Vec<f64> = (0..SEG)
        .map(|m| 0.5 - 0.5 * (std::f64::consts::TAU * m as f64 / SEG as f64).cos())
        .collect();
    let w2: f64 = w.iter().map(|v| v * v).sum();
    let (cs, sn): (Vec<f64>, Vec<f64>) = (0..SEG)
        .map(|k| (std::f64::consts::TAU * k as f64 / SEG as f64).sin_cos())
        .map(|(s, c)| (c, -s))
        .unzip();
    let mut acc = vec![0.0; SEG / 2];
    let mut count = 0;
    let mut start = 0;
    while start + SEG <= x.len() {
        let seg = &x[start..start + SEG];
        let mean = seg.iter().sum::<f64>() / SEG as f64;
        for (j, a) in acc.iter_mut().enumerate().skip(1) {
            let (mut re, mut im) = (0.0, 0.0);
            for m in 0..SEG {
                let k = (j * m) % SEG; // e^{−2πi jm/N} from the table
                let v = w[m] * (seg[m] - mean);
                re += v * cs[k];
                im += v * sn[k];
            }
            *a += 2.0 * DX * (re * re + im * im) / w2;
        }
        count += 1;
        start += SEG / 2;
    }
    acc.iter().map(|a| a / count as f64).collect()
}

fn check_class(class: Iso8608Class, gd_n0_expected: f64, seed_base: u64) {
    let n_seg = (SAMPLES - SEG) / (SEG / 2) + 1; // 31 segments per road
    let dn = 1.0 / (SEG as f64 * DX);
    let mut ratio = vec![0.0; SEG / 2];
    for seed in 0..SEEDS {
        let p = RandomIso8608Params::class(class, SAMPLES as f64 * DX, seed_base + seed);
        let road = Shape::RandomIso8608(RandomRoad::new(p).unwrap());
        let x: Vec<f64> = (0..SAMPLES).map(|k| road.sample(k as f64 * DX).h).collect();
        let psd = welch(&x);
        for j in 1..SEG / 2 {
            let n = j as f64 * dn;
            // ISO 8608 target, written out: Gd(n0)·(n/0.1)^−2.
            ratio[j] += psd[j] / (gd_n0_expected * (n / 0.1).powi(-2)) / SEEDS as f64;
        }
    }
    // Bands away from the generated band's ends (0.011 and 2.83 cycles/m) and from the
    // lowest bins, where the Hann window's smoothing of a steep n^-2 spectrum biases
    // the estimate: at ≥ 13 bins the bias is ≈ 3·σ_W²/j² ≤ 1 % (σ_W² ≈ 0.5 bin²).
    for (lo, hi) in [(0.5, 1.0), (1.0, 2.0), (0.5, 2.5)] {
        let bins: Vec<usize> = (1..SEG / 2)
            .filter(|&j| (j as f64 * dn) >= lo && (j as f64 * dn) < hi)
            .collect();
        let mean = bins.iter().map(|&j| ratio[j]).sum::<f64>() / bins.len() as f64;
        // Each Welch bin of one segment is ≈ Gd·χ²₂/2 (relative std 1). Averages:
        // SEEDS roads × ≈ 0.94·n_seg effectively independent overlapped Hann segments
        // × bins/2 (adjacent Hann bins are correlated). 4σ plus the 1 % window bias.
        // (Random phases with fixed amplitudes scatter less than Gaussian noise, so
        // this bound is conservative.)
        let m = SEEDS as f64 * 0.94 * n_seg as f64 * (bins.len() as f64 / 2.0);
        let tol = 4.0 / m.sqrt() + 0.01;
        eprintln!("class {class:?} [{lo}, {hi}) cycles/m: PSD/Gd = {mean:.4} ± {tol:.4}");
        assert!(
            (mean - 1.0).abs() < tol,
            "class {class:?}, band [{lo}, {hi}) cycles/m: mean PSD/Gd = {mean:.4}, tolerance {tol:.4}"
        );
    }
}

#[test]
fn class_a_psd_matches_iso8608() {
    check_class(Iso8608Class::A, 16e-6, 1000);
}

#[test]
fn class_d_psd_matches_iso8608() {
    check_class(Iso8608Class::D, 1024e-6, 2000);
}

#[test]
fn class_centres_are_16e_6_times_powers_of_4() {
    let expect = [
        16.0, 64.0, 256.0, 1024.0, 4096.0, 16384.0, 65536.0, 262144.0,
    ];
    for (c, e) in Iso8608Class::ALL.iter().zip(expect) {
        // Exact powers of two times 16e-6: one rounding.
        assert!((c.gd_n0() / (e * 1e-6) - 1.0).abs() < 1e-15);
    }
    assert_eq!(Iso8608Class::from_letter("h"), Some(Iso8608Class::H));
    assert_eq!(Iso8608Class::from_letter("I"), None);
}

#[test]
fn the_seed_reproduces_the_road() {
    let p = RandomIso8608Params::class(Iso8608Class::B, 50.0, 42);
    let a = RandomRoad::new(p.clone()).unwrap();
    let b = RandomRoad::new(p.clone()).unwrap();
    assert_eq!(a, b);
    let mut q = p;
    q.seed = 43;
    let c = RandomRoad::new(q).unwrap();
    assert!((a.sample(10.0).h - c.sample(10.0).h).abs() > 0.0);
}
