//! `c40emu float to-c40 VALUE [--format short|single|extended]` and `float from-c40 HEX`;
//! `c40emu float VALUE` alone is `from-c40` for a `0x…` word and `to-c40` (single) for a
//! decimal.
//!
//! Output (one line, stable — other tools diff against it):
//! - `to-c40`: `<hex word>  <exact decimal value of that word>`; the word is 4 (short),
//!   8 (single) or 10 (extended, `EEMMMMMMMM`) lowercase hex digits. A value the format
//!   cannot hold is an error (exit code 1).
//! - `from-c40`: `<exact decimal value>  e=<exponent> s=<sign> f=0x<fraction>`, the fraction
//!   printed with 3 (short), 6 (single) or 8 (extended) hex digits.
//!
//! The decimal text is converted exactly (round to nearest, ties to even), see
//! `c40_emulator::float::Decimal`.

use c40_emulator::float::{Decimal, Format, F40};

#[derive(clap::Subcommand)]
pub enum FloatCmd {
    /// Decimal value → C40 float word (round to nearest, ties to even).
    ToC40 {
        #[arg(allow_hyphen_values = true)]
        value: String,
        #[arg(long, default_value = "single")]
        format: String,
    },
    /// C40 float word (4 hex digits: short, 8: single, 10: extended) → decimal.
    FromC40 {
        #[arg(allow_hyphen_values = true)]
        hex: String,
    },
    /// VALUE alone: a `0x…` word → decimal (from-c40), a decimal → single word (to-c40).
    #[command(external_subcommand)]
    Value(Vec<String>),
}

pub fn run(c: FloatCmd) -> Result<(), super::Error> {
    let line = match c {
        FloatCmd::ToC40 { value, format } => to_c40(&value, &format)?,
        FloatCmd::FromC40 { hex } => from_c40(&hex)?,
        FloatCmd::Value(args) => match args.as_slice() {
            [v] => match v.strip_prefix("0x").or_else(|| v.strip_prefix("0X")) {
                Some(hex) => from_c40(hex)?,
                None => to_c40(v, "single").map_err(|e| -> super::Error {
                    format!("{e} (`c40emu float to-c40 VALUE [--format …]` or `float from-c40 HEX`; a `0x…` word alone is read as a C40 word)").into()
                })?,
            },
            _ => return Err(format!("float: expected one value, got `{}` (`c40emu float to-c40 VALUE [--format …]`, `float from-c40 HEX`, or one value alone)", args.join(" ")).into()),
        },
    };
    println!("{line}");
    Ok(())
}

fn parse_format(s: &str) -> Result<Format, super::Error> {
    match s {
        "short" => Ok(Format::Short),
        "single" => Ok(Format::Single),
        "extended" => Ok(Format::Extended),
        _ => Err(format!("float: unknown format '{s}' (expected short, single or extended)").into()),
    }
}

fn to_c40(value: &str, format: &str) -> Result<String, super::Error> {
    let fmt = parse_format(format)?;
    let d = Decimal::parse(value).map_err(|e| format!("float: {e}"))?;
    let not_repr = || -> super::Error {
        let range = match fmt {
            Format::Short => "the short range is -256 … 255.9375, smallest magnitude 2^-7",
            Format::Single => "the single range is -2^128 … (2-2^-23)·2^127, smallest magnitude 2^-127",
            Format::Extended => "the extended range is -2^128 … (2-2^-31)·2^127, smallest magnitude 2^-127",
        };
        let name = match fmt {
            Format::Short => "short",
            Format::Single => "single",
            Format::Extended => "extended",
        };
        format!("float: {value} is not representable in the {name} format ({range})").into()
    };
    Ok(match fmt {
        Format::Short => {
            let h = d.to_short().ok_or_else(not_repr)?;
            format!("{h:04x}  {}", F40::from_short(h).to_decimal())
        }
        Format::Single => {
            let w = d.to_single().ok_or_else(not_repr)?;
            format!("{w:08x}  {}", F40::from_single(w).to_decimal())
        }
        Format::Extended => {
            let x = d.to_extended().ok_or_else(not_repr)?;
            format!("{:010x}  {}", x.to_bits40(), x.to_decimal())
        }
    })
}

fn from_c40(hex: &str) -> Result<String, super::Error> {
    let digits = hex.strip_prefix("0x").or_else(|| hex.strip_prefix("0X")).unwrap_or(hex);
    let bad = |why: &str| -> super::Error { format!("float: bad C40 word '{hex}': {why}").into() };
    if !digits.bytes().all(|b| b.is_ascii_hexdigit()) || digits.is_empty() {
        return Err(bad("not a hex number"));
    }
    // At most 10 digits here, so the parse cannot overflow.
    let parse = || u64::from_str_radix(digits, 16).map_err(|e| bad(&e.to_string()));
    Ok(match digits.len() {
        4 => {
            let h = parse()? as u16;
            let e = (h as i16) >> 12;
            let s = (h >> 11) & 1;
            format!("{}  e={e} s={s} f=0x{:03x}", F40::from_short(h).to_decimal(), h & 0x7FF)
        }
        8 => {
            let w = parse()? as u32;
            let e = (w >> 24) as u8 as i8;
            let s = (w >> 23) & 1;
            format!("{}  e={e} s={s} f=0x{:06x}", F40::from_single(w).to_decimal(), w & 0x7F_FFFF)
        }
        10 => {
            let x = F40::from_bits40(parse()?);
            let s = x.man >> 31;
            format!("{}  e={} s={s} f=0x{:08x}", x.to_decimal(), x.exp, x.man & 0x7FFF_FFFF)
        }
        n => return Err(bad(&format!("{n} hex digits; expected 4 (short), 8 (single) or 10 (extended)"))),
    })
}
