//! The integration tests of `linear7`, one module per file (one binary: see Cargo.toml).
//! Run one file's tests with `cargo test -p linear7 --test all <file>::`.

mod blocks;
mod common;
mod direct_integration;
mod params;
mod properties;
mod random_road;
mod repeated_roots;
mod roots;
mod spectral;
