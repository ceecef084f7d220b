//! The record log: an append-only file of postcard frames, safe against torn tails.
//!
//! ```text
//! file   = header frame*
//! header = "CORVIDLG" | version u16 | flags u16 | schema_hash u64 | len u32 | crc32 u32 | body
//!          body = postcard(LogHeader { cell, created_unix_ns, topics: [LogTopic] })
//! frame  = len u32 | crc32 u32 | body            (little-endian; crc over body)
//!          body = postcard(FrameRecord { topic, seq, stamp_ns, payload })
//!          payload = postcard(message)           (camera: postcard(RecordedFrame))
//! ```
//!
//! Why this shape: a crash (or `kill -9`, or power loss) can only cut the file short, so the
//! reader treats an incomplete **last** frame as a torn tail — it returns every complete frame and
//! reports how many bytes were torn off. Anything else that does not check out (a bad magic, a
//! schema the reader does not know, a CRC mismatch, a length no writer produces) is corruption
//! and is reported as an error with its offset, never a panic.
//!
//! The schema hash covers the layout ids of every wire type ([`schema_hash`]): a log written by a
//! build with other wire types refuses to open rather than being misread.

mod reader;
mod writer;

pub use reader::{LogReader, TornTail};
pub use writer::LogWriter;

use serde::{Deserialize, Serialize};

use crate::schema::{JsonSchema, fnv1a64};
use crate::topics::TopicKind;
use crate::wire::*;

/// The file's first eight bytes.
pub const MAGIC: [u8; 8] = *b"CORVIDLG";
/// The format version this build writes and reads.
pub const FORMAT_VERSION: u16 = 1;
/// Bytes of the fixed part of the header.
pub const FIXED_HEADER_LEN: usize = 8 + 2 + 2 + 8 + 4 + 4;
/// Bytes of a frame's length + CRC prefix.
pub const FRAME_PREFIX_LEN: usize = 8;
/// No writer produces a frame body larger than this (a 4K RGB frame fits); a larger length field
/// is corruption.
pub const MAX_FRAME_LEN: usize = 64 << 20;

/// A topic of the log.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct LogTopic {
    /// The id frames refer to.
    pub id: u16,
    /// The bus service name.
    pub name: String,
    /// The kind of payload.
    pub kind: TopicKind,
    /// The full iceoryx2 type name (with layout id) at recording time.
    pub type_name: String,
}

/// The header body.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct LogHeader {
    /// The cell's name.
    pub cell: String,
    /// Wall-clock creation time (ns since the Unix epoch), for humans only.
    pub created_unix_ns: u64,
    /// The topic table.
    pub topics: Vec<LogTopic>,
}

/// One frame of the log (borrowed payload for writing).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FrameRecord<'a> {
    /// Topic id from the header.
    pub topic: u16,
    /// The message's sequence number.
    pub seq: u64,
    /// The message's monotonic stamp (ns).
    pub stamp_ns: u64,
    /// postcard of the message (as bytes: one length and a copy, not a sequence of `u8`s).
    #[serde(borrow, with = "serde_bytes")]
    pub payload: &'a [u8],
}

/// A frame read back.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OwnedFrame {
    /// Topic id.
    pub topic: u16,
    /// Sequence number.
    pub seq: u64,
    /// Monotonic stamp (ns).
    pub stamp_ns: u64,
    /// postcard of the message.
    pub payload: Vec<u8>,
    /// Byte offset of the frame in the file.
    pub offset: u64,
}

impl OwnedFrame {
    /// Decodes the payload as `M`.
    pub fn decode<M: Message>(&self) -> Result<M, LogError> {
        postcard::from_bytes(&self.payload).map_err(|e| LogError::Payload {
            offset: self.offset,
            type_name: M::NAME,
            detail: e.to_string(),
        })
    }
}

/// A camera frame as recorded: the header, and the pixels when the recorder was asked to keep
/// them (they are large: 0.9 MB a 720p grey frame).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RecordedFrame {
    /// The frame's header.
    pub header: FrameHeader,
    /// The pixels, or empty.
    #[serde(with = "serde_bytes")]
    pub pixels: Vec<u8>,
}

/// Why a log cannot be read (or written).
#[derive(Debug)]
pub enum LogError {
    /// The file could not be read or written.
    Io(std::io::Error),
    /// The file ends inside the header: nothing was ever recorded in it.
    TruncatedHeader {
        /// Bytes there are.
        len: u64,
    },
    /// Not a corvid log.
    BadMagic,
    /// A format version this build does not read.
    UnsupportedVersion {
        /// The file's version.
        found: u16,
    },
    /// Written by a build with other wire types.
    SchemaMismatch {
        /// The file's schema hash.
        found: u64,
        /// This build's.
        expected: u64,
    },
    /// The header body's CRC or encoding is wrong.
    CorruptHeader(String),
    /// A frame's CRC does not match its bytes.
    BadChecksum {
        /// Frame number (0-based).
        index: u64,
        /// Byte offset of the frame.
        offset: u64,
    },
    /// A frame's length field is impossible.
    BadLength {
        /// Frame number.
        index: u64,
        /// Byte offset.
        offset: u64,
        /// The length found.
        len: u64,
    },
    /// A frame's body does not decode, or names a topic the header does not have.
    CorruptFrame {
        /// Frame number.
        index: u64,
        /// Byte offset.
        offset: u64,
        /// What is wrong.
        detail: String,
    },
    /// A payload does not decode as its topic's type.
    Payload {
        /// Byte offset of the frame.
        offset: u64,
        /// The type expected.
        type_name: &'static str,
        /// The decoder's reason.
        detail: String,
    },
    /// The output file exists already (logs are never overwritten).
    Exists(std::path::PathBuf),
}

impl core::fmt::Display for LogError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            LogError::Io(e) => write!(f, "log I/O: {e}"),
            LogError::TruncatedHeader { len } => write!(
                f,
                "the log is {len} bytes long and ends inside its header: nothing was recorded"
            ),
            LogError::BadMagic => f.write_str("not a corvid log (bad magic)"),
            LogError::UnsupportedVersion { found } => write!(
                f,
                "log format version {found}; this build reads version {FORMAT_VERSION}"
            ),
            LogError::SchemaMismatch { found, expected } => write!(
                f,
                "the log was written with other wire types (schema {found:016x}, this build \
                 {expected:016x}); read it with the build that wrote it"
            ),
            LogError::CorruptHeader(d) => write!(f, "corrupt log header: {d}"),
            LogError::BadChecksum { index, offset } => write!(
                f,
                "frame {index} at byte {offset}: checksum mismatch (corrupted log)"
            ),
            LogError::BadLength { index, offset, len } => write!(
                f,
                "frame {index} at byte {offset}: impossible length {len} (corrupted log)"
            ),
            LogError::CorruptFrame {
                index,
                offset,
                detail,
            } => write!(f, "frame {index} at byte {offset}: {detail}"),
            LogError::Payload {
                offset,
                type_name,
                detail,
            } => write!(
                f,
                "frame at byte {offset}: payload is not a {type_name}: {detail}"
            ),
            LogError::Exists(p) => write!(
                f,
                "{} exists already; logs are never overwritten",
                p.display()
            ),
        }
    }
}

impl std::error::Error for LogError {}

impl From<std::io::Error> for LogError {
    fn from(e: std::io::Error) -> Self {
        LogError::Io(e)
    }
}

impl TopicKind {
    /// Every kind.
    pub const ALL: [TopicKind; 8] = [
        TopicKind::ArmState,
        TopicKind::Subtask,
        TopicKind::SubtaskStatus,
        TopicKind::LoopStats,
        TopicKind::Scene,
        TopicKind::ToolModel,
        TopicKind::Plan,
        TopicKind::Frames,
    ];

    /// The message type's short name.
    pub fn type_base_name(self) -> &'static str {
        match self {
            TopicKind::ArmState => ArmState::NAME,
            TopicKind::Subtask => Subtask::NAME,
            TopicKind::SubtaskStatus => SubtaskStatus::NAME,
            TopicKind::LoopStats => LoopStats::NAME,
            TopicKind::Scene => Scene::NAME,
            TopicKind::ToolModel => ToolModelMsg::NAME,
            TopicKind::Plan => Plan::NAME,
            TopicKind::Frames => FrameHeader::NAME,
        }
    }

    /// The full type name with layout id.
    pub fn type_name(self) -> &'static str {
        match self {
            TopicKind::ArmState => <ArmState as Message>::type_name(),
            TopicKind::Subtask => <Subtask as Message>::type_name(),
            TopicKind::SubtaskStatus => <SubtaskStatus as Message>::type_name(),
            TopicKind::LoopStats => <LoopStats as Message>::type_name(),
            TopicKind::Scene => <Scene as Message>::type_name(),
            TopicKind::ToolModel => <ToolModelMsg as Message>::type_name(),
            TopicKind::Plan => <Plan as Message>::type_name(),
            TopicKind::Frames => <FrameHeader as Message>::type_name(),
        }
    }

    /// The JSON Schema of a decoded payload (what [`TopicKind::decode_json`] returns).
    pub fn json_schema(self) -> serde_json::Value {
        match self {
            TopicKind::ArmState => ArmState::json_schema(),
            TopicKind::Subtask => Subtask::json_schema(),
            TopicKind::SubtaskStatus => SubtaskStatus::json_schema(),
            TopicKind::LoopStats => LoopStats::json_schema(),
            TopicKind::Scene => Scene::json_schema(),
            TopicKind::ToolModel => ToolModelMsg::json_schema(),
            TopicKind::Plan => Plan::json_schema(),
            // Pixels are left out of JSON exports; their count is given instead.
            TopicKind::Frames => crate::schema::object_schema(
                "RecordedFrame",
                &[
                    ("header", FrameHeader::json_schema()),
                    ("pixel_bytes", u64::json_schema()),
                ],
            ),
        }
    }

    /// Decodes a recorded payload into JSON.
    pub fn decode_json(self, payload: &[u8]) -> Result<serde_json::Value, String> {
        fn dec<M: Message>(p: &[u8]) -> Result<serde_json::Value, String> {
            let m: M = postcard::from_bytes(p).map_err(|e| e.to_string())?;
            serde_json::to_value(m).map_err(|e| e.to_string())
        }
        match self {
            TopicKind::ArmState => dec::<ArmState>(payload),
            TopicKind::Subtask => dec::<Subtask>(payload),
            TopicKind::SubtaskStatus => dec::<SubtaskStatus>(payload),
            TopicKind::LoopStats => dec::<LoopStats>(payload),
            TopicKind::Scene => dec::<Scene>(payload),
            TopicKind::ToolModel => dec::<ToolModelMsg>(payload),
            TopicKind::Plan => dec::<Plan>(payload),
            TopicKind::Frames => {
                let f: RecordedFrame = postcard::from_bytes(payload).map_err(|e| e.to_string())?;
                Ok(serde_json::json!({
                    "header": serde_json::to_value(f.header).map_err(|e| e.to_string())?,
                    "pixel_bytes": f.pixels.len(),
                }))
            }
        }
    }
}

/// The schema hash of this build: the layout ids of every wire type, and the format version.
pub fn schema_hash() -> u64 {
    let mut text = format!("corvid-log-v{FORMAT_VERSION}");
    for kind in TopicKind::ALL {
        text.push('|');
        text.push_str(kind.type_name());
    }
    for extra in [
        <PlanRequest as Message>::type_name(),
        <PlanReply as Message>::type_name(),
    ] {
        text.push('|');
        text.push_str(extra);
    }
    fnv1a64(text.as_bytes())
}

impl serde::Serialize for TopicKind {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.type_base_name())
    }
}

impl<'de> serde::Deserialize<'de> for TopicKind {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = <std::borrow::Cow<'de, str>>::deserialize(d)?;
        TopicKind::ALL
            .into_iter()
            .find(|k| k.type_base_name() == s)
            .ok_or_else(|| serde::de::Error::custom(format!("unknown topic kind {s:?}")))
    }
}

#[cfg(test)]
mod tests;
