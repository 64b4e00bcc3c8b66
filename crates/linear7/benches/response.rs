//! Benchmarks (see the crate README for the figures they back).

fn main() {
    divan::main();
}
