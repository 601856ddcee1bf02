//! What the NetAPI mirror needs from the emulated system: the [`Target`] trait.
//!
//! The emulated board (chip + TIM-40 module + LIA) implements it; the NetAPI functions in
//! [`super::NetApi`] are written against it only, and the tests drive them with a scripted
//! mock ([`super::mock::ScriptTarget`]).
//!
//! ## Time
//! Emulated time is the target's counted cycle, the H1 cycle (CLKIN/2, 40 ns at the seed's
//! 50 MHz). Every call that runs the emulation takes an absolute deadline in those cycles
//! and must return by then, so no NetAPI call can hang: a read that can never be satisfied
//! ends with RC_TIMEOUT (deadline) or RC_DSP_ERROR (the DSP halted, faulted, or idles with
//! nothing to wake it), together with the DSP's [`DspState`].
//!
//! ## Loading
//! Two ways, chosen by the NetAPI session ([`super::LoadMode`]); the target needs no COFF
//! knowledge either way, and the load logic (which sections, which addresses, which checks
//! and return codes) lives in the NetAPI:
//! - **direct**: the NetAPI writes the COFF sections with [`Target::write_memory`]
//!   (debug-port style, no cycles), the memory-interface control registers at
//!   0x100000/0x100004 through the same call and IVTP/TVTP with
//!   [`Target::set_vector_pointers`], then [`Target::start`]s the CPU at the entry point;
//! - **comm-boot**: the NetAPI builds a boot table ([`super::boot`]) and
//!   [`Target::comm_boot`] releases the CPU from reset into its on-chip boot loader with
//!   the table queued at the host end of the comm port, and runs until the program starts.
//!   The memory, GMCR/LMCR, IVTP/TVTP and PC the program starts with are the same.

use std::fmt;

/// What the DSP is doing.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum DspStatus {
    /// Held in reset (after a reboot, before a program is started).
    Reset,
    /// Executing (possibly stalled on a bus or comm-port access that the host can resolve).
    Running,
    /// Executed IDLE. `can_wake` says whether anything (an enabled interrupt with a source
    /// that will fire) can end it; `false` means no more progress is possible.
    Idle { can_wake: bool },
    /// Stopped for good: the reason as the emulator gives it (an unexpected vector, a halt
    /// instruction, a breakpoint…).
    Halted(String),
    /// An emulation fault (an access to unmapped memory, an illegal opcode, …).
    Faulted(String),
}

/// The DSP's state as a NetAPI error reports it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DspState {
    pub status: DspStatus,
    /// Program counter.
    pub pc: u32,
    /// Emulated time, in target cycles since the last reboot (H1 cycles).
    pub cycle: u64,
}

impl DspState {
    /// Whether the DSP can still produce anything: running, or idle with a wake-up source.
    pub fn can_progress(&self) -> bool {
        matches!(
            self.status,
            DspStatus::Running | DspStatus::Idle { can_wake: true }
        )
    }
}

impl fmt::Display for DspStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DspStatus::Reset => f.write_str("in reset"),
            DspStatus::Running => f.write_str("running"),
            DspStatus::Idle { can_wake: true } => f.write_str("idle (an interrupt can wake it)"),
            DspStatus::Idle { can_wake: false } => f.write_str("idle with nothing to wake it"),
            DspStatus::Halted(r) => write!(f, "halted: {r}"),
            DspStatus::Faulted(r) => write!(f, "faulted: {r}"),
        }
    }
}

impl fmt::Display for DspState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} at PC 0x{:08X}, cycle {}",
            self.status, self.pc, self.cycle
        )
    }
}

/// Why [`Target::run_until_words`] returned.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RunStop {
    /// At least the requested number of words wait in the host-side buffer.
    Ready,
    /// Emulated time reached the deadline first; the DSP could still go on.
    Deadline,
    /// The DSP can make no more progress (halted, faulted, in reset, idle with nothing to
    /// wake it): nothing more will come. Words already buffered can still be read.
    Stuck(DspState),
}

/// What [`Target::comm_boot`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BootDone {
    /// Target cycles from the release from reset to the program's first fetch (its F
    /// slot; the boot loader's last instructions may still be in the pipeline then).
    pub cycles: u64,
    /// Boot-table words the DSP took.
    pub words: usize,
}

/// Why [`Target::comm_boot`] did not start the program.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BootFailure {
    /// Boot-table words the DSP had taken (the word it went wrong at is the next one, or
    /// the last one taken when the loader faulted on it).
    pub consumed: usize,
    pub dsp: DspState,
    pub reason: String,
}

/// An error of a target operation.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TargetError {
    /// Nothing answers at this word address (NetAPI: RC_MEM_ACCESS_ERROR).
    #[error("no memory at word address 0x{0:08X}")]
    NoMemory(u32),
    /// The target cannot do it in its current state, or failed (NetAPI: RC_TARGET_ERROR).
    #[error("{0}")]
    Failed(String),
}

/// The emulated system behind one processor (the seed's CPU_A on site A).
///
/// Contract, for implementers:
/// - no method may block beyond the deadline it is given; the others return at once;
/// - `port` is the C40 comm port that the PC interface routes through the LIA for the
///   processor's carrier site (A1, B1, C4, D4: the seed's site A → port 1, see
///   `cfg::Module::lia_comm_port`);
/// - words the DSP sends on a comm port that the LIA serves (site A: port 1) are taken by
///   the LIA as they come and kept, in order, in a host-side buffer (unbounded: the host
///   reads as fast as the DSP sends) until [`Target::read_port_words`] takes them;
/// - words the host writes are queued for the DSP to read from the same port.
pub trait Target {
    /// `Global_Network_Reboot`: reset the board and processor to the state after power-on
    /// and monitor load: CPU in reset ([`DspStatus::Reset`]), comm-port FIFOs and host
    /// buffers empty, devices reset. Emulated time restarts at 0.
    fn reboot(&mut self) -> Result<(), TargetError>;

    /// Write `words` to consecutive word addresses from `addr`, as the boot monitor would,
    /// without spending emulated cycles. Addresses 0x100000 and 0x100004 are the C40's
    /// global and local memory interface control registers (GMCR, LMCR) and must reach them.
    fn write_memory(&mut self, addr: u32, words: &[u32]) -> Result<(), TargetError>;

    /// Release the CPU at `entry` (PC ← entry; status [`DspStatus::Running`]).
    fn start(&mut self, entry: u32) -> Result<(), TargetError>;

    /// Set IVTP and TVTP (the interrupt- and trap-vector table pointers) before
    /// [`Target::start`], as the boot loader's table would.
    fn set_vector_pointers(&mut self, ivtp: u32, tvtp: u32) -> Result<(), TargetError>;

    /// Comm-port boot: release the CPU from reset (after [`Target::reboot`]) into the
    /// C40's on-chip boot loader with the boot table `table` queued at the host end of
    /// comm port `port`, and run until the program starts at `entry` (the table's first
    /// block; status [`DspStatus::Running`]), the DSP can make no more progress, or
    /// emulated time reaches `deadline`.
    fn comm_boot(&mut self, port: u8, table: &[u32], entry: u32, deadline: u64) -> Result<BootDone, BootFailure>;

    /// Emulated time now, in target cycles (H1) since the last reboot.
    fn now(&self) -> u64;

    /// Run the emulation until at least `n` words wait in the host-side buffer of comm port
    /// `port` ([`RunStop::Ready`], also at once when they already do), until emulated time
    /// reaches `deadline` (absolute, in [`Target::now`] units: [`RunStop::Deadline`]), or
    /// until the DSP can make no more progress ([`RunStop::Stuck`]). Must return in every
    /// case; a target that cannot tell "stuck" from "slow" just runs to the deadline.
    fn run_until_words(&mut self, port: u8, n: usize, deadline: u64) -> RunStop;

    /// Take up to `out.len()` words from the host-side buffer of `port`, oldest first, into
    /// `out`; returns how many. Never runs the emulation.
    fn read_port_words(&mut self, port: u8, out: &mut [u32]) -> usize;

    /// Queue `words` for the DSP to read from comm port `port`. Never runs the emulation.
    fn write_port_words(&mut self, port: u8, words: &[u32]) -> Result<(), TargetError>;

    /// The DSP's state now.
    fn state(&self) -> DspState;

    /// What the host is about to wait for in [`Target::run_until_words`] (`Read_LIA_Words_32
    /// of w (TempW): 1 word on comm port 1`), for a progress display. Default: ignored.
    fn waiting_for(&mut self, _what: &str) {}
}

/// `Target` through a reference or a box: every method forwards (one list, so a new
/// method cannot be forgotten in one of them — `Box` used to drop `waiting_for`).
macro_rules! forward_target {
    ($($ty:ty),*) => {$(
        impl<T: Target + ?Sized> Target for $ty {
            fn waiting_for(&mut self, what: &str) {
                (**self).waiting_for(what)
            }
            fn reboot(&mut self) -> Result<(), TargetError> {
                (**self).reboot()
            }
            fn write_memory(&mut self, addr: u32, words: &[u32]) -> Result<(), TargetError> {
                (**self).write_memory(addr, words)
            }
            fn start(&mut self, entry: u32) -> Result<(), TargetError> {
                (**self).start(entry)
            }
            fn set_vector_pointers(&mut self, ivtp: u32, tvtp: u32) -> Result<(), TargetError> {
                (**self).set_vector_pointers(ivtp, tvtp)
            }
            fn comm_boot(&mut self, port: u8, table: &[u32], entry: u32, deadline: u64) -> Result<BootDone, BootFailure> {
                (**self).comm_boot(port, table, entry, deadline)
            }
            fn now(&self) -> u64 {
                (**self).now()
            }
            fn run_until_words(&mut self, port: u8, n: usize, deadline: u64) -> RunStop {
                (**self).run_until_words(port, n, deadline)
            }
            fn read_port_words(&mut self, port: u8, out: &mut [u32]) -> usize {
                (**self).read_port_words(port, out)
            }
            fn write_port_words(&mut self, port: u8, words: &[u32]) -> Result<(), TargetError> {
                (**self).write_port_words(port, words)
            }
            fn state(&self) -> DspState {
                (**self).state()
            }
        }
    )*};
}

forward_target!(&mut T, Box<T>);
