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

    /// Whether this shard runs unit `i` (a batch of cases, of pairs).
    pub fn holds(self, i: usize) -> bool {
        i % self.count == self.index
    }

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

    /// From the environment of a Slurm job array or a Kubernetes indexed
    /// Job: the shard index is the task's own index (`SLURM_ARRAY_TASK_ID`,
    /// `JOB_COMPLETION_INDEX`), the count is `DRILLSWEEP_SHARD_COUNT`. The
    /// count never comes from the array that happens to be running: a
    /// resubmitted task (`sbatch --array=1`) or a stepped array
    /// (`--array=0-6:2`) would otherwise run another sweep.
    pub fn from_env() -> Result<Option<Self>> {
        Self::from_vars(|k| std::env::var(k).ok())
    }

    /// [`Shard::from_env`] with the variables given by `get`.
    pub fn from_vars(get: impl Fn(&str) -> Option<String>) -> Result<Option<Self>> {
        let get = |k: &str| get(k).filter(|v| !v.trim().is_empty());
        let Some((var, id)) = ["SLURM_ARRAY_TASK_ID", "JOB_COMPLETION_INDEX"]
            .into_iter()
            .find_map(|k| get(k).map(|v| (k, v)))
        else {
            return Ok(None);
        };
        let count = get("DRILLSWEEP_SHARD_COUNT").with_context(|| {
            format!(
                "{var}={id} is set: set DRILLSWEEP_SHARD_COUNT to the number of shards of the sweep (the array's size; scripts/slurm-array.sh does), or give --shard K/N"
            )
        })?;
        let s = Self::parse(&format!("{}/{}", id.trim(), count.trim())).with_context(|| {
            format!("shard from the environment ({var}={id}, DRILLSWEEP_SHARD_COUNT={count})")
        })?;
        Ok(Some(s))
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

    #[test]
    fn the_shard_count_comes_from_the_sweep_not_the_array() {
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |k: &str| {
                pairs
                    .iter()
                    .find(|(n, _)| *n == k)
                    .map(|(_, v)| v.to_string())
            }
        };
        // A resubmitted task of a 4-shard sweep: its array has one task.
        let s = Shard::from_vars(env(&[
            ("SLURM_ARRAY_TASK_ID", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "1"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("DRILLSWEEP_SHARD_COUNT", "4"),
        ]))
        .unwrap();
        assert_eq!(s, Some(Shard { index: 1, count: 4 }));
        // Without the count: a clear refusal.
        let e = Shard::from_vars(env(&[
            ("SLURM_ARRAY_TASK_ID", "6"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ]))
        .unwrap_err();
        assert!(format!("{e:#}").contains("DRILLSWEEP_SHARD_COUNT"), "{e:#}");
        // A stepped array's task 6 of a 7-shard sweep.
        let s = Shard::from_vars(env(&[
            ("SLURM_ARRAY_TASK_ID", "6"),
            ("DRILLSWEEP_SHARD_COUNT", "7"),
        ]))
        .unwrap();
        assert_eq!(s, Some(Shard { index: 6, count: 7 }));
        assert_eq!(Shard::from_vars(env(&[])).unwrap(), None);
    }
}
