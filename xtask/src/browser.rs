//! `cargo xtask verify`'s browser step: the default study's `report.html` opened
//! by `tests/browser/check-report.mjs`, with the same checks in two browsers:
//! headless Chromium (playwright-core from the npm registry driving Debian's
//! `chromium`) and Firefox (puppeteer-core over WebDriver BiDi driving Debian's
//! `firefox-esr`, headed on a private Xvfb display: headless Firefox finds no GL
//! driver for WebGL here, Mesa's software GL under Xvfb works).
//!
//! The step installs what is missing (`apt-get install -y chromium`, `firefox-esr
//! xvfb`, as root) and the script's dependencies (`npm ci`). Where a browser
//! cannot be had its part is *skipped*, loudly: it prints `SKIPPED: no browser:
//! <reason>` and verify's summary says so — never a silent pass.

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

/// The Firefox the script drives.
pub const FIREFOX: &str = "/usr/bin/firefox-esr";

/// The X server Firefox draws on.
pub const XVFB: &str = "/usr/bin/Xvfb";

/// Installs `packages` with apt-get when `path` is missing; `Err` says why not.
fn ensure(path: &str, packages: &[&str]) -> Result<(), String> {
    if Path::new(path).exists() {
        return Ok(());
    }
    if !have("apt-get") {
        return Err(format!(
            "{path} is missing and there is no apt-get to install it"
        ));
    }
    println!(
        "xtask: {path} missing: apt-get install -y {}",
        packages.join(" ")
    );
    let ok = |args: &[&str]| {
        Command::new("apt-get")
            .args(args)
            .env("DEBIAN_FRONTEND", "noninteractive")
            .status()
            .is_ok_and(|s| s.success())
    };
    let mut install = vec!["install", "-y"];
    install.extend(packages);
    let installed = ok(&install) || (ok(&["update"]) && ok(&install));
    if !installed {
        return Err(format!(
            "`apt-get install -y {}` failed (not root, or no Debian mirror reachable)",
            packages.join(" ")
        ));
    }
    if Path::new(path).exists() {
        Ok(())
    } else {
        Err(format!(
            "apt-get installed {} but {path} is not there",
            packages.join(" ")
        ))
    }
}

/// The Firefox run of the checks on its own Xvfb display. `Ok(Err(why))`: Firefox
/// could not be had or started (the step says so loudly); `Err`: a check failed.
fn firefox(dir: &Path, run_dir: &Path) -> Result<Result<(), String>, String> {
    if let Err(why) = ensure(FIREFOX, &["firefox-esr"]).and_then(|()| ensure(XVFB, &["xvfb"])) {
        return Ok(Err(why));
    }
    // A display number of our own (several verify runs may share the machine).
    let display = format!(":{}", 100 + std::process::id() % 800);
    let mut x = match Command::new(XVFB)
        .args([
            display.as_str(),
            "-screen",
            "0",
            "1600x1000x24",
            "-nolisten",
            "tcp",
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
    {
        Ok(x) => x,
        Err(e) => return Ok(Err(format!("could not start {XVFB}: {e}"))),
    };
    std::thread::sleep(std::time::Duration::from_millis(500));
    let status = Command::new("node")
        .arg("check-report.mjs")
        .arg(run_dir)
        .args(["--browser", "firefox"])
        .current_dir(dir)
        .env("FIREFOX", FIREFOX)
        .env("DISPLAY", &display)
        .status();
    // Only the X server this step started.
    let _ = x.kill();
    let _ = x.wait();
    match status {
        Ok(s) if s.success() => Ok(Ok(())),
        Ok(_) => Err(
            "report.html failed in Firefox (see the `browser: FAIL` lines above; rerun with \
             `DISPLAY=:N node tests/browser/check-report.mjs target/xtask-study --browser firefox` \
             under an Xvfb on :N)"
                .into(),
        ),
        Err(e) => Err(format!("could not run node: {e}")),
    }
}

/// Installs Debian's chromium if it is missing; `Err` says why it cannot be had.
fn ensure_chromium() -> Result<(), String> {
    ensure(CHROMIUM, &["chromium"])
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
    if !status.success() {
        return Err(
            "report.html failed in Chromium (see the `browser: FAIL` lines above; \
             rerun with `node tests/browser/check-report.mjs target/xtask-study`)"
                .into(),
        );
    }
    let ff = firefox(&dir, run_dir)?;
    println!(
        "xtask: browser step took {:.1} s",
        start.elapsed().as_secs_f64()
    );
    match ff {
        Ok(()) => Ok(Outcome::Passed),
        Err(why) => Ok(skip(format!("Chromium passed, Firefox SKIPPED: {why}"))),
    }
}

fn skip(why: String) -> Outcome {
    println!("xtask: SKIPPED: no browser: {why}");
    Outcome::Skipped(why)
}
