//! `c40emu run --kernel-opt KEY=VALUE`: named build options of the seed kernels, applied to
//! their C text before the embedded compiler builds them (no hand-edited C). Every patch keeps
//! the line count, so traces and the per-line profile still point at the printed lines.
//!
//! - `filter=off`: the 4th-order Butterworth pre-filters are not applied (`FY=TY;`,
//!   `FU=TU;`): Table 5.1's Cases 2 and 4 ("WITHOUT ANTI-ALIASING FILTER"). SDOF and DDOF
//!   kernels only (C40DDOFF.C's filters are its band separation).
//! - `record_points=N`: `#define BUF_SIZE N` (the stored points; the report's Table 5.2 Case 1
//!   ran "almost 80 seconds"); the host program reads N values per array.
//! - `store_every=N`: keep every N-th identification result (C40DDOF.C's and C40DDOFF.C's
//!   `count2 == K`; in C40SDOF.C a counter around its `index += 1`).
//!
//! What the options do comes back as [`KernelOpts`], which the host's time axis and reads
//! follow.

/// What the applied options change for the host.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct KernelOpts {
    /// Stored points per array (`BUF_SIZE`), if changed.
    pub buf_size: Option<usize>,
    /// Results per stored point, if changed.
    pub keep_every: Option<u32>,
    pub filter_off: bool,
}

/// Stored points the seed kernels can hold: six float arrays of N words in the 64K-word
/// ERAM0 with the rest of `.bss`.
pub const MAX_POINTS: usize = 10_000;

fn one<'a>(src: &'a str, file: &str, pat: &str, opt: &str) -> Result<usize, String> {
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

/// Applies `opts` (each `KEY=VALUE`) to the kernel `file`'s text.
pub fn apply(src: &str, file: &str, opts: &[String]) -> Result<(String, KernelOpts), String> {
    let mut out = src.to_string();
    let mut k = KernelOpts::default();
    let ddoff = file.to_ascii_uppercase().contains("DDOFF");
    let sdof = file.to_ascii_uppercase().contains("SDOF");
    for o in opts {
        let (key, val) = o.split_once('=').ok_or_else(|| format!("--kernel-opt {o}: expected KEY=VALUE (filter=off, record_points=N, store_every=N)"))?;
        let (key, val) = (key.trim(), val.trim());
        let num = |lo: usize, hi: usize| -> Result<usize, String> {
            match val.parse::<usize>() {
                Ok(n) if (lo..=hi).contains(&n) => Ok(n),
                _ => Err(format!("--kernel-opt {o}: {key} must be a whole number {lo}..={hi}")),
            }
        };
        match key {
            "filter" => match val {
                "on" => {}
                "off" => {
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
                    k.filter_off = true;
                }
                _ => return Err(format!("--kernel-opt {o}: filter is on or off")),
            },
            "record_points" => {
                let n = num(2, MAX_POINTS)?;
                let at = one(&out, file, "#define BUF_SIZE ", o)? + "#define BUF_SIZE ".len();
                let end = at + out[at..].find(|c: char| !c.is_ascii_digit()).unwrap_or(out.len() - at);
                out = format!("{}{n}{}", &out[..at], &out[end..]);
                k.buf_size = Some(n);
            }
            "store_every" => {
                let n = num(1, 100_000)?;
                if sdof {
                    // Declare the counter on the globals' first line, count on the store's.
                    let decl = "long int counter = 0, index = 0;";
                    let at = one(&out, file, decl, o)?;
                    out.replace_range(at..at + decl.len(), "long int counter = 0, index = 0, kept = 0;");
                    let inc = "index += 1;";
                    let at = one(&out, file, inc, o)?;
                    out.replace_range(at..at + inc.len(), &format!("kept += 1; if(kept == {n}){{ index += 1; kept = 0; }}"));
                } else {
                    let at = one(&out, file, "if(count2 == ", o)? + "if(count2 == ".len();
                    let end = at + out[at..].find(')').ok_or_else(|| format!("--kernel-opt {o}: unclosed `if(count2 ==`"))?;
                    out.replace_range(at..end, &n.to_string());
                }
                k.keep_every = Some(n as u32);
            }
            _ => return Err(format!("--kernel-opt {o}: unknown option `{key}` (filter=off, record_points=N, store_every=N)")),
        }
    }
    Ok((out, k))
}

#[cfg(test)]
mod tests {
    use super::*;

    const SDOF: &str = include_str!("../../isr-kernel/kernels/C40SDOF.C");
    const DDOF: &str = include_str!("../../isr-kernel/kernels/C40DDOF.C");

    #[test]
    fn options_patch_the_kernels_and_keep_the_lines() {
        let (s, k) = apply(SDOF, "C40SDOF.C", &["filter=off".into(), "record_points=600".into(), "store_every=3".into()]).unwrap();
        assert_eq!(s.lines().count(), SDOF.lines().count());
        assert!(s.contains("\nFY=TY;\n") && s.contains("\nFU=TU;\n") && !s.contains("3.917907865*ya1"));
        assert!(s.contains("#define BUF_SIZE 600 ") && s.contains("if(kept == 3){ index += 1; kept = 0; }"));
        assert_eq!(k, KernelOpts { buf_size: Some(600), keep_every: Some(3), filter_off: true });
        let (d, _) = apply(DDOF, "C40DDOF.C", &["filter=off".into(), "store_every=4".into()]).unwrap();
        assert_eq!(d.lines().count(), DDOF.lines().count());
        assert!(d.contains("\nFY=TY;\n") && d.contains("if(count2 == 4)"));
        for bad in ["filter=maybe", "record_points=1", "record_points=x", "depth=3", "store_every"] {
            assert!(apply(SDOF, "C40SDOF.C", &[bad.into()]).is_err(), "{bad}");
        }
        assert!(apply(SDOF, "C40DDOFF.C", &["filter=off".into()]).unwrap_err().contains("separate"));
    }
}
