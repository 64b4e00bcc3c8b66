//! The integration tests of `road`, one module per file (one binary: see Cargo.toml).
//! Run one file's tests with `cargo test -p road --test all <file>::`.

mod core;
mod coverage;
mod envelope;
mod iso8608_fast;
mod iso8608_psd;
mod measured;
mod props;
mod shape_limits;
