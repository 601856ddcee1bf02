//! netapi.cfg and board000.cfg: the seed's files parsed into what they say (expected values
//! written by hand from `loader/netapi/netapi.cfg`), errors with file:line:col for bad
//! files, and no panic on random or mutated input.

use c40_loader::netapi::cfg::{self, Access, BoardType, Pos};
use c40_loader::netapi::{NetConfig, SEED_BOARD000_CFG, SEED_NETAPI_CFG};
use proptest::prelude::*;

#[test]
fn seed_netapi_cfg_as_printed() {
    let c = cfg::parse(SEED_NETAPI_CFG, "netapi.cfg").unwrap();
    assert_eq!(c, NetConfig::seed());
    assert_eq!(c.hostname, "LSI_HOST");
    assert_eq!(c.boards.len(), 1);
    let b = &c.boards[0];
    assert_eq!(b.board_type, "QPC/C40B");
    assert_eq!(b.kind(), BoardType::QpcC40);
    assert_eq!(b.pos, Pos { line: 30, col: 3 });
    let hc: Vec<(u32, Option<&str>)> = b
        .host_connections
        .iter()
        .map(|h| (h.io_base, h.label.as_deref()))
        .collect();
    assert_eq!(
        hc,
        [
            (0x300, Some("Block 0 Base Address")),
            (0x320, Some("Block 1 Base Address (JTAG)")),
            (0x400, Some("LIA Base Address")),
        ]
    );
    assert_eq!(
        (b.control_block(), b.jtag_block(), b.lia_block()),
        (Some(0x300), Some(0x320), Some(0x400))
    );
    assert_eq!(b.registers.len(), 1);
    assert_eq!((b.registers[0].offset, b.registers[0].value), (0x10, 0));
    assert_eq!(b.registers[0].label.as_deref(), Some("Control Register"));
    assert!(b.dp_ram_maps.is_empty());

    assert_eq!(b.modules.len(), 1);
    let m = &b.modules[0];
    assert_eq!((m.module_type.as_str(), m.site), ("MDC40S1", 'A'));
    assert_eq!(m.lia_comm_port(), 1);
    assert_eq!(m.processors.len(), 1);
    let p = &m.processors[0];
    assert_eq!(p.name, "CPU_A");
    assert_eq!(p.processor_type, "C40");
    assert_eq!(p.clock_speed_mhz, 50);
    assert_eq!(p.clkin_hz(), 50_000_000);
    assert_eq!(p.h1_hz(), 25_000_000);
    assert_eq!(p.pos, Pos { line: 39, col: 7 });

    let pages: Vec<(u32, u32, Access, &str, u32)> = p
        .memory_map
        .iter()
        .map(|q| {
            (
                q.start,
                q.end,
                q.access,
                q.label.as_deref().unwrap(),
                q.pos.line,
            )
        })
        .collect();
    use Access::NoRtAccess as N;
    assert_eq!(
        pages,
        [
            (0x002F_F800, 0x002F_FBFF, N, "INT0", 44),
            (0x002F_FC00, 0x002F_FFFF, N, "INT1", 45),
            (0x0030_0000, 0x0030_7FFF, N, "BANK0", 46),
            (0x0030_8000, 0x0030_FFFF, N, "BANK1", 47),
            (0x4000_0000, 0x4000_7FFF, N, "PEROM", 48),
            (0x7000_0000, 0x7000_7FFF, N, "IDROM", 49),
            (0x8000_0000, 0x8000_7FFF, N, "BANK2", 50),
        ]
    );
    assert!(p
        .memory_map
        .iter()
        .all(|q| q.len_words() == 0x400 || q.len_words() == 0x8000));

    // Lookup by name; the .cmd placements lie in the map (ERAM0 as linked, 64K, spans BANK0+1).
    let r = c.processor("CPU_A").unwrap();
    assert_eq!(r.module.site, 'A');
    assert!(c.processor("CPU_B").is_none());
    assert_eq!(c.processors().count(), 1);
    assert!(p.covers(0x0030_0000, 0x1_0000));
    assert!(p.covers(0x002F_F800, 0x800)); // IRAM0 + IRAM1
    assert!(p.covers(0x8000_0000, 0x8000));
    assert!(!p.covers(0x8000_0000, 0x8001));
    assert!(!p.covers(0x0031_0000, 1));
    assert!(!p.covers(0xB000_0300, 1)); // DSPLINK is not in the file's map
    assert!(p.covers(0x1234_5678, 0));
    assert_eq!(
        p.page_of(0x0030_8000).unwrap().label.as_deref(),
        Some("BANK1")
    );
}

#[test]
fn seed_board000_cfg() {
    let chain = cfg::parse_jtag_chain(SEED_BOARD000_CFG, "board000.cfg").unwrap();
    assert_eq!(chain.len(), 1);
    assert_eq!(
        (chain[0].name.as_str(), chain[0].device_type.as_str()),
        ("CPU_A", "TI320C40")
    );
    assert_eq!(chain[0].pos, Pos { line: 1, col: 1 });
    NetConfig::seed().check_jtag_chain(&chain).unwrap();

    let other =
        cfg::parse_jtag_chain("\"CPU_A\" TI320C40\n\"CPU_B\"  TI320C4X\n", "b.cfg").unwrap();
    let e = NetConfig::seed().check_jtag_chain(&other).unwrap_err();
    assert_eq!(
        e.to_string(),
        "b.cfg:2:1: processor \"CPU_B\" of the scan chain is not described in netapi.cfg"
    );

    for (text, want) in [
        (
            "\"CPU_A\"\n",
            "j.cfg:1:1: expected a device type after \"CPU_A\"",
        ),
        (
            "CPU_A TI320C40\n",
            "j.cfg:1:1: expected a quoted processor name, found `CPU_A`",
        ),
        (
            "\"CPU_A TI320C40\n",
            "j.cfg:1:1: unterminated string (no closing `\"` on this line)",
        ),
        (
            "\"CPU_A\" TI320C40 extra\n",
            "j.cfg:1:18: unexpected `extra` after the device type",
        ),
        ("\n\n", "j.cfg:1:1: the scan chain lists no device"),
    ] {
        assert_eq!(
            cfg::parse_jtag_chain(text, "j.cfg")
                .unwrap_err()
                .to_string(),
            want,
            "{text:?}"
        );
    }
}

/// A small valid file; the bad files below change one line of it.
const BASE: &str = "\
Host {
  Hostname: H
  Board {
    Board_Type: QPC/C40B
    Host_Connection: 0300h
    Register: 010h, 00000h
    Module {
      Module_Type: MDC40S1
      Site: A
      Processor CPU_A {
        Processor_Type: C40
        Clock_Speed: 50
        Memory_Map {
          Page 0002FF800h 0002FFBFFh No_RT_Access ; INT0
          Page 080000000h 080007FFFh RT_Access
        }
      }
    }
  }
}
";

fn with_line(n: usize, text: &str) -> String {
    let mut lines: Vec<&str> = BASE.lines().collect();
    lines[n - 1] = text;
    lines.join("\n") + "\n"
}

#[test]
fn base_file_parses() {
    let c = cfg::parse(BASE, "t.cfg").unwrap();
    let p = c.processor("CPU_A").unwrap().processor;
    assert_eq!(p.memory_map[1].access, Access::RtAccess);
    assert_eq!(p.memory_map[1].label, None);
    // Keywords without regard to case, 0x hex, comments anywhere.
    let t = BASE
        .replace("Clock_Speed: 50", "clock_speed: 0x32 ; MHz")
        .replace("Page 0002FF800h", "PAGE 0x2FF800");
    let c2 = cfg::parse(&t, "t.cfg").unwrap();
    let p2 = c2.processor("CPU_A").unwrap().processor;
    assert_eq!(p2.clock_speed_mhz, 50);
    assert_eq!(p2.memory_map[0].start, 0x2FF800);
}

#[test]
fn bad_files_name_line_and_column() {
    let cases: Vec<(String, &str)> = vec![
        // 1. a block left open
        (BASE.trim_end().trim_end_matches('}').to_string(), "t.cfg:20:1: unexpected end of file: the Host block opened at 1:1 is not closed"),
        // 2. an unknown key
        (with_line(12, "        Clock_Rate: 50"), "t.cfg:12:9: unknown entry `Clock_Rate` in Processor CPU_A (expected Processor_Type:, Clock_Speed: or Memory_Map)"),
        // 3. hex without a leading digit
        (with_line(14, "          Page FF800h 0002FFBFFh No_RT_Access"), "t.cfg:14:16: hex number `FF800h` must start with a digit (write 0FF800h)"),
        // 4. a page that ends before it starts
        (with_line(14, "          Page 0002FFBFFh 0002FF800h No_RT_Access"), "t.cfg:14:27: page ends (0x002FF800) before it starts (0x002FFBFF)"),
        // 5. overlapping pages
        (with_line(15, "          Page 0002FFB00h 0002FFFFFh No_RT_Access"), "t.cfg:15:11: page 0x002FFB00-0x002FFFFF overlaps the page 0x002FF800-0x002FFBFF at 14:11"),
        // 6. a required key missing
        (with_line(12, ""), "t.cfg:10:7: Processor CPU_A has no `Clock_Speed:`"),
        // 7. an unknown access class
        (with_line(15, "          Page 080000000h 080007FFFh Shared"), "t.cfg:15:38: unknown access class `Shared` (expected No_RT_Access or RT_Access)"),
        // 8. a key given twice
        (with_line(11, "        Clock_Speed: 40"), "t.cfg:12:9: `Clock_Speed` given twice in this block"),
        // 9. a site that does not exist
        (with_line(9, "      Site: E"), "t.cfg:9:13: site `E` is not one of A, B, C, D"),
        // 10. the register's comma missing
        (with_line(6, "    Register: 010h 00000h"), "t.cfg:6:20: expected `,` between the register offset and its value, found `00000h`"),
        // 11. a number too large
        (with_line(5, "    Host_Connection: 0123456789h"), "t.cfg:5:22: number `0123456789h` does not fit in 32 bits"),
        // 12. not a number
        (with_line(12, "        Clock_Speed: fifty"), "t.cfg:12:22: `fifty` is not a number (hex is written like 0300h, decimal like 50)"),
        // 13. text after the Host block (the link-map syntax is not known)
        (format!("{BASE}\"CPU_A\" 1 <-> \"CPU_B\" 4\n"), "t.cfg:21:1: unexpected string \"CPU_A\" after the Host block (only comments may follow; the link-map syntax is not known)"),
        // 14. a missing brace
        (with_line(10, "      Processor CPU_A"), "t.cfg:11:9: expected `{` after the processor name, found `Processor_Type`"),
        // 15. an empty file
        ("; nothing but a comment\n".to_string(), "t.cfg:2:1: empty file: expected `Host {`"),
        // 16. a stray character class
        (with_line(2, "  Hostname: H\u{7}"), "t.cfg:2:14: unexpected control character U+0007"),
    ];
    for (text, want) in &cases {
        let e = cfg::parse(text, "t.cfg").unwrap_err();
        assert_eq!(&e.to_string(), want, "for\n{text}");
    }

    // Two processors with one name, two modules in one site.
    let dup = BASE.replace(
        "      Processor CPU_A {",
        "      Processor CPU_A {\n        Processor_Type: C40\n        Clock_Speed: 50\n      }\n      Processor CPU_A {",
    );
    assert_eq!(
        cfg::parse(&dup, "t.cfg").unwrap_err().to_string(),
        "t.cfg:14:7: processor name CPU_A is used twice (first at 10:7)"
    );
    let two_sites = BASE.replace(
        "    Module {",
        "    Module {\n      Module_Type: MDC40S1\n      Site: A\n    }\n    Module {",
    );
    assert_eq!(
        cfg::parse(&two_sites, "t.cfg").unwrap_err().to_string(),
        "t.cfg:11:5: site A is used twice on this board (first at 7:5)"
    );

    // Not UTF-8: the position of the first bad byte.
    let mut bytes = BASE.as_bytes().to_vec();
    bytes[BASE.find("CPU_A").unwrap() + 2] = 0xFF;
    assert_eq!(
        cfg::parse_bytes(&bytes, "t.cfg").unwrap_err().to_string(),
        "t.cfg:10:19: not UTF-8 text"
    );

    // A missing file.
    let e = NetConfig::load(std::path::Path::new("/nonexistent/netapi.cfg")).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("/nonexistent/netapi.cfg:0:0: cannot read:"),
        "{e}"
    );
}

fn check_no_panic(bytes: &[u8]) {
    let lines = bytes.iter().filter(|&&b| b == b'\n').count() as u32 + 1;
    match cfg::parse_bytes(bytes, "f.cfg") {
        Ok(c) => {
            // A file that parses describes consistent processors.
            for p in c.processors() {
                assert!(p.processor.clock_speed_mhz > 0);
                for q in &p.processor.memory_map {
                    assert!(q.start <= q.end);
                }
            }
        }
        Err(e) => {
            assert!(
                e.pos.line >= 1 && e.pos.line <= lines,
                "{e} ({lines} lines)"
            );
            assert!(e.pos.col >= 1, "{e}");
            assert!(e.to_string().starts_with("f.cfg:"));
        }
    }
    let _ = cfg::parse_jtag_chain(&String::from_utf8_lossy(bytes), "j.cfg");
}

const TOKENS: &[&str] = &[
    "Host",
    "Board",
    "Module",
    "Processor",
    "Memory_Map",
    "Page",
    "{",
    "}",
    ":",
    ",",
    ";",
    "\"",
    "\n",
    " ",
    "Hostname:",
    "Clock_Speed:",
    "Site:",
    "0300h",
    "0x",
    "h",
    "50",
    "No_RT_Access",
    "RT_Access",
    "CPU_A",
    "\u{0}",
    "é",
    "\r\n",
    "\t",
];

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, .. ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        check_no_panic(&bytes);
    }

    #[test]
    fn token_soup_never_panics(toks in proptest::collection::vec(0..TOKENS.len(), 0..120)) {
        let s: String = toks.iter().map(|&i| TOKENS[i]).collect();
        check_no_panic(s.as_bytes());
    }

    #[test]
    fn mutated_seed_never_panics(
        edits in proptest::collection::vec((0usize..1_000_000, 0usize..12, proptest::option::of(0..TOKENS.len())), 1..6)
    ) {
        let mut s = SEED_NETAPI_CFG.as_bytes().to_vec();
        for (at, del, ins) in edits {
            let at = at % (s.len() + 1);
            let end = (at + del).min(s.len());
            let tok = ins.map(|i| TOKENS[i].as_bytes().to_vec()).unwrap_or_default();
            s.splice(at..end, tok);
        }
        check_no_panic(&s);
    }
}
