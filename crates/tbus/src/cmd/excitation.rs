//! `tbus excitation`: the per-tyre excitation of the passage as CSV.

use crate::cli::ExcitationArgs;
use crate::error::Result;
use crate::history::History;
use study::Scenario;

/// The excitation history: columns `h_<tyre>` (m) and `hd_<tyre>` (m/s) for
/// every tyre of the passage, after `t` (s), at the scenario's output times.
pub fn history(sc: &Scenario, tyres: Vec<road::Tyre>) -> Result<History> {
    let p = sc.passage(tyres)?;
    let mut names = Vec::new();
    for t in p.tyres() {
        names.push(format!("h_{}", t.name));
    }
    for t in p.tyres() {
        names.push(format!("hd_{}", t.name));
    }
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let mut h = History::new(&refs);
    let n = p.tyres().len();
    let mut row = vec![0.0; 2 * n];
    for t in sc.grid().iter() {
        for i in 0..n {
            let e = p.excitation(i, t);
            row[i] = e.h;
            row[n + i] = e.hd;
        }
        h.push(t, &row);
    }
    Ok(h)
}

/// `tbus excitation`: [`history`] written to `--out`.
pub fn run(sc: &Scenario, tyres: Vec<road::Tyre>, args: &ExcitationArgs) -> Result<String> {
    let n = tyres.len();
    let h = history(sc, tyres)?;
    crate::output::write_atomic(&args.out, crate::history::to_csv(&h).as_bytes())?;
    Ok(format!(
        "excitation of {n} tyres, {} samples at {} Hz over {} s, {} km/h on {}: wrote {}",
        h.len(),
        sc.sample_rate,
        sc.t_end,
        sc.speed_kmh,
        sc.track_source,
        args.out.display()
    ))
}
