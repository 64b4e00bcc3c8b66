//! Peak memory of `tbus mbs`, `tbus linear` and `tbus study` does not grow with the
//! length of the run: they stream their rows to the CSV files as they compute them,
//! and the output times are a grid computed on demand (`road::Times`), never held
//! (issue #11).
//!
//! Measured from outside: the child's `VmHWM` (peak resident set) from
//! `/proc/PID/status`, polled until it exits. Linux only (elsewhere the test
//! says so and passes without a measurement).

mod common;

use std::path::Path;
use std::time::Duration;

/// Runs `tbus args` in `dir` and returns the last `VmHWM` read (bytes) and the
/// exit status.
fn peak_rss(args: &[&str], dir: &Path) -> (Option<u64>, std::process::ExitStatus) {
    let mut child = common::bin()
        .args(args)
        .current_dir(dir)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("spawn tbus");
    let status_file = format!("/proc/{}/status", child.id());
    let mut peak = None;
    loop {
        // VmHWM is monotonic; the last value read before the exit is the peak
        // up to the last 10 ms.
        if let Ok(text) = std::fs::read_to_string(&status_file)
            && let Some(kb) = text
                .lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|v| v.parse::<u64>().ok())
        {
            peak = Some(kb * 1024);
        }
        if let Some(status) = child.try_wait().expect("wait") {
            return (peak, status);
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[test]
fn a_29_body_run_six_times_longer_needs_no_more_memory() {
    if !Path::new("/proc/self/status").exists() {
        eprintln!("SKIPPED: no /proc on this system, peak memory not measured");
        return;
    }
    let dir = common::fresh_dir("memory", "mbs");
    let (short, s1) = peak_rss(&["mbs", "--t-end", "4", "--out", "short.csv"], &dir);
    let (long, s2) = peak_rss(&["mbs", "--t-end", "24", "--out", "long.csv"], &dir);
    assert!(s1.success() && s2.success());
    let (short, long) = (short.expect("VmHWM"), long.expect("VmHWM"));
    // 20 000 more samples. Holding the run in memory cost 4.2 kB per sample
    // (84 MB here); streaming with the times held cost 8 bytes per sample
    // (0.16 MB), and nothing with the grid. 10 MB separates them with room for
    // allocator noise.
    let growth = long.saturating_sub(short);
    assert!(
        growth < 10_000_000,
        "peak memory grew by {:.1} MB from 4 s to 24 s ({:.1} → {:.1} MB)",
        growth as f64 / 1e6,
        short as f64 / 1e6,
        long as f64 / 1e6
    );
    // The long file is whole: a header and 24 001 rows.
    let text = std::fs::read_to_string(dir.join("long.csv")).expect("long.csv");
    let rows = text.lines().filter(|l| !l.starts_with('#')).count();
    assert_eq!(rows, 1 + 24_001);
    let z = common::column(&text, "z");
    assert_eq!(z.len(), 24_001);
}

#[test]
fn a_linear_run_ten_times_longer_needs_no_more_memory() {
    if !Path::new("/proc/self/status").exists() {
        eprintln!("SKIPPED: no /proc on this system, peak memory not measured");
        return;
    }
    let dir = common::fresh_dir("memory", "linear");
    let (short, s1) = peak_rss(&["linear", "--t-end", "20", "--out", "short.csv"], &dir);
    let (long, s2) = peak_rss(&["linear", "--t-end", "200", "--out", "long.csv"], &dir);
    assert!(s1.success() && s2.success());
    let (short, long) = (short.expect("VmHWM"), long.expect("VmHWM"));
    // 180 000 more samples. Collecting the response, its history and its text cost
    // 0.5 kB per sample (90 MB here); streaming in blocks with the times held cost
    // 8 bytes per sample (1.4 MB), and nothing with the grid. 10 MB separates them.
    let growth = long.saturating_sub(short);
    assert!(
        growth < 10_000_000,
        "peak memory grew by {:.1} MB from 20 s to 200 s ({:.1} → {:.1} MB)",
        growth as f64 / 1e6,
        short as f64 / 1e6,
        long as f64 / 1e6
    );
    let text = std::fs::read_to_string(dir.join("long.csv")).expect("long.csv");
    assert_eq!(common::column(&text, "z").len(), 200_001);
}

#[test]
fn a_study_two_and_a_half_times_longer_needs_no_more_memory() {
    if !Path::new("/proc/self/status").exists() {
        eprintln!("SKIPPED: no /proc on this system, peak memory not measured");
        return;
    }
    let dir = common::fresh_dir("memory", "study");
    // From 80 s on every bounded buffer of the study is at its cap (the body's
    // decay window at 20 s, the page's PSD segment at 8192 samples), so the heap's
    // peak stays where it is: heaptrack measured 80.85 MB at 80 s and at 200 s alike.
    // The resident set is noisier than the heap, because the allocator keeps freed
    // pages of the worker threads' arenas: it measured 106.9 / 105.8 / 107.6 MB at
    // 80 / 160 / 320 s on one machine, and 96.5 → 102.9 MB (+6.3 MB) from 80 to 200 s
    // on a 2-core CI machine, with the same peak heap. Holding the records costs
    // 0.63 kB per sample, 76 MB for the 120 000 more samples here; 20 MB is three
    // times the largest spread seen and a quarter of that regression.
    let (short, s1) = peak_rss(&["study", "--t-end", "80", "--out", "short"], &dir);
    let (long, s2) = peak_rss(&["study", "--t-end", "200", "--out", "long"], &dir);
    assert!(s1.success() && s2.success());
    let (short, long) = (short.expect("VmHWM"), long.expect("VmHWM"));
    let growth = long.saturating_sub(short);
    assert!(
        growth < 20_000_000,
        "peak memory grew by {:.1} MB from 80 s to 200 s ({:.1} → {:.1} MB)",
        growth as f64 / 1e6,
        short as f64 / 1e6,
        long as f64 / 1e6
    );
    // Both models' files are whole: a header and 200 001 rows each.
    for f in ["linear.csv", "nonlinear.csv"] {
        let text = std::fs::read_to_string(dir.join("long").join(f)).expect("csv");
        let rows = text.lines().filter(|l| !l.starts_with('#')).count();
        assert_eq!(rows, 1 + 200_001, "{f}");
    }
}
