//! The integration tests of `ride`, one module per file (one binary: see Cargo.toml).
//! Run one file's tests with `cargo test -p ride --test all <file>::`.

mod comfort;
mod psd;
mod signal;
mod weighting;
mod wheel;
