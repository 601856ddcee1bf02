//! `netapi.cfg` (the system configuration file) and `board000.cfg` (the JTAG scan chain).
//!
//! The grammar is the one the seed's file implies (reference `c4x-toolchain-and-board.md`
//! §6.5, inferred from KU-FRL-1178-2 appendix B and LSI's examples):
//!
//! ```text
//! file       := comment* host comment*            ; only comments may follow the Host block
//! host       := "Host" "{" "Hostname:" NAME board* "}"
//! board      := "Board" "{" "Board_Type:" NAME
//!                 { "Host_Connection:" NUM        ; 1st control block, 2nd JTAG, 3rd LIA
//!                 | "Register:" NUM "," NUM       ; register offset, initial value
//!                 | "DP_Ram_Map:" NUM NUM }       ; boards with dual-port RAM only
//!                 module* "}"
//! module     := "Module" "{" "Module_Type:" NAME "Site:" LETTER processor* "}"
//! processor  := "Processor" NAME "{" "Processor_Type:" NAME "Clock_Speed:" NUM
//!                 [ "Memory_Map" "{" page* "}" ] "}"
//! page       := "Page" NUM NUM ( "No_RT_Access" | "RT_Access" )
//! comment    := ";" to the end of the line
//! NUM        := hex with a trailing h and a leading digit (0300h, 0002FF800h) | decimal (50)
//! ```
//!
//! Choices where the grammar is silent (documented, not from a manual):
//! - keywords match without regard to case (`clock_speed:` = `Clock_Speed:`); names keep
//!   their spelling and processor names are compared exactly (`"CPU_A"`);
//! - the entries of a block may come in any order; a single-valued key given twice is an
//!   error; `Hostname`, `Board_Type`, `Module_Type`, `Site`, `Processor_Type` and
//!   `Clock_Speed` are required;
//! - `0x`-prefixed hex is accepted besides the file's `…h` form;
//! - a comment on the same line as an entry is kept as that entry's label (`; INT0`);
//! - the link map that the seed's last comment reserves a place for has no known syntax, so
//!   anything but comments after the Host block is an error;
//! - `Page` ranges are inclusive word addresses; start ≤ end and no two pages of one
//!   processor may overlap; processor names are unique in the file; `Site` is one of A–D.
//!
//! Every error names `file:line:col` (1-based; the column counts characters).

mod jtag;
mod lex;
mod parser;

pub use jtag::{parse_jtag_chain, JtagDevice};
use lex::*;
pub use parser::{parse, parse_bytes};

use std::fmt;
use std::path::Path;


/// The seed's `netapi.cfg` (appendix B, with its extraction note at the top), the default
/// configuration of every NetAPI session.
pub const SEED_NETAPI_CFG: &str = include_str!("../../netapi/netapi.cfg");
/// The seed's `board000.cfg` (§4.2.1): one scan chain with one processor.
pub const SEED_BOARD000_CFG: &str = include_str!("../../netapi/board000.cfg");

/// A position in a configuration file (1-based line and character column).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub struct Pos {
    pub line: u32,
    pub col: u32,
}

impl fmt::Display for Pos {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.line, self.col)
    }
}

/// A configuration-file error: `file:line:col: message`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{file}:{}:{}: {message}", pos.line, pos.col)]
pub struct CfgError {
    pub file: String,
    pub pos: Pos,
    pub message: String,
}

/// The whole `netapi.cfg`: one host with its boards.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NetConfig {
    /// The name the file was read under (used in error messages).
    pub file: String,
    pub hostname: String,
    pub boards: Vec<Board>,
}

/// The carrier boards NetAPI knows (c4xapp.h `BOARD_TYPE_ENUM`, values as there).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BoardType {
    DpcC40 = 0,
    QpcC40 = 1,
    QpcC40S = 2,
    Dbv42 = 3,
    Dbv44 = 4,
    Dbv46 = 5,
    EvmC40 = 6,
    Unknown = 7,
}

impl BoardType {
    /// The enum value for a `Board_Type:` string. `QPC/C40B` (the seed) and `QPC/C40S`
    /// (LSI's example) are attested; the other spellings are guesses from the enum names.
    pub fn from_name(s: &str) -> BoardType {
        match s.to_ascii_uppercase().as_str() {
            "QPC/C40B" | "QPC/C40" => BoardType::QpcC40,
            "QPC/C40S" => BoardType::QpcC40S,
            "DPC/C40B" | "DPC/C40" => BoardType::DpcC40,
            "DBV42" => BoardType::Dbv42,
            "DBV44" => BoardType::Dbv44,
            "DBV46" => BoardType::Dbv46,
            "EVM/C40" | "EVMC40" => BoardType::EvmC40,
            _ => BoardType::Unknown,
        }
    }

    /// Whether the board has a Link Interface Adapter (the `*_LIA` functions work).
    pub fn has_lia(self) -> bool {
        matches!(self, BoardType::QpcC40 | BoardType::QpcC40S)
    }
}

/// One `Board { … }` block.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Board {
    pub board_type: String,
    /// PC I/O bases in file order: control block, JTAG block, LIA block.
    pub host_connections: Vec<HostConnection>,
    pub registers: Vec<BoardRegister>,
    /// `DP_Ram_Map: a b` entries (boards with dual-port RAM; none in the seed's file).
    pub dp_ram_maps: Vec<(u32, u32)>,
    pub modules: Vec<Module>,
    /// Where the `Board` keyword stands.
    pub pos: Pos,
}

impl Board {
    pub fn kind(&self) -> BoardType {
        BoardType::from_name(&self.board_type)
    }
    /// 1st `Host_Connection`: the control-register block (seed: 0x300, "Block 0").
    pub fn control_block(&self) -> Option<u32> {
        self.host_connections.first().map(|h| h.io_base)
    }
    /// 2nd `Host_Connection`: the JTAG test-bus controller (seed: 0x320, "Block 1 (JTAG)").
    pub fn jtag_block(&self) -> Option<u32> {
        self.host_connections.get(1).map(|h| h.io_base)
    }
    /// 3rd `Host_Connection`: the Link Interface Adapter (seed: 0x400).
    pub fn lia_block(&self) -> Option<u32> {
        self.host_connections.get(2).map(|h| h.io_base)
    }
}

/// A `Host_Connection:` line: a PC I/O base address.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct HostConnection {
    pub io_base: u32,
    /// The comment on the same line (`Block 0 Base Address`).
    pub label: Option<String>,
}

/// A `Register: offset, value` line: a board register and its initial value.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BoardRegister {
    pub offset: u32,
    pub value: u32,
    pub label: Option<String>,
}

/// One `Module { … }` block (a TIM-40 module in a carrier site).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Module {
    pub module_type: String,
    /// Where the `Module_Type:` value stands.
    pub module_type_pos: Pos,
    /// Carrier site, `A`–`D`.
    pub site: char,
    pub processors: Vec<Processor>,
    pub pos: Pos,
}

impl Module {
    /// The C40 comm port of this site that the PC interface routes through the LIA:
    /// A1, B1, C4, D4 (seed §4.1.3.1).
    pub fn lia_comm_port(&self) -> u8 {
        match self.site {
            'A' | 'B' => 1,
            _ => 4,
        }
    }
}

/// One `Processor NAME { … }` block.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Processor {
    pub name: String,
    pub processor_type: String,
    /// Where the `Processor_Type:` value stands.
    pub processor_type_pos: Pos,
    /// `Clock_Speed:` in MHz: the CLKIN frequency (the seed's "50 MHz C40").
    pub clock_speed_mhz: u32,
    /// Where the `Clock_Speed:` value stands.
    pub clock_speed_pos: Pos,
    /// The `Memory_Map` pages in file order (empty without a `Memory_Map` block).
    pub memory_map: Vec<Page>,
    pub pos: Pos,
}

impl Processor {
    /// CLKIN in Hz (`Clock_Speed` MHz).
    pub fn clkin_hz(&self) -> u64 {
        self.clock_speed_mhz as u64 * 1_000_000
    }
    /// The H1 clock in Hz, CLKIN/2: the rate of the emulator's counted cycle (25 MHz for the
    /// seed's 50 MHz part; one instruction cycle = 40 ns).
    pub fn h1_hz(&self) -> u64 {
        self.clkin_hz() / 2
    }
    /// The page holding word address `addr`.
    pub fn page_of(&self, addr: u32) -> Option<&Page> {
        self.memory_map.iter().find(|p| p.contains(addr))
    }
    /// Whether the words `addr .. addr+len` all lie in pages of the memory map (adjacent
    /// pages join: the seed's .data spans BANK0 and BANK1). `len == 0` is covered.
    pub fn covers(&self, addr: u32, len: u64) -> bool {
        let end = addr as u64 + len; // exclusive
        let mut a = addr as u64;
        while a < end {
            if a > u32::MAX as u64 {
                return false;
            }
            match self.page_of(a as u32) {
                Some(p) => a = p.end as u64 + 1,
                None => return false,
            }
        }
        true
    }
}

/// A `Page start end access` line: an inclusive range of word addresses.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Page {
    pub start: u32,
    pub end: u32,
    pub access: Access,
    /// The comment on the same line (`INT0`, `BANK2`).
    pub label: Option<String>,
    pub pos: Pos,
}

impl Page {
    pub fn contains(&self, addr: u32) -> bool {
        self.start <= addr && addr <= self.end
    }
    /// Size in words.
    pub fn len_words(&self) -> u64 {
        self.end as u64 - self.start as u64 + 1
    }
}

/// Run-time access class of a page (INFERRED: `RT_Access` marks memory the host may touch
/// while the DSP runs, as LSI's dual-port-RAM example uses it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Access {
    NoRtAccess,
    RtAccess,
}

/// A processor with the board and module it sits on.
#[derive(Debug, Clone, Copy)]
pub struct ProcessorRef<'a> {
    pub board: &'a Board,
    pub module: &'a Module,
    pub processor: &'a Processor,
}

impl NetConfig {
    /// The seed's file ([`SEED_NETAPI_CFG`]), parsed.
    pub fn seed() -> NetConfig {
        parse(SEED_NETAPI_CFG, "netapi.cfg").expect("the embedded seed netapi.cfg parses")
    }

    /// Read and parse a file. An unreadable file is an error at 0:0.
    pub fn load(path: &Path) -> Result<NetConfig, CfgError> {
        let name = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|e| CfgError {
            file: name.clone(),
            pos: Pos::default(),
            message: format!("cannot read: {e}"),
        })?;
        parse_bytes(&bytes, &name)
    }

    /// Every processor in file order.
    pub fn processors(&self) -> impl Iterator<Item = ProcessorRef<'_>> {
        self.boards.iter().flat_map(|board| {
            board.modules.iter().flat_map(move |module| {
                module.processors.iter().map(move |processor| ProcessorRef {
                    board,
                    module,
                    processor,
                })
            })
        })
    }

    /// The processor called `name` (exact spelling, as `Open_Processor_ID` takes it).
    pub fn processor(&self, name: &str) -> Option<ProcessorRef<'_>> {
        self.processors().find(|p| p.processor.name == name)
    }

    /// Check a JTAG scan chain against this file: every processor the chain names must be
    /// described here (NetAPI answers RC_CONFIG_FILE_ERROR otherwise).
    pub fn check_jtag_chain(&self, chain: &[JtagDevice]) -> Result<(), CfgError> {
        for d in chain {
            if self.processor(&d.name).is_none() {
                return Err(CfgError {
                    file: d.file.clone(),
                    pos: d.pos,
                    message: format!(
                        "processor \"{}\" of the scan chain is not described in {}",
                        d.name, self.file
                    ),
                });
            }
        }
        Ok(())
    }
}
