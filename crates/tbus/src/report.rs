//! `report.md`: the study's report ([`study::Report`]) as Markdown, the
//! presentation of the numbers `report.json` holds (mm and mrad, rounded; the
//! tables of modes, metrics, ride comfort and wheel loads, the conclusions).

use study::{ModeRow, Report, STUDY_COLUMNS};

/// The comfort and wheel-load tables of report.md.
fn ride_markdown(r: &Report) -> String {
    let mut s = String::from("\n## Ride comfort (ISO 2631-1)\n\n");
    if let Some(why) = &r.comfort_skipped {
        s += &format!("Not computed: {why}.\n");
    } else {
        s += "Vertical accelerations weighted by Wk (ISO 2631-1 Annex A) over the whole \
              record: a_w and MTVV (1 s running RMS) and peak in m/s², VDV in m/s^1.75; \
              the comfort band is Annex C's for a_w.\n\n\
              | model | channel | a_w | VDV | MTVV | peak | crest factor | comfort |\n\
              |---|---|---|---|---|---|---|---|\n";
        for (model, chans) in &r.comfort {
            for (c, m) in chans {
                s += &format!(
                    "| {model} | {c} | {:.4} | {:.4} | {:.4} | {:.4} | {} | {} |\n",
                    m.a_w,
                    m.vdv,
                    m.mtvv,
                    m.peak,
                    opt(m.crest_factor, 2),
                    m.category
                );
            }
        }
    }
    s += "\n## Wheel loads\n\nForces in kN; DLC = σ_F / F_static; off the road: the \
          nonlinear tyres' time out of contact, the linear (bilateral) tyres' time with \
          F ≤ 0.\n\n\
          | model | tyre | F_static | DLC | min | max | off the road (s) | lift-offs |\n\
          |---|---|---|---|---|---|---|---|\n";
    for (model, tyres) in &r.loads {
        for (t, l) in tyres {
            s += &format!(
                "| {model} | {t} | {:.2} | {:.4} | {:.2} | {:.2} | {:.3} | {} |\n",
                l.static_load / 1e3,
                l.dlc,
                l.min / 1e3,
                l.max / 1e3,
                l.time_off_road,
                l.lift_offs
            );
        }
    }
    s
}

fn mm(x: f64) -> String {
    format!("{:.2}", x * 1e3)
}

fn opt(x: Option<f64>, digits: usize) -> String {
    x.map_or("–".into(), |v| format!("{v:.digits$}"))
}

/// The Markdown report.
pub fn markdown(r: &Report) -> String {
    let mut s = String::new();
    s += "# Trolleybus vertical dynamics: linear 7-DOF vs nonlinear multibody\n\n";
    s += &format!(
        "Track: {}; speed {} km/h; output at {} Hz for {} s. Displacements from static \
         equilibrium, positive up; φ left side up, θ nose down positive. 29-body model \
         integrated by {} at rtol {:e}, atol {:e}.\n\n",
        r.scenario.track,
        r.scenario.speed_kmh,
        r.scenario.sample_rate_hz,
        r.scenario.t_end_s,
        r.scenario.integrator.method,
        r.scenario.integrator.rtol,
        r.scenario.integrator.atol
    );
    s += "Axle passages over the obstacles (s): ";
    s += &r
        .scenario
        .events
        .iter()
        .map(|e| format!("{} {:.3}–{:.3}", e.axle, e.t0, e.t1))
        .collect::<Vec<_>>()
        .join(", ");
    s += "\n\n## Natural modes\n\n";
    let cell = |m: Option<&ModeRow>| {
        m.map_or(" | | ".to_string(), |m| {
            let shape = if m.damped_hz == 0.0 {
                format!("overdamped ({})", m.dominant)
            } else {
                m.dominant.clone()
            };
            format!("{:.3} | {:.3} | {}", m.frequency_hz, m.damping_ratio, shape)
        })
    };
    if r.modes.pairs.is_empty() {
        s += "| # | linear f (Hz) | ζ | shape | nonlinear f (Hz) | ζ | shape |\n|---|---|---|---|---|---|---|\n";
        for i in 0..r.modes.linear.len().max(r.modes.nonlinear.len()) {
            s += &format!(
                "| {} | {} | {} |\n",
                i + 1,
                cell(r.modes.linear.get(i)),
                cell(r.modes.nonlinear.get(i))
            );
        }
    } else {
        s += "Matched by shape: each 7-DOF mode with the 29-body mode whose shape, projected \
              onto the seven coordinates, has the largest modal assurance criterion (MAC, \
              rotations weighted by their lever arms); 29-body modes the seven coordinates \
              barely see are not matched and follow below. An overdamped root (a real pair) \
              has f = |λ|/2π and ζ ≥ 1.\n\n";
        s += "| # | linear f (Hz) | ζ | shape | nonlinear f (Hz) | ζ | shape | MAC |\n|---|---|---|---|---|---|---|---|\n";
        for (i, p) in r.modes.pairs.iter().enumerate() {
            s += &format!(
                "| {} | {} | {} | {} |\n",
                i + 1,
                cell(p.linear.and_then(|k| r.modes.linear.get(k))),
                cell(p.nonlinear.and_then(|k| r.modes.nonlinear.get(k))),
                p.mac.map_or("–".into(), |m| format!("{m:.3}"))
            );
        }
    }
    s += "\n## Metrics\n\nDisplacements in mm, rotations in mrad; σ is the envelope decay rate (1/s), δ the logarithmic decrement.\n\n";
    s += "| coordinate | model | max | t max (s) | min | t min (s) | RMS | σ (1/s) | δ | window (s) |\n|---|---|---|---|---|---|---|---|---|---|\n";
    for c in STUDY_COLUMNS {
        let Some(p) = r.metrics.get(c) else { continue };
        for (name, m) in [("linear", &p.linear), ("nonlinear", &p.nonlinear)] {
            s += &format!(
                "| {c} | {name} | {} | {:.3} | {} | {:.3} | {} | {} | {} | {:.2}–{:.2} |\n",
                mm(m.max),
                m.t_max,
                mm(m.min),
                m.t_min,
                mm(m.rms),
                opt(m.decay.envelope_rate, 3),
                opt(m.decay.log_decrement, 3),
                m.decay.t0,
                m.decay.t1
            );
        }
    }
    s += "\n| coordinate | max abs Δ | RMS Δ | RMS Δ / RMS lin | correlation | shift (s) | extreme ratio |\n|---|---|---|---|---|---|---|\n";
    for c in STUDY_COLUMNS {
        let Some(p) = r.metrics.get(c) else { continue };
        s += &format!(
            "| {c} | {} | {} | {} | {} | {} | {:.3} |\n",
            mm(p.max_abs_diff),
            mm(p.rms_diff),
            opt(p.rel_rms_diff, 3),
            opt(p.correlation, 3),
            opt(p.time_shift, 4),
            p.extreme_ratio
        );
    }
    if !r.warnings.is_empty() {
        s += "\n## Warnings\n\n";
        for w in &r.warnings {
            s += &format!("- {w}\n");
        }
    }
    s += &ride_markdown(r);
    s += "\n## The paper's conclusions, checked on these models\n\n";
    for c in &r.conclusions {
        let verdict = match &c.reason {
            Some(why) => format!("{} ({why})", c.verdict),
            None => c.verdict.to_string(),
        };
        s += &format!(
            "- **{}** — {}  \n  criterion: {}  \n  numbers: {}\n",
            verdict,
            c.statement,
            c.criterion,
            c.numbers
                .iter()
                .map(|(k, v)| format!("{k} = {v:.5e}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    s
}
