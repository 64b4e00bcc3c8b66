//! `tbus sweep --shard K/N` and `tbus sweep merge` (issue #15): shards run in
//! separate processes and merged equal the unsharded sweep byte for byte (after the
//! provenance line, which records each process's own command line); a merge refuses
//! missing, duplicated and foreign parts with one line naming them.

mod common;

use common::{fresh_dir, stderr, tbus};

/// A grid of 3 speeds × 2 front tyre dampings × 2 car-body masses with the linear
/// model; the mass 8000 kg fails the data set's kerb-mass check, so half the points
/// are error rows, which must merge like the others.
fn grid_args<'a>(out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec![
        "sweep",
        "--models",
        "linear",
        "--speeds",
        "30,45,60",
        "--param",
        "tyre_models.front.damping=800,1200",
        "--param",
        "bodies.car_body.mass=8000,8252",
        "--out",
        out,
    ];
    a.extend_from_slice(extra);
    a
}

/// Everything after the provenance line.
fn after_provenance(text: &str) -> &str {
    assert!(text.starts_with("# provenance: {"), "{text}");
    text.split_once('\n').expect("more than one line").1
}

#[test]
fn shards_in_separate_processes_merge_into_the_unsharded_sweep_byte_for_byte() {
    let d = fresh_dir("shard", "merge");
    let o = tbus(&grid_args("full.csv", &[]), &d);
    assert!(o.status.success(), "{}", stderr(&o));
    // The three shards at once, each its own process.
    let children: Vec<_> = (0..3)
        .map(|k| {
            let shard = format!("{k}/3");
            let out = format!("part{k}.csv");
            common::bin()
                .args(grid_args(&out, &["--shard", &shard]))
                .current_dir(&d)
                .stdout(std::process::Stdio::piped())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .expect("tbus starts")
        })
        .collect();
    for c in children {
        let o = c.wait_with_output().expect("tbus runs");
        assert!(o.status.success(), "{}", stderr(&o));
    }
    // Shard k holds exactly the grid points i with i mod 3 = k.
    for k in 0..3 {
        let text = std::fs::read_to_string(d.join(format!("part{k}.csv"))).unwrap();
        let idx: Vec<usize> = text
            .lines()
            .filter(|l| !l.starts_with('#'))
            .skip(1)
            .map(|l| l.split(',').next().unwrap().parse().unwrap())
            .collect();
        let want: Vec<usize> = (0..12).filter(|i| i % 3 == k).collect();
        assert_eq!(idx, want, "shard {k}");
        assert!(text.contains(&format!("\"shard\":\"{k}/3\"")), "{text}");
    }
    // Parts in any order.
    let o = tbus(
        &[
            "sweep",
            "merge",
            "part2.csv",
            "part0.csv",
            "part1.csv",
            "--out",
            "merged.csv",
        ],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let full = std::fs::read_to_string(d.join("full.csv")).unwrap();
    let merged = std::fs::read_to_string(d.join("merged.csv")).unwrap();
    assert_eq!(after_provenance(&merged), after_provenance(&full));
    // The grid really has ok and error rows (so both kinds were merged).
    assert!(
        full.contains(",linear,ok,") && full.contains(",linear,error,"),
        "{full}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_merge_names_missing_duplicated_and_foreign_parts() {
    let d = fresh_dir("shard", "refuse");
    for k in 0..2 {
        let (shard, out) = (format!("{k}/2"), format!("p{k}.csv"));
        let o = tbus(&grid_args(&out, &["--shard", &shard]), &d);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let o = tbus(
        &[
            "sweep",
            "--models",
            "linear",
            "--speeds",
            "30",
            "--shard",
            "0/2",
            "--out",
            "other.csv",
        ],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let refused = |parts: &[&str], needle: &str| {
        let mut a = vec!["sweep", "merge"];
        a.extend_from_slice(parts);
        a.extend_from_slice(&["--out", "m.csv"]);
        let o = tbus(&a, &d);
        let e = stderr(&o);
        assert!(!o.status.success(), "{parts:?} merged");
        assert_eq!(e.lines().count(), 1, "{e}");
        assert!(e.contains(needle), "{parts:?}: {e}");
        assert!(!d.join("m.csv").exists());
    };
    // Shard 1/2 holds the odd points.
    refused(
        &["p0.csv"],
        "6 of 12 row(s) missing, grid point(s) 1, 3, 5, 7, 9, 11",
    );
    refused(
        &["p0.csv", "p1.csv", "p1.csv"],
        "6 duplicated point(s): 1 (linear",
    );
    refused(
        &["p0.csv", "other.csv"],
        "other.csv is a part of a different sweep",
    );
    std::fs::write(d.join("plain.csv"), "t,z\n0,0\n").unwrap();
    refused(&["p0.csv", "plain.csv"], "plain.csv:1: no `# grid:` line");
    let _ = std::fs::remove_dir_all(&d);
}
