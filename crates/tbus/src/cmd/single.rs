//! `tbus linear` and `tbus mbs`: one model, one CSV file.

use crate::cli::{Common, LinearArgs, MbsArgs};
use crate::error::{CliError, Result};
use crate::models;
use study::Scenario;

/// `tbus linear [--params FILE] [--out FILE]`.
pub fn linear(sc: &Scenario, c: &Common, a: &LinearArgs) -> Result<String> {
    let params = models::linear_params(c, a.params.as_deref())?;
    let model = models::linear_model(&params)?;
    crate::checks::stable(&models::linear_modes(&model), "linear 7-DOF model")?;
    models::check_road(&models::vehicle(c)?, sc, &model.tyres())?;
    let rows = if a.outputs.outputs.is_empty() {
        // Written block by block as it is computed: memory does not grow with --t-end.
        models::stream_linear_csv(&model, sc, &a.out)?
    } else {
        let layout = trolleybus::channels::Layout::new(&models::vehicle(c)?)
            .map_err(CliError::model("output channels"))?;
        let names = crate::cmd::outputs::refs(&a.outputs.outputs);
        let h = models::linear_channels(&model, &layout, sc, &names)?;
        // Written row by row from the history, never built as text.
        let mut file = crate::output::StreamFile::create(&a.out)?;
        let names: Vec<&str> = h.names.iter().map(String::as_str).collect();
        crate::history::write_csv(&h, &names, &mut file).map_err(|source| CliError::Write {
            path: a.out.clone(),
            source,
        })?;
        file.finish()?;
        h.len()
    };
    Ok(format!(
        "linear 7-DOF model ({}): {} samples over {} s at {} km/h on {}: wrote {}",
        a.params
            .as_ref()
            .map_or("derived from the vehicle data".to_string(), |p| p
                .display()
                .to_string()),
        rows,
        sc.t_end,
        sc.speed_kmh,
        sc.track_source,
        a.out.display()
    ))
}

/// `tbus mbs [--variant V | --model FILE] [--out FILE]`.
pub fn mbs(sc: &Scenario, c: &Common, a: &MbsArgs) -> Result<String> {
    if a.model.is_some() && !a.outputs.outputs.is_empty() {
        return Err(CliError::Option {
            name: "outputs",
            reason:
                "applies to the trolleybus variants; a --model file's columns are its own outputs"
                    .into(),
        });
    }
    let mut facts = String::new();
    let (rows, last, what) = match &a.model {
        Some(p) => {
            // Written as it is computed: memory does not grow with --t-end.
            let mut file = crate::output::StreamFile::create(&a.out)?;
            let (mut rows, mut last) = (0usize, 0.0);
            let mut line = String::new();
            let run = models::mbs_file_rows(p, sc, a.equilibrium, |r| match r {
                models::FileRow::Header(names) => {
                    file.append(crate::history::csv_header(names).as_bytes())
                }
                models::FileRow::Values(t, row) => {
                    line.clear();
                    crate::history::push_csv_row(&mut line, t, row);
                    rows += 1;
                    last = t;
                    file.append(line.as_bytes())
                }
            })?;
            file.finish_with_head(&crate::provenance::csv_comment())?;
            let s = &run.stats;
            let lift = run.events.iter().filter(|e| e.2 < 0).count();
            facts = format!(
                "\n  integrator: {} steps ({} rejected), {} right-hand sides, {} breakpoints\n  tyre events: {} lift-offs, {} touchdowns",
                s.steps,
                s.rejected,
                s.rhs_evals,
                s.breakpoints,
                lift,
                run.events.len() - lift
            );
            for (t, tyre, dir) in run.events.iter().take(20) {
                facts += &format!(
                    "\n    t = {t:.6} s: tyre {tyre} {}",
                    if *dir < 0 {
                        "lifts off"
                    } else {
                        "touches down"
                    }
                );
            }
            if run.events.len() > 20 {
                facts += &format!("\n    … and {} more", run.events.len() - 20);
            }
            if let Some(r) = run.equilibrium_residual {
                facts += &format!("\n  started from static equilibrium (residual {r:.2e} N)");
            }
            (rows, last, p.display().to_string())
        }
        None => {
            let data = models::vehicle(c)?;
            let v = models::variant(a.variant);
            let tb = models::trolleybus_model(&data, v)?;
            models::check_road(&data, sc, &tb.road_tyres())?;
            crate::checks::memory(
                sc,
                crate::checks::STREAM_BYTES_PER_SAMPLE,
                "the 29-body run",
            )?;
            // Written as it is computed: memory does not grow with --t-end.
            let names = crate::cmd::outputs::refs(&a.outputs.outputs);
            let (rows, last) = models::stream_trolleybus_csv(&tb, sc, &names, &a.out)?;
            (rows, last, format!("29-body trolleybus, {v:?}"))
        }
    };
    Ok(format!(
        "multibody model ({what}): {rows} samples over {last} s at {} km/h on {}: wrote {}{facts}",
        sc.speed_kmh,
        sc.track_source,
        a.out.display()
    ))
}
