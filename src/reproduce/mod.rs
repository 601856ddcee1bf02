//! The report's tables, figures and numbers rerun on the emulated lab and set side by side
//! with the report's values: the engine behind `c40emu reproduce`.
//!
//! 1. [`cases`]: the cases file (`reproduce/cases.toml`, embedded) — every report item with
//!    its setting, the report's result as a number with a tolerance or a phenomenon with a
//!    machine-checkable criterion, the reason when it is known to differ, and the report's
//!    own inconsistencies.
//! 2. [`Plan::new`]: the runs the selected sections need — each runnable case's run
//!    description for seeds 1..=K (identical descriptions run once, whichever cases share
//!    them; cases a selected row compares with are included).
//! 3. [`run_plan`]: the runs on the sweep engine ([`crate::sweep::run_all_with`]: a thread
//!    pool, a callback per finished run, results in plan order), each measured into a
//!    [`metrics::RunRecord`]; `--shard I/N` runs the runs k with k mod N = I.
//! 4. [`verdict::evaluate`]: per row the median over seeds and the spread, the difference,
//!    ✓/≈/✗ or "not yet runnable", and the reason.
//! 5. [`output`]: REPRODUCTION.md, reproduction.csv, reproduction.json, summary.md (the
//!    README's section), runs.json (the records: what `reproduce merge` joins) and the plots
//!    ([`plot`]).
//!
//! Every file is a function of the cases file, the selection, the seeds and the records,
//! which depend only on their run descriptions: the bytes do not depend on `--jobs`, on
//! scheduling or on sharding.

pub mod analyses;
pub mod cases;
pub mod metrics;
pub mod output;
pub mod plot;
pub mod verdict;

use serde::{Deserialize, Serialize};

use crate::lab::{KernelCache, RunDescription};
use crate::sweep::{self, shard::Shard, Job};
use cases::CaseFile;
use metrics::RunRecord;

/// Most seeds per case (`--seeds`, `default_seeds`): a plan's size stays reasonable.
pub const MAX_SEEDS: u32 = 100;

/// One run of a plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlannedRun {
    pub desc: RunDescription,
    pub seed: u64,
    /// Keep its time series (a case draws the report figure's counterpart).
    pub series: bool,
    /// The cases it serves.
    pub cases: Vec<String>,
}

/// What a reproduction runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// The sections reported, in the cases file's order.
    pub sections: Vec<String>,
    /// Seeds per case (1..=seeds, or fewer where a case says so).
    pub seeds: u32,
    pub runs: Vec<PlannedRun>,
}

impl Plan {
    /// The runs of `sections` (ids, checked) with `seeds` seeds.
    pub fn new(file: &CaseFile, sections: &[String], seeds: u32) -> Result<Plan, String> {
        if !(1..=MAX_SEEDS).contains(&seeds) {
            return Err(format!("--seeds {seeds}: 1 to {MAX_SEEDS}"));
        }
        let mut wanted: Vec<&str> = file.cases.iter().filter(|c| sections.contains(&c.section)).map(|c| c.id.as_str()).collect();
        // The cases a wanted row compares with, and theirs.
        let mut i = 0;
        while i < wanted.len() {
            let c = file.case(wanted[i]).ok_or("unreachable: a wanted case vanished")?;
            for r in &c.rows {
                if let Some(o) = &r.than {
                    if !wanted.contains(&o.as_str()) {
                        wanted.push(o.as_str());
                    }
                }
            }
            i += 1;
        }
        let mut runs: Vec<PlannedRun> = Vec::new();
        let mut keys: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
        for c in file.cases.iter().filter(|c| wanted.contains(&c.id.as_str())) {
            let Some(base) = &c.run else { continue };
            for seed in 1..=u64::from(seeds.min(c.seeds.unwrap_or(seeds))) {
                let mut d = base.clone();
                d.seed = Some(seed);
                match keys.get(&d.to_json()) {
                    Some(&k) => {
                        runs[k].cases.push(c.id.clone());
                        runs[k].series |= c.figure.is_some();
                    }
                    None => {
                        keys.insert(d.to_json(), runs.len());
                        runs.push(PlannedRun { desc: d, seed, series: c.figure.is_some(), cases: vec![c.id.clone()] });
                    }
                }
            }
        }
        Ok(Plan { sections: sections.to_vec(), seeds, runs })
    }

    /// The plan's runs of `case`, with their indices.
    pub fn runs_of<'a>(&'a self, case: &'a str) -> impl Iterator<Item = (usize, &'a PlannedRun)> + 'a {
        self.runs.iter().enumerate().filter(move |(_, r)| r.cases.iter().any(|c| c == case))
    }

    /// The run indices of `shard` (all without one).
    pub fn indices(&self, shard: Option<Shard>) -> Vec<usize> {
        shard.map_or_else(|| (0..self.runs.len()).collect(), |s| s.points(self.runs.len()))
    }
}

/// Checks every run of `indices` before any runs (kernels build, symbols exist, bench keys
/// are known), on `threads` threads; the first bad run's error names its cases.
pub fn validate(plan: &Plan, indices: &[usize], threads: usize, cache: &KernelCache) -> Result<(), String> {
    use rayon::prelude::*;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| format!("thread pool: {e}"))?;
    let r: Vec<Result<(), String>> =
        pool.install(|| indices.par_iter().map(|&k| crate::lab::prepare_with(&plan.runs[k].desc, cache).map(|_| ())).collect());
    for (&k, r) in indices.iter().zip(r) {
        r.map_err(|e| format!("case {}: {e}", plan.runs[k].cases.join(", ")))?;
    }
    Ok(())
}

/// Runs `indices` of `plan` on `threads` threads, measuring each; `done` is called as each
/// finishes. The records come back in `indices` order.
pub fn run_plan(plan: &Plan, indices: &[usize], threads: usize, cache: &KernelCache, done: &(dyn Fn(&RunRecord) + Sync)) -> Result<Vec<RunRecord>, String> {
    let jobs: Vec<Job> = indices.iter().map(|&k| Job { index: k, values: Vec::new(), desc: plan.runs[k].desc.clone() }).collect();
    let map = |j: &Job, r: Result<crate::lab::Outcome, String>| {
        let p = &plan.runs[j.index];
        match r {
            Ok(o) => metrics::measure(j.index, p.seed, &o, p.series),
            Err(e) => RunRecord {
                run: j.index,
                seed: p.seed,
                status: crate::lab::Status::Fault,
                message: Some(e),
                metrics: Default::default(),
                series: None,
                budget: None,
            },
        }
    };
    sweep::run_all_with(&jobs, threads, cache, &map, done)
}
