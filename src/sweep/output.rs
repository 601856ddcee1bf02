//! A sweep's files, in its output directory:
//!
//! - `sweep.csv`: a header, then one row per point in grid order: `index`, the axis values,
//!   `status`, per mode m `f{m}_mean_hz, f{m}_final_hz, f{m}_true_hz, f{m}_warped_hz,
//!   f{m}_err_true_pct, f{m}_err_warped_pct, zeta{m}_mean, modal_constant{m}_mean,
//!   convergence{m}_s, f{m}_corrected_mean_hz, f{m}_corrected_err_true_pct,
//!   zeta{m}_corrected_mean` (the last three: §5.5's correction, eq. 5.6–5.8), then `isr_min, isr_mean, isr_p99, isr_max, headroom_cycles,
//!   overruns, samples_lost, lost_in_isr, emulated_s, message` (empty: no value). While the
//!   sweep runs the file grows by whole rows as the points before them finish.
//! - `sweep.json`: `{"sweep": {points, modes, shard, spec: {base, axes, plot}}, "rows": [...]}` with
//!   every row's figures; written when the sweep (or shard) is complete.
//! - `sweep.journal.jsonl`: the spec on its first line, then each row as it finishes (any
//!   order). `--resume` reads it and `sweep.json` and runs only the missing points; it is
//!   removed once the outputs are complete.
//! - `stability.png/.svg`, `spread.png/.svg` (not for a shard: the merge draws them).
//!
//! Every file is a function of the spec and the rows alone (no times, no thread counts), so
//! `--jobs 1`, `--jobs 4` and a merge of shards give the same bytes.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::shard::Shard;
use super::{Row, SweepSpec};

pub const CSV: &str = "sweep.csv";
pub const JSON: &str = "sweep.json";
pub const JOURNAL: &str = "sweep.journal.jsonl";

/// The `sweep` block of sweep.json (and the journal's first line).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header {
    pub points: usize,
    /// Mode columns in the CSV (the most any point's program identifies).
    pub modes: u8,
    pub shard: Option<Shard>,
    pub spec: SweepSpec,
}

#[derive(Serialize, Deserialize)]
struct JsonFile {
    sweep: Header,
    rows: Vec<Row>,
}

/// A CSV/markdown number: empty when there is none.
pub(crate) fn opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x}")).unwrap_or_default()
}

/// One CSV field (RFC 4180): quoted when it holds a comma, a quote or a line break.
pub(crate) fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn value_text(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// The CSV header line.
pub fn csv_header(spec: &SweepSpec, modes: u8) -> String {
    let mut s = String::from("index");
    for a in &spec.axes {
        let _ = write!(s, ",{}", csv_field(&a.name));
    }
    s.push_str(",status");
    for m in 1..=modes {
        for c in [
            "f{}_mean_hz",
            "f{}_final_hz",
            "f{}_true_hz",
            "f{}_warped_hz",
            "f{}_err_true_pct",
            "f{}_err_warped_pct",
            "zeta{}_mean",
            "modal_constant{}_mean",
            "convergence{}_s",
            "f{}_corrected_mean_hz",
            "f{}_corrected_err_true_pct",
            "zeta{}_corrected_mean",
        ] {
            let _ = write!(s, ",{}", c.replace("{}", &m.to_string()));
        }
    }
    s.push_str(",isr_min,isr_mean,isr_p99,isr_max,headroom_cycles,overruns,samples_lost,lost_in_isr,emulated_s,message\n");
    s
}

/// One CSV line.
pub fn csv_row(r: &Row, modes: u8) -> String {
    let mut s = r.index.to_string();
    for v in &r.values {
        let _ = write!(s, ",{}", csv_field(&value_text(v)));
    }
    let _ = write!(s, ",{}", r.status.name());
    let f = r.figures.as_ref();
    for m in 0..modes as usize {
        let mf = f.and_then(|f| f.modes.get(m));
        let cols = [
            mf.and_then(|x| x.f_mean_hz),
            mf.and_then(|x| x.f_final_hz),
            mf.and_then(|x| x.f_true_hz),
            mf.and_then(|x| x.f_warped_hz),
            mf.and_then(|x| x.err_true_pct),
            mf.and_then(|x| x.err_warped_pct),
            mf.and_then(|x| x.zeta_mean),
            mf.and_then(|x| x.modal_constant_mean),
            mf.and_then(|x| x.convergence_s),
            mf.and_then(|x| x.f_corrected_mean_hz),
            mf.and_then(|x| x.err_corrected_true_pct),
            mf.and_then(|x| x.zeta_corrected_mean),
        ];
        for c in cols {
            let _ = write!(s, ",{}", opt(c));
        }
    }
    let isr = f.and_then(|f| f.isr.as_ref());
    let int = |v: Option<u64>| v.map(|x| x.to_string()).unwrap_or_default();
    let _ = writeln!(
        s,
        ",{},{},{},{},{},{},{},{},{},{}",
        int(isr.map(|i| i.min)),
        opt(isr.map(|i| i.mean)),
        int(isr.and_then(|i| i.p99)),
        int(isr.map(|i| i.max)),
        isr.map(|i| i.headroom_cycles.to_string()).unwrap_or_default(),
        int(isr.and_then(|i| i.overruns)),
        int(f.and_then(|f| f.samples_lost)),
        int(f.and_then(|f| f.lost_in_isr)),
        opt(f.map(|f| f.emulated_s)),
        csv_field(r.message.as_deref().unwrap_or("")),
    );
    s
}

/// The whole CSV of `rows` (in the order given).
pub fn format_csv(h: &Header, rows: &[Row]) -> String {
    let mut s = csv_header(&h.spec, h.modes);
    for r in rows {
        s.push_str(&csv_row(r, h.modes));
    }
    s
}

pub fn format_json(h: &Header, rows: &[Row]) -> String {
    let f = JsonFile { sweep: h.clone(), rows: rows.to_vec() };
    let mut s = serde_json::to_string_pretty(&f).expect("sweep rows serialize");
    s.push('\n');
    s
}

fn io(p: &Path) -> impl Fn(std::io::Error) -> String + '_ {
    move |e| format!("{}: {e}", p.display())
}

/// The journal and the growing CSV of a running sweep.
pub struct Writer {
    dir: PathBuf,
    header: Header,
    /// The grid points of this run (shard), in order.
    order: Vec<usize>,
    rows: BTreeMap<usize, Row>,
    /// Rows of `order` before this position are in the CSV.
    written: usize,
    csv: std::fs::File,
    journal: std::fs::File,
}

impl Writer {
    /// Starts the outputs in `dir`: with `resume`, the rows already there (sweep.json,
    /// journal) of the same sweep are kept and returned in the writer; without, the
    /// directory's sweep files are started anew.
    pub fn open(dir: &Path, header: Header, order: Vec<usize>, resume: bool) -> Result<Writer, String> {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let rows = if resume { load(dir, &header)? } else { BTreeMap::new() };
        let jp = dir.join(JOURNAL);
        let mut journal = std::fs::File::create(&jp).map_err(io(&jp))?;
        let mut text = serde_json::to_string(&header).map_err(|e| e.to_string())? + "\n";
        for r in rows.values() {
            text += &(serde_json::to_string(r).map_err(|e| e.to_string())? + "\n");
        }
        journal.write_all(text.as_bytes()).and_then(|_| journal.sync_data()).map_err(io(&jp))?;
        let cp = dir.join(CSV);
        let mut csv = std::fs::File::create(&cp).map_err(io(&cp))?;
        csv.write_all(csv_header(&header.spec, header.modes).as_bytes()).map_err(io(&cp))?;
        let mut w = Writer { dir: dir.to_path_buf(), header, order, rows, written: 0, csv, journal };
        w.flush_csv()?;
        Ok(w)
    }

    /// Points of the run still to do.
    pub fn missing(&self) -> Vec<usize> {
        self.order.iter().copied().filter(|k| !self.rows.contains_key(k)).collect()
    }

    /// Records a finished row: the journal at once, the CSV as far as the grid order allows.
    pub fn add(&mut self, r: Row) -> Result<(), String> {
        let jp = self.dir.join(JOURNAL);
        let line = serde_json::to_string(&r).map_err(|e| e.to_string())? + "\n";
        self.journal.write_all(line.as_bytes()).and_then(|_| self.journal.flush()).map_err(io(&jp))?;
        self.rows.insert(r.index, r);
        self.flush_csv()
    }

    fn flush_csv(&mut self) -> Result<(), String> {
        let mut s = String::new();
        while let Some(r) = self.order.get(self.written).and_then(|k| self.rows.get(k)) {
            s.push_str(&csv_row(r, self.header.modes));
            self.written += 1;
        }
        let cp = self.dir.join(CSV);
        self.csv.write_all(s.as_bytes()).and_then(|_| self.csv.flush()).map_err(io(&cp))
    }

    /// Writes the complete outputs (atomically) and removes the journal; returns the rows.
    pub fn finish(self, plots: bool) -> Result<Vec<Row>, String> {
        let rows: Vec<Row> = self.order.iter().filter_map(|k| self.rows.get(k).cloned()).collect();
        if rows.len() != self.order.len() {
            return Err(format!("{} points have no row", self.order.len() - rows.len()));
        }
        drop(self.csv);
        write_outputs(&self.dir, &self.header, &rows, plots)?;
        let jp = self.dir.join(JOURNAL);
        std::fs::remove_file(&jp).map_err(io(&jp))?;
        Ok(rows)
    }
}

/// sweep.csv, sweep.json and (unless a shard, or `plots` is off) the figures.
pub fn write_outputs(dir: &Path, h: &Header, rows: &[Row], plots: bool) -> Result<Vec<PathBuf>, String> {
    let mut out = Vec::new();
    for (name, text) in [(CSV, format_csv(h, rows)), (JSON, format_json(h, rows))] {
        let p = dir.join(name);
        c40_loader::coff::write_file_atomic(&p, text.as_bytes()).map_err(io(&p))?;
        out.push(p);
    }
    if plots && h.shard.is_none() {
        out.extend(super::plot::write(dir, &h.spec, rows)?);
    }
    Ok(out)
}

/// Rows of a previous run of the same sweep in `dir` (sweep.json, then the journal; a torn
/// last journal line is skipped).
fn load(dir: &Path, h: &Header) -> Result<BTreeMap<usize, Row>, String> {
    let mut rows = BTreeMap::new();
    let jp = dir.join(JSON);
    if let Ok(text) = std::fs::read_to_string(&jp) {
        let f: JsonFile = serde_json::from_str(&text).map_err(|e| format!("--resume: {}:{}:{}: {e}", jp.display(), e.line(), e.column()))?;
        if f.sweep != *h {
            return Err(format!("--resume: {} is of another sweep (its spec, shard or grid differ); use another --out", jp.display()));
        }
        rows.extend(f.rows.into_iter().map(|r| (r.index, r)));
    }
    let jp = dir.join(JOURNAL);
    if let Ok(text) = std::fs::read_to_string(&jp) {
        let mut lines = text.lines();
        if let Some(first) = lines.next() {
            let old: Header = serde_json::from_str(first).map_err(|e| format!("--resume: {}:1: {e}", jp.display()))?;
            if old != *h {
                return Err(format!("--resume: {} is of another sweep (its spec, shard or grid differ); use another --out", jp.display()));
            }
        }
        for l in lines {
            if let Ok(r) = serde_json::from_str::<Row>(l) {
                rows.insert(r.index, r);
            }
        }
    }
    Ok(rows)
}

/// `c40emu sweep merge DIR…`: the shards' sweep.json files, checked to be the shards of one
/// sweep with every point once, written into `out` as the unsharded sweep would be.
pub fn merge(dirs: &[PathBuf], out: &Path, plots: bool) -> Result<Vec<PathBuf>, String> {
    let mut header: Option<Header> = None;
    let mut seen = Vec::new();
    let mut rows: BTreeMap<usize, Row> = BTreeMap::new();
    for d in dirs {
        let p = d.join(JSON);
        let text = std::fs::read_to_string(&p).map_err(|e| format!("merge: {}: {e} (is the shard finished?)", p.display()))?;
        let f: JsonFile = serde_json::from_str(&text).map_err(|e| format!("merge: {}:{}:{}: {e}", p.display(), e.line(), e.column()))?;
        let shard = f.sweep.shard.unwrap_or(Shard { index: 0, count: 1 });
        let mut h = f.sweep.clone();
        h.shard = None;
        match &header {
            None => header = Some(h),
            Some(h0) if *h0 != h => return Err(format!("merge: {} is of another sweep than {}", p.display(), dirs[0].display())),
            _ => {}
        }
        if let Some((_, s0)) = seen.first() {
            let s0: &Shard = s0;
            if s0.count != shard.count {
                return Err(format!("merge: {} is shard {}/{} but {} is of {} shards", p.display(), shard.index, shard.count, dirs[0].display(), s0.count));
            }
        }
        if let Some((dup, _)) = seen.iter().find(|(_, s): &&(PathBuf, Shard)| s.index == shard.index) {
            return Err(format!("merge: {} and {} are both shard {}/{}", dup.display(), p.display(), shard.index, shard.count));
        }
        seen.push((d.clone(), shard));
        for r in f.rows {
            if rows.insert(r.index, r).is_some() {
                return Err(format!("merge: a point is in two shards ({})", p.display()));
            }
        }
    }
    let h = header.ok_or("merge: no shard directories given")?;
    let count = seen[0].1.count;
    if seen.len() != count {
        let have: Vec<usize> = seen.iter().map(|s| s.1.index).collect();
        let missing: Vec<String> = (0..count).filter(|i| !have.contains(i)).map(|i| format!("{i}/{count}")).collect();
        return Err(format!("merge: shards {} are missing", missing.join(", ")));
    }
    if rows.len() != h.points || rows.keys().enumerate().any(|(i, &k)| i != k) {
        return Err(format!("merge: {} of {} points have rows (a shard is unfinished?)", rows.len(), h.points));
    }
    std::fs::create_dir_all(out).map_err(io(out))?;
    let rows: Vec<Row> = rows.into_values().collect();
    write_outputs(out, &h, &rows, plots)
}
