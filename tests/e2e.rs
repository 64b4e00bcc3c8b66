//! End-to-end tests: run the `tbus` binary as a user would.

use std::process::Command;

#[test]
fn tbus_runs_with_no_arguments() {
    let out = Command::new(env!("CARGO_BIN_EXE_tbus"))
        .output()
        .expect("the tbus binary runs");
    assert!(out.status.success(), "tbus failed: {out:?}");
}
