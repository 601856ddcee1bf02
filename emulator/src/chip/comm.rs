//! The six communication ports: control register, 8-word input and output FIFOs, the
//! token (direction), and the word-at-a-time link to a [`CommLink`].
//!
//! Registers of port n at 0x100040 + 16n: +0 control, +1 input channel (read pops the
//! oldest word), +2 output channel (write appends). Control bits (Helios `c40mmap.m`;
//! level encoding and interrupt conditions C4x guide p.12-9, PDF p.366): PORT DIR 2
//! (read only; 1 = input, i.e. the far end holds the token [U polarity]), ICH 3 (input
//! channel halt), OCH 4 (output channel halt), OUTPUT LEVEL 8–5, INPUT LEVEL 12–9
//! (0000 empty, 0001–0111 words, 1111 full).
//!
//! Interrupt/ready conditions (level, no IIF flag): ICFULLn = input full, ICRDYn = input
//! not empty, OCRDYn = output not full, OCEMPTYn = output empty (p.366).
//!
//! The link: the side holding the token sends. A word takes
//! [`COMM_WORD_CYCLES`] from the start of its transfer to its arrival; it stays in the
//! sender's FIFO until it has arrived. A transfer starts only when the far end can accept
//! (flow control). The token moves ([`COMM_TOKEN_CYCLES`]) when the holder has nothing to
//! send and the other side has; ports 0–2 hold it after reset, 3–5 do not [U].

use super::board::CommLink;
use super::rules::{COMM_FIFO_WORDS, COMM_TOKEN_CYCLES, COMM_WORD_CYCLES};
use std::collections::VecDeque;

pub const PORT_DIR: u32 = 1 << 2;
pub const ICH: u32 = 1 << 3;
pub const OCH: u32 = 1 << 4;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Activity {
    Idle,
    Sending(u32),
    Receiving(u32),
    /// Giving the token to the far end.
    TokenOut,
    /// Getting the token from the far end.
    TokenIn,
}

#[derive(Clone, Debug)]
pub struct CommPort {
    n: u8,
    pub(crate) out: VecDeque<u32>,
    pub(crate) inp: VecDeque<u32>,
    holds_token: bool,
    ctl: u32,
    activity: Activity,
}

fn level(len: usize) -> u32 {
    if len >= COMM_FIFO_WORDS {
        0xF
    } else {
        len as u32
    }
}

impl CommPort {
    pub fn new(n: u8) -> Self {
        CommPort {
            n,
            out: VecDeque::with_capacity(COMM_FIFO_WORDS),
            inp: VecDeque::with_capacity(COMM_FIFO_WORDS),
            holds_token: n < 3,
            ctl: 0,
            activity: Activity::Idle,
        }
    }

    pub fn reset(&mut self) {
        *self = CommPort::new(self.n);
    }

    pub fn control(&self) -> u32 {
        let mut v = self.ctl & (ICH | OCH);
        if !self.holds_token {
            v |= PORT_DIR;
        }
        v | level(self.out.len()) << 5 | level(self.inp.len()) << 9
    }

    pub fn write_control(&mut self, v: u32) {
        self.ctl = v & (ICH | OCH);
    }

    pub fn out_full(&self) -> bool {
        self.out.len() >= COMM_FIFO_WORDS
    }
    pub fn in_full(&self) -> bool {
        self.inp.len() >= COMM_FIFO_WORDS
    }
    /// ICFULL, ICRDY, OCRDY, OCEMPTY as bits 0..3.
    pub fn conditions(&self) -> u8 {
        (self.in_full() as u8)
            | ((!self.inp.is_empty() as u8) << 1)
            | ((!self.out_full() as u8) << 2)
            | ((self.out.is_empty() as u8) << 3)
    }

    /// Busy with a transfer whose completion is scheduled.
    pub fn busy(&self) -> bool {
        self.activity != Activity::Idle
    }

    /// Start the next link activity if there is one; returns the cycle it completes.
    pub fn kick(&mut self, link: Option<&mut (dyn CommLink + 'static)>, now: u64) -> Option<u64> {
        if self.busy() {
            return None;
        }
        let link = link?;
        if self.holds_token {
            if let Some(&w) = self.out.front() {
                if self.ctl & OCH == 0 && link.can_accept(now) {
                    self.activity = Activity::Sending(w);
                    return Some(now + COMM_WORD_CYCLES);
                }
                return None;
            }
            if link.peek_send(now).is_some() {
                self.activity = Activity::TokenOut;
                return Some(now + COMM_TOKEN_CYCLES);
            }
            None
        } else {
            match link.peek_send(now) {
                Some(w) => {
                    if !self.in_full() && self.ctl & ICH == 0 {
                        self.activity = Activity::Receiving(w);
                        return Some(now + COMM_WORD_CYCLES);
                    }
                    None
                }
                None if !self.out.is_empty() => {
                    self.activity = Activity::TokenIn;
                    Some(now + COMM_TOKEN_CYCLES)
                }
                None => None,
            }
        }
    }

    /// The scheduled activity completes at `now`; returns the word it moved, if any
    /// (`true` = sent out over the link).
    pub fn complete(&mut self, link: Option<&mut (dyn CommLink + 'static)>, now: u64) -> Option<(bool, u32)> {
        let a = std::mem::replace(&mut self.activity, Activity::Idle);
        match a {
            Activity::Sending(w) => {
                self.out.pop_front();
                if let Some(l) = link {
                    l.deliver(now, w);
                }
                Some((true, w))
            }
            Activity::Receiving(w) => {
                if let Some(l) = link {
                    l.sent(now);
                }
                self.inp.push_back(w);
                Some((false, w))
            }
            Activity::TokenOut => {
                self.holds_token = false;
                None
            }
            Activity::TokenIn => {
                self.holds_token = true;
                None
            }
            Activity::Idle => None,
        }
    }
}
