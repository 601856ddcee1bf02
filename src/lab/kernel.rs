//! The kernel of a run: a seed kernel compiled from the embedded C (with `--decimate` or
//! `--fs`, `--points` and `--kernel-opt` applied to its text), or a COFF file; then `--set`
//! patches on its `.cinit`.
//!
//! `--set SYMBOL=VALUE` patches an initialized global before the load: the symbol (with or
//! without its leading `_`) is looked up in the COFF symbol table, and the word of the
//! `.cinit` record that initializes its address is replaced (the C runtime's c_int00 copies
//! `.cinit` into `.bss`, so the kernel starts with the new value). The value is stored as a
//! C40 single-precision float when the symbol's COFF type is float/double, or when the
//! type is unknown and VALUE has a `.`, `e` or `E`; otherwise as a 32-bit integer.
//! `SYMBOL[K]=VALUE` patches element K of an array.

use std::path::Path;

use c40_loader::coff::Coff;
use c40_loader::host::Program;

use super::kernel_opts::KernelOpts;

/// One of the seed's kernels, embedded.
pub struct Seed {
    pub name: &'static str,
    pub file: &'static str,
    pub src: &'static str,
    pub cmd: &'static str,
    pub program: Program,
}

pub const SEEDS: [Seed; 5] = [
    Seed {
        name: "sdof",
        file: "C40SDOF",
        src: include_str!("../../isr-kernel/kernels/C40SDOF.C"),
        cmd: include_str!("../../isr-kernel/cmd/C40SDOF.CMD"),
        program: Program::Pcsdof,
    },
    // C40SDOF.C with §5.5's z-domain correction computed in the ISR (issue 18 item 3).
    Seed {
        name: "sdof-z",
        file: "C40SDOFZ",
        src: include_str!("../../isr-kernel/kernels/C40SDOFZ.C"),
        cmd: include_str!("../../isr-kernel/cmd/C40SDOF.CMD"),
        program: Program::Pcsdof,
    },
    Seed {
        name: "ddof",
        file: "C40DDOF",
        src: include_str!("../../isr-kernel/kernels/C40DDOF.C"),
        cmd: include_str!("../../isr-kernel/cmd/C40DDOF.CMD"),
        program: Program::Pcddof,
    },
    Seed {
        name: "ddof-printed",
        file: "C40DDOF_PRINTED",
        src: include_str!("../../isr-kernel/kernels/C40DDOF_PRINTED.C"),
        cmd: include_str!("../../isr-kernel/cmd/C40DDOF.CMD"),
        program: Program::Pcddof,
    },
    Seed {
        name: "ddoff",
        file: "C40DDOFF",
        src: include_str!("../../isr-kernel/kernels/C40DDOFF.C"),
        cmd: include_str!("../../isr-kernel/cmd/C40DDOFF.CMD"),
        program: Program::Pcddoff,
    },
];

pub fn seed_kernel(name: &str) -> Result<&'static Seed, String> {
    let n = name.to_ascii_lowercase().replace('_', "-");
    SEEDS
        .iter()
        .find(|s| s.name == n)
        .ok_or_else(|| format!("unknown kernel `{name}` (sdof, sdof-z, ddof, ddof-printed, ddoff)"))
}

/// How the kernel's rate is set: as printed, `--decimate N` at 4 kHz, or `--fs`'s choice.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum KernelRate {
    Printed,
    Decimate(u32),
    Fs(RateChoice),
}

impl KernelRate {
    /// From `decimate` and `fs` (which exclude each other).
    pub fn of(decimate: Option<u32>, fs: Option<f64>) -> Result<KernelRate, String> {
        Ok(match (decimate, fs) {
            (Some(_), Some(_)) => return Err("decimate and fs (--decimate, --fs) exclude each other".into()),
            (Some(n), None) => KernelRate::Decimate(n),
            (None, Some(f)) => KernelRate::Fs(choose_rate(f)?),
            (None, None) => KernelRate::Printed,
        })
    }

    pub fn is_printed(&self) -> bool {
        *self == KernelRate::Printed
    }
}

/// The seed kernel's C text with `--decimate` or `--fs`, `--points` and `--kernel-opt`
/// applied.
pub fn kernel_source(s: &Seed, rate: KernelRate, points: Option<u32>, opts: &KernelOpts) -> Result<String, String> {
    let file = format!("{}.C", s.file);
    let mut src = match rate {
        KernelRate::Printed => s.src.to_string(),
        KernelRate::Decimate(n) => self::decimate(s.src, &file, n, s.program.spec().adc_rate_hz)?,
        KernelRate::Fs(c) => set_rate(s.src, &file, &c)?,
    };
    if let Some(n) = points {
        src = buf_size(&src, &file, n)?;
    }
    super::kernel_opts::apply(&src, &file, opts)
}

/// Largest `--points`: six float arrays of 10000 words fit the 64K words of ERAM0 that
/// the seed's .cmd files give .bss (10909 would be the last to link for C40SDOF.C).
pub const MAX_POINTS: u32 = 10_000;

/// Largest `--decimate`: the counter's 4000 makes fs = 1 Hz at the 4 kHz DM rate.
pub const MAX_DECIMATE: u32 = 4000;

/// `--points N` on a seed kernel's C text: its `#define BUF_SIZE 3000` becomes N (the
/// arrays, the stores and the sends all use it; the line numbers stay).
pub fn buf_size(src: &str, file: &str, n: u32) -> Result<String, String> {
    if !(2..=MAX_POINTS).contains(&n) {
        return Err(format!("--points {n}: must be 2..={MAX_POINTS} (the kernel's six arrays of N words share ERAM0's 64K words with its other data)"));
    }
    let pat = "#define BUF_SIZE ";
    let hits: Vec<usize> = src.match_indices(pat).map(|(i, _)| i).collect();
    let [i] = hits.as_slice() else {
        return Err(format!("--points: {file} has {} `{pat}` lines; which one is the record length is unclear", hits.len()));
    };
    let v = i + pat.len();
    let end = v + src[v..].find(|c: char| !c.is_ascii_digit()).unwrap_or(src.len() - v);
    Ok(format!("{}{n}{}", &src[..v], &src[end..]))
}

/// `--decimate N` on a seed kernel's C text: its one decimation test `counter == D` becomes
/// `counter == N`, and its `fs=` initializer (the effective rate the modal formulas use)
/// becomes `4000/N`, as §5.4 describes ("selecting a desired counter value"; Table 5.1 ran
/// 100, 200 and 400 Hz: N = 40, 20, 10). Line numbers are unchanged, so traces still point
/// at the printed lines.
pub fn decimate(src: &str, file: &str, n: u32, adc_rate_hz: f64) -> Result<String, String> {
    if !(1..=MAX_DECIMATE).contains(&n) {
        return Err(format!("--decimate {n}: must be 1..={MAX_DECIMATE} (fs = {adc_rate_hz}/N: {adc_rate_hz} Hz down to {} Hz)", adc_rate_hz / f64::from(MAX_DECIMATE)));
    }
    let one = |pat: &str| -> Result<usize, String> {
        let hits: Vec<usize> = src.match_indices(pat).map(|(i, _)| i).collect();
        match hits.as_slice() {
            [i] => Ok(*i),
            [] => Err(format!("--decimate: {file} has no `{pat}`")),
            _ => Err(format!("--decimate: {file} has {} `{pat}`; which one is the decimation is unclear", hits.len())),
        }
    };
    let c = one("if(counter == ")? + "if(counter == ".len();
    let c_end = c + src[c..].find(')').ok_or_else(|| format!("--decimate: {file}: unclosed `if(counter ==`"))?;
    let f = one(", fs=")? + ", fs=".len();
    let f_end = f + src[f..].find(';').ok_or_else(|| format!("--decimate: {file}: `fs=` without `;`"))?;
    let fs = adc_rate_hz / f64::from(n);
    let (first, second) = if c < f { ((c, c_end, n.to_string()), (f, f_end, fmt_fs(fs))) } else { ((f, f_end, fmt_fs(fs)), (c, c_end, n.to_string())) };
    let mut out = String::with_capacity(src.len() + 16);
    out.push_str(&src[..first.0]);
    out.push_str(&first.2);
    out.push_str(&src[first.1..second.0]);
    out.push_str(&second.2);
    out.push_str(&src[second.1..]);
    Ok(out)
}

/// What `--fs HZ` chose: a DM rate of the AMELIA/DM table (§4.1.4's eight register sets)
/// and the decimation counter that give `fs` (or the nearest rate they can give).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateChoice {
    pub dm_hz: u32,
    /// AMELIA Control with CM6 = 1 (the second write; the first is the same with CM6 = 0).
    pub control: u8,
    pub user_control: u16,
    pub decimation: u32,
    /// The rate the kernel really gets: `dm_hz / decimation`.
    pub fs_hz: f64,
}

impl RateChoice {
    pub fn exact(&self, asked: f64) -> bool {
        (self.fs_hz - asked).abs() <= 1e-9 * asked
    }
}

/// `--fs HZ`: the lowest DM rate of the table (most ISR cycles per sample) with a decimation
/// 1..=4000 giving `fs` exactly; if none does, the lowest DM rate that comes within 0.1 % of
/// it (a lower DM rate leaves the ISR more cycles per sample), else the nearest achievable
/// rate. The seed kernels' own choice is 4 kHz.
pub fn choose_rate(fs: f64) -> Result<RateChoice, String> {
    use c40_peripherals::amelia::SEED_SETS;
    if !(fs.is_finite() && fs > 0.0) {
        return Err(format!("--fs {fs}: must be a positive rate in Hz"));
    }
    // Outside the table's span no rate is near: 1e308 would get "the nearest", 4 kHz.
    let lo = f64::from(SEED_SETS.iter().map(|s| s.0).min().unwrap_or(4000)) / 4000.0;
    let hi = f64::from(SEED_SETS.iter().map(|s| s.0).max().unwrap_or(48000));
    if fs < lo * (1.0 - 1e-9) || fs > hi * (1.0 + 1e-9) {
        return Err(format!("--fs {}: outside {lo}..{hi} Hz (the DM's rates of §4.1.4, 4 to 48 kHz, with a counter 1..=4000)", crate::lab::num(fs)));
    }
    let per_rate = per_rate(fs);
    let exact = per_rate.iter().find(|(e, _)| *e <= 1e-12);
    let close = per_rate.iter().find(|(e, _)| *e <= 1e-3);
    let nearest = per_rate.iter().min_by(|a, b| a.0.total_cmp(&b.0));
    exact.or(close).or(nearest).map(|b| b.1).ok_or_else(|| format!("--fs {fs}: no DM rate and decimation reach it"))
}

/// The best counter for each DM rate of the table for `fs`, with its relative error, in
/// table order (ascending rate).
fn per_rate(fs: f64) -> Vec<(f64, RateChoice)> {
    use c40_peripherals::amelia::SEED_SETS;
    let mut per_rate: Vec<(f64, RateChoice)> = Vec::new();
    for &(dm, control, user_control) in SEED_SETS.iter() {
        let n0 = (f64::from(dm) / fs).round().clamp(1.0, 4000.0);
        let best = [n0 - 1.0, n0, n0 + 1.0]
            .into_iter()
            .filter(|n| (1.0..=4000.0).contains(n))
            .map(|n| {
                let got = f64::from(dm) / n;
                ((got - fs).abs() / fs, RateChoice { dm_hz: dm, control, user_control, decimation: n as u32, fs_hz: got })
            })
            .min_by(|a, b| a.0.total_cmp(&b.0));
        per_rate.extend(best);
    }
    per_rate
}

/// H1 cycles between two samples of a DM at `dm_hz` (H1 = CLKIN/2 = 25 MHz on the lab's
/// 50 MHz C40): the time an ISR has before the next sample.
pub fn dm_period_cycles(dm_hz: u32) -> u64 {
    25_000_000 / u64::from(dm_hz.max(1))
}

/// The rate nearest `fs` (relative error; of equals the lower DM rate) among the DM rates of
/// the table whose period is longer than `service` H1 cycles, so that an ISR taking
/// `service` ends before the next sample; `None` when no DM rate has so long a period.
pub fn rate_that_fits(fs: f64, service: u64) -> Option<RateChoice> {
    per_rate(fs)
        .into_iter()
        .filter(|(_, c)| dm_period_cycles(c.dm_hz) > service)
        .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.dm_hz.cmp(&b.1.dm_hz)))
        .map(|(_, c)| c)
}

/// What to run instead of a rate whose DM the ISR overran (its longest service `service`
/// H1 cycles, the kernel at `fs` Hz): the nearest rate whose DM period holds the service —
/// as a `--fs` value that chooses that very DM and counter for an embedded kernel
/// (`embedded`), as the DM rate and counter to program for the user's own.
pub fn fitting_rate(fs: f64, service: u64, embedded: bool) -> String {
    let Some(c) = rate_that_fits(fs, service) else {
        let slowest = c40_peripherals::amelia::SEED_SETS.iter().map(|s| s.0).min().unwrap_or(4000);
        return format!(
            "no DM rate of §4.1.4 gives a period that long (the slowest, {slowest} Hz, gives {} H1 cycles): the ISR itself must take less",
            dm_period_cycles(slowest)
        );
    };
    let period = dm_period_cycles(c.dm_hz);
    let hz = format!("{:.2}", c.fs_hz).trim_end_matches('0').trim_end_matches('.').to_string();
    if !embedded {
        return format!(
            "the nearest rate whose DM period holds that service is {hz} Hz: the {} Hz DM with a counter of {} (a {period}-cycle period)",
            c.dm_hz, c.decimation
        );
    }
    // The shortest text of the rate that `--fs` turns into this very DM and counter.
    let text = [2, 4, 6, 9, 12]
        .into_iter()
        .map(|d| {
            let t = format!("{:.*}", d, c.fs_hz);
            if t.contains('.') { t.trim_end_matches('0').trim_end_matches('.').to_string() } else { t }
        })
        .find(|t| t.parse::<f64>().ok().and_then(|f| choose_rate(f).ok()).is_some_and(|g| g.dm_hz == c.dm_hz && g.decimation == c.decimation))
        .unwrap_or_else(|| crate::lab::num(c.fs_hz));
    format!(
        "the nearest rate whose DM period holds that service is {hz} Hz: `--fs {text}` (the {} Hz DM, counter {}: a {period}-cycle period)",
        c.dm_hz, c.decimation
    )
}

/// `--fs` on a seed kernel's C text: its AMELIA Control writes (`0xB30000`, `0xF30000`) and
/// its User Control write (`0xA8E00000`) get the chosen register set, then [`decimate`] sets
/// the counter and `fs`. Each pattern must occur exactly once.
pub fn set_rate(src: &str, file: &str, c: &RateChoice) -> Result<String, String> {
    let mut out = src.to_string();
    for (from, to) in [
        ("= 0xB30000;", format!("= 0x{:02X}0000;", c.control & !c40_peripherals::amelia::CM6)),
        ("= 0xF30000;", format!("= 0x{:02X}0000;", c.control)),
        ("= 0xA8E00000;", format!("= 0x{:04X}0000;", c.user_control)),
    ] {
        let hits = out.matches(from).count();
        if hits != 1 {
            return Err(format!("--fs: {file} has {hits} `{from}` (expected the seed's one DM register write)"));
        }
        out = out.replacen(from, &to, 1);
    }
    decimate(&out, file, c.decimation, f64::from(c.dm_hz))
}

/// The printed kernels write fs with two decimals (333.33) or none (200).
fn fmt_fs(fs: f64) -> String {
    if fs.fract() == 0.0 {
        format!("{fs:.0}")
    } else {
        format!("{fs:.2}")
    }
}

/// `--set` on a COFF image: see the module doc.
pub fn apply_set(coff: &mut Coff, spec: &str) -> Result<(), String> {
    let (lhs, value) = spec.split_once('=').ok_or_else(|| format!("--set {spec}: expected SYMBOL=VALUE"))?;
    let (name, index) = match lhs.split_once('[') {
        Some((n, rest)) => {
            let k = rest.trim_end_matches(']').trim().parse::<u32>().map_err(|_| format!("--set {spec}: bad index"))?;
            (n.trim(), k)
        }
        None => (lhs.trim(), 0),
    };
    let value = value.trim();
    let sym = coff
        .symbols
        .iter()
        .find(|s| s.name == name)
        .or_else(|| coff.symbols.iter().find(|s| s.name == format!("_{name}")))
        .or_else(|| name.strip_prefix('_').and_then(|n| coff.symbols.iter().find(|s| s.name == n)))
        .ok_or_else(|| format!("--set {spec}: no symbol `{name}` (nor `_{name}`) in the executable"))?;
    let addr = sym.value.wrapping_add(index);
    // COFF basic types: T_FLOAT 6, T_DOUBLE 7 (both single precision on the C40); the
    // embedded compiler writes them, as `cl30 -g` does. Only an untyped symbol (another
    // compiler's executable without debug information) is typed by the value's text.
    let basic = sym.typ & 0xF;
    let as_float = basic == 6 || basic == 7 || (basic == 0 && value.contains(['.', 'e', 'E']));
    let typed_int = matches!(basic, 2..=5 | 12..=15) || sym.typ & 0x30 == 0x10;
    let word = if as_float {
        let x: f64 = value.parse().map_err(|_| format!("--set {spec}: `{value}` is not a number"))?;
        c40_emulator::float::single_from_f64(x).ok_or_else(|| format!("--set {spec}: {} has no C40 single value", super::num(x)))?
    } else {
        let v = value.trim_start_matches('+');
        let x: i64 = if let Some(h) = v.strip_prefix("0x").or_else(|| v.strip_prefix("0X")) {
            i64::from_str_radix(h, 16)
        } else {
            v.parse()
        }
        .map_err(|_| match typed_int {
            true => format!("--set {spec}: `{}` is an integer (its COFF type) and `{value}` is not one", sym.name),
            false => format!("--set {spec}: `{value}` is not an integer (write 1.0 for a float)"),
        })?;
        if !(i32::MIN as i64..=u32::MAX as i64).contains(&x) {
            return Err(format!("--set {spec}: {x} does not fit a 32-bit word"));
        }
        x as u32
    };
    // The .cinit records: [count, address, count words]…, ending with a 0 count.
    let cinit = coff
        .sections
        .iter_mut()
        .find(|s| s.name == ".cinit")
        .ok_or_else(|| format!("--set {spec}: the executable has no .cinit section"))?;
    let d = &mut cinit.data;
    if let Some((at, _)) = cinit_record(d, addr) {
        d[at] = word;
        return Ok(());
    }
    // The symbol itself initialized, the index past its words: say so, not "no record".
    if let Some((_, n)) = cinit_record(d, sym.value).filter(|_| index != 0) {
        return Err(format!(
            "--set {spec}: index {index} is past `{}`'s {n} initialized word{} (indices 0..={})",
            sym.name,
            if n == 1 { "" } else { "s" },
            n - 1
        ));
    }
    Err(format!(
        "--set {spec}: `{}` (0x{addr:08X}) has no .cinit record (not an initialized global)",
        sym.name
    ))
}

/// The `.cinit` record word that initializes `addr`, as its index in the records `d`
/// ([count, address, count words]…, ending with a 0 count), and how many words that
/// record initializes from `addr` on; none if no whole record holds `addr`.
fn cinit_record(d: &[u32], addr: u32) -> Option<(usize, u32)> {
    let mut i = 0usize;
    while i + 1 < d.len() && d[i] != 0 {
        let (n, base) = (d[i], d[i + 1]);
        if addr >= base && addr - base < n && i + 2 + n as usize <= d.len() {
            return Some((i + 2 + (addr - base) as usize, n - (addr - base)));
        }
        i += 2 + n as usize;
    }
    None
}

pub fn program_for_file(path: &Path) -> Program {
    let n = path.file_name().map(|n| n.to_string_lossy().to_ascii_uppercase()).unwrap_or_default();
    if n.contains("DDOFF") {
        Program::Pcddoff
    } else if n.contains("DDOF") {
        Program::Pcddof
    } else {
        Program::Pcsdof
    }
}


#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimate_patches_counter_and_fs_once() {
        let src = "float alpha=0.01, fs=333.33;\nif(counter == 12){ x; }\n";
        let out = decimate(src, "K.C", 40, 4000.0).unwrap();
        assert_eq!(out, "float alpha=0.01, fs=100;\nif(counter == 40){ x; }\n");
        let out = decimate(src, "K.C", 12, 4000.0).unwrap();
        assert_eq!(out, src);
        assert!(decimate("if(counter == 1){} if(counter == 2){} , fs=1;", "K.C", 3, 4000.0).unwrap_err().contains("2 `if(counter == `"));
        assert!(decimate(src, "K.C", 0, 4000.0).is_err());
    }

    #[test]
    fn fs_picks_the_lowest_dm_rate_that_gives_it() {
        // §4.1.4's rates: 4, 6, 8, 12, 16, 24, 32, 48 kHz. 64 Hz = 8000/125 (4000/62.5 and
        // 6000/93.75 are not whole counters); 200 Hz = 4000/20; 128 Hz = 16000/125; 110 Hz is
        // nowhere exact.
        let c = choose_rate(64.0).unwrap();
        assert_eq!((c.dm_hz, c.decimation, c.control, c.user_control), (8000, 125, 0xF3, 0xA8A0));
        assert!(c.exact(64.0));
        assert_eq!((choose_rate(200.0).unwrap().dm_hz, choose_rate(200.0).unwrap().decimation), (4000, 20));
        assert_eq!(choose_rate(128.0).unwrap().decimation, 125);
        // 110 Hz: the first table rate within 0.1 % is 12000/109 = 110.092 Hz (4000/36 =
        // 111.1, 6000/55 = 109.09, 8000/73 = 109.59 are further); 32000/291 = 109.966 is nearer
        // but would leave the ISR 781 cycles.
        let c = choose_rate(110.0).unwrap();
        assert!(!c.exact(110.0));
        assert_eq!((c.dm_hz, c.decimation), (12000, 109));
        // 1 Hz = 4000/4000 and 48 kHz = 48000/1 are the ends; beyond them nothing is near.
        assert_eq!(choose_rate(1.0).unwrap().fs_hz, 1.0);
        assert_eq!(choose_rate(48000.0).unwrap().fs_hz, 48000.0);
        for fs in [0.9, 48001.0, 1e308, 1e-300] {
            let e = choose_rate(fs).unwrap_err();
            assert!(e.contains("outside 1..48000 Hz"), "{e}");
        }
        assert!(choose_rate(0.0).is_err() && choose_rate(f64::NAN).is_err());
        let src = "x = 0xB30000;\ny = 0xF30000;\nz = 0xA8E00000;\nfloat a=1, fs=200;\nif(counter == 20){}";
        let out = set_rate(src, "K.C", &choose_rate(64.0).unwrap()).unwrap();
        assert_eq!(out, "x = 0xB30000;\ny = 0xF30000;\nz = 0xA8A00000;\nfloat a=1, fs=64;\nif(counter == 125){}");
    }

    #[test]
    fn the_rate_that_fits_a_service_is_the_nearest_with_a_long_enough_dm_period() {
        // Periods, 25 MHz / DM rate: 4 kHz 6250, 6 kHz 4166, 8 kHz 3125, 12 kHz 2083,
        // 16 kHz 1562 H1 cycles. Near 110 Hz the counters give 4000/36 = 111.11 (1.0 % off),
        // 6000/55 = 109.09 (0.83 %), 8000/73 = 109.59 (0.37 %), 12000/109 = 110.09 (0.083 %),
        // 32000/291 = 109.97 (0.031 %).
        let pick = |service| rate_that_fits(110.0, service).map(|c| (c.dm_hz, c.decimation));
        assert_eq!(pick(0), Some((32000, 291)));
        assert_eq!(pick(2000), Some((12000, 109)));
        assert_eq!(pick(2100), Some((8000, 73)));
        // The two-mode kernel's 4295-cycle step: only the 4 kHz DM holds it.
        assert_eq!(pick(4295), Some((4000, 36)));
        assert_eq!(pick(6250), None);
        // The advice names a `--fs` that chooses that very DM and counter.
        let a = fitting_rate(110.0, 4295, true);
        assert!(a.ends_with("is 111.11 Hz: `--fs 111.11` (the 4000 Hz DM, counter 36: a 6250-cycle period)"), "{a}");
        let c = choose_rate(111.11).unwrap();
        assert_eq!((c.dm_hz, c.decimation), (4000, 36));
        assert!(fitting_rate(110.0, 4295, false).ends_with("is 111.11 Hz: the 4000 Hz DM with a counter of 36 (a 6250-cycle period)"));
        let a = fitting_rate(110.0, 7000, true);
        assert!(a.starts_with("no DM rate of §4.1.4 gives a period that long (the slowest, 4000 Hz, gives 6250 H1 cycles)"), "{a}");
    }

    #[test]
    fn set_names_an_index_past_an_initialized_global() {
        use c40_isr_kernel::cc::{self, BuildOptions};
        let s = seed_kernel("sdof").unwrap();
        let src = "float coef[3] = {1.0, 2.0, 3.0};\nint uninit[4];\nint main(void) { return (int)coef[0] + uninit[0]; }\n";
        let mut coff = cc::build(src, "T.C", s.cmd, "T.CMD", &BuildOptions::default()).unwrap().coff;
        // Three words (C: the initializer's count) at indices 0..=2; index 3 is past them.
        apply_set(&mut coff, "coef[2]=5.0").unwrap();
        let e = apply_set(&mut coff, "coef[3]=5.0").unwrap_err();
        assert!(e.contains("index 3 is past `_coef`'s 3 initialized words (indices 0..=2)"), "{e}");
        let e = apply_set(&mut coff, "coef[99999999]=1").unwrap_err();
        assert!(e.contains("index 99999999 is past"), "{e}");
        // An uninitialized array has no record at any index.
        let e = apply_set(&mut coff, "uninit[1]=1").unwrap_err();
        assert!(e.contains("has no .cinit record"), "{e}");
    }

    #[test]
    fn points_patches_buf_size_once() {
        let src = "#define BUF_SIZE 3000      /* size */\nfloat a[BUF_SIZE];\n";
        assert_eq!(buf_size(src, "K.C", 500).unwrap(), "#define BUF_SIZE 500      /* size */\nfloat a[BUF_SIZE];\n");
        assert!(buf_size(src, "K.C", 1).is_err());
        assert!(buf_size("int x;", "K.C", 10).unwrap_err().contains("0 `#define BUF_SIZE `"));
        for s in &SEEDS {
            assert!(kernel_source(s, KernelRate::Printed, Some(100), &KernelOpts::default()).unwrap().contains("#define BUF_SIZE 100 "), "{}", s.name);
        }
    }
}
