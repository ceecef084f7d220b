//! Reading a log back.

use std::fs::File;
use std::io::{BufReader, Read};
use std::path::Path;

use super::*;

/// The incomplete last frame of a log whose writer was killed mid-write.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TornTail {
    /// Where the incomplete frame starts.
    pub offset: u64,
    /// Bytes of it that are in the file.
    pub bytes: u64,
}

/// Reads a log frame by frame.
pub struct LogReader {
    input: BufReader<File>,
    header: LogHeader,
    schema_hash: u64,
    offset: u64,
    index: u64,
    torn: Option<TornTail>,
    done: bool,
}

/// Reads until `buf` is full or the input ends; returns the bytes read.
fn read_full(input: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut got = 0;
    while got < buf.len() {
        match input.read(&mut buf[got..]) {
            Ok(0) => break,
            Ok(n) => got += n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(got)
}

impl LogReader {
    /// Opens a log written by a build with the same wire types.
    pub fn open(path: &Path) -> Result<LogReader, LogError> {
        let r = Self::open_any_schema(path)?;
        let expected = schema_hash();
        if r.schema_hash != expected {
            return Err(LogError::SchemaMismatch {
                found: r.schema_hash,
                expected,
            });
        }
        Ok(r)
    }

    /// Opens a log whatever its schema hash (to list its topics; payloads may not decode).
    pub fn open_any_schema(path: &Path) -> Result<LogReader, LogError> {
        let file = File::open(path)?;
        let len = file.metadata()?.len();
        let mut input = BufReader::with_capacity(1 << 16, file);
        let mut fixed = [0u8; FIXED_HEADER_LEN];
        let got = read_full(&mut input, &mut fixed)?;
        if got >= 8 && fixed[..8] != MAGIC {
            return Err(LogError::BadMagic);
        }
        if got < FIXED_HEADER_LEN {
            return Err(LogError::TruncatedHeader { len });
        }
        let version = u16::from_le_bytes([fixed[8], fixed[9]]);
        if version != FORMAT_VERSION {
            return Err(LogError::UnsupportedVersion { found: version });
        }
        let schema_hash = u64::from_le_bytes(fixed[12..20].try_into().expect("8 bytes"));
        let body_len = u32::from_le_bytes(fixed[20..24].try_into().expect("4 bytes")) as u64;
        let crc = u32::from_le_bytes(fixed[24..28].try_into().expect("4 bytes"));
        if body_len > MAX_FRAME_LEN as u64 {
            return Err(LogError::CorruptHeader(format!(
                "header length {body_len} is impossible"
            )));
        }
        if FIXED_HEADER_LEN as u64 + body_len > len {
            return Err(LogError::TruncatedHeader { len });
        }
        let mut body = vec![0u8; body_len as usize];
        read_full(&mut input, &mut body)?;
        if crc32fast::hash(&body) != crc {
            return Err(LogError::CorruptHeader("header checksum mismatch".into()));
        }
        let header: LogHeader = postcard::from_bytes(&body)
            .map_err(|e| LogError::CorruptHeader(format!("header does not decode: {e}")))?;
        Ok(LogReader {
            input,
            header,
            schema_hash,
            offset: FIXED_HEADER_LEN as u64 + body_len,
            index: 0,
            torn: None,
            done: false,
        })
    }

    /// The header.
    pub fn header(&self) -> &LogHeader {
        &self.header
    }

    /// The file's schema hash.
    pub fn schema_hash(&self) -> u64 {
        self.schema_hash
    }

    /// The topic with id `id`.
    pub fn topic(&self, id: u16) -> Option<&LogTopic> {
        self.header.topics.iter().find(|t| t.id == id)
    }

    /// The torn tail, once reading has reached the end (`None`: the file ends cleanly).
    pub fn torn_tail(&self) -> Option<TornTail> {
        self.torn
    }

    /// Byte offset after the last complete frame read so far.
    pub fn offset(&self) -> u64 {
        self.offset
    }

    /// The next frame; `Ok(None)` at the end (clean, or after a torn tail — see
    /// [`LogReader::torn_tail`]). After an error, reading stops.
    pub fn next_frame(&mut self) -> Result<Option<OwnedFrame>, LogError> {
        if self.done {
            return Ok(None);
        }
        match self.read_frame() {
            Ok(f) => Ok(f),
            Err(e) => {
                self.done = true;
                Err(e)
            }
        }
    }

    fn read_frame(&mut self) -> Result<Option<OwnedFrame>, LogError> {
        let start = self.offset;
        let mut prefix = [0u8; FRAME_PREFIX_LEN];
        let got = read_full(&mut self.input, &mut prefix)?;
        if got == 0 {
            self.done = true;
            return Ok(None);
        }
        if got < FRAME_PREFIX_LEN {
            self.tear(start, got as u64);
            return Ok(None);
        }
        let len = u32::from_le_bytes(prefix[..4].try_into().expect("4 bytes")) as u64;
        let crc = u32::from_le_bytes(prefix[4..].try_into().expect("4 bytes"));
        if len == 0 || len > MAX_FRAME_LEN as u64 {
            return Err(LogError::BadLength {
                index: self.index,
                offset: start,
                len,
            });
        }
        let mut body = vec![0u8; len as usize];
        let got_body = read_full(&mut self.input, &mut body)?;
        if (got_body as u64) < len {
            self.tear(start, FRAME_PREFIX_LEN as u64 + got_body as u64);
            return Ok(None);
        }
        if crc32fast::hash(&body) != crc {
            return Err(LogError::BadChecksum {
                index: self.index,
                offset: start,
            });
        }
        let record: FrameRecord<'_> =
            postcard::from_bytes(&body).map_err(|e| LogError::CorruptFrame {
                index: self.index,
                offset: start,
                detail: format!("does not decode: {e}"),
            })?;
        if self.topic(record.topic).is_none() {
            return Err(LogError::CorruptFrame {
                index: self.index,
                offset: start,
                detail: format!(
                    "names topic {} which the header does not list",
                    record.topic
                ),
            });
        }
        let frame = OwnedFrame {
            topic: record.topic,
            seq: record.seq,
            stamp_ns: record.stamp_ns,
            payload: record.payload.to_vec(),
            offset: start,
        };
        self.offset = start + FRAME_PREFIX_LEN as u64 + len;
        self.index += 1;
        Ok(Some(frame))
    }

    fn tear(&mut self, offset: u64, bytes: u64) {
        self.torn = Some(TornTail { offset, bytes });
        self.done = true;
    }

    /// Reads every remaining frame (stops at the first error).
    pub fn read_all(&mut self) -> Result<Vec<OwnedFrame>, LogError> {
        let mut v = Vec::new();
        while let Some(f) = self.next_frame()? {
            v.push(f);
        }
        Ok(v)
    }
}
