//! JSON Lines: one serde-serialized [`Event`] per line, internally tagged by `"type"`
//! (`{"type":"instr","cycle":12,"pc":256,...}`). Numbers are plain JSON integers (addresses
//! in decimal); register writes are `[[reg, value], ...]`. Each line deserializes back into
//! an `Event`. Serialization writes straight into a buffered writer: no allocation per
//! event.

use crate::event::Event;
use crate::tracer::{Sink, Sticky};
use std::io::{self, BufWriter, Write};

/// Streaming JSON Lines sink.
pub struct JsonlSink<W: Write> {
    w: BufWriter<W>,
    err: Sticky,
}

impl<W: Write> JsonlSink<W> {
    pub fn new(w: W) -> Self {
        JsonlSink {
            w: BufWriter::with_capacity(64 * 1024, w),
            err: Sticky::default(),
        }
    }
}

impl<W: Write> Sink for JsonlSink<W> {
    fn event(&mut self, e: &Event) {
        if !self.err.ok() {
            return;
        }
        let r = serde_json::to_writer(&mut self.w, e)
            .map_err(io::Error::other)
            .and_then(|_| self.w.write_all(b"\n"));
        self.err.keep(r);
    }

    fn finish(&mut self) -> io::Result<()> {
        let r = self.w.flush();
        self.err.keep(r);
        self.err.take()
    }
}
