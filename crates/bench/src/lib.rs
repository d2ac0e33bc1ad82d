//! Benchmarks and measurements of the drillsweep model: `cargo bench -p
//! drillsweep-bench` (criterion; `DRILLSWEEP_BENCH_SHORT=1` for the short
//! variant) and `cargo run --release -p drillsweep-bench --bin floor` (the
//! least work per paper case).
