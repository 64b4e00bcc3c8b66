//! The estimators against closed-form indices: the Ishigami function
//! (Ishigami & Homma 1990; a = 7, b = 0.1) and a linear additive model.
//!
//! Tolerances come from the estimators' own variance: each index is a mean over
//! the n base rows of one term per row (S_i: f_B (f_ABi − f_A) / V; ST_i:
//! (f_A − f_ABi)² / 2V), so its standard error is about sd(term)/√n. A test allows
//! 4 standard errors (a false failure of a normal estimator has probability
//! 6e-5 per index) and asserts that the standard error itself is small enough for
//! the test to tell the indices apart. For the scrambled Sobol design that bound,
//! which assumes independent rows, is conservative: its error is smaller.

use std::f64::consts::PI;

use sensitivity::{Method, saltelli::Design};

const A: f64 = 7.0;
const B: f64 = 0.1;

fn ishigami(u: &[f64]) -> f64 {
    let x: Vec<f64> = u.iter().map(|v| PI * (2.0 * v - 1.0)).collect();
    x[0].sin() + A * x[1].sin().powi(2) + B * x[2].powi(4) * x[0].sin()
}

/// (S, ST) from the closed form: V1 = ½(1 + bπ⁴/5)², V2 = a²/8, V3 = 0,
/// V13 = 8b²π⁸/225, V = a²/8 + bπ⁴/5 + b²π⁸/18 + ½.
fn ishigami_exact() -> ([f64; 3], [f64; 3]) {
    let v = A * A / 8.0 + B * PI.powi(4) / 5.0 + B * B * PI.powi(8) / 18.0 + 0.5;
    let v1 = 0.5 * (1.0 + B * PI.powi(4) / 5.0).powi(2);
    let v2 = A * A / 8.0;
    let v13 = 8.0 * B * B * PI.powi(8) / 225.0;
    ([v1 / v, v2 / v, 0.0], [(v1 + v13) / v, v2 / v, v13 / v])
}

/// Standard errors of S_i and ST_i by the delta method: an index is a ratio
/// ḡ / V̂ of two row means, whose influence per row j is
/// (g_j − I·v_j) / V with v_j = ½((f_A,j − μ)² + (f_B,j − μ)²), so the
/// variance of the denominator counts too.
fn standard_errors(d: &Design, y: &[f64], variance: f64) -> (Vec<f64>, Vec<f64>) {
    let n = d.n();
    let (fa, fb) = (&y[..n], &y[n..2 * n]);
    let mu = (fa.iter().sum::<f64>() + fb.iter().sum::<f64>()) / (2.0 * n as f64);
    let v: Vec<f64> = (0..n)
        .map(|j| 0.5 * ((fa[j] - mu).powi(2) + (fb[j] - mu).powi(2)))
        .collect();
    let se = |g: Vec<f64>| {
        let index = g.iter().sum::<f64>() / n as f64 / variance;
        let psi: Vec<f64> = (0..n).map(|j| (g[j] - index * v[j]) / variance).collect();
        let m = psi.iter().sum::<f64>() / n as f64;
        let var = psi.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n as f64 - 1.0);
        (var / n as f64).sqrt()
    };
    let mut s = Vec::new();
    let mut st = Vec::new();
    for i in 0..d.k() {
        let fab = &y[(2 + i) * n..(3 + i) * n];
        s.push(se((0..n).map(|j| fb[j] * (fab[j] - fa[j])).collect()));
        st.push(se((0..n).map(|j| 0.5 * (fa[j] - fab[j]).powi(2)).collect()));
    }
    (s, st)
}

#[test]
fn the_published_ishigami_values_are_the_closed_form() {
    // The four-digit values quoted in the literature against the formulas:
    // within their rounding (5e-5).
    let (s, st) = ishigami_exact();
    for (got, want) in s
        .iter()
        .chain(&st)
        .zip([0.3139, 0.4424, 0.0, 0.5576, 0.4424, 0.2437])
    {
        assert!((got - want).abs() < 5e-5, "{got} vs {want}");
    }
}

fn check_ishigami(method: Method, n: usize, seed: u64) {
    let d = Design::new(n, 3, method, seed).unwrap();
    let y: Vec<f64> = d.points().iter().map(|u| ishigami(u)).collect();
    let ix = d.indices(&y).unwrap();
    let (se_s, se_st) = standard_errors(&d, &y, ix.variance);
    let (s, st) = ishigami_exact();
    for i in 0..3 {
        // The bound must separate S1 = 0.314 from S2 = 0.442 and S3 = 0 from ST3 = 0.244.
        assert!(
            se_s[i] < 0.02 && se_st[i] < 0.02,
            "{method:?}: SE {se_s:?} {se_st:?}"
        );
        assert!(
            (ix.first[i] - s[i]).abs() < 4.0 * se_s[i],
            "{method:?} S{}: {} vs {} (SE {})",
            i + 1,
            ix.first[i],
            s[i],
            se_s[i]
        );
        assert!(
            (ix.total[i] - st[i]).abs() < 4.0 * se_st[i],
            "{method:?} ST{}: {} vs {} (SE {})",
            i + 1,
            ix.total[i],
            st[i],
            se_st[i]
        );
    }
}

#[test]
fn ishigami_indices_from_a_latin_hypercube() {
    check_ishigami(Method::Lhs, 8192, 1);
}

#[test]
fn ishigami_indices_from_a_sobol_sequence() {
    check_ishigami(Method::Sobol, 8192, 2);
}

#[test]
fn bootstrap_intervals_have_the_estimators_width() {
    let d = Design::new(4096, 3, Method::Lhs, 5).unwrap();
    let y: Vec<f64> = d.points().iter().map(|u| ishigami(u)).collect();
    let ci = d.indices_ci(&y, 0.95, 400, 9).unwrap();
    let (se_s, se_st) = standard_errors(&d, &y, ci.variance);
    for i in 0..3 {
        for (e, se) in [(ci.first[i], se_s[i]), (ci.total[i], se_st[i])] {
            assert!(e.lo <= e.value && e.value <= e.hi, "{e:?}");
            // The half-width of a 95 % interval is 1.96 SE (delta method) to within
            // 20 % (the percentile's own noise with 400 resamples is about 10 %).
            let half = 0.5 * (e.hi - e.lo);
            assert!(
                (half / (1.96 * se) - 1.0).abs() < 0.2,
                "half-width {half} vs 1.96·SE {}",
                1.96 * se
            );
        }
    }
    assert_eq!(ci.resamples, 400);
}

#[test]
fn bootstrap_intervals_cover_the_exact_indices_at_their_level() {
    // 40 independent designs × 6 indices = 240 intervals at 95 %: the count that
    // covers the exact value is binomial(240, 0.95) for exact intervals, sd 3.4;
    // 4 sd either side (and the bootstrap's small-n shortfall) gives [0.89, 0.995].
    let (s, st) = ishigami_exact();
    let mut covered = 0;
    let mut total = 0;
    for seed in 0..40 {
        let d = Design::new(512, 3, Method::Lhs, 100 + seed).unwrap();
        let y: Vec<f64> = d.points().iter().map(|u| ishigami(u)).collect();
        let ci = d.indices_ci(&y, 0.95, 200, seed).unwrap();
        for i in 0..3 {
            for (e, exact) in [(ci.first[i], s[i]), (ci.total[i], st[i])] {
                total += 1;
                covered += usize::from(e.lo <= exact && exact <= e.hi);
            }
        }
    }
    let rate = covered as f64 / total as f64;
    assert!((0.89..=0.995).contains(&rate), "coverage {rate}");
}

#[test]
fn a_linear_additive_model_has_equal_first_and_total_indices() {
    // y = Σ c_i u_i, u_i uniform on [0, 1): V_i = c_i²/12, S_i = ST_i = c_i² / Σ c².
    let c = [1.0, 2.0, 3.0, 0.0];
    let total: f64 = c.iter().map(|x| x * x).sum();
    let d = Design::new(4096, 4, Method::Sobol, 3).unwrap();
    let y: Vec<f64> = d
        .points()
        .iter()
        .map(|u| u.iter().zip(&c).map(|(a, b)| a * b).sum())
        .collect();
    let ix = d.indices(&y).unwrap();
    let (se_s, se_st) = standard_errors(&d, &y, ix.variance);
    for i in 0..4 {
        let want = c[i] * c[i] / total;
        assert!((ix.first[i] - want).abs() < 4.0 * se_s[i] + 1e-12, "S{i}");
        assert!((ix.total[i] - want).abs() < 4.0 * se_st[i] + 1e-12, "ST{i}");
    }
    // An input with no effect: Jansen's ST is exactly zero (every term is 0).
    assert!(ix.total[3].abs() < 1e-15);
}

#[test]
fn bad_sizes_and_outputs_are_errors() {
    assert!(Design::new(4, 3, Method::Lhs, 0).is_err());
    assert!(Design::new(64, 0, Method::Lhs, 0).is_err());
    assert!(Design::new(64, 200, Method::Sobol, 0).is_err());
    let d = Design::new(16, 2, Method::Lhs, 0).unwrap();
    assert!(d.indices(&[1.0; 5]).is_err());
    let e = d.indices(&vec![2.0; d.runs()]).unwrap_err();
    assert!(e.to_string().contains("does not vary"), "{e}");
    let mut y = vec![1.0; d.runs()];
    y[3] = f64::NAN;
    assert!(d.indices(&y).is_err());
}
