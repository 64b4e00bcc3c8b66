//! `cargo xtask verify`'s browser step: the default study's `report.html` opened
//! in headless Chromium by `tests/browser/check-report.mjs` (playwright-core from
//! the npm registry driving Debian's `chromium`).
//!
//! The step installs the browser when it is missing (`apt-get install -y
//! chromium`, as root) and the script's one dependency (`npm ci`). Where either
//! cannot be had it is *skipped*, loudly: it prints `SKIPPED: no browser: <reason>`
//! and verify's summary says so — never a silent pass.

use std::path::Path;
use std::process::Command;
use std::time::Instant;

/// What the step did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Outcome {
    /// Every check of the script passed.
    Passed,
    /// No browser (or no Node.js) could be had: the reason.
    Skipped(String),
}

/// The Chromium the script drives.
pub const CHROMIUM: &str = "/usr/bin/chromium";

fn have(cmd: &str) -> bool {
    Command::new(cmd)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

/// Installs Debian's chromium if it is missing; `Err` says why it cannot be had.
fn ensure_chromium() -> Result<(), String> {
    if Path::new(CHROMIUM).exists() {
        return Ok(());
    }
    if !have("apt-get") {
        return Err(format!(
            "{CHROMIUM} is missing and there is no apt-get to install it"
        ));
    }
    println!("xtask: {CHROMIUM} missing: apt-get install -y chromium");
    let ok = |args: &[&str]| {
        Command::new("apt-get")
            .args(args)
            .env("DEBIAN_FRONTEND", "noninteractive")
            .status()
            .is_ok_and(|s| s.success())
    };
    // A stale package list is the usual reason the first attempt fails.
    let installed = ok(&["install", "-y", "chromium"])
        || (ok(&["update"]) && ok(&["install", "-y", "chromium"]));
    if !installed {
        return Err(
            "`apt-get install -y chromium` failed (not root, or no Debian mirror reachable)".into(),
        );
    }
    if Path::new(CHROMIUM).exists() {
        Ok(())
    } else {
        Err(format!(
            "apt-get installed chromium but {CHROMIUM} is not there"
        ))
    }
}

/// Runs the browser checks on `run_dir` (a `tbus study` output with
/// `report.html`). `Err`: a check failed (the script's output says which).
pub fn verify(root: &Path, run_dir: &Path) -> Result<Outcome, String> {
    let start = Instant::now();
    if !run_dir.join("report.html").exists() {
        return Err(format!("no report.html in {}", run_dir.display()));
    }
    if let Err(why) = ensure_chromium() {
        return Ok(skip(why));
    }
    if !have("node") || !have("npm") {
        return Ok(skip("Node.js (node, npm) is not installed".into()));
    }
    let dir = root.join("tests").join("browser");
    let npm = Command::new("npm")
        .args(["ci", "--no-audit", "--no-fund"])
        .current_dir(&dir)
        .status()
        .map_err(|e| format!("could not run npm ci: {e}"))?;
    if !npm.success() {
        return Ok(skip(
            "`npm ci` in tests/browser failed (no npm registry reachable?)".into(),
        ));
    }
    let status = Command::new("node")
        .arg("check-report.mjs")
        .arg(run_dir)
        .current_dir(&dir)
        .env("CHROMIUM", CHROMIUM)
        .status()
        .map_err(|e| format!("could not run node: {e}"))?;
    println!(
        "xtask: browser step took {:.1} s",
        start.elapsed().as_secs_f64()
    );
    if status.success() {
        Ok(Outcome::Passed)
    } else {
        Err(
            "report.html failed in the browser (see the `browser: FAIL` lines above; \
             rerun with `node tests/browser/check-report.mjs target/xtask-study`)"
                .into(),
        )
    }
}

fn skip(why: String) -> Outcome {
    println!("xtask: SKIPPED: no browser: {why}");
    Outcome::Skipped(why)
}
