//! The estimates over the sample: fractions, distributions, drivers, criterion
//! margins and control-variate means.

use std::collections::BTreeMap;

use trolleybus::uncertainty::Uncertainty;

use super::{CONFIDENCE, Control, Distribution, Drivers, Fraction, Influence, Margin};
use crate::error::{CliError, Result};
use study::{SIMILAR_CORRELATION, SIMILAR_EXTREME_RATIO};

pub(super) fn unit_of(metric: &str) -> &'static str {
    if metric.ends_with("max_abs") {
        "m"
    } else if metric.ends_with("rate") {
        "1/s"
    } else {
        "–"
    }
}

/// The influence of each parameter on `y` (one value per design point, NaN where
/// missing): Spearman over the population rows, Sobol indices over the design.
pub fn drivers(
    entries: &[Uncertainty],
    units: &[Vec<f64>],
    y: &[f64],
    population: &[usize],
    design: Option<&sensitivity::saltelli::Design>,
    bootstrap: usize,
    seed: u64,
) -> Drivers {
    let pop: Vec<usize> = population
        .iter()
        .copied()
        .filter(|&i| y[i].is_finite())
        .collect();
    let yy: Vec<f64> = pop.iter().map(|&i| y[i]).collect();
    let mut parameters: Vec<Influence> = entries
        .iter()
        .enumerate()
        .map(|(k, e)| {
            let x: Vec<f64> = pop.iter().map(|&i| units[i][k]).collect();
            Influence {
                parameter: e.name.clone(),
                spearman: sensitivity::spearman(&x, &yy),
                first: None,
                total: None,
            }
        })
        .collect();
    let mut indices_note = None;
    let mut by_total = false;
    if let Some(d) = design {
        let n = d.n();
        let rows: Vec<usize> = (0..n)
            .filter(|&j| (0..d.k() + 2).all(|m| y[m * n + j].is_finite()))
            .collect();
        match d.indices_ci_rows(y, &rows, CONFIDENCE, bootstrap, seed) {
            Ok(ix) => {
                for (p, (f, t)) in parameters.iter_mut().zip(ix.first.iter().zip(&ix.total)) {
                    p.first = Some(*f);
                    p.total = Some(*t);
                }
                by_total = true;
            }
            Err(e) => {
                indices_note = Some(format!(
                    "no Sobol indices over {} complete base rows of {n}: {e}",
                    rows.len()
                ));
            }
        }
    }
    let score = |p: &Influence| {
        if by_total {
            p.total.map_or(0.0, |t| t.value)
        } else {
            p.spearman.map_or(0.0, f64::abs)
        }
    };
    let mut order: Vec<usize> = (0..parameters.len()).collect();
    order.sort_by(|&a, &b| score(&parameters[b]).total_cmp(&score(&parameters[a])));
    // "Mainly": the largest, and the second if it has at least half its weight;
    // none if even the largest is small (ST < 0.1, |ρ| < 0.2).
    let floor = if by_total { 0.1 } else { 0.2 };
    let mut mainly = Vec::new();
    let mut hinges_on = None;
    if let Some(&top) = order.first() {
        let s0 = score(&parameters[top]);
        if s0 >= floor {
            mainly.push(parameters[top].parameter.clone());
            let s1 = order.get(1).map_or(0.0, |&i| score(&parameters[i]));
            if s1 >= 0.5 * s0 && s1 >= floor {
                mainly.push(parameters[order[1]].parameter.clone());
            }
            // One estimate dominates: ST ≥ 0.5 (half the variance is its own and
            // its interactions), or |ρ| ≥ 0.5, and the next has under half of it.
            if s0 >= 0.5 && s1 < 0.5 * s0 {
                hinges_on = Some(parameters[top].parameter.clone());
            }
        }
    }
    Drivers {
        parameters,
        indices_note,
        mainly,
        hinges_on,
    }
}

pub fn fraction(
    name: &str,
    verdicts: &[Option<Option<bool>>],
    population: &[usize],
    drivers: Drivers,
) -> Result<Fraction> {
    let (mut holds, mut decided, mut undetermined) = (0, 0, 0);
    for &i in population {
        match verdicts[i] {
            Some(Some(h)) => {
                decided += 1;
                holds += usize::from(h);
            }
            Some(None) => undetermined += 1,
            None => {}
        }
    }
    let interval = if decided > 0 {
        Some(
            sensitivity::wilson(holds, decided, CONFIDENCE)
                .map_err(CliError::model("Wilson interval"))?,
        )
    } else {
        None
    };
    let fraction = (decided > 0).then(|| holds as f64 / decided as f64);
    let samples_for_5_points = fraction.map(|p| {
        let z = 1.959_963_984_540_054_f64;
        // n = z² p(1−p) / 0.05² (normal approximation), and at p = 0 or 1 the
        // Wilson interval's width z²/(n + z²) ≤ 0.05, i.e. n ≥ 19 z² (= 73).
        (z * z * p * (1.0 - p) / 0.0025).max(19.0 * z * z).ceil() as usize
    });
    Ok(Fraction {
        name: name.to_string(),
        holds,
        decided,
        undetermined,
        fraction,
        interval,
        samples_for_5_points,
        drivers,
        margin: None,
        control_variate: None,
    })
}

pub(super) fn distribution(
    name: &str,
    y: &[f64],
    population: &[usize],
    drivers: Drivers,
) -> Distribution {
    let mut v: Vec<f64> = population
        .iter()
        .map(|&i| y[i])
        .filter(|x| x.is_finite())
        .collect();
    v.sort_by(f64::total_cmp);
    let q = |p: f64| sensitivity::quantile(&v, p).unwrap_or(f64::NAN);
    let failed_or_missing = population.len() - v.len();
    Distribution {
        name: name.to_string(),
        unit: unit_of(name),
        count: v.len(),
        missing: failed_or_missing,
        min: v.first().copied().unwrap_or(f64::NAN),
        quantiles: [q(0.05), q(0.25), q(0.5), q(0.75), q(0.95)],
        max: v.last().copied().unwrap_or(f64::NAN),
        mean: if v.is_empty() {
            f64::NAN
        } else {
            v.iter().sum::<f64>() / v.len() as f64
        },
        drivers,
        control_variate: None,
    }
}

/// One linear metric as a control: its values over the design (NaN where
/// missing) and over the control sample (finite ones only).
pub(super) struct ControlColumn {
    pub name: String,
    pub paired: Vec<f64>,
    pub sample: Vec<f64>,
}

/// The control-variate estimate of the mean of `y` over the population, with the
/// linear metric most correlated with it (|ρ| over the complete pairs) as the
/// control. `None` without controls, or when no control applies (no variance,
/// fewer than three pairs).
///
/// Choosing the best of eight controls on the same pairs flatters the stated
/// reduction slightly (selection bias of order 1/n); the estimate stays unbiased
/// to O(1/n).
pub(super) fn control(
    y: &[f64],
    population: &[usize],
    controls: &[ControlColumn],
) -> Option<Control> {
    let mut best: Option<Control> = None;
    for c in controls {
        let rows: Vec<usize> = population
            .iter()
            .copied()
            .filter(|&i| y[i].is_finite() && c.paired[i].is_finite())
            .collect();
        let yy: Vec<f64> = rows.iter().map(|&i| y[i]).collect();
        let xx: Vec<f64> = rows.iter().map(|&i| c.paired[i]).collect();
        let Ok((mu, var_mu)) = sensitivity::mean_and_variance_of_mean(&c.sample) else {
            continue;
        };
        let Ok(e) = sensitivity::control_variate(&yy, &xx, mu, var_mu) else {
            continue;
        };
        if best
            .as_ref()
            .is_none_or(|b| e.correlation.abs() > b.estimate.correlation.abs())
        {
            best = Some(Control {
                control: c.name.clone(),
                control_mean: mu,
                control_samples: c.sample.len(),
                estimate: e,
            });
        }
    }
    best
}

/// How a criterion compares its value with its threshold.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Compare {
    /// value > threshold.
    Above,
    /// value ≥ threshold.
    AtLeast,
    /// value < threshold.
    Below,
}

/// One criterion of a conclusion: a label, the metric, how its value is formed,
/// the threshold and the comparison.
#[derive(Debug, Clone)]
pub struct Criterion {
    /// E.g. `z.extreme_ratio > 1`.
    pub label: String,
    /// The metric it tests.
    pub metric: String,
    /// The value's definition.
    pub value: String,
    /// The threshold.
    pub threshold: f64,
    /// The comparison.
    pub compare: Compare,
}

impl Criterion {
    /// The value for one vehicle's metrics (NaN where missing).
    #[must_use]
    pub fn value_of(&self, m: &BTreeMap<String, f64>) -> f64 {
        let get = |k: &str| m.get(k).copied().unwrap_or(f64::NAN);
        match self.value.as_str() {
            v if v.starts_with('|') => (get(&self.metric) - 1.0).abs(),
            v if v.contains(" / ") => {
                let c = self.metric.split('.').next().unwrap_or("");
                get(&format!("{c}.nonlinear_rate")) / get(&format!("{c}.linear_rate"))
            }
            _ => get(&self.metric),
        }
    }

    /// Positive where the criterion passes.
    #[must_use]
    pub fn margin(&self, value: f64) -> f64 {
        match self.compare {
            Compare::Above | Compare::AtLeast => value - self.threshold,
            Compare::Below => self.threshold - value,
        }
    }

    fn passes(&self, value: f64) -> bool {
        match self.compare {
            Compare::Above => value > self.threshold,
            Compare::AtLeast => value >= self.threshold,
            Compare::Below => value < self.threshold,
        }
    }
}

/// The criteria of conclusion `k` (0-based, [`super::CONCLUSIONS`] order), the
/// same tests as [`study::conclusions`] written on the sample's metrics: a
/// conclusion holds when every criterion passes. Decay rates are compared as the
/// ratio nonlinear/linear (the same test for positive rates).
#[must_use]
pub fn criteria(k: usize) -> Vec<Criterion> {
    let ratio = |c: &str, op: Compare, sym: &str| Criterion {
        label: format!("{c}.nonlinear_rate / {c}.linear_rate {sym} 1"),
        metric: format!("{c}.nonlinear_rate"),
        value: format!("{c}.nonlinear_rate / {c}.linear_rate"),
        threshold: 1.0,
        compare: op,
    };
    match k {
        0 => ["z", "z1", "z2", "z3"]
            .iter()
            .map(|c| Criterion {
                label: format!("{c}.extreme_ratio > 1"),
                metric: format!("{c}.extreme_ratio"),
                value: format!("{c}.extreme_ratio"),
                threshold: 1.0,
                compare: Compare::Above,
            })
            .collect(),
        1 => ["z1", "z2", "z3"]
            .iter()
            .map(|c| ratio(c, Compare::Below, "<"))
            .collect(),
        2 => vec![ratio("z", Compare::Above, ">")],
        3 => ["z", "z1", "z2", "z3"]
            .iter()
            .flat_map(|c| {
                [
                    Criterion {
                        label: format!("{c}.correlation ≥ {SIMILAR_CORRELATION}"),
                        metric: format!("{c}.correlation"),
                        value: format!("{c}.correlation"),
                        threshold: SIMILAR_CORRELATION,
                        compare: Compare::AtLeast,
                    },
                    Criterion {
                        label: format!("|{c}.extreme_ratio − 1| < {SIMILAR_EXTREME_RATIO}"),
                        metric: format!("{c}.extreme_ratio"),
                        value: format!("|{c}.extreme_ratio − 1|"),
                        threshold: SIMILAR_EXTREME_RATIO,
                        compare: Compare::Below,
                    },
                ]
            })
            .collect(),
        _ => vec![],
    }
}

/// For a conclusion with the same verdict in every vehicle of `rows` (each
/// vehicle's metrics): when it fails everywhere, the criterion that fails in the
/// most vehicles, and among those by the widest median margin; when it holds
/// everywhere, the criterion with the narrowest smallest margin (closest to
/// failing). `None` without criteria or values.
pub(super) fn deciding_margin(
    k: usize,
    rows: &[&BTreeMap<String, f64>],
    holds: bool,
) -> Option<Margin> {
    let mut best: Option<(Margin, (f64, f64))> = None;
    for c in criteria(k) {
        let mut v: Vec<f64> = rows
            .iter()
            .map(|m| c.value_of(m))
            .filter(|x| x.is_finite())
            .collect();
        if v.is_empty() {
            continue;
        }
        let fails = v.iter().filter(|&&x| !c.passes(x)).count();
        v.sort_by(f64::total_cmp);
        let q = |p: f64| sensitivity::quantile(&v, p).unwrap_or(f64::NAN);
        let value_range = [v[0], q(0.5), v[v.len() - 1]];
        let mut mg: Vec<f64> = v.iter().map(|&x| c.margin(x)).collect();
        mg.sort_by(f64::total_cmp);
        let margin_range = [
            mg[0],
            sensitivity::quantile(&mg, 0.5).unwrap_or(f64::NAN),
            mg[mg.len() - 1],
        ];
        // The key to maximise: failing everywhere → (fails, −median margin);
        // holding everywhere → (−fails, −smallest margin).
        let key = if holds {
            (-(fails as f64), -margin_range[0])
        } else {
            (fails as f64, -margin_range[1])
        };
        let m = Margin {
            criterion: c.label.clone(),
            metric: c.metric.clone(),
            value: c.value.clone(),
            threshold: c.threshold,
            fails,
            of: v.len(),
            value_range,
            margin_range,
        };
        if best
            .as_ref()
            .is_none_or(|(_, b)| key.0 > b.0 || (key.0 == b.0 && key.1 > b.1))
        {
            best = Some((m, key));
        }
    }
    best.map(|(m, _)| m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use trolleybus::uncertainty::{Distribution as Dist, Kind};

    fn entry(name: &str) -> Uncertainty {
        Uncertainty {
            name: name.into(),
            kind: Kind::Factor,
            paths: vec!["x".into()],
            distribution: Dist::Uniform,
            min: 0.5,
            max: 1.5,
            reason: "r".into(),
            settle: Some(format!("a test of {name}")),
        }
    }

    #[test]
    fn an_outcome_driven_by_one_parameter_hinges_on_it() {
        // y = 10·u0 + 0.1·u1 on a Saltelli design: S0 = ST0 ≈ 1, the others ≈ 0
        // (closed form 100/100.01): the driver is found by the indices and by
        // Spearman, and the sentence names the data that would settle it.
        let entries = vec![entry("a"), entry("b"), entry("c")];
        let d = sensitivity::saltelli::Design::new(256, 3, sensitivity::Method::Sobol, 4).unwrap();
        let units = d.points();
        let y: Vec<f64> = units.iter().map(|u| 10.0 * u[0] + 0.1 * u[1]).collect();
        let population: Vec<usize> = (0..512).collect();
        let dr = drivers(&entries, &units, &y, &population, Some(&d), 50, 1);
        assert_eq!(dr.mainly, vec!["a".to_string()]);
        assert_eq!(dr.hinges_on.as_deref(), Some("a"));
        let t = dr.parameters[0].total.unwrap();
        // 256 Sobol rows of a linear function: ST within 0.1 of 1 (the bootstrap
        // interval of the test in `sensitivity` is about ±0.05 at this size).
        assert!((t.value - 1.0).abs() < 0.1, "{t:?}");
        assert!(dr.parameters[0].spearman.unwrap() > 0.99);
        let s = super::super::write::drivers_sentence(&dr, &entries, true);
        assert!(
            s.contains("mainly by a") && s.contains("a test of a"),
            "{s}"
        );
        // Without indices, Spearman decides; a constant outcome names nobody.
        let dr = drivers(
            &entries,
            &units,
            &vec![1.0; y.len()],
            &population,
            None,
            50,
            1,
        );
        assert!(dr.mainly.is_empty() && dr.hinges_on.is_none());
    }

    #[test]
    fn fractions_count_decided_samples_only() {
        let verdicts = vec![
            Some(Some(true)),
            Some(Some(false)),
            Some(None),
            None,
            Some(Some(true)),
        ];
        let d = Drivers {
            parameters: vec![],
            indices_note: None,
            mainly: vec![],
            hinges_on: None,
        };
        let f = fraction("c", &verdicts, &[0, 1, 2, 3, 4], d).unwrap();
        assert_eq!((f.holds, f.decided, f.undetermined), (2, 3, 1));
        assert!((f.fraction.unwrap() - 2.0 / 3.0).abs() < 1e-15);
        let (lo, hi) = f.interval.unwrap();
        assert!(lo < 2.0 / 3.0 && 2.0 / 3.0 < hi);
    }

    fn metrics(pairs: &[(&str, f64)]) -> BTreeMap<String, f64> {
        pairs.iter().map(|(k, v)| ((*k).to_string(), *v)).collect()
    }

    #[test]
    fn a_conclusion_failing_everywhere_names_the_criterion_that_fails_widest() {
        // Conclusion 4 on three vehicles: every correlation passes (0.9 ≥ 0.8); the
        // extreme ratio of z is 3, 4, 6 (|r − 1| = 2, 3, 5 against < 0.5: fails in
        // all three, margins −1.5, −2.5, −4.5), of z1 1.6 in one vehicle only. The
        // named criterion is z's, with median value 3 and median margin −2.5.
        let mk = |rz: f64, r1: f64| {
            let mut m = metrics(&[("z.extreme_ratio", rz), ("z1.extreme_ratio", r1)]);
            for c in ["z", "z1", "z2", "z3"] {
                m.insert(format!("{c}.correlation"), 0.9);
            }
            m.insert("z2.extreme_ratio".into(), 1.1);
            m.insert("z3.extreme_ratio".into(), 1.1);
            m
        };
        let rows = [mk(3.0, 1.2), mk(4.0, 1.6), mk(6.0, 1.1)];
        let refs: Vec<&BTreeMap<String, f64>> = rows.iter().collect();
        let m = deciding_margin(3, &refs, false).unwrap();
        assert_eq!(m.criterion, "|z.extreme_ratio − 1| < 0.5");
        assert_eq!((m.fails, m.of), (3, 3));
        // Exact small numbers: 1e-12 leaves room for rounding only.
        for (got, want) in m.value_range.iter().zip([2.0, 3.0, 5.0]) {
            assert!((got - want).abs() < 1e-12, "{:?}", m.value_range);
        }
        for (got, want) in m.margin_range.iter().zip([-4.5, -2.5, -1.5]) {
            assert!((got - want).abs() < 1e-12, "{:?}", m.margin_range);
        }
        // Holding everywhere (conclusion 1), the narrowest criterion is named:
        // z2's ratio 1.02 is closest to 1.
        let rows = [
            metrics(&[
                ("z.extreme_ratio", 2.0),
                ("z1.extreme_ratio", 1.5),
                ("z2.extreme_ratio", 1.02),
                ("z3.extreme_ratio", 1.3),
            ]),
            metrics(&[
                ("z.extreme_ratio", 3.0),
                ("z1.extreme_ratio", 1.4),
                ("z2.extreme_ratio", 1.2),
                ("z3.extreme_ratio", 1.3),
            ]),
        ];
        let refs: Vec<&BTreeMap<String, f64>> = rows.iter().collect();
        let m = deciding_margin(0, &refs, true).unwrap();
        assert_eq!((m.criterion.as_str(), m.fails), ("z2.extreme_ratio > 1", 0));
        assert!(
            (m.margin_range[0] - 0.02).abs() < 1e-12,
            "{:?}",
            m.margin_range
        );
    }

    #[test]
    fn the_criteria_decide_as_the_report_does() {
        // Criterion by criterion against the definitions of report::conclusions:
        // a decay-rate ratio below 1 is "slower"; correlation 0.8 exactly passes.
        let m = metrics(&[
            ("z1.nonlinear_rate", 1.0),
            ("z1.linear_rate", 2.0),
            ("z.correlation", 0.8),
        ]);
        let c2 = &criteria(1)[0];
        assert!((c2.value_of(&m) - 0.5).abs() < 1e-15 && c2.passes(c2.value_of(&m)));
        let c4 = &criteria(3)[0];
        assert!(c4.passes(c4.value_of(&m)) && c4.margin(c4.value_of(&m)).abs() < 1e-15);
        assert!(criteria(4).is_empty());
    }
}
