//! `tbus spectral` (stationary response of the 7-DOF model to an ISO 8608 road,
//! from its exact H(iω), no time simulation) and `tbus frf` (the
//! transmissibility per metre of road height of the 7-DOF model and/or of the
//! 29-body model linearised about static equilibrium, `trolleybus::frf`, as CSV
//! and a log-log SVG).

use std::fmt::Write as _;

use serde::Serialize;

use crate::cli::{Common, FrfArgs, FrfModels, SpectralArgs};
use crate::error::{CliError, Result};
use crate::models;

const COORDS: [(&str, &str); 7] = [
    ("phi", "rad"),
    ("theta", "rad"),
    ("z", "m"),
    ("z1", "m"),
    ("z2", "m"),
    ("z3", "m"),
    ("phi3", "rad"),
];

/// The ISO 8608 class of a letter A–H.
fn class(s: &str) -> Result<road::iso8608::Iso8608Class> {
    use road::iso8608::Iso8608Class as K;
    Ok(match s.trim().to_ascii_uppercase().as_str() {
        "A" => K::A,
        "B" => K::B,
        "C" => K::C,
        "D" => K::D,
        "E" => K::E,
        "F" => K::F,
        "G" => K::G,
        "H" => K::H,
        _ => {
            return Err(CliError::Option {
                name: "class",
                reason: format!("`{s}` is not an ISO 8608 road class (A–H)"),
            });
        }
    })
}

/// The model, its layout and the body points (relative to the sprung CoG) of
/// the acceleration channels.
fn model(c: &Common) -> Result<(linear7::Model, trolleybus::channels::Layout)> {
    let data = models::vehicle(c)?;
    let params = models::derive_params(&data)?;
    let layout =
        trolleybus::channels::Layout::new(&data).map_err(CliError::model("output channels"))?;
    Ok((models::linear_model(&params)?, layout))
}

fn points(m: &linear7::Model, layout: &trolleybus::channels::Layout) -> Vec<(String, f64, f64)> {
    let (cx, cy) = (m.params.cog_x, m.params.cog_y);
    layout
        .points
        .iter()
        .map(|p| (p.name.clone(), p.position[0] - cx, p.position[1] - cy))
        .collect()
}

/// tbus's name and unit of a linear7 spectral channel (its own name where
/// tbus has none). Element forces and deflections are the dynamic parts.
fn rename(name: &str, layout: &trolleybus::channels::Layout) -> (String, String) {
    for t in &layout.tyres {
        if name == format!("{} force", t.linear7) {
            return (format!("tyre_{}_force", t.name), "N".into());
        }
    }
    for s in &layout.springs {
        if name == format!("{} force", s.linear7) {
            return (format!("spring_{}_force", s.name), "N".into());
        }
        if name == format!("{} deflection", s.linear7) {
            return (format!("spring_{}_travel", s.name), "m".into());
        }
    }
    for d in &layout.dampers {
        if name == format!("{} force", d.linear7) {
            return (format!("damper_{}_force", d.name), "N".into());
        }
    }
    let base = name.trim_end_matches('\'');
    let primes = name.len() - base.len();
    if let Some((_, u)) = COORDS.iter().find(|(c, _)| *c == base) {
        let unit = match primes {
            0 => u.to_string(),
            1 => format!("{u}/s"),
            _ => format!("{u}/s²"),
        };
        return (name.to_string(), unit);
    }
    let unit = if name.ends_with(" force") { "N" } else { "m" };
    (name.to_string(), unit.into())
}

/// One channel of `tbus spectral --json`.
#[derive(Debug, Serialize)]
struct Row {
    name: String,
    unit: String,
    rms: f64,
    /// ISO 2631-1 Wk-weighted RMS (m/s²) of a vertical acceleration.
    #[serde(skip_serializing_if = "Option::is_none")]
    a_w: Option<f64>,
}

/// `tbus spectral --class C [--n-min --n-max --waviness --points] [--json] [--out FILE]`.
pub fn spectral(c: &Common, a: &SpectralArgs) -> Result<String> {
    let k = class(&a.class)?;
    for (name, v) in [
        ("n-min", a.n_min),
        ("n-max", a.n_max),
        ("waviness", a.waviness),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(CliError::Option {
                name: match name {
                    "n-min" => "n-min",
                    "n-max" => "n-max",
                    _ => "waviness",
                },
                reason: format!("{v} must be finite and positive"),
            });
        }
    }
    if a.n_min >= a.n_max {
        return Err(CliError::Option {
            name: "n-min",
            reason: format!(
                "{} cycles/m must be below --n-max {} cycles/m",
                a.n_min, a.n_max
            ),
        });
    }
    if a.points < 2 {
        return Err(CliError::Option {
            name: "points",
            reason: format!("{} frequencies: at least 2 needed", a.points),
        });
    }
    let sc = crate::scenario::from_common(c)?;
    let (m, layout) = model(c)?;
    let pts = points(&m, &layout);
    let road = linear7::RoadPsd {
        gd_n0: k.gd_n0(),
        waviness: a.waviness,
        n_min: a.n_min,
        n_max: a.n_max,
    };
    let xy: Vec<(f64, f64)> = pts.iter().map(|p| (p.1, p.2)).collect();
    let s = m
        .road_spectra(&road, sc.speed, a.points, &xy)
        .map_err(CliError::model("7-DOF road spectra"))?;
    // linear7 names a point after its coordinates (two points may coincide in
    // the 7-DOF model); the points are the last 2·len channels (value,
    // acceleration) in request order.
    let first_point = s.channels.len() - 2 * pts.len();
    let mut rows = Vec::with_capacity(s.channels.len());
    for (i, ch) in s.channels.iter().enumerate() {
        let (name, unit) = if i >= first_point {
            let (p, acc) = ((i - first_point) / 2, (i - first_point) % 2 == 1);
            if acc {
                (format!("{}_az", pts[p].0), "m/s²".to_string())
            } else {
                (format!("{}_z", pts[p].0), "m".to_string())
            }
        } else {
            rename(&ch.name, &layout)
        };
        let a_w = if name.ends_with("_az") || name == "z''" {
            Some(
                ride::weighted_rms_from_psd(&s.f, &ch.psd, ride::Weighting::Wk)
                    .map_err(CliError::model(format!("Wk-weighted RMS of {name}")))?,
            )
        } else {
            None
        };
        rows.push(Row {
            name,
            unit,
            rms: ch.rms,
            a_w,
        });
    }
    let lin_psd: Vec<&[f64]> = s.channels.iter().map(|c| c.psd.as_slice()).collect();
    let non = match a.model {
        FrfModels::Linear => None,
        FrfModels::Nonlinear | FrfModels::Both => {
            Some(nonlinear_spectra(c, sc.speed, &s.f, &s.road)?)
        }
    };
    // (title, column prefix, rows, PSDs) per model asked for.
    let mut parts: Vec<SpectralPart> = Vec::new();
    let both = matches!(a.model, FrfModels::Both);
    if !matches!(a.model, FrfModels::Nonlinear) {
        parts.push((
            "7-DOF model",
            if both { "linear_" } else { "" },
            &rows,
            lin_psd,
        ));
    }
    if let Some((nrows, npsd)) = &non {
        parts.push((
            "29-body model linearised",
            if both { "nonlinear_" } else { "" },
            nrows,
            npsd.iter().map(Vec::as_slice).collect(),
        ));
    }
    let what = match a.model {
        FrfModels::Linear => "7-DOF",
        FrfModels::Nonlinear => {
            "linearised 29-body (static equilibrium, tyres in contact, damper tables at the mean of their two slopes at zero rate)"
        }
        FrfModels::Both => {
            "7-DOF (columns linear_*) and linearised 29-body (columns nonlinear_*; static equilibrium, tyres in contact, damper tables at the mean of their two slopes at zero rate)"
        }
    };
    let mut csv = crate::provenance::csv_comment();
    let _ = writeln!(
        csv,
        "# {what} stationary response, ISO 8608 class {} (Gd(n0) = {} m³, n0 = 0.1 /m, w = {}, n {}–{} /m) at {} km/h; both tracks independent, rear tyres delayed by wheelbase/v; one-sided PSDs in unit²/Hz (road: m²/Hz); element forces and deflections are the dynamic parts",
        a.class.trim().to_ascii_uppercase(),
        road.gd_n0,
        a.waviness,
        a.n_min,
        a.n_max,
        sc.speed_kmh
    );
    csv += "f,road";
    for (_, prefix, rs, _) in &parts {
        for r in rs.iter() {
            let _ = write!(csv, ",{prefix}{}", r.name);
        }
    }
    csv.push('\n');
    for (i, f) in s.f.iter().enumerate() {
        let _ = write!(csv, "{f},{}", s.road[i]);
        for (_, _, _, psds) in &parts {
            for p in psds {
                let _ = write!(csv, ",{}", p[i]);
            }
        }
        csv.push('\n');
    }
    let svg_path = svg_beside(&a.out, a.svg.as_ref());
    let accs: Vec<Vec<FrfColumn>> = parts
        .iter()
        .map(|(_, _, rs, psds)| {
            rs.iter()
                .zip(psds)
                .filter(|(r, _)| r.name.ends_with("_az"))
                .map(|(r, p)| {
                    let psd = p
                        .iter()
                        .map(|&p| num_complex::Complex::new(p, 0.0))
                        .collect();
                    (r.name.clone(), r.unit.clone(), psd)
                })
                .collect()
        })
        .collect();
    let panels: Vec<(&str, &[FrfColumn])> = parts
        .iter()
        .zip(&accs)
        .map(|(p, acc)| (p.0, acc.as_slice()))
        .collect();
    let svg = log_log_svg(
        &s.f,
        &panels,
        &format!(
            "PSD of vertical accelerations, ISO 8608 class {} at {} km/h",
            a.class.trim().to_ascii_uppercase(),
            sc.speed_kmh
        ),
        "log10 PSD ((m/s²)²/Hz)",
    );
    crate::output::write_atomic(&a.out, csv.as_bytes())?;
    crate::output::write_atomic(&svg_path, svg.as_bytes())?;
    if a.json {
        let mut v = serde_json::json!({
            "class": a.class.trim().to_ascii_uppercase(),
            "gd_n0_m3": road.gd_n0,
            "waviness": a.waviness,
            "n_min_per_m": a.n_min,
            "n_max_per_m": a.n_max,
            "speed_kmh": sc.speed_kmh,
            "frequencies": s.f.len(),
            "f_min_hz": s.f[0],
            "f_max_hz": s.f[s.f.len() - 1],
            "channels": parts[0].2,
            "psd_csv": a.out.display().to_string(),
            "psd_svg": svg_path.display().to_string(),
        });
        if both && let Some((nrows, _)) = &non {
            v["nonlinear_channels"] = serde_json::json!(nrows);
        }
        return serde_json::to_string_pretty(&v).map_err(CliError::model("JSON"));
    }
    let mut out = String::new();
    for (title, _, rs, _) in &parts {
        let w = rs.iter().map(|r| r.name.len()).max().unwrap_or(7).max(7);
        let _ = write!(
            out,
            "{title} on an ISO 8608 class {} road at {} km/h ({} frequencies, {:.4}–{:.3} Hz): RMS of every channel; a_w = ISO 2631-1 Wk-weighted RMS\n{:<w$}  {:<7}  {:>12}  {:>12}\n",
            a.class.trim().to_ascii_uppercase(),
            sc.speed_kmh,
            s.f.len(),
            s.f[0],
            s.f[s.f.len() - 1],
            "channel",
            "unit",
            "RMS",
            "a_w (m/s²)"
        );
        for r in rs.iter() {
            let _ = writeln!(
                out,
                "{:<w$}  {:<7}  {:>12.5e}  {:>12}",
                r.name,
                r.unit,
                r.rms,
                r.a_w.map_or(String::new(), |x| format!("{x:.5}"))
            );
        }
    }
    let _ = write!(
        out,
        "wrote PSDs to {} and {}",
        a.out.display(),
        svg_path.display()
    );
    Ok(out)
}

/// The linearised 29-body model's PSDs of every channel on the grid `f` for
/// the road PSD `g` under every tyre, with their rows (RMS by the trapezoidal
/// rule in ln f as `linear7::spectral`, Wk-weighted RMS of the accelerations).
fn nonlinear_spectra(
    c: &Common,
    speed: f64,
    f: &[f64],
    g: &[f64],
) -> Result<(Vec<Row>, Vec<Vec<f64>>)> {
    let data = models::vehicle(c)?;
    let tb = models::trolleybus_model(&data, trolleybus::Variant::Nonlinear)?;
    let lin = tb
        .linearise()
        .map_err(CliError::model("linearised 29-body model"))?;
    let (chans, psd) = lin
        .road_spectra(&["all"], speed, f, g)
        .map_err(CliError::model("linearised 29-body road spectra"))?;
    let n = f.len();
    let dl = (f[n - 1] / f[0]).ln() / (n - 1) as f64;
    let mut rows = Vec::with_capacity(chans.len());
    for (ch, p) in chans.iter().zip(&psd) {
        let ms: f64 = p
            .iter()
            .zip(f)
            .enumerate()
            .map(|(k, (p, f))| {
                let end = if k == 0 || k == n - 1 { 0.5 } else { 1.0 };
                end * dl * f * p
            })
            .sum();
        let a_w = if ch.name.ends_with("_az") {
            Some(
                ride::weighted_rms_from_psd(f, p, ride::Weighting::Wk)
                    .map_err(CliError::model(format!("Wk-weighted RMS of {}", ch.name)))?,
            )
        } else {
            None
        };
        rows.push(Row {
            name: ch.name.clone(),
            unit: ch.unit.to_string(),
            rms: ms.sqrt(),
            a_w,
        });
    }
    Ok((rows, psd))
}

/// One model's part of `tbus spectral`: title, column prefix, rows, PSDs.
type SpectralPart<'a> = (&'a str, &'a str, &'a [Row], Vec<&'a [f64]>);

/// `svg` if given, else `out` with the extension `.svg` (`.svg` appended if
/// `out` already has it).
fn svg_beside(out: &std::path::Path, svg: Option<&std::path::PathBuf>) -> std::path::PathBuf {
    match svg {
        Some(p) => p.clone(),
        None if out.extension().is_some_and(|e| e == "svg") => {
            let mut p = out.to_path_buf().into_os_string();
            p.push(".svg");
            p.into()
        }
        None => out.with_extension("svg"),
    }
}

/// One transmissibility column: name, unit, H on the frequency grid.
type FrfColumn = (String, String, Vec<num_complex::Complex<f64>>);

/// The index of `tyre:NAME` among `names`, or the one-line error listing them.
fn input_tyre(n: &str, names: &[&str]) -> Result<usize> {
    names
        .iter()
        .position(|t| *t == n)
        .ok_or_else(|| CliError::Option {
            name: "input",
            reason: format!("no tyre `{n}`; the tyres are {}", names.join(", ")),
        })
}

/// `in-phase`, `anti-phase` or `tyre:NAME` checked against the tyre names.
fn check_input(s: &str, names: &[&str]) -> Result<()> {
    match s {
        "in-phase" | "anti-phase" => Ok(()),
        s => match s.strip_prefix("tyre:") {
            Some(n) => input_tyre(n, names).map(|_| ()),
            None => Err(CliError::Option {
                name: "input",
                reason: format!("`{s}`: expected in-phase, anti-phase or tyre:NAME"),
            }),
        },
    }
}

/// The 7-DOF model's transmissibilities: the 7 coordinates (rad/m, m/m), the
/// body points' vertical accelerations ((m/s²)/m: −ω²·H of their
/// displacement) and the tyre forces (N/m, dynamic part).
fn linear_frf(c: &Common, input: &str, speed: f64, freqs: &[f64]) -> Result<Vec<FrfColumn>> {
    let (m, layout) = model(c)?;
    let tyres = m.tyres();
    let names: Vec<&str> = tyres.iter().map(|t| t.name.as_str()).collect();
    check_input(input, &names)?;
    let input = match input {
        "in-phase" => linear7::RoadInput::InPhase,
        "anti-phase" => linear7::RoadInput::AntiPhase,
        s => linear7::RoadInput::Tyre(input_tyre(&s["tyre:".len()..], &names)?),
    };
    let mut outs: Vec<(String, String, linear7::Output, bool)> = COORDS
        .iter()
        .enumerate()
        .map(|(j, (n, u))| {
            (
                n.to_string(),
                format!("{u}/m"),
                linear7::Output::Coordinate(j),
                false,
            )
        })
        .collect();
    for (n, x, y) in points(&m, &layout) {
        outs.push((
            format!("{n}_az"),
            "(m/s²)/m".into(),
            linear7::Output::Point { x, y },
            true,
        ));
    }
    for t in &layout.tyres {
        let e = m.element_index(&t.linear7).ok_or_else(|| CliError::Model {
            context: "7-DOF model".into(),
            reason: format!("no element `{}`", t.linear7),
        })?;
        outs.push((
            format!("tyre_{}_force", t.name),
            "N/m".into(),
            linear7::Output::Force(e),
            false,
        ));
    }
    let mut cols = Vec::with_capacity(outs.len());
    for (name, unit, o, acc) in outs {
        let mut h = Vec::with_capacity(freqs.len());
        for f in freqs {
            let w2 = (std::f64::consts::TAU * f).powi(2);
            let v = m
                .transmissibility(o, input, speed, *f)
                .map_err(CliError::model(format!("transmissibility of {name}")))?;
            h.push(if acc { -v * w2 } else { v });
        }
        cols.push((name, unit, h));
    }
    Ok(cols)
}

/// The linearised 29-body model's transmissibilities of every channel
/// (`trolleybus::frf`; units per metre of road height).
fn nonlinear_frf(c: &Common, input: &str, speed: f64, freqs: &[f64]) -> Result<Vec<FrfColumn>> {
    let data = models::vehicle(c)?;
    let tb = models::trolleybus_model(&data, trolleybus::Variant::Nonlinear)?;
    let lin = tb
        .linearise()
        .map_err(CliError::model("linearised 29-body model"))?;
    let names: Vec<&str> = lin.tyres().iter().map(|t| t.name.as_str()).collect();
    check_input(input, &names)?;
    let input = match input {
        "in-phase" => trolleybus::frf::FrfInput::InPhase,
        "anti-phase" => trolleybus::frf::FrfInput::AntiPhase,
        s => trolleybus::frf::FrfInput::Tyre(input_tyre(&s["tyre:".len()..], &names)?),
    };
    let frf = lin
        .transmissibility(&["all"], input, speed, freqs)
        .map_err(CliError::model("linearised 29-body transmissibility"))?;
    Ok(frf
        .channels
        .into_iter()
        .zip(frf.h)
        .map(|(ch, h)| (ch.name, format!("({})/m", ch.unit), h))
        .collect())
}

/// Local maxima of a curve: the largest value within ±8 grid points and at
/// least 1.2× the lowest value on each side within ±n/8 points (so that
/// ripples of a flat curve are not marked), as frequencies (Hz).
fn peaks(f: &[f64], mag: &[f64]) -> Vec<f64> {
    let n = mag.len();
    let w = (n / 8).max(2);
    let mut out = Vec::new();
    for k in 1..n.saturating_sub(1) {
        let (lo, hi) = (k.saturating_sub(8), (k + 8).min(n - 1));
        if (lo..=hi).any(|j| mag[j] > mag[k]) {
            continue;
        }
        let min = |r: std::ops::Range<usize>| mag[r].iter().copied().fold(f64::INFINITY, f64::min);
        let left = min(k.saturating_sub(w)..k);
        let right = min(k + 1..(k + 1 + w).min(n));
        if mag[k] >= 1.2 * left.max(right) {
            out.push(f[k]);
        }
    }
    out
}

/// A log-log SVG of the vertical accelerations' |H| (or PSD), one panel per
/// model, the peaks of any plotted curve (the resonances; with in-phase or anti-phase
/// input also the maxima of the wheelbase filter) shaded and listed in the
/// panel title.
fn log_log_svg(
    freqs: &[f64],
    models: &[(&str, &[FrfColumn])],
    title: &str,
    y_label: &str,
) -> String {
    use crate::svg::{Band, Figure, Panel, Series};
    const COLORS: [&str; 6] = [
        "black", "#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#8c564b",
    ];
    let lf: Vec<f64> = freqs.iter().map(|f| f.log10()).collect();
    let mut panels = Vec::new();
    for (title, cols) in models {
        let acc: Vec<&FrfColumn> = cols.iter().filter(|c| c.0.ends_with("_az")).collect();
        let mut res: Vec<f64> = Vec::new();
        let mut series = Vec::new();
        for (j, (name, _, h)) in acc.iter().enumerate() {
            let mag: Vec<f64> = h.iter().map(|c| c.norm()).collect();
            for p in peaks(freqs, &mag) {
                if !res.iter().any(|r| (p / r - 1.0).abs() < 0.05) {
                    res.push(p);
                }
            }
            series.push(Series {
                name: name.clone(),
                t: &lf,
                v: mag.iter().map(|m| m.max(1e-300).log10()).collect(),
                color: COLORS[j % COLORS.len()],
                dashed: j >= COLORS.len(),
            });
        }
        res.sort_by(f64::total_cmp);
        let bands = res
            .iter()
            .map(|r| Band {
                t0: r.log10() - 0.004,
                t1: r.log10() + 0.004,
                label: format!("peak of |H| at {r:.3} Hz"),
            })
            .collect();
        // The panel title holds the first peaks only (it does not wrap); every peak
        // is shaded and named in its band's tooltip.
        const LISTED: usize = 7;
        let mut list: Vec<String> = res.iter().take(LISTED).map(|r| format!("{r:.2}")).collect();
        if res.len() > LISTED {
            list.push(format!("… ({} in all)", res.len()));
        }
        panels.push(Panel {
            title: format!("{title}: peaks {} Hz", list.join(", ")),
            series,
            bands,
        });
    }
    Figure {
        title: title.to_string(),
        y_label: y_label.to_string(),
        x_label: "log10 f (Hz)".into(),
        panels,
    }
    .render()
}

/// `tbus frf [--model linear|nonlinear|both] [--input in-phase|anti-phase|tyre:NAME]
/// [--points N] [--out FILE] [--svg FILE]`.
pub fn frf(c: &Common, a: &FrfArgs) -> Result<String> {
    let sc = crate::scenario::from_common(c)?;
    if a.points < 2 {
        return Err(CliError::Option {
            name: "points",
            reason: format!("{} frequencies: at least 2 needed", a.points),
        });
    }
    let (f0, f1) = (0.1_f64, 100.0_f64);
    let n = a.points;
    let freqs: Vec<f64> = (0..n)
        .map(|i| f0 * (f1 / f0).powf(i as f64 / (n - 1) as f64))
        .collect();
    let lin = match a.model {
        FrfModels::Linear | FrfModels::Both => Some(linear_frf(c, &a.input, sc.speed, &freqs)?),
        FrfModels::Nonlinear => None,
    };
    let non = match a.model {
        FrfModels::Nonlinear | FrfModels::Both => {
            Some(nonlinear_frf(c, &a.input, sc.speed, &freqs)?)
        }
        FrfModels::Linear => None,
    };
    let mut parts: Vec<(&str, &str, &[FrfColumn])> = Vec::new();
    let both = lin.is_some() && non.is_some();
    if let Some(l) = &lin {
        parts.push((if both { "linear_" } else { "" }, "7-DOF model", l));
    }
    if let Some(nl) = &non {
        parts.push((
            if both { "nonlinear_" } else { "" },
            "29-body model linearised",
            nl,
        ));
    }
    let mut csv = crate::provenance::csv_comment();
    let what = match a.model {
        FrfModels::Linear => "7-DOF",
        FrfModels::Nonlinear => {
            "linearised 29-body (static equilibrium, tyres in contact, damper tables at the mean of their two slopes at zero rate)"
        }
        FrfModels::Both => {
            "7-DOF (columns linear_*) and linearised 29-body (columns nonlinear_*; static equilibrium, tyres in contact, damper tables at the mean of their two slopes at zero rate)"
        }
    };
    let _ = writeln!(
        csv,
        "# {what} transmissibility per metre of road height, input {} at {} km/h (every tyre delayed by its offset/v); |H| in the unit named per channel, phase in degrees (output relative to the road at the front axle)",
        a.input, sc.speed_kmh
    );
    let mut units = String::from("# units: f Hz");
    let mut header = String::from("f");
    let mut total = 0;
    for (prefix, _, cols) in &parts {
        for (name, unit, _) in cols.iter() {
            let _ = write!(units, ", {prefix}{name} {unit}");
            let _ = write!(header, ",{prefix}{name}_mag,{prefix}{name}_phase_deg");
            total += 1;
        }
    }
    let _ = writeln!(csv, "{units}");
    let _ = writeln!(csv, "{header}");
    for (k, f) in freqs.iter().enumerate() {
        let _ = write!(csv, "{f}");
        for (_, _, cols) in &parts {
            for (_, _, h) in cols.iter() {
                let _ = write!(csv, ",{},{}", h[k].norm(), h[k].arg().to_degrees());
            }
        }
        csv.push('\n');
    }
    let svg_path = svg_beside(&a.out, a.svg.as_ref());
    let panels: Vec<(&str, &[FrfColumn])> = parts.iter().map(|p| (p.1, p.2)).collect();
    let svg = log_log_svg(
        &freqs,
        &panels,
        &format!(
            "Transmissibility of vertical accelerations, input {} at {} km/h",
            a.input, sc.speed_kmh
        ),
        "log10 |H| ((m/s²)/m)",
    );
    crate::output::write_atomic(&a.out, csv.as_bytes())?;
    crate::output::write_atomic(&svg_path, svg.as_bytes())?;
    let label = match a.model {
        FrfModels::Linear => "7-DOF",
        FrfModels::Nonlinear => "linearised 29-body",
        FrfModels::Both => "7-DOF and linearised 29-body",
    };
    Ok(format!(
        "frf: {label} transmissibility of {total} channels, input {} at {} km/h, {} frequencies 0.1–100 Hz: wrote {} and {}",
        a.input,
        sc.speed_kmh,
        n,
        a.out.display(),
        svg_path.display()
    ))
}
