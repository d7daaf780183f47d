//! The byte sink under both event-file writers (AEDAT4, EVT 3.0): each encoded batch goes out
//! whole, the count of events written grows by the batch's events only when it did, and every
//! error names the file format.

use std::io::Write;

/// A byte sink that counts the events written to it.
pub(super) struct EventSink<W: Write> {
    out: W,
    format: &'static str,
    written: u64,
}

impl<W: Write> EventSink<W> {
    /// A sink for the `format` ("AEDAT4", "EVT 3.0") whose header is already in `out`.
    pub(super) fn new(out: W, format: &'static str) -> Self {
        EventSink {
            out,
            format,
            written: 0,
        }
    }

    /// Writes `bytes`, the encoding of `events` events.
    pub(super) fn write(&mut self, bytes: &[u8], events: usize) -> Result<(), String> {
        self.out
            .write_all(bytes)
            .map_err(|e| format!("cannot write the {} events: {e}", self.format))?;
        self.written += events as u64;
        Ok(())
    }

    /// Events written so far.
    pub(super) fn written(&self) -> u64 {
        self.written
    }

    /// Flushes and returns the underlying writer.
    pub(super) fn finish(mut self) -> Result<W, String> {
        self.out
            .flush()
            .map_err(|e| format!("cannot flush the {} file: {e}", self.format))?;
        Ok(self.out)
    }
}
