//! `board000.cfg`: the JTAG scan chain, one [`JtagDevice`] per line ([`parse_jtag_chain`]).

use super::*;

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
