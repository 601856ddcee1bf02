//! `--kernel-opt KEY=VALUE` (`kernel_opt` in a run description): named build options of the
//! seed kernels, applied to their C text before the embedded compiler builds them (no
//! hand-edited C). Every patch keeps the line count, so traces and the per-line profile still
//! point at the printed lines.
//!
//! - `filter=off`: the 4th-order Butterworth pre-filters are not applied (`FY=TY;`,
//!   `FU=TU;`): Table 5.1's Cases 2 and 4 ("WITHOUT ANTI-ALIASING FILTER"). SDOF and DDOF
//!   kernels only (C40DDOFF.C's filters are its band separation).
//! - `record_points=N`: `#define BUF_SIZE N` (the stored points; the report's Table 5.2 Case 1
//!   ran "almost 80 seconds"); the host program reads N values per array. The same patch as
//!   `--points N`, with exp's 2..=10000 range; the two exclude each other unless equal.
//! - `store_every=N`: keep every N-th identification result (C40DDOF.C's and C40DDOFF.C's
//!   `count2 == K`; in C40SDOF.C a counter around its `index += 1`).
//!
//! The host's time axis and reads follow what the options do (`prepare`).

use serde::{Deserialize, Serialize};

/// The kernel's build options. Serde: `{"filter": "on"|"off", "record_points": N|null,
/// "store_every": N|null}`, every field optional.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct KernelOpts {
    /// The Butterworth pre-filters (`filter=on|off`).
    pub filter: Filter,
    /// Stored points per array (`BUF_SIZE`), if changed.
    pub record_points: Option<u32>,
    /// Results per stored point, if changed.
    pub store_every: Option<u32>,
}

/// `filter=on|off`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Filter {
    #[default]
    On,
    Off,
}

/// Stored points the seed kernels can hold with `record_points`: six float arrays of N words
/// in the 64K-word ERAM0 with the rest of `.bss`.
pub const MAX_POINTS: u32 = 10_000;
/// Most results per stored point.
pub const MAX_STORE_EVERY: u32 = 100_000;

const KEYS: &str = "filter=off, record_points=N, store_every=N";

impl KernelOpts {
    /// No option set: the kernel as printed.
    pub fn is_default(&self) -> bool {
        *self == KernelOpts::default()
    }

    /// Sets one `KEY=VALUE` (`--kernel-opt`); the error names the option.
    pub fn set(&mut self, o: &str) -> Result<(), String> {
        let (key, val) = o.split_once('=').ok_or_else(|| format!("--kernel-opt {o}: expected KEY=VALUE ({KEYS})"))?;
        let (key, val) = (key.trim(), val.trim());
        let num = |lo: u32, hi: u32| -> Result<u32, String> {
            match val.parse::<u32>() {
                Ok(n) if (lo..=hi).contains(&n) => Ok(n),
                _ => Err(format!("--kernel-opt {o}: {key} must be a whole number {lo}..={hi}")),
            }
        };
        match key {
            "filter" => {
                self.filter = match val {
                    "on" => Filter::On,
                    "off" => Filter::Off,
                    _ => return Err(format!("--kernel-opt {o}: filter is on or off")),
                }
            }
            "record_points" => self.record_points = Some(num(2, MAX_POINTS)?),
            "store_every" => self.store_every = Some(num(1, MAX_STORE_EVERY)?),
            _ => return Err(format!("--kernel-opt {o}: unknown option `{key}` ({KEYS})")),
        }
        Ok(())
    }

    /// The ranges (for a description read from a file).
    pub fn check(&self) -> Result<(), String> {
        if let Some(n) = self.record_points {
            if !(2..=MAX_POINTS).contains(&n) {
                return Err(format!("kernel_opt.record_points {n}: must be 2..={MAX_POINTS}"));
            }
        }
        if let Some(n) = self.store_every {
            if !(1..=MAX_STORE_EVERY).contains(&n) {
                return Err(format!("kernel_opt.store_every {n}: must be 1..={MAX_STORE_EVERY}"));
            }
        }
        Ok(())
    }
}

fn one(src: &str, file: &str, pat: &str, opt: &str) -> Result<usize, String> {
    let hits: Vec<usize> = src.match_indices(pat).map(|(i, _)| i).collect();
    match hits.as_slice() {
        [i] => Ok(*i),
        [] => Err(format!("--kernel-opt {opt}: {file} has no `{pat}`")),
        _ => Err(format!("--kernel-opt {opt}: {file} has {} `{pat}`", hits.len())),
    }
}

/// Replaces the statement that starts at `at` (up to and including its `;`) by `with`,
/// followed by as many newlines as the statement spanned.
fn replace_statement(src: &str, at: usize, with: &str) -> Result<String, String> {
    let end = at + src[at..].find(';').ok_or("unterminated statement")? + 1;
    let newlines = src[at..end].matches('\n').count();
    Ok(format!("{}{}{}{}", &src[..at], with, "\n".repeat(newlines), &src[end..]))
}

/// Applies `filter` and `store_every` to the kernel `file`'s text (`record_points` is the
/// record length, which `kernel::buf_size` patches).
pub fn apply(src: &str, file: &str, k: &KernelOpts) -> Result<String, String> {
    k.check()?;
    let mut out = src.to_string();
    let upper = file.to_ascii_uppercase();
    let (ddoff, sdof) = (upper.contains("DDOFF"), upper.contains("SDOF"));
    if k.filter == Filter::Off {
        let o = "filter=off";
        if ddoff {
            return Err(format!("--kernel-opt {o}: {file}'s filters separate its two modes; filter=off is for the sdof and ddof kernels"));
        }
        for (lhs, input) in [("FY", "TY"), ("FU", "TU")] {
            // The filter statement starts a line: `FY=3.9…` or `FY = 3.6…`.
            let at = match one(&out, file, &format!("\n{lhs}="), o) {
                Ok(i) => i,
                Err(_) => one(&out, file, &format!("\n{lhs} ="), o)?,
            } + 1;
            out = replace_statement(&out, at, &format!("{lhs}={input};"))?;
        }
    }
    if let Some(n) = k.store_every {
        let o = format!("store_every={n}");
        if sdof {
            // Declare the counter on the globals' first line, count on the store's.
            let decl = "long int counter = 0, index = 0;";
            let at = one(&out, file, decl, &o)?;
            out.replace_range(at..at + decl.len(), "long int counter = 0, index = 0, kept = 0;");
            let inc = "index += 1;";
            let at = one(&out, file, inc, &o)?;
            out.replace_range(at..at + inc.len(), &format!("kept += 1; if(kept == {n}){{ index += 1; kept = 0; }}"));
        } else {
            let at = one(&out, file, "if(count2 == ", &o)? + "if(count2 == ".len();
            let end = at + out[at..].find(')').ok_or_else(|| format!("--kernel-opt {o}: unclosed `if(count2 ==`"))?;
            out.replace_range(at..end, &n.to_string());
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const SDOF: &str = include_str!("../../isr-kernel/kernels/C40SDOF.C");
    const DDOF: &str = include_str!("../../isr-kernel/kernels/C40DDOF.C");

    fn opts(list: &[&str]) -> Result<KernelOpts, String> {
        let mut k = KernelOpts::default();
        for o in list {
            k.set(o)?;
        }
        Ok(k)
    }

    #[test]
    fn options_patch_the_kernels_and_keep_the_lines() {
        let k = opts(&["filter=off", "record_points=600", "store_every=3"]).unwrap();
        assert_eq!(k, KernelOpts { filter: Filter::Off, record_points: Some(600), store_every: Some(3) });
        let s = apply(SDOF, "C40SDOF.C", &k).unwrap();
        assert_eq!(s.lines().count(), SDOF.lines().count());
        assert!(s.contains("\nFY=TY;\n") && s.contains("\nFU=TU;\n") && !s.contains("3.917907865*ya1"));
        assert!(s.contains("if(kept == 3){ index += 1; kept = 0; }"));
        let d = apply(DDOF, "C40DDOF.C", &opts(&["filter=off", "store_every=4"]).unwrap()).unwrap();
        assert_eq!(d.lines().count(), DDOF.lines().count());
        assert!(d.contains("\nFY=TY;\n") && d.contains("if(count2 == 4)"));
        for bad in ["filter=maybe", "record_points=1", "record_points=x", "depth=3", "store_every"] {
            assert!(opts(&[bad]).is_err(), "{bad}");
        }
        assert!(apply(SDOF, "C40DDOFF.C", &opts(&["filter=off"]).unwrap()).unwrap_err().contains("separate"));
        // As a description field: the object with its defaults.
        let j = serde_json::to_string(&KernelOpts::default()).unwrap();
        assert_eq!(j, r#"{"filter":"on","record_points":null,"store_every":null}"#);
        assert!(KernelOpts { store_every: Some(0), ..Default::default() }.check().is_err());
    }
}
