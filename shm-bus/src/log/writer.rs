//! Writing a log.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::Path;

use super::*;

/// Appends frames to a new log file.
///
/// Frames are encoded into an in-memory batch; [`LogWriter::flush`] writes the batch with one
/// `write` call. Whatever was flushed survives a `kill -9` of the writer (it is in the kernel's
/// page cache); a crash can at worst tear the last frame, which the reader detects.
pub struct LogWriter {
    file: File,
    batch: Vec<u8>,
    scratch: Vec<u8>,
    frames: u64,
    bytes: u64,
}

impl LogWriter {
    /// Creates `path` (which must not exist) and writes the header.
    pub fn create(path: &Path, header: &LogHeader) -> Result<LogWriter, LogError> {
        let file = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(path)
            .map_err(|e| match e.kind() {
                std::io::ErrorKind::AlreadyExists => LogError::Exists(path.to_owned()),
                _ => LogError::Io(e),
            })?;
        let body = postcard::to_stdvec(header)
            .map_err(|e| LogError::CorruptHeader(format!("cannot encode header: {e}")))?;
        let mut head = Vec::with_capacity(FIXED_HEADER_LEN + body.len());
        head.extend_from_slice(&MAGIC);
        head.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        head.extend_from_slice(&0u16.to_le_bytes());
        head.extend_from_slice(&schema_hash().to_le_bytes());
        head.extend_from_slice(&(body.len() as u32).to_le_bytes());
        head.extend_from_slice(&crc32fast::hash(&body).to_le_bytes());
        head.extend_from_slice(&body);
        let mut w = LogWriter {
            file,
            batch: Vec::with_capacity(1 << 16),
            scratch: Vec::with_capacity(1 << 12),
            frames: 0,
            bytes: 0,
        };
        w.file.write_all(&head)?;
        w.bytes = head.len() as u64;
        Ok(w)
    }

    /// Adds a frame with an already-encoded payload to the batch.
    pub fn append_raw(
        &mut self,
        topic: u16,
        seq: u64,
        stamp_ns: u64,
        payload: &[u8],
    ) -> Result<(), LogError> {
        self.scratch.clear();
        let record = FrameRecord {
            topic,
            seq,
            stamp_ns,
            payload,
        };
        let body = postcard::to_extend(&record, std::mem::take(&mut self.scratch))
            .map_err(|e| LogError::Io(std::io::Error::other(e.to_string())))?;
        if body.len() > MAX_FRAME_LEN {
            return Err(LogError::Io(std::io::Error::other(format!(
                "frame of {} bytes exceeds the log's limit of {MAX_FRAME_LEN}",
                body.len()
            ))));
        }
        self.batch
            .extend_from_slice(&(body.len() as u32).to_le_bytes());
        self.batch
            .extend_from_slice(&crc32fast::hash(&body).to_le_bytes());
        self.batch.extend_from_slice(&body);
        self.scratch = body;
        self.frames += 1;
        Ok(())
    }

    /// Adds a message (its own `seq` and `stamp_ns` go into the frame).
    pub fn append<M: Message>(&mut self, topic: u16, msg: &M) -> Result<(), LogError> {
        let payload = postcard::to_stdvec(msg)
            .map_err(|e| LogError::Io(std::io::Error::other(e.to_string())))?;
        self.append_raw(topic, msg.seq(), msg.stamp_ns(), &payload)
    }

    /// Writes the batch to the file (one `write_all`).
    pub fn flush(&mut self) -> Result<(), LogError> {
        if !self.batch.is_empty() {
            self.file.write_all(&self.batch)?;
            self.bytes += self.batch.len() as u64;
            self.batch.clear();
        }
        Ok(())
    }

    /// Flushes and `fsync`s.
    pub fn sync(&mut self) -> Result<(), LogError> {
        self.flush()?;
        self.file.sync_data()?;
        Ok(())
    }

    /// Frames appended so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Bytes written to the file so far.
    pub fn bytes_written(&self) -> u64 {
        self.bytes
    }
}

impl Drop for LogWriter {
    fn drop(&mut self) {
        let _ = self.flush();
    }
}
