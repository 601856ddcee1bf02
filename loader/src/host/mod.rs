//! The seed's host programs and their outputs.
//!
//! - [`program`]: PCSDOF.C, PCDDOF.C and PCDDOFF.C over the NetAPI mirror ([`run_program`]):
//!   the call sequence and the .dat files (SDModPar.dat + SDWeight.dat, DDMP1.dat +
//!   DDMP2.dat, ModPar1.dat + ModPar2.dat).
//! - [`output`]: the .dat text, the CSV with a time axis, the JSON summary
//!   ([`write_outputs`]).
//! - `plot` (feature `plot`): the figures, PNG and SVG.
//! - [`spectrum`]: Welch spectra of the recorded response and excitation, with the modes
//!   marked (`run --spectrum`).

pub mod output;
#[cfg(feature = "plot")]
pub mod plot;
pub mod program;
pub mod spectrum;

pub use output::{
    format_csv, format_dat, format_summary, summary, write_outputs, DmaFacts, IsrCycles, OutputOptions,
    RunFacts, SpeedFacts, Summary, TimeAxis, UnmappedAccesses, VectorIsrCycles,
};
pub use program::{
    run_program, Executable, HostError, HostOptions, Program, ProgramSpec, Quantity, ReadPolicy,
    Received, BUF_SIZE, write_dat_files,
};
