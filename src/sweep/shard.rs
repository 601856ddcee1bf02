//! `--shard I/N` (0-based: shard I of N runs the grid points k with k mod N = I, so every
//! shard gets a mix of the grid) and `--shard auto`, which reads the engine's environment:
//!
//! - Slurm job arrays (`sbatch --array=0-3`): I = (`SLURM_ARRAY_TASK_ID` −
//!   `SLURM_ARRAY_TASK_MIN`) / `SLURM_ARRAY_TASK_STEP`, N = `SLURM_ARRAY_TASK_COUNT`
//!   (MIN defaults to 0 and STEP to 1 when unset);
//! - Kubernetes Indexed Jobs (`completionMode: Indexed`): I = `JOB_COMPLETION_INDEX`, N =
//!   `--shard-count N` (the Job's `completions`; Kubernetes does not pass it).

use serde::{Deserialize, Serialize};

/// One slice of a grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    pub fn new(index: usize, count: usize) -> Result<Shard, String> {
        if count == 0 {
            return Err("shard count must be at least 1".into());
        }
        if index >= count {
            return Err(format!("shard {index}/{count} out of range: the index is 0-based, 0..={}", count - 1));
        }
        Ok(Shard { index, count })
    }

    /// The grid points of this shard, of `n`.
    pub fn points(&self, n: usize) -> Vec<usize> {
        (self.index..n).step_by(self.count).collect()
    }
}

fn num(name: &str, v: &str) -> Result<usize, String> {
    v.trim().parse().map_err(|_| format!("{name}={v:?} is not a non-negative integer"))
}

/// Parses `--shard`: `I/N`, or `auto` with `env` (a variable's value by name) and
/// `--shard-count`.
pub fn parse(s: &str, count: Option<usize>, env: &dyn Fn(&str) -> Option<String>) -> Result<Shard, String> {
    let e = |m: String| format!("--shard {s}: {m}");
    if s != "auto" {
        let (i, n) = s.split_once('/').ok_or_else(|| e("expected I/N (0-based I) or auto".into()))?;
        return Shard::new(num("I", i).map_err(e)?, num("N", n).map_err(e)?).map_err(e);
    }
    if let Some(id) = env("SLURM_ARRAY_TASK_ID") {
        let get = |n: &str, d: usize| env(n).map_or(Ok(d), |v| num(n, &v));
        let id = num("SLURM_ARRAY_TASK_ID", &id).map_err(e)?;
        let n = env("SLURM_ARRAY_TASK_COUNT")
            .ok_or_else(|| e("SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not".into()))
            .and_then(|v| num("SLURM_ARRAY_TASK_COUNT", &v).map_err(e))?;
        let (min, step) = (get("SLURM_ARRAY_TASK_MIN", 0).map_err(e)?, get("SLURM_ARRAY_TASK_STEP", 1).map_err(e)?.max(1));
        if id < min || (id - min) % step != 0 {
            return Err(e(format!("SLURM_ARRAY_TASK_ID={id} is not in the array (min {min}, step {step})")));
        }
        return Shard::new((id - min) / step, n).map_err(e);
    }
    if let Some(i) = env("JOB_COMPLETION_INDEX") {
        let i = num("JOB_COMPLETION_INDEX", &i).map_err(e)?;
        let n = count.ok_or_else(|| e("JOB_COMPLETION_INDEX is set: give the shard count (the Job's completions) with --shard-count N".into()))?;
        return Shard::new(i, n).map_err(e);
    }
    Err(e("neither SLURM_ARRAY_TASK_ID (Slurm job array) nor JOB_COMPLETION_INDEX (Kubernetes Indexed Job) is set".into()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env<'a>(vars: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |n| vars.iter().find(|(k, _)| *k == n).map(|(_, v)| v.to_string())
    }

    #[test]
    fn explicit_and_auto_shards() {
        assert_eq!(parse("1/3", None, &env(&[])).unwrap(), Shard { index: 1, count: 3 });
        assert!(parse("3/3", None, &env(&[])).unwrap_err().contains("out of range"));
        assert!(parse("1/0", None, &env(&[])).unwrap_err().contains("at least 1"));
        assert!(parse("x/3", None, &env(&[])).unwrap_err().contains("not a non-negative integer"));
        let slurm = [("SLURM_ARRAY_TASK_ID", "5"), ("SLURM_ARRAY_TASK_COUNT", "3"), ("SLURM_ARRAY_TASK_MIN", "1"), ("SLURM_ARRAY_TASK_STEP", "2")];
        assert_eq!(parse("auto", None, &env(&slurm)).unwrap(), Shard { index: 2, count: 3 });
        let k8s = [("JOB_COMPLETION_INDEX", "2")];
        assert_eq!(parse("auto", Some(4), &env(&k8s)).unwrap(), Shard { index: 2, count: 4 });
        assert!(parse("auto", None, &env(&k8s)).unwrap_err().contains("--shard-count"));
        assert!(parse("auto", None, &env(&[])).unwrap_err().contains("neither"));
        assert_eq!(Shard::new(1, 3).unwrap().points(8), [1, 4, 7]);
    }
}
