//! The `netapi.cfg` parser: the grammar of the module comment over the lexer's tokens,
//! building a [`NetConfig`] and checking its rules (required and single-valued keys,
//! page ranges, unique names); [`parse`] and [`parse_bytes`].

use super::*;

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
