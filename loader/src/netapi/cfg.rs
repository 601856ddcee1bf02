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

// ---------------------------------------------------------------------------------------
// Lexer

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    /// A run of characters other than blanks and `{ } : , ; "`.
    Word(String),
    Colon,
    Comma,
    LBrace,
    RBrace,
    /// `"…"` (board000.cfg names; not used by netapi.cfg itself).
    Str(String),
    /// `; text` (text trimmed).
    Comment(String),
    Eof,
}

#[derive(Debug, Clone)]
struct Token {
    tok: Tok,
    pos: Pos,
}

fn describe(t: &Tok) -> String {
    match t {
        Tok::Word(w) => format!("`{w}`"),
        Tok::Colon => "`:`".into(),
        Tok::Comma => "`,`".into(),
        Tok::LBrace => "`{`".into(),
        Tok::RBrace => "`}`".into(),
        Tok::Str(s) => format!("string \"{s}\""),
        Tok::Comment(_) => "a comment".into(),
        Tok::Eof => "end of file".into(),
    }
}

fn lex(text: &str, file: &str) -> Result<Vec<Token>, CfgError> {
    let mut out = Vec::new();
    let mut line = 1u32;
    let mut col = 1u32;
    let mut it = text.chars().peekable();
    let err = |pos: Pos, m: String| CfgError {
        file: file.to_string(),
        pos,
        message: m,
    };
    while let Some(&c) = it.peek() {
        let pos = Pos { line, col };
        match c {
            '\n' => {
                it.next();
                line += 1;
                col = 1;
            }
            c if c.is_whitespace() => {
                it.next();
                col += 1;
            }
            ';' => {
                let mut s = String::new();
                it.next();
                col += 1;
                while let Some(&d) = it.peek() {
                    if d == '\n' {
                        break;
                    }
                    s.push(d);
                    it.next();
                    col += 1;
                }
                out.push(Token {
                    tok: Tok::Comment(s.trim().to_string()),
                    pos,
                });
            }
            '{' | '}' | ':' | ',' => {
                it.next();
                col += 1;
                let tok = match c {
                    '{' => Tok::LBrace,
                    '}' => Tok::RBrace,
                    ':' => Tok::Colon,
                    _ => Tok::Comma,
                };
                out.push(Token { tok, pos });
            }
            '"' => {
                it.next();
                col += 1;
                let mut s = String::new();
                loop {
                    match it.next() {
                        Some('"') => {
                            col += 1;
                            break;
                        }
                        Some('\n') | None => {
                            return Err(err(
                                pos,
                                "unterminated string (no closing `\"` on this line)".into(),
                            ))
                        }
                        Some(d) => {
                            s.push(d);
                            col += 1;
                        }
                    }
                }
                out.push(Token {
                    tok: Tok::Str(s),
                    pos,
                });
            }
            c if c.is_control() => {
                return Err(err(
                    pos,
                    format!("unexpected control character U+{:04X}", c as u32),
                ));
            }
            _ => {
                let mut s = String::new();
                while let Some(&d) = it.peek() {
                    if d.is_whitespace()
                        || matches!(d, '{' | '}' | ':' | ',' | ';' | '"')
                        || d.is_control()
                    {
                        break;
                    }
                    s.push(d);
                    it.next();
                    col += 1;
                }
                out.push(Token {
                    tok: Tok::Word(s),
                    pos,
                });
            }
        }
    }
    out.push(Token {
        tok: Tok::Eof,
        pos: Pos { line, col },
    });
    Ok(out)
}

/// A number as the file writes it: `0300h` / `0002FF800h` (hex, trailing `h`, leading
/// digit), `0x300` (accepted too), or decimal `50`.
fn parse_number(w: &str) -> Result<u32, String> {
    let bad = || format!("`{w}` is not a number (hex is written like 0300h, decimal like 50)");
    let (digits, radix) = if let Some(h) = w.strip_suffix(['h', 'H']) {
        if !h.starts_with(|c: char| c.is_ascii_digit()) {
            return Err(format!(
                "hex number `{w}` must start with a digit (write 0{w})"
            ));
        }
        (h, 16)
    } else if let Some(h) = w.strip_prefix("0x").or_else(|| w.strip_prefix("0X")) {
        (h, 16)
    } else {
        (w, 10)
    };
    if digits.is_empty() || !digits.chars().all(|c| c.is_digit(radix)) {
        return Err(bad());
    }
    u32::from_str_radix(digits, radix).map_err(|_| format!("number `{w}` does not fit in 32 bits"))
}

// ---------------------------------------------------------------------------------------
// Parser

struct Parser<'a> {
    toks: Vec<Token>,
    i: usize,
    file: &'a str,
}

type PResult<T> = Result<T, CfgError>;

impl<'a> Parser<'a> {
    fn err<T>(&self, pos: Pos, m: impl Into<String>) -> PResult<T> {
        Err(CfgError {
            file: self.file.to_string(),
            pos,
            message: m.into(),
        })
    }

    /// The next token that is not a comment (without consuming it).
    fn peek(&mut self) -> &Token {
        while matches!(self.toks[self.i].tok, Tok::Comment(_)) {
            self.i += 1;
        }
        &self.toks[self.i]
    }

    fn next(&mut self) -> Token {
        self.peek();
        let t = self.toks[self.i].clone();
        if !matches!(t.tok, Tok::Eof) {
            self.i += 1;
        }
        t
    }

    /// A comment right after the last token and on its line: the entry's label.
    fn trailing_label(&mut self, line: u32) -> Option<String> {
        if let Tok::Comment(c) = &self.toks[self.i].tok {
            if self.toks[self.i].pos.line == line {
                let c = c.clone();
                self.i += 1;
                return Some(c);
            }
        }
        None
    }

    fn expect(&mut self, want: Tok, what: &str) -> PResult<Token> {
        let t = self.next();
        if t.tok == want {
            Ok(t)
        } else {
            self.err(
                t.pos,
                format!("expected {what}, found {}", describe(&t.tok)),
            )
        }
    }

    fn word(&mut self, what: &str) -> PResult<(String, Pos)> {
        let t = self.next();
        match t.tok {
            Tok::Word(w) => Ok((w, t.pos)),
            other => self.err(
                t.pos,
                format!("expected {what}, found {}", describe(&other)),
            ),
        }
    }

    fn number(&mut self, what: &str) -> PResult<(u32, Pos)> {
        let (w, pos) = self.word(what)?;
        match parse_number(&w) {
            Ok(n) => Ok((n, pos)),
            Err(m) => self.err(pos, m),
        }
    }

    /// At a block's entry: `Key:` → Some(key), or a bare keyword (`Board`, `Page`) → None
    /// for the caller to dispatch on. `}` ends the block.
    fn entry(&mut self) -> PResult<Entry> {
        let t = self.next();
        match t.tok {
            Tok::RBrace => Ok(Entry::End),
            Tok::Word(w) => {
                if self.peek().tok == Tok::Colon {
                    self.next();
                    Ok(Entry::Key(w, t.pos))
                } else {
                    Ok(Entry::Keyword(w, t.pos))
                }
            }
            Tok::Eof => Ok(Entry::Eof(t.pos)),
            other => self.err(
                t.pos,
                format!("expected a key or `}}`, found {}", describe(&other)),
            ),
        }
    }

    fn once<T>(&self, slot: &Option<T>, key: &str, pos: Pos) -> PResult<()> {
        if slot.is_some() {
            self.err(pos, format!("`{key}` given twice in this block"))
        } else {
            Ok(())
        }
    }

    fn unclosed<T>(&self, block: &str, opened: Pos, at: Pos) -> PResult<T> {
        self.err(
            at,
            format!("unexpected end of file: the {block} block opened at {opened} is not closed"),
        )
    }

    fn file(&mut self) -> PResult<NetConfig> {
        let (w, pos) = match self.next() {
            Token {
                tok: Tok::Word(w),
                pos,
            } => (w, pos),
            Token { tok: Tok::Eof, pos } => return self.err(pos, "empty file: expected `Host {`"),
            t => {
                return self.err(
                    t.pos,
                    format!("expected `Host`, found {}", describe(&t.tok)),
                )
            }
        };
        if !w.eq_ignore_ascii_case("Host") {
            return self.err(pos, format!("expected `Host`, found `{w}`"));
        }
        self.expect(Tok::LBrace, "`{` after `Host`")?;
        let mut hostname = None;
        let mut boards = Vec::new();
        loop {
            match self.entry()? {
                Entry::End => break,
                Entry::Eof(at) => return self.unclosed("Host", pos, at),
                Entry::Key(k, kp) if k.eq_ignore_ascii_case("Hostname") => {
                    self.once(&hostname, "Hostname", kp)?;
                    let (v, vp) = self.word("a host name")?;
                    self.trailing_label(vp.line);
                    hostname = Some(v);
                }
                Entry::Keyword(k, kp) if k.eq_ignore_ascii_case("Board") => {
                    boards.push(self.board(kp)?)
                }
                Entry::Key(k, kp) | Entry::Keyword(k, kp) => {
                    return self.err(
                        kp,
                        format!(
                            "unknown entry `{k}` in the Host block (expected Hostname: or Board)"
                        ),
                    )
                }
            }
        }
        let Some(hostname) = hostname else {
            return self.err(pos, "the Host block has no `Hostname:`");
        };
        let t = self.next();
        if t.tok != Tok::Eof {
            return self.err(
                t.pos,
                format!(
                    "unexpected {} after the Host block (only comments may follow; the link-map syntax is not known)",
                    describe(&t.tok)
                ),
            );
        }
        let cfg = NetConfig {
            file: self.file.to_string(),
            hostname,
            boards,
        };
        self.validate(&cfg)?;
        Ok(cfg)
    }

    fn board(&mut self, pos: Pos) -> PResult<Board> {
        self.expect(Tok::LBrace, "`{` after `Board`")?;
        let mut board_type = None;
        let mut b = Board {
            board_type: String::new(),
            host_connections: Vec::new(),
            registers: Vec::new(),
            dp_ram_maps: Vec::new(),
            modules: Vec::new(),
            pos,
        };
        loop {
            match self.entry()? {
                Entry::End => break,
                Entry::Eof(at) => return self.unclosed("Board", pos, at),
                Entry::Key(k, kp) if k.eq_ignore_ascii_case("Board_Type") => {
                    self.once(&board_type, "Board_Type", kp)?;
                    let (v, vp) = self.word("a board type")?;
                    self.trailing_label(vp.line);
                    board_type = Some(v);
                }
                Entry::Key(k, _) if k.eq_ignore_ascii_case("Host_Connection") => {
                    let (n, np) = self.number("an I/O base address")?;
                    let label = self.trailing_label(np.line);
                    b.host_connections.push(HostConnection { io_base: n, label });
                }
                Entry::Key(k, _) if k.eq_ignore_ascii_case("Register") => {
                    let (offset, _) = self.number("a register offset")?;
                    self.expect(Tok::Comma, "`,` between the register offset and its value")?;
                    let (value, vp) = self.number("a register value")?;
                    let label = self.trailing_label(vp.line);
                    b.registers.push(BoardRegister { offset, value, label });
                }
                Entry::Key(k, _) if k.eq_ignore_ascii_case("DP_Ram_Map") => {
                    let (a, _) = self.number("a dual-port RAM address")?;
                    let (l, lp) = self.number("a dual-port RAM size")?;
                    self.trailing_label(lp.line);
                    b.dp_ram_maps.push((a, l));
                }
                Entry::Keyword(k, kp) if k.eq_ignore_ascii_case("Module") => b.modules.push(self.module(kp)?),
                Entry::Key(k, kp) | Entry::Keyword(k, kp) => {
                    return self.err(
                        kp,
                        format!(
                            "unknown entry `{k}` in a Board block (expected Board_Type:, Host_Connection:, Register:, DP_Ram_Map: or Module)"
                        ),
                    )
                }
            }
        }
        match board_type {
            Some(t) => b.board_type = t,
            None => return self.err(pos, "this Board block has no `Board_Type:`"),
        }
        Ok(b)
    }

    fn module(&mut self, pos: Pos) -> PResult<Module> {
        self.expect(Tok::LBrace, "`{` after `Module`")?;
        let mut module_type = None;
        let mut module_type_pos = pos;
        let mut site: Option<char> = None;
        let mut processors = Vec::new();
        loop {
            match self.entry()? {
                Entry::End => break,
                Entry::Eof(at) => return self.unclosed("Module", pos, at),
                Entry::Key(k, kp) if k.eq_ignore_ascii_case("Module_Type") => {
                    self.once(&module_type, "Module_Type", kp)?;
                    let (v, vp) = self.word("a module type")?;
                    self.trailing_label(vp.line);
                    module_type = Some(v);
                    module_type_pos = vp;
                }
                Entry::Key(k, kp) if k.eq_ignore_ascii_case("Site") => {
                    self.once(&site, "Site", kp)?;
                    let (v, vp) = self.word("a site letter")?;
                    let mut cs = v.chars();
                    let c = match (cs.next(), cs.next()) {
                        (Some(c), None) if matches!(c.to_ascii_uppercase(), 'A'..='D') => c.to_ascii_uppercase(),
                        _ => return self.err(vp, format!("site `{v}` is not one of A, B, C, D")),
                    };
                    self.trailing_label(vp.line);
                    site = Some(c);
                }
                Entry::Keyword(k, kp) if k.eq_ignore_ascii_case("Processor") => processors.push(self.processor(kp)?),
                Entry::Key(k, kp) | Entry::Keyword(k, kp) => {
                    return self.err(
                        kp,
                        format!("unknown entry `{k}` in a Module block (expected Module_Type:, Site: or Processor)"),
                    )
                }
            }
        }
        let Some(module_type) = module_type else {
            return self.err(pos, "this Module block has no `Module_Type:`");
        };
        let Some(site) = site else {
            return self.err(pos, "this Module block has no `Site:`");
        };
        Ok(Module {
            module_type,
            module_type_pos,
            site,
            processors,
            pos,
        })
    }

    fn processor(&mut self, pos: Pos) -> PResult<Processor> {
        let (name, _) = self.word("a processor name after `Processor`")?;
        self.expect(Tok::LBrace, "`{` after the processor name")?;
        let mut processor_type = None;
        let mut processor_type_pos = pos;
        let mut clock = None;
        let mut clock_speed_pos = pos;
        let mut map: Option<Vec<Page>> = None;
        loop {
            match self.entry()? {
                Entry::End => break,
                Entry::Eof(at) => return self.unclosed(&format!("Processor {name}"), pos, at),
                Entry::Key(k, kp) if k.eq_ignore_ascii_case("Processor_Type") => {
                    self.once(&processor_type, "Processor_Type", kp)?;
                    let (v, vp) = self.word("a processor type")?;
                    self.trailing_label(vp.line);
                    processor_type = Some(v);
                    processor_type_pos = vp;
                }
                Entry::Key(k, kp) if k.eq_ignore_ascii_case("Clock_Speed") => {
                    self.once(&clock, "Clock_Speed", kp)?;
                    let (v, vp) = self.number("a clock speed in MHz")?;
                    if v == 0 {
                        return self.err(vp, "Clock_Speed must not be 0");
                    }
                    self.trailing_label(vp.line);
                    clock = Some(v);
                    clock_speed_pos = vp;
                }
                Entry::Keyword(k, kp) if k.eq_ignore_ascii_case("Memory_Map") => {
                    self.once(&map, "Memory_Map", kp)?;
                    map = Some(self.memory_map(kp)?);
                }
                Entry::Key(k, kp) | Entry::Keyword(k, kp) => {
                    return self.err(
                        kp,
                        format!(
                            "unknown entry `{k}` in Processor {name} (expected Processor_Type:, Clock_Speed: or Memory_Map)"
                        ),
                    )
                }
            }
        }
        let Some(processor_type) = processor_type else {
            return self.err(pos, format!("Processor {name} has no `Processor_Type:`"));
        };
        let Some(clock_speed_mhz) = clock else {
            return self.err(pos, format!("Processor {name} has no `Clock_Speed:`"));
        };
        Ok(Processor {
            name,
            processor_type,
            processor_type_pos,
            clock_speed_mhz,
            clock_speed_pos,
            memory_map: map.unwrap_or_default(),
            pos,
        })
    }

    fn memory_map(&mut self, pos: Pos) -> PResult<Vec<Page>> {
        self.expect(Tok::LBrace, "`{` after `Memory_Map`")?;
        let mut pages: Vec<Page> = Vec::new();
        loop {
            match self.entry()? {
                Entry::End => break,
                Entry::Eof(at) => return self.unclosed("Memory_Map", pos, at),
                Entry::Keyword(k, kp) if k.eq_ignore_ascii_case("Page") => {
                    let (start, _) = self.number("the first address of the page")?;
                    let (end, ep) = self.number("the last address of the page")?;
                    if start > end {
                        return self.err(
                            ep,
                            format!("page ends (0x{end:08X}) before it starts (0x{start:08X})"),
                        );
                    }
                    let (acc, ap) = self.word("No_RT_Access or RT_Access")?;
                    let access = if acc.eq_ignore_ascii_case("No_RT_Access") {
                        Access::NoRtAccess
                    } else if acc.eq_ignore_ascii_case("RT_Access") {
                        Access::RtAccess
                    } else {
                        return self.err(
                            ap,
                            format!(
                                "unknown access class `{acc}` (expected No_RT_Access or RT_Access)"
                            ),
                        );
                    };
                    if let Some(o) = pages.iter().find(|p| p.start <= end && start <= p.end) {
                        return self.err(
                            kp,
                            format!(
                                "page 0x{start:08X}-0x{end:08X} overlaps the page 0x{:08X}-0x{:08X} at {}",
                                o.start, o.end, o.pos
                            ),
                        );
                    }
                    let label = self.trailing_label(ap.line);
                    pages.push(Page {
                        start,
                        end,
                        access,
                        label,
                        pos: kp,
                    });
                }
                Entry::Key(k, kp) | Entry::Keyword(k, kp) => {
                    return self.err(
                        kp,
                        format!("unknown entry `{k}` in Memory_Map (expected Page)"),
                    )
                }
            }
        }
        Ok(pages)
    }

    fn validate(&self, cfg: &NetConfig) -> PResult<()> {
        let mut seen: Vec<&Processor> = Vec::new();
        for p in cfg.processors() {
            if let Some(first) = seen.iter().find(|q| q.name == p.processor.name) {
                return self.err(
                    p.processor.pos,
                    format!(
                        "processor name {} is used twice (first at {})",
                        p.processor.name, first.pos
                    ),
                );
            }
            seen.push(p.processor);
        }
        for b in &cfg.boards {
            let mut sites: Vec<&Module> = Vec::new();
            for m in &b.modules {
                if let Some(first) = sites.iter().find(|n| n.site == m.site) {
                    return self.err(
                        m.pos,
                        format!(
                            "site {} is used twice on this board (first at {})",
                            m.site, first.pos
                        ),
                    );
                }
                sites.push(m);
            }
        }
        Ok(())
    }
}

enum Entry {
    End,
    Eof(Pos),
    Key(String, Pos),
    Keyword(String, Pos),
}

/// Parse `netapi.cfg` text; `file` names it in errors.
pub fn parse(text: &str, file: &str) -> Result<NetConfig, CfgError> {
    let toks = lex(text, file)?;
    Parser { toks, i: 0, file }.file()
}

/// Parse raw bytes: UTF-8 (the seed's file is ASCII); invalid UTF-8 is an error at its
/// position.
pub fn parse_bytes(bytes: &[u8], file: &str) -> Result<NetConfig, CfgError> {
    match std::str::from_utf8(bytes) {
        Ok(t) => parse(t, file),
        Err(e) => Err(CfgError {
            file: file.to_string(),
            pos: pos_of(bytes, e.valid_up_to()),
            message: "not UTF-8 text".into(),
        }),
    }
}

fn pos_of(bytes: &[u8], at: usize) -> Pos {
    let good = String::from_utf8_lossy(&bytes[..at]);
    let line = good.matches('\n').count() as u32 + 1;
    let col = good.rsplit('\n').next().map_or(0, |l| l.chars().count()) as u32 + 1;
    Pos { line, col }
}

// ---------------------------------------------------------------------------------------
// board000.cfg

/// One device of a JTAG scan chain (`"CPU_A"  TI320C40`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct JtagDevice {
    pub name: String,
    pub device_type: String,
    pub file: String,
    pub pos: Pos,
}

/// Parse a JTAG scan-chain file: one device a line, a quoted processor name and a device
/// type (`"CPU_A"          TI320C40`); blank lines are skipped. The file's comment syntax
/// is not known, so none is accepted.
pub fn parse_jtag_chain(text: &str, file: &str) -> Result<Vec<JtagDevice>, CfgError> {
    let toks = lex(text, file)?;
    let err = |pos: Pos, m: String| CfgError {
        file: file.to_string(),
        pos,
        message: m,
    };
    let mut out = Vec::new();
    let mut i = 0;
    while i < toks.len() {
        let t = &toks[i];
        match &t.tok {
            Tok::Eof => break,
            Tok::Str(name) => {
                let Some(Token {
                    tok: Tok::Word(ty),
                    pos: tp,
                }) = toks.get(i + 1)
                else {
                    return Err(err(
                        t.pos,
                        format!("expected a device type after \"{name}\""),
                    ));
                };
                if tp.line != t.pos.line {
                    return Err(err(
                        t.pos,
                        format!("expected a device type after \"{name}\" on the same line"),
                    ));
                }
                if let Some(n) = toks.get(i + 2) {
                    if n.pos.line == t.pos.line && n.tok != Tok::Eof {
                        return Err(err(
                            n.pos,
                            format!("unexpected {} after the device type", describe(&n.tok)),
                        ));
                    }
                }
                out.push(JtagDevice {
                    name: name.clone(),
                    device_type: ty.clone(),
                    file: file.to_string(),
                    pos: t.pos,
                });
                i += 2;
            }
            other => {
                return Err(err(
                    t.pos,
                    format!(
                        "expected a quoted processor name, found {}",
                        describe(other)
                    ),
                ))
            }
        }
    }
    if out.is_empty() {
        return Err(err(
            Pos { line: 1, col: 1 },
            "the scan chain lists no device".into(),
        ));
    }
    Ok(out)
}
