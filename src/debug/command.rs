//! The debugger's command line: DB40's vocabulary where it has a word for the job (`run`,
//! `go`, `step`, `runb`, `ba`/`bd`/`bl`/`br`, `wa`/`wd`/`wr`, `disp`, `?`/`eval`, `mem`,
//! `dasm`, `reg`, `fill`, `?clk`), and `next`, `wp`, `bi`, `bo`, `set` for what it has not.
//! Arguments are separated by blanks or commas outside parentheses and brackets.

use super::show::Fmt;
use c40_emulator::chip::WatchKind;

/// A parsed command.
#[derive(Clone, Debug, PartialEq)]
pub enum Cmd {
    /// `run` / `go`: run to the next stop.
    Run,
    /// `go ADDR|SYM|FILE:LINE`: run to there (or an earlier stop).
    Go(String),
    /// `runb`: run to the next stop and print the cycles it took (DB40's benchmark run).
    Runb,
    /// `step [N]`: N instructions (an interrupt entry is a step of its own).
    Step(u64),
    /// `next [N]`: N C lines, calls and interrupts stepped over.
    Next(u64),
    /// `ba ADDR|SYM|FILE:LINE`.
    Ba(String),
    /// `bd N|ADDR|SYM|FILE:LINE|*`: delete stops (breakpoints, watchpoints, `bi`, `bo`).
    Bd(String),
    Bl,
    /// `br`: delete every stop.
    Br,
    /// `wp ADDR [r|w|rw]`.
    Wp(String, WatchKind),
    /// `bi VECTOR`: stop after that interrupt's entry.
    Bi(String),
    /// `bo [CYCLES|off]`: stop when an ISR's response reaches CYCLES (default: the period).
    Bo(Option<Option<u64>>),
    /// `wa EXPR [fmt]`: add to the watch window.
    Wa(String, Option<Fmt>),
    /// `wd N`: delete watch-window entry N.
    Wd(usize),
    /// `wr`: clear the watch window.
    Wr,
    /// `disp SYM [COUNT] [fmt]` (COUNT 0: not given; a struct shows its members).
    Disp(String, u32, Option<Fmt>),
    /// `? EXPR [fmt]` / `eval EXPR [fmt]`.
    Eval(String, Option<Fmt>),
    /// `?clk`: the cycle counter and the ISR timing around it.
    Clk,
    /// `mem ADDR [N] [fmt]`.
    Mem(String, u32, Fmt),
    /// `dasm [ADDR] [N]`.
    Dasm(Option<String>, u32),
    Reg,
    /// `dma`: the six DMA channels.
    Dma,
    /// `fill ADDR N VALUE`.
    Fill(String, u32, String),
    /// `set TARGET = VALUE` or `TARGET = VALUE` (a register, `CLK`, or an address).
    Set(String, String),
    /// `halt` at the prompt (the run is already stopped; Ctrl-C halts a run).
    Halt,
    Help,
    Quit,
    /// A blank line or a comment.
    Nothing,
}

/// The largest `step`/`next` count and memory span one command takes.
pub const MAX_COUNT: u64 = 100_000_000;
pub const MAX_WORDS: u32 = 65_536;

/// Split arguments at blanks and commas outside `()` and `[]`.
fn args(s: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut depth = 0i32;
    for ch in s.chars() {
        match ch {
            '(' | '[' => depth += 1,
            ')' | ']' => depth -= 1,
            _ => {}
        }
        if depth <= 0 && (ch.is_whitespace() || ch == ',') {
            if !cur.is_empty() {
                out.push(std::mem::take(&mut cur));
            }
        } else {
            cur.push(ch);
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

fn count(s: &str, what: &str, max: u64) -> Result<u64, String> {
    let n: u64 = s.parse().map_err(|_| format!("{what}: `{s}` is not a count"))?;
    if n == 0 || n > max {
        return Err(format!("{what}: {n}: give 1 to {max}"));
    }
    Ok(n)
}

fn fmt(s: &str) -> Result<Fmt, String> {
    Fmt::parse(s).ok_or_else(|| format!("`{s}` is not a format (x, d, u, o, f, e)"))
}

/// An expression with an optional format after a comma or as its last word.
fn expr_fmt(rest: &str) -> (String, Option<Fmt>) {
    let rest = rest.trim();
    if let Some((e, f)) = rest.rsplit_once(',') {
        if let Some(f) = Fmt::parse(f.trim()) {
            return (e.trim().to_string(), Some(f));
        }
    }
    if let Some((e, f)) = rest.rsplit_once(char::is_whitespace) {
        if let Some(f) = Fmt::parse(f.trim()) {
            if !e.trim().is_empty() {
                return (e.trim().to_string(), Some(f));
            }
        }
    }
    (rest.to_string(), None)
}

/// Parse one command line. One arm per command (the table `help` prints), kept whole so
/// the command language reads in one place; the longer argument forms are `wp`, `disp`
/// and `mem`.
pub fn parse(line: &str) -> Result<Cmd, String> {
    let line = line.trim();
    if line.is_empty() || line.starts_with('#') || line.starts_with(';') {
        return Ok(Cmd::Nothing);
    }
    // `?clk`, `?expr`: `?` needs no blank after it
    let (word, rest) = match line.strip_prefix('?') {
        Some(r) => ("?", r.trim()),
        None => match line.split_once(char::is_whitespace) {
            Some((w, r)) => (w, r.trim()),
            None => (line, ""),
        },
    };
    let lw = word.to_ascii_lowercase();
    // `TARGET = VALUE`
    if let Some((t, v)) = line.split_once('=') {
        let plain = !v.starts_with('=') && !t.ends_with(['!', '<', '>', '=']);
        if plain && !KNOWN.contains(&lw.as_str()) {
            return set(t, v);
        }
    }
    let a = args(rest);
    let none = |c: Cmd| if a.is_empty() { Ok(c) } else { Err(format!("{word} takes no arguments")) };
    let need = |what: &str| -> Result<String, String> {
        if rest.is_empty() {
            Err(format!("{word}: expected {what}"))
        } else {
            Ok(rest.to_string())
        }
    };
    match lw.as_str() {
        "run" | "r" | "c" | "cont" | "continue" => none(Cmd::Run),
        "go" | "g" => Ok(if rest.is_empty() { Cmd::Run } else { Cmd::Go(rest.to_string()) }),
        "runb" => none(Cmd::Runb),
        "step" | "s" | "stepi" | "si" => match a.as_slice() {
            [] => Ok(Cmd::Step(1)),
            [n] => Ok(Cmd::Step(count(n, word, MAX_COUNT)?)),
            _ => Err(format!("{word} [N]: one count")),
        },
        "next" | "n" => match a.as_slice() {
            [] => Ok(Cmd::Next(1)),
            [n] => Ok(Cmd::Next(count(n, word, MAX_COUNT)?)),
            _ => Err(format!("{word} [N]: one count")),
        },
        "ba" | "b" | "break" => Ok(Cmd::Ba(need("an address, a symbol or FILE:LINE")?)),
        "bd" | "delete" => Ok(Cmd::Bd(need("a stop number (bl lists them), an address or *")?)),
        "bl" => none(Cmd::Bl),
        "br" => none(Cmd::Br),
        "wp" | "watch" => wp(&a),
        "bi" => match a.as_slice() {
            [v] => Ok(Cmd::Bi(v.clone())),
            _ => Err("bi: expected one interrupt (IIOF1, TINT0, … or a vector number)".into()),
        },
        "bo" => match a.as_slice() {
            [] => Ok(Cmd::Bo(None)),
            [x] if x.eq_ignore_ascii_case("off") => Ok(Cmd::Bo(Some(None))),
            [x] => Ok(Cmd::Bo(Some(Some(count(x, "bo", u32::MAX as u64)?)))),
            _ => Err("bo [CYCLES|off]: one argument".into()),
        },
        "wa" => {
            let (e, f) = expr_fmt(&need("an expression")?);
            Ok(Cmd::Wa(e, f))
        }
        "wd" => match a.as_slice() {
            [n] => Ok(Cmd::Wd(n.parse().map_err(|_| format!("wd: `{n}` is not a watch-window number"))?)),
            _ => Err("wd: expected a watch-window number".into()),
        },
        "wr" => none(Cmd::Wr),
        "disp" => disp(&a),
        "?" | "eval" | "e" | "print" | "p" => {
            if rest.eq_ignore_ascii_case("clk") {
                return Ok(Cmd::Clk);
            }
            let (e, f) = expr_fmt(&need("an expression")?);
            Ok(Cmd::Eval(e, f))
        }
        "mem" | "x" => mem(&a),
        "dasm" | "u" => match a.as_slice() {
            [] => Ok(Cmd::Dasm(None, 10)),
            [x] => Ok(Cmd::Dasm(Some(x.clone()), 10)),
            [x, n] => Ok(Cmd::Dasm(Some(x.clone()), count(n, "dasm", MAX_WORDS as u64)? as u32)),
            _ => Err("dasm [ADDR] [N]: too many arguments".into()),
        },
        "reg" | "regs" => none(Cmd::Reg),
        "dma" => none(Cmd::Dma),
        "fill" => match a.as_slice() {
            [x, n, v] => Ok(Cmd::Fill(x.clone(), count(n, "fill", MAX_WORDS as u64)? as u32, v.clone())),
            _ => Err("fill: expected ADDR N VALUE".into()),
        },
        "set" => match rest.split_once('=') {
            Some((t, v)) => set(t, v),
            None => Err("set: expected TARGET = VALUE".into()),
        },
        "halt" => none(Cmd::Halt),
        "help" | "h" => Ok(Cmd::Help),
        "quit" | "q" | "exit" => none(Cmd::Quit),
        _ => Err(format!("unknown command `{word}` (help lists the commands)")),
    }
}

/// `wp ADDR [r|w|rw]`: a watchpoint, on writes by default.
fn wp(a: &[String]) -> Result<Cmd, String> {
    let (addr, kind) = match a {
        [x] => (x.clone(), WatchKind::Write),
        [x, k] => (
            x.clone(),
            match k.to_ascii_lowercase().as_str() {
                "r" => WatchKind::Read,
                "w" => WatchKind::Write,
                "rw" | "wr" => WatchKind::ReadWrite,
                _ => return Err(format!("wp: `{k}`: r, w or rw")),
            },
        ),
        [] => return Err("wp: expected ADDR [r|w|rw]".into()),
        _ => return Err("wp ADDR [r|w|rw]: too many arguments".into()),
    };
    Ok(Cmd::Wp(addr, kind))
}

/// `disp SYM [COUNT] [fmt]`: a number second is the count, anything else the format.
fn disp(a: &[String]) -> Result<Cmd, String> {
    let (sym, n, f) = match a {
        [s] => (s.clone(), 0, None),
        [s, x] => match x.parse::<u64>() {
            Ok(_) => (s.clone(), count(x, "disp", MAX_WORDS as u64)? as u32, None),
            Err(_) => (s.clone(), 0, Some(fmt(x)?)),
        },
        [s, n, f] => (s.clone(), count(n, "disp", MAX_WORDS as u64)? as u32, Some(fmt(f)?)),
        [] => return Err("disp: expected SYM [COUNT] [fmt]".into()),
        _ => return Err("disp SYM [COUNT] [fmt]: too many arguments".into()),
    };
    Ok(Cmd::Disp(sym, n, f))
}

/// `mem ADDR [N] [fmt]`: 16 words in hex by default; a number second is the count.
fn mem(a: &[String]) -> Result<Cmd, String> {
    let (addr, n, f) = match a {
        [x] => (x.clone(), 16, Fmt::Hex),
        [x, y] => match y.parse::<u64>() {
            Ok(_) => (x.clone(), count(y, "mem", MAX_WORDS as u64)? as u32, Fmt::Hex),
            Err(_) => (x.clone(), 16, fmt(y)?),
        },
        [x, n, f] => (x.clone(), count(n, "mem", MAX_WORDS as u64)? as u32, fmt(f)?),
        [] => return Err("mem: expected ADDR [N] [fmt]".into()),
        _ => return Err("mem ADDR [N] [fmt]: too many arguments".into()),
    };
    Ok(Cmd::Mem(addr, n, f))
}

/// Command words that may have `=` in their arguments (everything else with one is an
/// assignment).
const KNOWN: [&str; 3] = ["set", "wa", "?"];

fn set(t: &str, v: &str) -> Result<Cmd, String> {
    let (t, v) = (t.trim(), v.trim());
    if t.is_empty() || v.is_empty() {
        return Err("expected TARGET = VALUE".into());
    }
    Ok(Cmd::Set(t.to_string(), v.to_string()))
}

/// The `help` text.
pub const HELP: &str = "\
run | go             run to the next stop (breakpoint, watchpoint, bi, bo, Ctrl-C, the end)
go ADDR|SYM|F:L      run to there
runb                 run to the next stop, print the H1 cycles taken (CLK restarts at 0)
step [N]             N instructions (an interrupt entry counts as one), each printed
next [N]             N C lines, stepping over calls and interrupts
halt                 (Ctrl-C while running) stop at an instruction boundary
ba ADDR|SYM|F:L      breakpoint                bl  list stops    br  delete all stops
bd N|ADDR|SYM|F:L|*  delete a stop             wp ADDR [r|w|rw]  watchpoint (CPU data accesses)
bi VECTOR            stop after an interrupt's entry (IIOF1, TINT0, …, or 0-63)
bo [CYCLES|off]      stop when an ISR's response reaches CYCLES (default: the sample period)
wa EXPR [fmt]        watch window (shown at every stop)    wd N  delete    wr  clear
disp SYM [N] [fmt]   N words from SYM          mem ADDR [N] [fmt]  memory rows
? EXPR [fmt]         evaluate (eval)           ?clk  the cycle counter, emulated time, ISR timing
dasm [ADDR] [N]      disassembly with labels and C lines       reg  registers
dma                  the six DMA channels: control decoded, addresses, counter, words, the wait in progress
set T = V | T = V    set a register, CLK, or memory (T an address or symbol); a V with a point or an
                     exponent is stored as a C40 float (0.0), one without as an integer (0 reads as 1.0 in f)
fill ADDR N VALUE    N words
quit                 end the session (the run is abandoned)
formats: x hex, d signed, u unsigned, o octal, f C40 float, e float with exponent
numbers: 123, 0x7B, 7Bh; symbols with or without `_`; registers R0-R11 AR0-AR7 DP IR0 IR1 BK SP ST DIE IIE IIF RS RE RC PC IVTP TVTP; CLK";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commands() {
        assert_eq!(parse("run").unwrap(), Cmd::Run);
        assert_eq!(parse("go _c_int04").unwrap(), Cmd::Go("_c_int04".into()));
        assert_eq!(parse("step 5").unwrap(), Cmd::Step(5));
        assert_eq!(parse("?clk").unwrap(), Cmd::Clk);
        assert_eq!(parse("? clk").unwrap(), Cmd::Clk);
        assert_eq!(parse("clk = 0").unwrap(), Cmd::Set("clk".into(), "0".into()));
        assert_eq!(parse("? W1,f").unwrap(), Cmd::Eval("W1".into(), Some(Fmt::Float)));
        assert_eq!(parse("? W1 + 1 x").unwrap(), Cmd::Eval("W1 + 1".into(), Some(Fmt::Hex)));
        assert_eq!(parse("disp WW1 3 f").unwrap(), Cmd::Disp("WW1".into(), 3, Some(Fmt::Float)));
        assert_eq!(parse("mem (WW1 + 1), 4, f").unwrap(), Cmd::Mem("(WW1 + 1)".into(), 4, Fmt::Float));
        assert_eq!(parse("wp W1 rw").unwrap(), Cmd::Wp("W1".into(), WatchKind::ReadWrite));
        assert_eq!(parse("set R0 = 1.5").unwrap(), Cmd::Set("R0".into(), "1.5".into()));
        assert_eq!(parse("ba C40SDOF.C:166").unwrap(), Cmd::Ba("C40SDOF.C:166".into()));
        assert_eq!(parse("bo off").unwrap(), Cmd::Bo(Some(None)));
        assert_eq!(parse("  # a comment").unwrap(), Cmd::Nothing);
    }

    #[test]
    fn bad_commands_are_one_line_errors() {
        for (l, want) in [
            ("frobnicate", "unknown command `frobnicate`"),
            ("step 0", "give 1 to"),
            ("step x", "not a count"),
            ("ba", "expected an address"),
            ("wp W1 q", "r, w or rw"),
            ("mem W1 4 z", "not a format"),
            ("run now", "takes no arguments"),
            ("fill 1 2", "expected ADDR N VALUE"),
        ] {
            let e = parse(l).unwrap_err();
            assert!(e.contains(want), "{l}: {e}");
            assert!(!e.contains('\n'));
        }
    }
}
