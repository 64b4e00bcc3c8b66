//! `tbus` (library): the program behind the `tbus` command line, which runs the trolleybus vertical-dynamics study and its companions.
//!
//! `tbus` alone (or `cargo run --release` at the workspace root) reproduces section 4
//! of Polach et al. (2009) on the embedded defaults — ŠKODA 21 Tr reference data,
//! the ŠKODA VÝZKUM test track, 40 km/h — with the linear analytical 7-DOF model
//! (`linear7`) and the nonlinear 29-body model (`trolleybus` on `mbs`), and writes
//! CSV histories, SVG plots in the layout of the paper's figures 6–9, and
//! `report.md`/`report.json` with the paper's conclusions recomputed, and
//! `report.html`, one self-contained page with interactive plots of every channel
//! and the 29-body model moving in 3D (`html`; `tbus report RUN_DIR` rebuilds it).
//!
//! Every failure prints one line `tbus: error: …` on stderr and exits with status 1,
//! the argument parser's errors included; an interrupt (SIGINT, SIGTERM, SIGHUP)
//! exits with status 130 after removing the run's temporaries. A closed stdout pipe
//! (`tbus modes | head`) ends the program quietly with status 0. Outputs are checked
//! (never an input file or a device), locked against a second run, and published
//! whole (see `output`), so a failed run leaves no partial output.

//!
//! The binary (`src/main.rs`) only parses the arguments and maps the result to an
//! exit status; everything it runs is here, so the Python bindings (`crates/tbus-py`)
//! drive the same code paths as the command line and get identical results. The
//! modules are the program's internals, not a stable API; the study's scenario,
//! metrics and the paper's conclusions are the documented library `study`, which
//! this program calls.

#[doc(hidden)]
pub mod checks;
#[doc(hidden)]
pub mod cli;
#[doc(hidden)]
pub mod cmd;
#[doc(hidden)]
pub mod error;
#[cfg(test)]
pub mod fuzz;
#[doc(hidden)]
pub mod history;
#[doc(hidden)]
pub mod html;
#[doc(hidden)]
pub mod inputs;
#[doc(hidden)]
pub mod interrupt;
#[doc(hidden)]
pub mod models;
#[doc(hidden)]
pub mod output;
#[doc(hidden)]
pub mod progress;
#[doc(hidden)]
pub mod provenance;
#[doc(hidden)]
pub mod report;
#[doc(hidden)]
pub mod scenario;
#[doc(hidden)]
pub mod svg;
#[doc(hidden)]
pub mod uncertainty;
#[doc(hidden)]
pub mod warn;

use crate::cli::{Cli, Command, StudyArgs};
use crate::error::Result;
use crate::output::OutKind;

/// Runs one parsed command line; the text returned is what the program prints.
pub fn run(cli: Cli) -> Result<String> {
    let inputs = inputs::files(&cli);
    provenance::init(&inputs, inputs::embedded(&cli));
    let command = match (cli.command, &cli.out) {
        (None, out) => Command::Study(StudyArgs {
            out: out.clone().unwrap_or_else(|| "out".into()),
            outputs: Default::default(),
        }),
        (Some(_), Some(out)) => {
            return Err(error::CliError::Option {
                name: "out",
                reason: format!(
                    "{} given before the subcommand: that --out belongs to the default \
                     study only; give it after the subcommand",
                    out.display()
                ),
            });
        }
        (Some(c), None) => c,
    };
    let report_out = match &command {
        Command::Report(a) => Some(
            a.out
                .clone()
                .unwrap_or_else(|| a.run_dir.join("report.html")),
        ),
        _ => None,
    };
    // The output is checked and locked before anything is computed.
    let out = match &command {
        Command::Study(a) => Some((&a.out, OutKind::Dir)),
        Command::Linear(a) => Some((&a.out, OutKind::File)),
        Command::Mbs(a) => Some((&a.out, OutKind::File)),
        Command::Excitation(a) => Some((&a.out, OutKind::File)),
        Command::Sweep(a) => Some((a.out_file(), OutKind::File)),
        Command::Psd(a) => Some((&a.out, OutKind::File)),
        Command::Spectral(a) => Some((&a.out, OutKind::File)),
        Command::Frf(a) => Some((&a.out, OutKind::File)),
        Command::Uncertainty(a) => Some((&a.out, OutKind::Dir)),
        Command::Influence(a) => a.out.as_ref().map(|o| (o, OutKind::File)),
        Command::Report(_) => report_out.as_ref().map(|o| (o, OutKind::File)),
        Command::Modes(_) | Command::Compare(_) | Command::Outputs(_) => None,
    };
    let _lock = match out {
        Some((path, kind)) => {
            output::check_out(path, kind, &inputs)?;
            Some(output::lock_out(path)?)
        }
        None => None,
    };
    let sc = || scenario::from_common(&cli.common);
    match &command {
        Command::Study(a) => cmd::study::run(&sc()?, &cli.common, a),
        Command::Linear(a) => cmd::single::linear(&sc()?, &cli.common, a),
        Command::Mbs(a) => cmd::single::mbs(&sc()?, &cli.common, a),
        Command::Excitation(a) => {
            let sc = sc()?;
            let tyres = models::tyres(&cli.common)?;
            cmd::excitation::run(&sc, tyres, a)
        }
        Command::Modes(a) => cmd::modes::run(&cli.common, a),
        // `compare` reads its own files and needs no scenario.
        Command::Compare(a) => cmd::compare::run(a),
        Command::Influence(a) => cmd::influence::run(&sc()?, &cli.common, a),
        Command::Sweep(a) => cmd::sweep::run(&sc()?, &cli.common, a),
        Command::Outputs(a) => cmd::outputs::run(&cli.common, a),
        Command::Psd(a) => cmd::psd::run(a),
        Command::Spectral(a) => cmd::spectral::spectral(&cli.common, a),
        Command::Frf(a) => cmd::spectral::frf(&cli.common, a),
        Command::Report(a) => {
            let out = report_out.unwrap_or_default();
            let page = html::from_run_dir(&a.run_dir, &cli.common)?;
            output::write_atomic(&out, page.as_bytes())?;
            Ok(format!("wrote {}", out.display()))
        }
        Command::Uncertainty(a) => cmd::uncertainty::run(&sc()?, &cli.common, a),
    }
}

/// Prints a line on stderr; a closed stderr is ignored (never a panic).
pub fn note(line: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr().lock(), "{line}");
}

/// A message on one line. A wrapped parser error (TOML's shows the offending line
/// and a caret under it) keeps its position line and its reason, joined by `: `;
/// the quoted source lines (`2 | x = …`, `  |     ^`) are left out.
pub fn one_line(msg: &str) -> String {
    let is_snippet = |l: &str| {
        let t = l.trim_start();
        let digits = t.trim_start_matches(|c: char| c.is_ascii_digit());
        t.starts_with('|') || (digits.len() < t.len() && digits.trim_start().starts_with('|'))
    };
    let parts: Vec<&str> = msg
        .lines()
        .filter(|l| !is_snippet(l))
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect();
    parts.join(": ")
}
