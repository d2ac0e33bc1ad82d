//! Shards: one process of several runs every N-th batch, for Slurm job
//! arrays and Kubernetes indexed Jobs.

use anyhow::{Context, Result, bail};

/// A shard: this process runs the units with `index % count == index_k`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard, 0-based.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// The whole sweep.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Parses `K/N` (0-based K).
    pub fn parse(s: &str) -> Result<Self> {
        let (k, n) = s
            .split_once('/')
            .with_context(|| format!("--shard {s:?}: expected K/N, for example 0/4"))?;
        let k: usize = k
            .trim()
            .parse()
            .with_context(|| format!("--shard {s:?}: K is not a whole number"))?;
        let n: usize = n
            .trim()
            .parse()
            .with_context(|| format!("--shard {s:?}: N is not a whole number"))?;
        if n == 0 || k >= n {
            bail!("--shard {s:?}: expected 0 <= K < N");
        }
        Ok(Self { index: k, count: n })
    }

    /// From the environment of a Slurm job array (`SLURM_ARRAY_TASK_ID`,
    /// `SLURM_ARRAY_TASK_COUNT`, `SLURM_ARRAY_TASK_MIN`) or a Kubernetes
    /// indexed Job (`JOB_COMPLETION_INDEX` with `DRILLSWEEP_SHARD_COUNT`).
    pub fn from_env() -> Result<Option<Self>> {
        let get = |k: &str| std::env::var(k).ok().filter(|v| !v.is_empty());
        let num = |k: &str, v: String| -> Result<usize> {
            v.trim()
                .parse()
                .with_context(|| format!("environment {k}={v:?}: not a whole number"))
        };
        if let (Some(id), Some(count)) = (get("SLURM_ARRAY_TASK_ID"), get("SLURM_ARRAY_TASK_COUNT"))
        {
            let min = match get("SLURM_ARRAY_TASK_MIN") {
                Some(m) => num("SLURM_ARRAY_TASK_MIN", m)?,
                None => 0,
            };
            let id = num("SLURM_ARRAY_TASK_ID", id)?;
            let count = num("SLURM_ARRAY_TASK_COUNT", count)?;
            return Self::parse(&format!("{}/{count}", id.saturating_sub(min))).map(Some);
        }
        if let Some(id) = get("JOB_COMPLETION_INDEX") {
            let count = get("DRILLSWEEP_SHARD_COUNT").context(
                "JOB_COMPLETION_INDEX is set: set DRILLSWEEP_SHARD_COUNT to the Job's completions",
            )?;
            return Self::parse(&format!("{id}/{count}")).map(Some);
        }
        Ok(None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse() {
        assert_eq!(Shard::parse("2/5").unwrap(), Shard { index: 2, count: 5 });
        assert!(Shard::parse("5/5").is_err());
        assert!(Shard::parse("x").is_err());
    }
}
