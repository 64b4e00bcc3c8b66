//! `tbus`: runs the trolleybus vertical-dynamics study and its companions.
//!
//! `tbus` alone (or `cargo run --release` at the workspace root) reproduces section 4
//! of Polach et al. (2009) on the embedded defaults — ŠKODA 21 Tr reference data,
//! the ŠKODA VÝZKUM test track, 40 km/h — with the linear analytical 7-DOF model
//! (`linear7`) and the nonlinear 29-body model (`trolleybus` on `mbs`), and writes
//! CSV histories, SVG plots in the layout of the paper's figures 6–9, and
//! `report.md`/`report.json` with the paper's conclusions recomputed.
//!
//! Every failure prints one line `tbus: error: …` on stderr and exits with status 1,
//! the argument parser's errors included; an interrupt (SIGINT, SIGTERM, SIGHUP)
//! exits with status 130 after removing the run's temporaries. A closed stdout pipe
//! (`tbus modes | head`) ends the program quietly with status 0. Outputs are checked
//! (never an input file or a device), locked against a second run, and published
//! whole (see `output`), so a failed run leaves no partial output.

use clap::Parser;

use tbus::cli::Cli;
use tbus::{error, interrupt, note, one_line, run};

/// Prints `text` on stdout. A closed pipe (`tbus modes | head`) is not an error:
/// the reader wanted no more, and the program ends quietly with status 0.
fn print_stdout(text: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match writeln!(out, "{text}").and_then(|_| out.flush()) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => std::process::exit(0),
        Err(e) => {
            note(&format!("tbus: error: cannot write to stdout: {e}"));
            std::process::exit(1);
        }
    }
}

/// clap's own error (unknown option, bad value) as one line: its message and tips,
/// without the usage block.
fn clap_one_line(e: &clap::Error) -> String {
    let text = e.render().to_string();
    let parts: Vec<&str> = text
        .lines()
        .map(str::trim)
        .filter(|l| {
            !l.is_empty() && !l.starts_with("Usage:") && !l.starts_with("For more information")
        })
        .collect();
    let msg = parts.join("; ");
    let msg = msg.strip_prefix("error: ").unwrap_or(&msg);
    format!("tbus: error: {msg} (see tbus --help)")
}

fn main() -> std::process::ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            return match e.kind() {
                ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
                    print_stdout(e.render().to_string().trim_end());
                    std::process::ExitCode::SUCCESS
                }
                _ => {
                    note(&clap_one_line(&e));
                    std::process::ExitCode::FAILURE
                }
            };
        }
    };
    interrupt::install();
    // A panic is a bug, but the user still gets one line (and the location to
    // report); RUST_BACKTRACE=1 shows the usual message and backtrace as well.
    static PANIC: std::sync::Mutex<Option<String>> = std::sync::Mutex::new(None);
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if std::env::var_os("RUST_BACKTRACE").is_some_and(|v| v != "0") {
            default_hook(info);
        }
        let at = info
            .location()
            .map_or(String::new(), |l| format!("at {}:{}: ", l.file(), l.line()));
        let what = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_default();
        if let Ok(mut p) = PANIC.lock() {
            p.get_or_insert(format!(
                "internal error{at}: {what} (a bug: please report it)"
            ));
        }
    }));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run(cli)));
    let result = result.unwrap_or_else(|_| {
        let msg = PANIC
            .lock()
            .ok()
            .and_then(|p| p.clone())
            .unwrap_or_else(|| "a panic (a bug: please report it)".into());
        Err(error::CliError::Model {
            context: "internal error".into(),
            reason: msg,
        })
    });
    match result {
        Ok(summary) => {
            if !summary.is_empty() {
                print_stdout(summary.trim_end());
            }
            std::process::ExitCode::SUCCESS
        }
        Err(e) => {
            note(&format!("tbus: error: {}", one_line(&e.to_string())));
            std::process::ExitCode::FAILURE
        }
    }
}
