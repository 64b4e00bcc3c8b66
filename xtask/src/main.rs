//! Project automation, run as `cargo xtask <command>`.
//!
//! - `verify`: every check CI runs, in order, stopping at the first failure with the
//!   command that fixes or explains it. Never rewrites a file.
//! - `browser [DIR]`: the browser step alone on a study output directory
//!   ([`browser`]; default `target/xtask-study`, which `verify` writes).
//! - `bless`: rewrites the golden files under `fixtures/golden/` from a fresh run of
//!   the default study, after a human has reviewed the change. insta snapshots are
//!   reviewed with `cargo insta review` (or accepted with `INSTA_UPDATE=always`).
//! - `python`: the Python step of `verify` alone (a fresh venv, the extension built
//!   with maturin, pytest; see `python.rs`).

mod browser;
mod golden;
mod layering;
mod python;

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use std::time::Instant;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("verify") => verify(),
        Some("python") => step_python(),
        Some("bless") => bless(),
        Some("layering") => layering::check_workspace(&project_root()),
        Some("golden") => golden::verify_study(&project_root()),
        Some("browser") => {
            let dir = args.get(1).map_or_else(
                || project_root().join("target").join("xtask-study"),
                std::path::PathBuf::from,
            );
            browser::verify(&project_root(), &dir).map(|_| ())
        }
        _ => {
            eprintln!(
                "usage: cargo xtask <verify|bless|layering|golden|python|browser [DIR]>\n  verify    run every check (fmt, clippy, rustdoc, tests, layering, golden study, python, report.html in a browser)\n  bless     rewrite fixtures/golden/ from the default study after review\n  layering  check the crate layering only\n  golden    the golden-study step of verify only\n  python    the Python step of verify only (fresh venv, build, pytest)\n  browser   check DIR/report.html (default target/xtask-study) in headless Chromium"
            );
            return ExitCode::from(2);
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(msg) => {
            eprintln!("\nxtask: FAILED: {msg}");
            ExitCode::FAILURE
        }
    }
}

/// The workspace root, from this crate's manifest directory.
pub fn project_root() -> PathBuf {
    // `cargo run` (the `cargo xtask` alias) sets CARGO_MANIFEST_DIR for the process:
    // prefer it to the compile-time value, which goes stale when a checkout is copied
    // or moved together with its target directory (cargo then reuses the old build).
    let manifest = std::env::var_os("CARGO_MANIFEST_DIR")
        .map_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")), PathBuf::from);
    Path::new(&manifest)
        .parent()
        .expect("xtask lives one level below the workspace root")
        .to_path_buf()
}

fn cargo() -> Command {
    let mut cmd = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    cmd.current_dir(project_root());
    cmd
}

/// Runs one step, timing it, and maps a failure to a message with the fix.
fn step(name: &str, fix: &str, cmd: &mut Command) -> Result<(), String> {
    println!("xtask: == {name} ==");
    let start = Instant::now();
    let status = cmd
        .status()
        .map_err(|e| format!("{name}: could not start {cmd:?}: {e}"))?;
    println!("xtask: {name} took {:.1} s", start.elapsed().as_secs_f64());
    if status.success() {
        Ok(())
    } else {
        Err(format!("{name} failed. {fix}"))
    }
}

fn verify() -> Result<(), String> {
    let start = Instant::now();
    step(
        "1/8 format",
        "Run `cargo fmt --all` and commit.",
        cargo().args(["fmt", "--all", "--", "--check"]),
    )?;
    step(
        "2/8 clippy",
        "Fix the lints above (`cargo clippy --workspace --all-targets -- -D warnings`).",
        cargo().args([
            "clippy",
            "--workspace",
            "--all-targets",
            "--release",
            "--",
            "-D",
            "warnings",
        ]),
    )?;
    // The links in private items' docs too (the documentation of the next engineer);
    // then the public documentation with every warning, which is what stays built.
    step(
        "3/8 rustdoc (private items' links)",
        "Fix the links above (`RUSTDOCFLAGS='-D rustdoc::broken_intra_doc_links' cargo doc \
         --workspace --no-deps --document-private-items`); maths in square brackets goes \
         in backticks.",
        cargo()
            .args([
                "doc",
                "--workspace",
                "--no-deps",
                "--release",
                "--document-private-items",
            ])
            .env("RUSTDOCFLAGS", "-D rustdoc::broken_intra_doc_links"),
    )?;
    step(
        "3/8 rustdoc",
        "Fix the documentation warnings above (`RUSTDOCFLAGS=-Dwarnings cargo doc --workspace --no-deps`).",
        cargo()
            .args(["doc", "--workspace", "--no-deps", "--release"])
            .env("RUSTDOCFLAGS", "-D warnings"),
    )?;
    // Tests run in the `release-checked` profile (release with debug assertions and
    // overflow checks, see the root Cargo.toml): the numerical tests are fast, every
    // `debug_assert!` still runs, and the same artefacts serve the study run below.
    // `INSTA_UPDATE=no` makes a changed snapshot a failure and never writes
    // `.snap.new` files; `INSTA_FORCE_PASS` is cleared.
    step(
        "4/8 tests",
        "A test failed. If it is a snapshot (`insta`), review it with `cargo insta review` \
         and commit the accepted `.snap` only if the change is intended.",
        cargo()
            .args(["test", "--workspace", "--profile", "release-checked"])
            .env("INSTA_UPDATE", "no")
            .env_remove("INSTA_FORCE_PASS"),
    )?;
    println!("xtask: == 5/8 layering ==");
    layering::check_workspace(&project_root())?;
    println!("xtask: == 6/8 golden study ==");
    golden::verify_study(&project_root())?;
    step_python()?;
    println!("xtask: == 8/8 report.html in a browser ==");
    let study = project_root().join("target").join("xtask-study");
    let browser = browser::verify(&project_root(), &study)?;
    let secs = start.elapsed().as_secs_f64();
    match browser {
        browser::Outcome::Passed => println!("xtask: verify passed in {secs:.1} s"),
        browser::Outcome::Skipped(why) => println!(
            "xtask: verify passed in {secs:.1} s, EXCEPT the browser step: SKIPPED: no browser: {why}"
        ),
    }
    Ok(())
}

/// Step 7: the Python package in a fresh venv (see `python.rs`), timed.
fn step_python() -> Result<(), String> {
    println!("xtask: == 7/8 python (fresh venv, maturin, pytest) ==");
    let start = Instant::now();
    let r = python::verify(&project_root());
    println!(
        "xtask: 7/8 python took {:.1} s",
        start.elapsed().as_secs_f64()
    );
    r
}

fn bless() -> Result<(), String> {
    golden::bless_study(&project_root())?;
    println!(
        "xtask: golden files rewritten. Review `git diff fixtures/golden` before committing; \
         insta snapshots: `cargo insta review`."
    );
    Ok(())
}
