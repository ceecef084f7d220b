//! The recorder: subscribes to every topic of a cell and appends what arrives to a log.

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use crate::bus::{Bus, BusError, FrameSubscriber, Subscriber};
use crate::log::{LogError, LogHeader, LogTopic, LogWriter, RecordedFrame};
use crate::topics::{Topic, TopicKind, Topics};
use crate::wire::*;

/// What stopped the recorder.
#[derive(Debug)]
pub enum RecordError {
    /// The bus failed.
    Bus(BusError),
    /// The log failed.
    Log(LogError),
}

impl core::fmt::Display for RecordError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            RecordError::Bus(e) => write!(f, "recorder: {e}"),
            RecordError::Log(e) => write!(f, "recorder: {e}"),
        }
    }
}

impl std::error::Error for RecordError {}

impl From<BusError> for RecordError {
    fn from(e: BusError) -> Self {
        RecordError::Bus(e)
    }
}

impl From<LogError> for RecordError {
    fn from(e: LogError) -> Self {
        RecordError::Log(e)
    }
}

/// Per-topic counts of a recording.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct TopicCount {
    /// Service name.
    pub name: String,
    /// Messages recorded.
    pub messages: u64,
    /// Messages missed (gaps in the publishers' sequence numbers: the recorder fell behind).
    pub missed: u64,
}

trait Source<S: iceoryx2::service::Service> {
    fn drain(&mut self, log: &mut LogWriter) -> Result<(), RecordError>;
    fn count(&self) -> &TopicCount;
}

struct MessageSource<S: iceoryx2::service::Service, M: Message> {
    id: u16,
    sub: Subscriber<S, M>,
    last_seq: Option<u64>,
    count: TopicCount,
    scratch: Vec<u8>,
}

impl<S: iceoryx2::service::Service, M: Message> Source<S> for MessageSource<S, M> {
    fn drain(&mut self, log: &mut LogWriter) -> Result<(), RecordError> {
        while let Some(m) = self.sub.recv()? {
            if let Some(last) = self.last_seq
                && m.seq() > last + 1
            {
                self.count.missed += m.seq() - last - 1;
            }
            self.last_seq = Some(m.seq());
            self.scratch.clear();
            let payload = postcard::to_extend(&m, std::mem::take(&mut self.scratch))
                .map_err(|e| LogError::Io(std::io::Error::other(e.to_string())))?;
            log.append_raw(self.id, m.seq(), m.stamp_ns(), &payload)?;
            self.scratch = payload;
            self.count.messages += 1;
        }
        Ok(())
    }
    fn count(&self) -> &TopicCount {
        &self.count
    }
}

struct FrameSource<S: iceoryx2::service::Service> {
    id: u16,
    sub: FrameSubscriber<S>,
    pixels: bool,
    count: TopicCount,
}

impl<S: iceoryx2::service::Service> Source<S> for FrameSource<S> {
    fn drain(&mut self, log: &mut LogWriter) -> Result<(), RecordError> {
        loop {
            let keep = self.pixels;
            let got = self.sub.recv_with(|h, px| RecordedFrame {
                header: *h,
                pixels: if keep { px.to_vec() } else { Vec::new() },
            })?;
            let Some(frame) = got else { return Ok(()) };
            let payload = postcard::to_stdvec(&frame)
                .map_err(|e| LogError::Io(std::io::Error::other(e.to_string())))?;
            log.append_raw(self.id, frame.header.seq, frame.header.stamp_ns, &payload)?;
            self.count.messages += 1;
        }
    }
    fn count(&self) -> &TopicCount {
        &self.count
    }
}

/// Options of a recording.
#[derive(Clone, Debug)]
pub struct RecordOptions {
    /// Keep camera pixels (large) instead of only frame headers.
    pub pixels: bool,
    /// How often the recorder polls and flushes.
    pub poll: Duration,
}

impl Default for RecordOptions {
    fn default() -> Self {
        RecordOptions {
            pixels: false,
            poll: Duration::from_millis(1),
        }
    }
}

/// Records every topic of a cell into a log.
pub struct Recorder<S: iceoryx2::service::Service> {
    sources: Vec<Box<dyn Source<S>>>,
    log: LogWriter,
    options: RecordOptions,
}

impl<S: iceoryx2::service::Service + 'static> Recorder<S> {
    /// Subscribes to every topic of `topics` and creates the log at `out`.
    pub fn new(
        bus: &Bus<S>,
        cell: &str,
        topics: &Topics,
        out: &Path,
        options: RecordOptions,
    ) -> Result<Recorder<S>, RecordError> {
        fn msg<S: iceoryx2::service::Service + 'static, M: Message>(
            bus: &Bus<S>,
            id: u16,
            topic: &Topic<M>,
        ) -> Result<Box<dyn Source<S>>, RecordError> {
            Ok(Box::new(MessageSource {
                id,
                sub: bus.subscriber(topic)?,
                last_seq: None,
                count: TopicCount {
                    name: topic.name.clone(),
                    ..Default::default()
                },
                scratch: Vec::with_capacity(4096),
            }))
        }
        let mut sources = Vec::new();
        let mut table = Vec::new();
        for (i, (name, kind)) in topics.all().into_iter().enumerate() {
            let id = i as u16;
            let qos = if kind == TopicKind::Subtask {
                crate::Qos::COMMAND
            } else {
                crate::Qos::STATE
            };
            let source = match kind {
                TopicKind::ArmState => msg::<S, ArmState>(bus, id, &Topic::new(&name, qos))?,
                TopicKind::Subtask => msg::<S, Subtask>(bus, id, &Topic::new(&name, qos))?,
                TopicKind::SubtaskStatus => {
                    msg::<S, SubtaskStatus>(bus, id, &Topic::new(&name, qos))?
                }
                TopicKind::LoopStats => msg::<S, LoopStats>(bus, id, &Topic::new(&name, qos))?,
                TopicKind::Scene => msg::<S, Scene>(bus, id, &Topic::new(&name, qos))?,
                TopicKind::ToolModel => msg::<S, ToolModelMsg>(bus, id, &Topic::new(&name, qos))?,
                TopicKind::Plan => msg::<S, Plan>(bus, id, &Topic::new(&name, qos))?,
                TopicKind::Frames => Box::new(FrameSource {
                    id,
                    sub: bus.frame_subscriber(&topics.camera())?,
                    pixels: options.pixels,
                    count: TopicCount {
                        name: name.clone(),
                        ..Default::default()
                    },
                }),
            };
            sources.push(source);
            table.push(LogTopic {
                id,
                name,
                kind,
                type_name: kind.type_name().to_owned(),
            });
        }
        let created_unix_ns = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos() as u64)
            .unwrap_or(0);
        let log = LogWriter::create(
            out,
            &LogHeader {
                cell: cell.to_owned(),
                created_unix_ns,
                topics: table,
            },
        )?;
        Ok(Recorder {
            sources,
            log,
            options,
        })
    }

    /// Drains every topic once and flushes the batch to the file.
    pub fn poll_once(&mut self) -> Result<(), RecordError> {
        for s in &mut self.sources {
            s.drain(&mut self.log)?;
        }
        self.log.flush()?;
        Ok(())
    }

    /// Records until `stop` is set; then drains a last time and syncs the file.
    pub fn run(&mut self, stop: &Arc<AtomicBool>) -> Result<(), RecordError> {
        while !stop.load(Ordering::Relaxed) {
            self.poll_once()?;
            std::thread::sleep(self.options.poll);
        }
        self.poll_once()?;
        self.log.sync()?;
        Ok(())
    }

    /// Counts per topic.
    pub fn counts(&self) -> Vec<TopicCount> {
        self.sources.iter().map(|s| s.count().clone()).collect()
    }

    /// Frames written.
    pub fn frames(&self) -> u64 {
        self.log.frames()
    }
}
