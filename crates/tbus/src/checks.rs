//! Plausibility checks of a run's inputs and results, with the element and time
//! named. Conditions that make a result meaningless are errors; the ones that only
//! limit its fidelity are warnings ([`crate::warn`]).
//!
//! | check | error | warning |
//! |---|---|---|
//! | road height under a tyre (relative to its radius R) | ≥ R: point contact cannot represent it | > [`HEIGHT_WARN`]·R |
//! | road slope under a tyre | – | > [`SLOPE_WARN`] (steeper than 45°) or a vertical face (h jumps) |
//! | an obstacle no tyre reaches (laterally, or beyond the run) | – | always |
//! | the shortest road wavelength at the output rate | – | fewer than [`SAMPLES_PER_WAVE`] samples per period |
//! | a road that ends with a profile (table, random road) before the run ends | – | always, with where and when it ends |
//! | unstable mode at equilibrium (Re λ > 0) | in every run | in `tbus modes` |
//! | memory a run holds (study: its histories; influence: one history per thread; mbs: only its times) | more than is available | more than 1 GB |
//!
//! The multibody engine and the vehicle model refuse motion beyond their range on
//! their own (`mbs::MbsError::NearSingularAngle`, `trolleybus::TrolleybusError::OutsideEnvelope`).

use road::{Passage, Track};

use crate::error::{CliError, Result};
use crate::warn::warn;
use study::ModeRow;
use study::Scenario;

/// Road height under a tyre, as a fraction of its radius, above which point contact
/// is a coarse model (a rigid-wheel envelope would bridge the obstacle's shape).
pub const HEIGHT_WARN: f64 = 0.25;
/// Road slope |dh/dx| above which point contact is a coarse model (45°).
pub const SLOPE_WARN: f64 = 1.0;
/// Fewest output samples per period of the shortest road wavelength at the run's
/// speed before the output under-resolves it (at 10 samples a sine's sampled peak
/// is within 5 % of the true one).
pub const SAMPLES_PER_WAVE: f64 = 10.0;

fn model_error(context: &str, reason: String) -> CliError {
    CliError::Model {
        context: context.into(),
        reason,
    }
}

/// Checks the road under the tyres of `passage` (radius `radii[i]` of tyre i, m)
/// over the run: heights and slopes against the tyre size, obstacles that no tyre
/// reaches, and wavelengths against the output rate.
pub fn road(sc: &Scenario, passage: &Passage, radii: &[f64]) -> Result<()> {
    let times = sc.grid();
    let t_end = sc.t_end;
    // Per kind of warning, the tyres it concerns with the worst value and time:
    // one line per kind, not one per tyre.
    let (mut high, mut faces, mut steep) = (Vec::new(), Vec::new(), Vec::new());
    for (i, tyre) in passage.tyres().iter().enumerate() {
        let r = radii.get(i).copied().unwrap_or(f64::INFINITY);
        let mut worst_h = (0.0f64, 0.0f64);
        let mut worst_slope = (0.0f64, 0.0f64);
        let mut consider = |t: f64, e: road::Excitation| {
            if e.h.abs() > worst_h.0.abs() {
                worst_h = (e.h, t);
            }
            let slope = e.hd / sc.speed;
            if slope.abs() > worst_slope.0.abs() {
                worst_slope = (slope, t);
            }
        };
        for t in times.iter() {
            consider(t, passage.excitation(i, t));
        }
        let mut jump: Option<(f64, f64)> = None;
        for &b in passage.breakpoints(i) {
            if !(0.0..=t_end).contains(&b) {
                continue;
            }
            let (before, after) = (
                passage.excitation_before(i, b),
                passage.excitation_after(i, b),
            );
            consider(b, before);
            consider(b, after);
            let dh = after.h - before.h;
            if dh.abs() > 1e-9 && jump.is_none_or(|j| dh.abs() > j.0.abs()) {
                jump = Some((dh, b));
            }
        }
        let name = &tyre.name;
        if worst_h.0.abs() >= r {
            return Err(model_error(
                &sc.track_source,
                format!(
                    "the road under tyre {name} reaches h = {:.3} m at t = {:.3} s, at least the tyre's radius {r:.3} m: \
                     point contact cannot represent an obstacle that size",
                    worst_h.0, worst_h.1
                ),
            ));
        }
        if worst_h.0.abs() > HEIGHT_WARN * r {
            high.push((name.clone(), worst_h.0, worst_h.1, r));
        }
        if let Some((dh, t)) = jump {
            faces.push((name.clone(), dh, t));
        } else if worst_slope.0.abs() > SLOPE_WARN {
            steep.push((name.clone(), worst_slope.0, worst_slope.1));
        }
    }
    let names = |v: Vec<&String>| v.into_iter().cloned().collect::<Vec<_>>().join(", ");
    if let Some(w) = high.iter().max_by(|a, b| a.1.abs().total_cmp(&b.1.abs())) {
        warn(format!(
            "the road under tyre(s) {} rises above {HEIGHT_WARN} of the tyre radius (worst: tyre {}, h = {:.3} m \
             at t = {:.3} s, radius {:.3} m): point contact is a coarse model of such an obstacle",
            names(high.iter().map(|h| &h.0).collect()),
            w.0,
            w.1,
            w.2,
            w.3
        ));
    }
    if let Some(w) = faces.iter().max_by(|a, b| a.1.abs().total_cmp(&b.1.abs())) {
        warn(format!(
            "the road under tyre(s) {} has a vertical face (worst: tyre {}, h jumps by {:.4} m at t = {:.3} s): \
             point contact follows it instantly, a real tyre rolls over the edge",
            names(faces.iter().map(|h| &h.0).collect()),
            w.0,
            w.1,
            w.2
        ));
    }
    if let Some(w) = steep.iter().max_by(|a, b| a.1.abs().total_cmp(&b.1.abs())) {
        warn(format!(
            "the road under tyre(s) {} is steeper than 45° (worst: tyre {}, slope {:.2} at t = {:.3} s): \
             point contact is a coarse model there",
            names(steep.iter().map(|h| &h.0).collect()),
            w.0,
            w.1,
            w.2
        ));
    }
    unreached(sc, passage)?;
    wavelengths(sc, passage.track());
    profile_end(sc, passage);
    Ok(())
}

/// Warns when the road ends with a profile (a measured or tabulated table, an
/// ISO 8608 random road) before the run does: from there on the tyres roll on
/// flat road, which is rarely what a run over a profile means. A road that ends
/// with discrete obstacles (the paper's track) is followed by flat road by
/// design.
fn profile_end(sc: &Scenario, passage: &Passage) {
    // The end of the whole road, if what ends last there is a profile (a table or
    // a random road; obstacles after a profile keep the road going).
    let last = passage
        .track()
        .obstacles
        .iter()
        .max_by(|a, b| a.road_support().1.total_cmp(&b.road_support().1));
    let Some(last) = last else {
        return;
    };
    if !matches!(
        last.shape,
        road::Shape::Tabulated(_) | road::Shape::RandomIso8608(_)
    ) {
        return;
    }
    let x_end = last.road_support().1;
    // The rearmost tyre leaves the profile last.
    let behind = passage.tyres().iter().map(|t| t.offset).fold(0.0, f64::max);
    let t_off = passage.motion().time_at(x_end + behind);
    if t_off.is_finite() && t_off < sc.t_end {
        warn(format!(
            "the road profile ends at x = {x_end:.2} m, which the last tyre passes at t = {t_off:.3} s: \
             the last {:.3} s of the {} s run are on flat road (shorten --t-end or lengthen the profile)",
            sc.t_end - t_off,
            sc.t_end
        ));
    }
}

/// Warns about every obstacle that no tyre runs over during the run
/// (`road::Passage::unreached`).
fn unreached(sc: &Scenario, passage: &Passage) -> Result<()> {
    let track = passage.track();
    for (k, why) in passage.unreached(0.0, sc.t_end) {
        let ob = &track.obstacles[k];
        let (x0, x1) = ob.road_support();
        let why = match why {
            road::Unreached::Lateral => "no tyre runs on its lateral position".to_string(),
            road::Unreached::AfterRun { last_tyre_end, .. } => format!(
                "the run ends first (at t = {} s the foremost tyre has reached x = {last_tyre_end:.2} m)",
                sc.t_end
            ),
            road::Unreached::BeforeRun {
                first_tyre_start, ..
            } => format!("it ends before the rearmost tyre starts (x = {first_tyre_start:.2} m)"),
            _ => "no tyre crosses it".to_string(),
        };
        warn(format!(
            "obstacle {k} ({}, x = {x0:.2}…{x1:.2} m) is reached by no tyre: {why}",
            ob.shape.type_name()
        ));
    }
    Ok(())
}

/// Warns when the output rate resolves a profile's shortest wavelength
/// (`road::Shape::shortest_scale`: a waviness, an ISO 8608 road's 1/n_max) with
/// fewer than [`SAMPLES_PER_WAVE`] samples per period (aliased below 2).
fn wavelengths(sc: &Scenario, track: &Track) {
    for (k, ob) in track.obstacles.iter().enumerate() {
        let scale = ob.shape.shortest_scale();
        if scale.kind != road::ScaleKind::Wavelength {
            continue;
        }
        let l = scale.length;
        let f = scale.frequency_at(sc.speed);
        let per_period = scale.samples_per_scale(sc.speed, sc.sample_rate);
        if per_period < SAMPLES_PER_WAVE {
            let how = if per_period < 2.0 {
                "aliased"
            } else {
                "under-resolved"
            };
            warn(format!(
                "obstacle {k} ({}) has wavelength {l:.3} m, {f:.1} Hz at {} km/h: the output at {} Hz \
                 has {per_period:.1} samples per period ({how}; use --sample-rate ≥ {:.0})",
                ob.shape.type_name(),
                sc.speed_kmh,
                sc.sample_rate,
                (SAMPLES_PER_WAVE * f).ceil()
            ));
        }
    }
}

/// Memory `tbus study` holds per output sample (bytes): none that grows, since
/// both models stream their rows into the CSVs and the bounded accumulators
/// (`study::StudyPass`, `html::PageRecorder`) and the output times are a grid
/// computed on demand. Measured with `/usr/bin/time -f %M tbus study --t-end T`:
/// 106.9 MB at 80 s, 105.8 MB at 160 s, 107.6 MB at 320 s (bounded); 4 bytes a
/// sample keeps the estimate above that noise.
pub const STUDY_BYTES_PER_SAMPLE: f64 = 4.0;

/// Memory a 29-body run collected into a history holds per output sample
/// (bytes): ≈ 30 columns of 8 bytes and the copy of the paper's columns
/// (`tbus influence`, one per thread).
pub const RUN_BYTES_PER_SAMPLE: f64 = 0.4e3;

/// Memory a streamed run (`tbus mbs`, written to its CSV as it is computed)
/// holds per output sample (bytes): none that grows (the output times are a
/// grid computed on demand). Measured: 8.9 MB peak at `--t-end 20` and 8.6 MB at
/// `--t-end 40`; 4 bytes a sample keeps the estimate above that noise.
pub const STREAM_BYTES_PER_SAMPLE: f64 = 4.0;

/// Above this a run warns (bytes).
pub const MEMORY_WARN: f64 = 1e9;

/// Warns before a run whose output record would hold more than
/// [`MEMORY_WARN`] at `bytes_per_sample`, and refuses one that would need
/// more than the memory available now (`MemAvailable` of `/proc/meminfo`,
/// where there is one). `what` names the run in the message.
pub fn memory(sc: &Scenario, bytes_per_sample: f64, what: &str) -> Result<()> {
    let samples = sc.samples() as f64;
    let need = samples * bytes_per_sample;
    let gb = need / 1e9;
    if let Some(avail) = available_memory()
        && need > 0.8 * avail
    {
        return Err(CliError::Option {
            name: "t-end",
            reason: format!(
                "{} s at {} Hz is {samples} samples: {what} would hold about {gb:.1} GB, \
                 more than the {:.1} GB available; shorten --t-end or lower --sample-rate",
                sc.t_end,
                sc.sample_rate,
                avail / 1e9
            ),
        });
    }
    if need > MEMORY_WARN {
        warn(format!(
            "{} s at {} Hz is {samples} samples: {what} will hold about {gb:.1} GB in memory",
            sc.t_end, sc.sample_rate
        ));
    }
    Ok(())
}

/// `MemAvailable` (bytes) from `/proc/meminfo`, if the system has one.
fn available_memory() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0)
}

/// The first unstable mode (Re λ > 0: damping ratio below zero) of a model, if any.
pub fn unstable(modes: &[ModeRow]) -> Option<&ModeRow> {
    // A stable root has ζ ≥ 0; round-off of an undamped mode stays within 1e-9.
    modes.iter().find(|m| m.damping_ratio < -1e-9)
}

/// Refuses a run of a model with an unstable equilibrium.
pub fn stable(modes: &[ModeRow], model: &str) -> Result<()> {
    match unstable(modes) {
        Some(m) => Err(model_error(
            model,
            format!(
                "unstable mode at static equilibrium ({:.3} Hz, ζ = {:.3}, dominated by {}): \
                 the response grows without bound; check the data (centre-of-gravity heights, stiffnesses)",
                m.frequency_hz, m.damping_ratio, m.dominant
            ),
        )),
        None => Ok(()),
    }
}
