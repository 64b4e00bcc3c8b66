//! The integration tests of `trolleybus`, one module per file (one binary: see Cargo.toml).
//! Run one file's tests with `cargo test -p trolleybus --test all <file>::`.

mod amplitude;
mod channels;
mod convergence;
mod frf;
mod linear_vs_linear7;
mod seven_mbs;
mod test_track;
