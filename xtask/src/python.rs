//! The Python step of `cargo xtask verify`: the `tbus` package built and tested in
//! a fresh virtual environment.
//!
//! 1. `python3 -m venv TARGET/py-verify/venv` (removed first if it exists; the
//!    interpreter is `$TBUS_PYTHON` or `python3`);
//! 2. `pip install -r python/requirements-dev.txt` from PyPI (maturin, numpy,
//!    pytest, dask, distributed, pandas at pinned versions);
//! 3. `maturin build --profile release-checked` of `python/pyproject.toml` into
//!    `TARGET/py-verify/wheels` (the workspace target directory and the profile of
//!    the test step, so the Rust crates are not built a second time), and
//!    `pip install` of that wheel;
//! 4. `pytest` of `python/tests` (run from that folder, so that `import tbus` is the
//!    installed wheel, never the source folder), with `TBUS_BIN` the `tbus` binary
//!    of the test step for the comparisons with the command line.
//!
//! Nothing in the source tree is written. Without Python, pip or network the step
//! fails, saying which command failed: it is never skipped.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// The workspace target directory (`$CARGO_TARGET_DIR` or `ROOT/target`).
fn target_dir(root: &Path) -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .map(|p| if p.is_absolute() { p } else { root.join(p) })
        .unwrap_or_else(|| root.join("target"))
}

fn run(what: &str, cmd: &mut Command) -> Result<(), String> {
    println!("xtask:   {what}");
    let status = cmd
        .status()
        .map_err(|e| format!("python: could not start {cmd:?}: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!(
            "python: `{what}` failed ({status}); see the output above"
        ))
    }
}

/// Runs the step; `Err` names the command that failed.
pub fn verify(root: &Path) -> Result<(), String> {
    let start = Instant::now();
    let target = target_dir(root);
    let base = target.join("py-verify");
    let venv = base.join("venv");
    let wheels = base.join("wheels");
    for d in [&venv, &wheels] {
        if d.exists() {
            std::fs::remove_dir_all(d)
                .map_err(|e| format!("python: cannot remove {}: {e}", d.display()))?;
        }
    }
    std::fs::create_dir_all(&wheels)
        .map_err(|e| format!("python: cannot create {}: {e}", wheels.display()))?;
    let python = std::env::var("TBUS_PYTHON").unwrap_or_else(|_| "python3".into());
    run(
        &format!("{python} -m venv {}", venv.display()),
        Command::new(&python).args(["-m", "venv"]).arg(&venv),
    )
    .map_err(|e| format!("{e} (Python 3.11+ with the venv module is needed)"))?;
    let bin = venv.join("bin");
    let vpy = bin.join("python");
    let reqs = root.join("python/requirements-dev.txt");
    run(
        "pip install -r python/requirements-dev.txt (from PyPI)",
        Command::new(&vpy)
            .args([
                "-m",
                "pip",
                "install",
                "--disable-pip-version-check",
                "-q",
                "-r",
            ])
            .arg(&reqs),
    )
    .map_err(|e| format!("{e} (is PyPI reachable?)"))?;
    let t_env = start.elapsed().as_secs_f64();
    let t0 = Instant::now();
    run(
        "maturin build --profile release-checked (python/pyproject.toml)",
        Command::new(bin.join("maturin"))
            .args(["build", "--profile", "release-checked", "--interpreter"])
            .arg(&vpy)
            .arg("--out")
            .arg(&wheels)
            .current_dir(root.join("python"))
            .env("CARGO_TARGET_DIR", &target)
            .env("VIRTUAL_ENV", &venv)
            .env("PYO3_PYTHON", &vpy),
    )?;
    let wheel = std::fs::read_dir(&wheels)
        .map_err(|e| format!("python: cannot read {}: {e}", wheels.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| p.extension().is_some_and(|x| x == "whl"))
        .ok_or_else(|| format!("python: maturin wrote no wheel into {}", wheels.display()))?;
    run(
        "pip install the wheel",
        Command::new(&vpy)
            .args([
                "-m",
                "pip",
                "install",
                "--disable-pip-version-check",
                "-q",
                "--no-deps",
            ])
            .arg(&wheel),
    )?;
    let t_build = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let tbus_bin = target.join("release-checked/tbus");
    run(
        "pytest python/tests",
        Command::new(&vpy)
            .args(["-m", "pytest", "-q", "-p", "no:cacheprovider"])
            .current_dir(root.join("python/tests"))
            .env("TBUS_BIN", &tbus_bin)
            .env("PYTHONDONTWRITEBYTECODE", "1"),
    )?;
    println!(
        "xtask: python: venv + pip {t_env:.1} s, extension build + install {t_build:.1} s, pytest {:.1} s",
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
