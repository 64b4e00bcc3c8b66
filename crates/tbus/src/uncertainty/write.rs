//! The output files: `report.md`, `samples.csv` and the histogram SVGs.

use std::fmt::Write as _;

use trolleybus::uncertainty::Uncertainty;

use super::estimate::unit_of;
use super::{
    CONFIDENCE, Context, Control, Drivers, Fraction, Influence, Margin, Sample, UncertaintyReport,
};

/// A histogram of `values` (already in the plotted unit) as SVG, 20 bins.
pub fn histogram_svg(title: &str, x_label: &str, values: &[f64]) -> String {
    let (w, h, ml, mr, mt, mb) = (560.0, 340.0, 64.0, 16.0, 48.0, 56.0);
    let v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    let mut s = String::new();
    let _ = write!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"{}\" y=\"24\" text-anchor=\"middle\" font-size=\"14\">{}</text>\n",
        w / 2.0,
        crate::svg::escape(title)
    );
    let (pw, ph) = (w - ml - mr, h - mt - mb);
    if v.is_empty() {
        let _ = write!(
            s,
            "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">no values</text>\n</svg>\n",
            w / 2.0,
            h / 2.0
        );
        return s;
    }
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = if hi > lo {
        (lo, hi)
    } else {
        (lo - 0.5 * lo.abs().max(1e-9), hi + 0.5 * hi.abs().max(1e-9))
    };
    let bins = 20;
    let mut counts = vec![0usize; bins];
    for x in &v {
        let b = (((x - lo) / (hi - lo)) * bins as f64).floor() as usize;
        counts[b.min(bins - 1)] += 1;
    }
    let top = counts.iter().copied().max().unwrap_or(1).max(1) as f64;
    let bw = pw / bins as f64;
    for (b, &c) in counts.iter().enumerate() {
        let bh = ph * c as f64 / top;
        let _ = writeln!(
            s,
            "<rect class=\"bin\" data-count=\"{c}\" x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"#1f4e9c\" stroke=\"white\"/>",
            ml + b as f64 * bw,
            mt + ph - bh,
            bw,
            bh
        );
    }
    let _ = writeln!(
        s,
        "<line x1=\"{ml}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"black\"/>",
        mt + ph,
        ml + pw,
        mt + ph
    );
    for t in crate::svg::ticks(lo, hi, 6) {
        let x = ml + (t - lo) / (hi - lo) * pw;
        let _ = writeln!(
            s,
            "<text x=\"{x:.2}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
            mt + ph + 16.0,
            format_g(t)
        );
    }
    let _ = writeln!(
        s,
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
        ml + pw / 2.0,
        h - 12.0,
        crate::svg::escape(x_label)
    );
    let _ = writeln!(
        s,
        "<text x=\"16\" y=\"{}\" transform=\"rotate(-90 16 {})\" text-anchor=\"middle\">vehicles (of {})</text>",
        mt + ph / 2.0,
        mt + ph / 2.0,
        v.len()
    );
    s + "</svg>\n"
}

fn format_g(x: f64) -> String {
    let s = format!("{x:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

/// The value of a metric for the Markdown tables: mm for displacements.
fn shown(metric: &str, x: f64) -> String {
    if metric.ends_with("max_abs") {
        format!("{:.2}", x * 1e3)
    } else {
        format!("{x:.3}")
    }
}

pub(super) fn shown_unit(metric: &str) -> &'static str {
    if metric.ends_with("max_abs") {
        "mm"
    } else {
        unit_of(metric)
    }
}

pub(super) fn drivers_sentence(d: &Drivers, entries: &[Uncertainty], sobol: bool) -> String {
    let mut s = String::new();
    let name_score = |n: &str| {
        let p = d.parameters.iter().find(|p| p.parameter == n);
        match (sobol, p) {
            (true, Some(Influence { total: Some(t), .. })) => {
                format!("{n} (ST = {:.2}, {:.2}–{:.2})", t.value, t.lo, t.hi)
            }
            (_, Some(p)) => format!(
                "{n} (ρ = {})",
                p.spearman.map_or("–".into(), |r| format!("{r:.2}"))
            ),
            _ => n.to_string(),
        }
    };
    if d.mainly.is_empty() {
        s += "no single estimated parameter stands out";
        s += if sobol {
            " (every total index below 0.1)"
        } else {
            " (every rank correlation below 0.2 in size)"
        };
    } else {
        s += "it is decided mainly by ";
        s += &d
            .mainly
            .iter()
            .map(|n| name_score(n))
            .collect::<Vec<_>>()
            .join(" and ");
    }
    if let Some(h) = &d.hinges_on {
        let e = entries.iter().find(|e| &e.name == h);
        s += &format!(
            ". It hinges on this one estimate; {} would settle it",
            e.and_then(|e| e.settle.clone())
                .unwrap_or_else(|| format!("a measurement of `{h}`"))
        );
    }
    if let Some(n) = &d.indices_note {
        s += &format!(" ({n})");
    }
    s
}

/// The Markdown report.
pub fn markdown(r: &UncertaintyReport) -> String {
    let mut s =
        String::from("# Uncertainty of the study: which findings survive the estimated data\n\n");
    let _ = writeln!(
        s,
        "{} vehicles ({} design, seed {}, {}), models: {}; {} failed and left out. \
         The fractions and quantiles are over {} vehicles{}. Intervals are {} %.\n",
        r.runs,
        r.method,
        r.seed,
        if r.sobol_indices {
            format!(
                "Saltelli design of {} base rows × ({} parameters + 2)",
                r.samples,
                r.parameters.len()
            )
        } else {
            format!("{} samples", r.samples)
        },
        r.models,
        r.failed.len(),
        r.population,
        if r.sobol_indices {
            " (the design's rows A and B)"
        } else {
            ""
        },
        CONFIDENCE * 100.0
    );
    s += "## Uncertain parameters\n\n| parameter | kind | distribution | range | items | reason |\n|---|---|---|---|---|---|\n";
    for e in &r.parameters {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {}–{} | {} | {} |",
            e.name,
            format!("{:?}", e.kind).to_lowercase(),
            format!("{:?}", e.distribution).to_lowercase(),
            format_g(e.min),
            format_g(e.max),
            e.paths.join(", "),
            e.reason
        );
    }
    if !r.conclusions.is_empty() {
        s += "\n## The paper's conclusions\n\n";
        for c in &r.conclusions {
            s += &fraction_line(c, &r.parameters, r.sobol_indices);
        }
    }
    if !r.rankings.is_empty() {
        s += "\n## The paper's influence rankings (our top class is the paper's)\n\n";
        for c in &r.rankings {
            s += &fraction_line(c, &r.parameters, r.sobol_indices);
        }
    }
    s += "\n## Headline metrics\n\n| metric | unit | n | missing | min | 5 % | 25 % | median | 75 % | 95 % | max | decided mainly by |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for m in &r.metrics {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            m.name,
            shown_unit(&m.name),
            m.count,
            m.missing,
            shown(&m.name, m.min),
            shown(&m.name, m.quantiles[0]),
            shown(&m.name, m.quantiles[1]),
            shown(&m.name, m.quantiles[2]),
            shown(&m.name, m.quantiles[3]),
            shown(&m.name, m.quantiles[4]),
            shown(&m.name, m.max),
            if m.drivers.mainly.is_empty() {
                "–".to_string()
            } else {
                m.drivers.mainly.join(", ")
            }
        );
    }
    if r.sobol_indices {
        s += "\n## Sobol indices (first order S / total ST, with intervals)\n\n";
        let rows: Vec<(&str, &Drivers)> = r
            .conclusions
            .iter()
            .chain(&r.rankings)
            .map(|c| (c.name.as_str(), &c.drivers))
            .chain(r.metrics.iter().map(|m| (m.name.as_str(), &m.drivers)))
            .collect();
        s += "| outcome |";
        for e in &r.parameters {
            let _ = write!(s, " {} |", e.name);
        }
        s += "\n|---|";
        s += &"---|".repeat(r.parameters.len());
        s += "\n";
        for (name, d) in rows {
            let _ = write!(s, "| {name} |");
            for p in &d.parameters {
                match (p.first, p.total) {
                    (Some(f), Some(t)) => {
                        let _ = write!(
                            s,
                            " {:.2} [{:.2}, {:.2}] / {:.2} [{:.2}, {:.2}] |",
                            f.value, f.lo, f.hi, t.value, t.lo, t.hi
                        );
                    }
                    _ => s += " – |",
                }
            }
            s += "\n";
        }
    }
    let cvs: Vec<(&str, &Control)> = r
        .conclusions
        .iter()
        .filter_map(|c| c.control_variate.as_ref().map(|v| (c.name.as_str(), v)))
        .chain(
            r.metrics
                .iter()
                .filter_map(|m| m.control_variate.as_ref().map(|v| (m.name.as_str(), v))),
        )
        .collect();
    if !cvs.is_empty() {
        let _ = writeln!(
            s,
            "\n## Control variate: the linear model as the control of the means\n\n\
             The mean of each 29-body outcome over the {} paired vehicles, corrected by the linear \
             model's metric most correlated with it, whose mean comes from {} linear-only vehicles \
             ({} failed). Reduction: the variance of the plain mean over that of the corrected one \
             (the same precision from that many times fewer 29-body runs).\n\n\
             | outcome | control | ρ | plain mean ± s.e. | corrected mean ± s.e. | variance reduction |\n|---|---|---|---|---|---|",
            r.population, r.control_samples, r.control_failed
        );
        for (name, c) in cvs {
            let e = &c.estimate;
            let f = |x: f64| shown(name, x);
            let _ = writeln!(
                s,
                "| {name} | {} | {:.3} | {} ± {} | {} ± {} | {:.2} |",
                c.control,
                e.correlation,
                f(e.plain_mean),
                f(e.plain_std_error),
                f(e.mean),
                f(e.std_error),
                e.reduction
            );
        }
    }
    cost(&mut s, r);
    if !r.failed.is_empty() {
        s += "\n## Failed vehicles (left out)\n\n";
        for f in &r.failed {
            let _ = writeln!(s, "- {}: {}", f.index, f.message);
        }
    }
    s
}

fn fraction_line(c: &Fraction, entries: &[Uncertainty], sobol: bool) -> String {
    let constant = c.decided > 0 && (c.holds == 0 || c.holds == c.decided);
    let why = if constant {
        format!(
            "it {} in every sampled vehicle, so no estimate within its range decides it{}",
            if c.holds == 0 { "fails" } else { "holds" },
            c.margin
                .as_ref()
                .map_or(String::new(), |m| margin_sentence(m, c.holds == 0))
        )
    } else {
        drivers_sentence(&c.drivers, entries, sobol)
    };
    match (c.fraction, c.interval) {
        (Some(p), Some((lo, hi))) => format!(
            "- **{}** holds in {:.1} % of plausible vehicles ({:.1}–{:.1} %, {} of {} decided; {} undetermined); {}. \
             About {} vehicles would give ±5 points at this fraction.\n",
            c.name,
            100.0 * p,
            100.0 * lo,
            100.0 * hi,
            c.holds,
            c.decided,
            c.undetermined,
            why,
            c.samples_for_5_points.unwrap_or(0)
        ),
        _ => format!(
            "- **{}**: decided in no vehicle ({} undetermined).\n",
            c.name, c.undetermined
        ),
    }
}

/// The deciding criterion of a verdict that never changes, in words.
fn margin_sentence(m: &Margin, fails: bool) -> String {
    let g = |x: f64| format_g(x);
    if fails {
        format!(
            ". It fails by the widest margin on `{}`, in {} of {} vehicles: `{}` is {}–{} (median {}) against {}, \
             so it misses by {}–{} (median {})",
            m.criterion,
            m.fails,
            m.of,
            m.value,
            g(m.value_range[0]),
            g(m.value_range[2]),
            g(m.value_range[1]),
            g(m.threshold),
            g(-m.margin_range[2]),
            g(-m.margin_range[0]),
            g(-m.margin_range[1])
        )
    } else {
        format!(
            ". Its narrowest criterion is `{}`: `{}` is {}–{} (median {}) against {}, a margin of at least {}",
            m.criterion,
            m.value,
            g(m.value_range[0]),
            g(m.value_range[2]),
            g(m.value_range[1]),
            g(m.threshold),
            g(m.margin_range[0])
        )
    }
}

/// The cost section: time per vehicle and what a stated confidence costs.
fn cost(s: &mut String, r: &UncertaintyReport) {
    let t = |k: &str| r.timing.get(k).copied();
    let Some(per) = t("per_vehicle_s") else {
        return;
    };
    let _ = write!(
        s,
        "\n## Cost\n\n- {} vehicles ({} models): {:.3} s per vehicle and thread (wall clock, on {} threads)",
        r.runs,
        r.models,
        per,
        t("threads").unwrap_or(1.0)
    );
    if let Some(c) = t("per_control_vehicle_s") {
        let _ = write!(
            s,
            "; {} control vehicles, the linear model alone: {:.4} s",
            r.control_samples, c
        );
    }
    let z = sensitivity::normal_quantile(0.5 + CONFIDENCE / 2.0).unwrap_or(1.96);
    // Half-width of the Wilson interval ≈ z √(p(1 − p)/n): the worst case p = ½
    // gives n = z²/(4h²).
    let n_for = |h: f64| (z * z / (4.0 * h * h)).ceil();
    let _ = writeln!(
        s,
        ".\n- A fraction to ±5 points ({:.0} % confidence, any fraction) needs {} vehicles, \
         {:.0} thread-minutes of both models; ±2 points needs {}, {:.0} thread-minutes.",
        CONFIDENCE * 100.0,
        n_for(0.05),
        n_for(0.05) * per / 60.0,
        n_for(0.02),
        n_for(0.02) * per / 60.0
    );
}

/// `samples.csv`: one row per vehicle (parameter values, metrics, verdicts, message).
#[must_use]
pub fn samples_csv(
    ctx: &Context,
    entries: &[Uncertainty],
    metric_names: &[String],
    samples: &[Sample],
) -> String {
    let mut csv = crate::provenance::csv_comment();
    csv += "index,matrix,status";
    for e in entries {
        csv += ",";
        csv += &e.name;
    }
    for m in metric_names {
        csv += ",";
        csv += m;
    }
    if ctx.both {
        for kc in 1..=4 {
            let _ = write!(csv, ",conclusion_{kc}");
        }
    }
    if ctx.rankings {
        for (q, _, _) in crate::cmd::influence::PAPER {
            let _ = write!(csv, ",ranking_{}", q.replace(' ', "_"));
        }
    }
    csv += ",message\n";
    for s in samples {
        let _ = write!(
            csv,
            "{},{},{}",
            s.index,
            s.matrix,
            if s.outcome.is_ok() { "ok" } else { "error" }
        );
        for v in &s.values {
            let _ = write!(csv, ",{v}");
        }
        match &s.outcome {
            Ok(o) => {
                for m in metric_names {
                    let _ = write!(csv, ",{}", o.metrics.get(m).copied().unwrap_or(f64::NAN));
                }
                for v in &o.conclusions {
                    let _ = write!(csv, ",{}", v.map_or("", |h| if h { "1" } else { "0" }));
                }
                for v in &o.rankings {
                    let _ = write!(csv, ",{}", u8::from(*v));
                }
                csv += ",\n";
            }
            Err(m) => {
                let blanks = metric_names.len()
                    + if ctx.both { 4 } else { 0 }
                    + if ctx.rankings { 4 } else { 0 };
                csv += &",".repeat(blanks);
                let _ = writeln!(csv, ",\"{}\"", m.replace('"', "\"\""));
            }
        }
    }
    csv
}
