//! Runs: the plan of a sweep (cases computed from their ids, batches of
//! work), the fan-out of batches over the run's threads with chunk files,
//! resume and shards, and the merge of shard folders.

pub mod exec;
pub mod levels;
pub mod memory;
pub mod merge;
pub mod plan;
pub mod refine;
pub mod shard;
