//! A scripted [`Target`] for tests: it records what the host writes and, once started,
//! "sends" words on comm ports at scripted emulated times, then ends as the script says
//! (halts, faults, idles for good, or runs on sending nothing).
//!
//! ```
//! use c40_loader::netapi::mock::{ScriptEnd, ScriptTarget};
//! let t = ScriptTarget::new(25_000_000)
//!     .wait(1000)
//!     .send_msg(1, &[0x0000_0000, 0x8000_0000]) // count word 2, then 1.0 and 0.0
//!     .end(ScriptEnd::Halt("test over".into()));
//! # let _ = t;
//! ```

use super::target::{BootDone, BootFailure, DspState, DspStatus, RunStop, Target, TargetError};
use std::collections::{BTreeMap, HashMap, VecDeque};

/// How the script ends once its last event has happened.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ScriptEnd {
    /// The DSP halts (e.g. an unexpected vector).
    Halt(String),
    /// The emulation faults.
    Fault(String),
    /// The DSP executes IDLE with nothing to wake it.
    IdleForever,
    /// The DSP keeps running and sends nothing more (a read then runs to its deadline).
    RunForever,
}

#[derive(Debug, Clone)]
enum Event {
    Send { port: u8, word: u32 },
    Stop(ScriptEnd),
}

/// The scripted target. Event times are cycles after [`Target::start`].
#[derive(Debug, Clone)]
pub struct ScriptTarget {
    h1_hz: u64,
    now: u64,
    started_at: Option<u64>,
    status: DspStatus,
    pc: u32,
    memory: BTreeMap<u32, u32>,
    valid: Option<Vec<(u32, u32)>>,
    script: VecDeque<(u64, Event)>,
    cursor: u64,
    cycles_per_word: u64,
    end: ScriptEnd,
    rx: HashMap<u8, VecDeque<u32>>,
    tx: HashMap<u8, Vec<u32>>,
    /// How often [`Target::run_until_words`] was called.
    pub run_calls: usize,
    /// How often [`Target::reboot`] was called.
    pub reboots: usize,
    /// The entry point of the last start.
    pub entry: Option<u32>,
    /// Every `write_memory` call in order: (address, words).
    pub writes: Vec<(u32, Vec<u32>)>,
    /// IVTP and TVTP as last set (by `set_vector_pointers` or a boot table).
    pub vector_pointers: Option<(u32, u32)>,
    /// Every boot table `comm_boot` was given.
    pub boot_tables: Vec<Vec<u32>>,
}

impl ScriptTarget {
    /// A target whose counted cycle runs at `h1_hz` (only used for
    /// [`ScriptTarget::wait_s`]); words are spaced 4 cycles apart by default.
    pub fn new(h1_hz: u64) -> ScriptTarget {
        ScriptTarget {
            h1_hz,
            now: 0,
            started_at: None,
            status: DspStatus::Reset,
            pc: 0,
            memory: BTreeMap::new(),
            valid: None,
            script: VecDeque::new(),
            cursor: 0,
            cycles_per_word: 4,
            end: ScriptEnd::RunForever,
            rx: HashMap::new(),
            tx: HashMap::new(),
            run_calls: 0,
            reboots: 0,
            entry: None,
            writes: Vec::new(),
            vector_pointers: None,
            boot_tables: Vec::new(),
        }
    }

    /// Only these inclusive word ranges take writes; others answer
    /// [`TargetError::NoMemory`] (default: every address does).
    pub fn with_memory(mut self, ranges: &[(u32, u32)]) -> ScriptTarget {
        self.valid = Some(ranges.to_vec());
        self
    }

    /// Cycles between two sent words (from now on in the script).
    pub fn cycles_per_word(mut self, c: u64) -> ScriptTarget {
        self.cycles_per_word = c.max(1);
        self
    }

    /// Advance the script's clock by `cycles`.
    pub fn wait(mut self, cycles: u64) -> ScriptTarget {
        self.cursor += cycles;
        self
    }

    /// Advance the script's clock by `s` seconds of emulated time.
    pub fn wait_s(self, s: f64) -> ScriptTarget {
        let c = (s * self.h1_hz as f64) as u64;
        self.wait(c)
    }

    /// Send `words` on `port`, one every [`Self::cycles_per_word`].
    pub fn send(mut self, port: u8, words: &[u32]) -> ScriptTarget {
        for &w in words {
            self.cursor += self.cycles_per_word;
            self.script
                .push_back((self.cursor, Event::Send { port, word: w }));
        }
        self
    }

    /// What the PRSL's `send_msg(port, data, n, 1)` puts on the port: the count `n`, then
    /// the `n` words.
    pub fn send_msg(self, port: u8, data: &[u32]) -> ScriptTarget {
        self.send(port, &[data.len() as u32]).send(port, data)
    }

    /// Stop at this point of the script (later events never happen).
    pub fn stop(mut self, how: ScriptEnd) -> ScriptTarget {
        self.script.push_back((self.cursor, Event::Stop(how)));
        self
    }

    /// What happens after the last event (default [`ScriptEnd::RunForever`]).
    pub fn end(mut self, how: ScriptEnd) -> ScriptTarget {
        self.end = how;
        self
    }

    /// The word last written at `addr`.
    pub fn word(&self, addr: u32) -> Option<u32> {
        self.memory.get(&addr).copied()
    }

    /// Every word written, by address.
    pub fn memory(&self) -> &BTreeMap<u32, u32> {
        &self.memory
    }

    /// Words the host wrote to `port`.
    pub fn written(&self, port: u8) -> &[u32] {
        self.tx.get(&port).map_or(&[], |v| v.as_slice())
    }

    /// Words sent by the "DSP" and not yet read.
    pub fn pending(&self, port: u8) -> usize {
        self.rx.get(&port).map_or(0, |q| q.len())
    }

    fn apply_end(&mut self, how: ScriptEnd) {
        self.status = match how {
            ScriptEnd::Halt(r) => DspStatus::Halted(r),
            ScriptEnd::Fault(r) => DspStatus::Faulted(r),
            ScriptEnd::IdleForever => DspStatus::Idle { can_wake: false },
            ScriptEnd::RunForever => DspStatus::Running,
        };
    }
}

impl Target for ScriptTarget {
    fn reboot(&mut self) -> Result<(), TargetError> {
        self.reboots += 1;
        self.now = 0;
        self.started_at = None;
        self.status = DspStatus::Reset;
        self.rx.clear();
        Ok(())
    }

    fn write_memory(&mut self, addr: u32, words: &[u32]) -> Result<(), TargetError> {
        for i in 0..words.len() as u32 {
            let a = addr.wrapping_add(i);
            if let Some(v) = &self.valid {
                if !v.iter().any(|&(s, e)| s <= a && a <= e) {
                    return Err(TargetError::NoMemory(a));
                }
            }
        }
        for (i, &w) in words.iter().enumerate() {
            self.memory.insert(addr.wrapping_add(i as u32), w);
        }
        self.writes.push((addr, words.to_vec()));
        Ok(())
    }

    fn start(&mut self, entry: u32) -> Result<(), TargetError> {
        self.entry = Some(entry);
        self.pc = entry;
        self.started_at = Some(self.now);
        self.status = DspStatus::Running;
        Ok(())
    }

    fn set_vector_pointers(&mut self, ivtp: u32, tvtp: u32) -> Result<(), TargetError> {
        self.vector_pointers = Some((ivtp, tvtp));
        Ok(())
    }

    /// Takes the table as the C40's boot loader would (checked with
    /// [`super::boot::BootTable::parse`] against the memory ranges), one word every
    /// [`Self::cycles_per_word`] cycles, then starts at `entry`.
    fn comm_boot(&mut self, port: u8, table: &[u32], entry: u32, deadline: u64) -> Result<BootDone, BootFailure> {
        self.boot_tables.push(table.to_vec());
        let valid = self.valid.clone();
        let covers = |a: u32, n: u64| {
            valid.as_ref().is_none_or(|v| (0..n).all(|k| v.iter().any(|&(s, e)| s as u64 <= a as u64 + k && a as u64 + k <= e as u64)))
        };
        let t = super::boot::BootTable::parse(table, covers).map_err(|e| BootFailure {
            consumed: e.word,
            dsp: self.state(),
            reason: format!("comm port {port}: {e}"),
        })?;
        let cycles = table.len() as u64 * self.cycles_per_word;
        if self.now + cycles > deadline {
            return Err(BootFailure { consumed: 0, dsp: self.state(), reason: "deadline".into() });
        }
        for b in &t.blocks {
            for (i, &w) in b.words.iter().enumerate() {
                self.memory.insert(b.addr.wrapping_add(i as u32), w);
            }
        }
        self.memory.insert(0x0010_0000, t.regs.gmcr);
        self.memory.insert(0x0010_0004, t.regs.lmcr);
        self.vector_pointers = Some((t.trailer.ivtp, t.trailer.tvtp));
        self.now += cycles;
        self.start(entry).map_err(|e| BootFailure { consumed: table.len(), dsp: self.state(), reason: e.to_string() })?;
        Ok(BootDone { cycles, words: table.len() })
    }

    fn now(&self) -> u64 {
        self.now
    }

    fn run_until_words(&mut self, port: u8, n: usize, deadline: u64) -> RunStop {
        self.run_calls += 1;
        loop {
            if self.pending(port) >= n {
                return RunStop::Ready;
            }
            if self.status != DspStatus::Running {
                return RunStop::Stuck(self.state());
            }
            let start = self.started_at.unwrap_or(0);
            let Some(&(at, _)) = self.script.front() else {
                let end = self.end.clone();
                if end == ScriptEnd::RunForever {
                    self.now = self.now.max(deadline);
                    return RunStop::Deadline;
                }
                self.apply_end(end);
                return RunStop::Stuck(self.state());
            };
            let t = start + at;
            if t > deadline {
                self.now = self.now.max(deadline);
                return RunStop::Deadline;
            }
            self.now = self.now.max(t);
            let (_, ev) = self.script.pop_front().expect("front exists");
            match ev {
                Event::Send { port: p, word } => self.rx.entry(p).or_default().push_back(word),
                Event::Stop(how) => {
                    self.apply_end(how);
                    self.script.clear();
                }
            }
        }
    }

    fn read_port_words(&mut self, port: u8, out: &mut [u32]) -> usize {
        let Some(q) = self.rx.get_mut(&port) else {
            return 0;
        };
        let n = out.len().min(q.len());
        for (o, w) in out.iter_mut().zip(q.drain(..n)) {
            *o = w;
        }
        n
    }

    fn write_port_words(&mut self, port: u8, words: &[u32]) -> Result<(), TargetError> {
        self.tx.entry(port).or_default().extend_from_slice(words);
        Ok(())
    }

    fn state(&self) -> DspState {
        DspState {
            status: self.status.clone(),
            pc: self.pc,
            cycle: self.now,
        }
    }
}
