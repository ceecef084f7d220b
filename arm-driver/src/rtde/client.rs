//! corvid's RTDE client: negotiate, set up recipes, start, then a steady state that allocates
//! nothing — [`RtdeClient::recv_newest`] drains the socket into a fixed buffer and keeps only
//! the newest data package (a servo loop wants the robot's current state, not a backlog), and
//! [`RtdeClient::send`] writes an input package from a fixed buffer.

use std::io::{ErrorKind, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::time::{Duration, Instant};

use super::codec::{CodecError, Direction, HEADER, Package, PackageType, Writer, decode};
use super::recipe::{Recipe, RecipeError, Value};

/// Bytes of the receive buffer (a few dozen data packages).
const RX: usize = 1 << 16;
/// Largest data package kept (header + recipe id + values).
const DATA: usize = 4096;

/// Why the client stopped.
#[derive(Debug)]
pub enum RtdeError {
    /// The connection failed or was closed.
    Io(std::io::Error),
    /// The controller closed the connection.
    Closed,
    /// Nothing arrived before the deadline (a stalled controller).
    Timeout {
        /// How long it waited.
        waited: Duration,
    },
    /// The controller sent bytes that are not a package.
    Codec(CodecError),
    /// The controller refused protocol version 2.
    VersionRefused,
    /// A setup was refused (unknown or in-use field) or does not fit.
    Setup(RecipeError),
    /// The controller refused to start.
    StartRefused,
    /// An unexpected package (a reply to something not asked).
    Unexpected(&'static str),
}

impl std::fmt::Display for RtdeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RtdeError::Io(e) => write!(f, "RTDE connection: {e}"),
            RtdeError::Closed => f.write_str("the controller closed the RTDE connection"),
            RtdeError::Timeout { waited } => {
                write!(f, "no RTDE package from the controller for {waited:?}")
            }
            RtdeError::Codec(e) => write!(f, "malformed RTDE data from the controller: {e}"),
            RtdeError::VersionRefused => f.write_str("the controller refused RTDE protocol 2"),
            RtdeError::Setup(e) => write!(f, "RTDE setup refused: {e}"),
            RtdeError::StartRefused => f.write_str("the controller refused to start streaming"),
            RtdeError::Unexpected(what) => write!(f, "unexpected RTDE package: {what}"),
        }
    }
}

impl std::error::Error for RtdeError {}

impl From<std::io::Error> for RtdeError {
    fn from(e: std::io::Error) -> Self {
        match e.kind() {
            ErrorKind::WouldBlock | ErrorKind::TimedOut => RtdeError::Timeout {
                waited: Duration::ZERO,
            },
            _ => RtdeError::Io(e),
        }
    }
}

/// The newest data package, as received.
pub struct DataView<'a> {
    recipe: &'a Recipe,
    payload: &'a [u8],
}

impl DataView<'_> {
    /// Field `i` of the output recipe.
    pub fn get(&self, i: usize) -> Option<Value> {
        self.recipe.get(self.payload, i)
    }
    /// Field `i` as a double.
    pub fn f64(&self, i: usize) -> Option<f64> {
        match self.get(i)? {
            Value::F64(v) => Some(v),
            _ => None,
        }
    }
    /// Field `i` as six doubles.
    pub fn vec6(&self, i: usize) -> Option<[f64; 6]> {
        match self.get(i)? {
            Value::V6(v) => Some(v),
            _ => None,
        }
    }
    /// Field `i` as an int32.
    pub fn i32(&self, i: usize) -> Option<i32> {
        match self.get(i)? {
            Value::I32(v) => Some(v),
            _ => None,
        }
    }
    /// Field `i` as a uint32.
    pub fn u32(&self, i: usize) -> Option<u32> {
        match self.get(i)? {
            Value::U32(v) => Some(v),
            _ => None,
        }
    }
}

/// A connected RTDE client.
pub struct RtdeClient {
    stream: TcpStream,
    rx: Box<[u8; RX]>,
    rx_len: usize,
    newest: Box<[u8; DATA]>,
    newest_len: usize,
    tx: Box<[u8; DATA]>,
    output: Option<Recipe>,
    /// Controller version: major, minor, bugfix, build.
    pub controller_version: [u32; 4],
    /// Data packages received (including those superseded before being read).
    pub packages: u64,
    /// Text messages the controller sent, newest last (level, message); kept short.
    pub last_message: Option<(u8, String)>,
}

impl RtdeClient {
    /// Connects, negotiates protocol 2 and reads the controller version.
    pub fn connect(addr: SocketAddr, timeout: Duration) -> Result<RtdeClient, RtdeError> {
        let stream = TcpStream::connect_timeout(&addr, timeout)?;
        stream.set_nodelay(true)?;
        let mut c = RtdeClient {
            stream,
            rx: Box::new([0; RX]),
            rx_len: 0,
            newest: Box::new([0; DATA]),
            newest_len: 0,
            tx: Box::new([0; DATA]),
            output: None,
            controller_version: [0; 4],
            packages: 0,
            last_message: None,
        };
        c.request(PackageType::RequestProtocolVersion, |w| {
            w.u16(2)?;
            Ok(())
        })?;
        match c.await_reply(PackageType::RequestProtocolVersion, timeout)? {
            Reply::Accepted(true) => {}
            _ => return Err(RtdeError::VersionRefused),
        }
        c.request(PackageType::GetUrcontrolVersion, |_| Ok(()))?;
        match c.await_reply(PackageType::GetUrcontrolVersion, timeout)? {
            Reply::Version(v) => c.controller_version = v,
            _ => return Err(RtdeError::Unexpected("version reply")),
        }
        Ok(c)
    }

    /// Sets up the output recipe (fields and rate); returns it.
    pub fn setup_outputs(&mut self, frequency: f64, names: &[&str]) -> Result<Recipe, RtdeError> {
        let list = names.join(",");
        self.request(PackageType::SetupOutputs, |w| {
            w.f64(frequency)?.bytes(list.as_bytes())?;
            Ok(())
        })?;
        let recipe = self.setup_reply(PackageType::SetupOutputs)?;
        self.output = Some(recipe);
        Ok(recipe)
    }

    /// Sets up an input recipe; returns it (its id is the controller's numbering).
    pub fn setup_inputs(&mut self, names: &[&str]) -> Result<Recipe, RtdeError> {
        let list = names.join(",");
        self.request(PackageType::SetupInputs, |w| {
            w.bytes(list.as_bytes())?;
            Ok(())
        })?;
        self.setup_reply(PackageType::SetupInputs)
    }

    fn setup_reply(&mut self, ty: PackageType) -> Result<Recipe, RtdeError> {
        match self.await_reply(ty, Duration::from_secs(2))? {
            Reply::Setup(_, Ok(r)) => Ok(r),
            Reply::Setup(_, Err(e)) => Err(RtdeError::Setup(e)),
            _ => Err(RtdeError::Unexpected("setup reply")),
        }
    }

    /// Starts the stream.
    pub fn start(&mut self) -> Result<(), RtdeError> {
        self.request(PackageType::Start, |_| Ok(()))?;
        match self.await_reply(PackageType::Start, Duration::from_secs(2))? {
            Reply::StartOrPause(_, true) => Ok(()),
            _ => Err(RtdeError::StartRefused),
        }
    }

    /// Waits until at least one data package arrived or `deadline` passes, drains whatever else
    /// is there, and lends the newest. Allocates nothing.
    pub fn recv_newest(&mut self, deadline: Instant) -> Result<DataView<'_>, RtdeError> {
        let before = self.packages;
        let start = Instant::now();
        loop {
            self.fill(deadline)?;
            self.parse_buffer()?;
            if self.packages > before {
                // Anything else already in the socket is newer: take it too, without waiting.
                self.stream.set_nonblocking(true)?;
                let more = self.read_available();
                self.stream.set_nonblocking(false)?;
                more?;
                self.parse_buffer()?;
                break;
            }
            if Instant::now() >= deadline {
                return Err(RtdeError::Timeout {
                    waited: start.elapsed(),
                });
            }
        }
        let recipe = self
            .output
            .as_ref()
            .ok_or(RtdeError::Unexpected("no output recipe"))?;
        Ok(DataView {
            recipe,
            payload: &self.newest[HEADER + 1..self.newest_len],
        })
    }

    /// Sends an input package of `recipe` with `values` (in recipe order). Allocates nothing.
    pub fn send(&mut self, recipe: &Recipe, values: &[Value]) -> Result<(), RtdeError> {
        let size = HEADER + 1 + recipe.payload_size();
        if size > DATA || values.len() != recipe.len() {
            return Err(RtdeError::Setup(RecipeError::WrongLength {
                expected: recipe.len(),
                got: values.len(),
            }));
        }
        let tx = &mut self.tx[..size];
        tx[..2].copy_from_slice(&(size as u16).to_be_bytes());
        tx[2] = PackageType::DataPackage.byte();
        tx[3] = recipe.id;
        for (i, v) in values.iter().enumerate() {
            if !recipe.set(&mut tx[HEADER + 1..], i, v) {
                return Err(RtdeError::Setup(RecipeError::Refused { index: i }));
            }
        }
        self.stream.write_all(tx)?;
        Ok(())
    }

    fn request(
        &mut self,
        ty: PackageType,
        fill: impl FnOnce(&mut Writer<'_>) -> Result<(), CodecError>,
    ) -> Result<(), RtdeError> {
        let mut w = Writer::new(&mut self.tx[..], ty).map_err(RtdeError::Codec)?;
        fill(&mut w).map_err(RtdeError::Codec)?;
        let bytes = w.finish();
        self.stream.write_all(bytes)?;
        Ok(())
    }

    /// Reads into the buffer, blocking until `deadline` at most.
    fn fill(&mut self, deadline: Instant) -> Result<(), RtdeError> {
        if self.rx_len == RX {
            return Err(RtdeError::Codec(CodecError::Overflow));
        }
        let left = deadline.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return Ok(());
        }
        self.stream
            .set_read_timeout(Some(left.max(Duration::from_micros(1))))?;
        match self.stream.read(&mut self.rx[self.rx_len..]) {
            Ok(0) => Err(RtdeError::Closed),
            Ok(n) => {
                self.rx_len += n;
                Ok(())
            }
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => Ok(()),
            Err(e) if e.kind() == ErrorKind::Interrupted => Ok(()),
            Err(e) => Err(RtdeError::Io(e)),
        }
    }

    fn read_available(&mut self) -> Result<(), RtdeError> {
        loop {
            if self.rx_len == RX {
                return Ok(());
            }
            match self.stream.read(&mut self.rx[self.rx_len..]) {
                Ok(0) => return Err(RtdeError::Closed),
                Ok(n) => self.rx_len += n,
                Err(e) if e.kind() == ErrorKind::WouldBlock => return Ok(()),
                Err(e) if e.kind() == ErrorKind::Interrupted => {}
                Err(e) => return Err(RtdeError::Io(e)),
            }
        }
    }

    /// Consumes every complete package in the buffer: data packages become the newest, text
    /// messages are kept; anything else here is unexpected.
    fn parse_buffer(&mut self) -> Result<Option<Reply>, RtdeError> {
        let mut used = 0;
        let mut reply = None;
        loop {
            match decode(&self.rx[used..self.rx_len], Direction::FromController) {
                Ok((pkg, n)) => {
                    match pkg {
                        Package::Data { recipe, payload } => {
                            if let Some(out) = &self.output {
                                out.check(recipe, payload).map_err(RtdeError::Setup)?;
                            }
                            if n <= DATA {
                                self.newest[..n].copy_from_slice(&self.rx[used..used + n]);
                                self.newest_len = n;
                                self.packages += 1;
                            }
                        }
                        Package::TextMessage { message, level, .. } => {
                            self.last_message =
                                Some((level, String::from_utf8_lossy(message).into_owned()));
                        }
                        other => reply = Some(Reply::from(other)),
                    }
                    used += n;
                }
                Err(CodecError::Incomplete { .. }) => break,
                Err(e) => return Err(RtdeError::Codec(e)),
            }
        }
        self.rx.copy_within(used..self.rx_len, 0);
        self.rx_len -= used;
        Ok(reply)
    }

    fn await_reply(&mut self, ty: PackageType, timeout: Duration) -> Result<Reply, RtdeError> {
        let deadline = Instant::now() + timeout;
        loop {
            if let Some(r) = self.parse_buffer()? {
                if r.kind() == ty {
                    return Ok(r);
                }
                return Err(RtdeError::Unexpected("a reply to another request"));
            }
            if Instant::now() >= deadline {
                return Err(RtdeError::Timeout { waited: timeout });
            }
            self.fill(deadline)?;
        }
    }
}

/// A controller's reply, owned (so the buffer can move on). It lives for one call on the setup
/// path; boxing the large variant would only add an allocation.
#[allow(clippy::large_enum_variant)]
enum Reply {
    Accepted(bool),
    Version([u32; 4]),
    Setup(PackageType, Result<Recipe, RecipeError>),
    StartOrPause(PackageType, bool),
}

impl Reply {
    fn kind(&self) -> PackageType {
        match self {
            Reply::Accepted(_) => PackageType::RequestProtocolVersion,
            Reply::Version(_) => PackageType::GetUrcontrolVersion,
            Reply::Setup(t, _) => *t,
            Reply::StartOrPause(t, _) => *t,
        }
    }
}

impl From<Package<'_>> for Reply {
    fn from(p: Package<'_>) -> Reply {
        match p {
            Package::ProtocolVersionAccepted(ok) => Reply::Accepted(ok),
            Package::UrcontrolVersion {
                major,
                minor,
                bugfix,
                build,
            } => Reply::Version([major, minor, bugfix, build]),
            Package::SetupOutputsReply { recipe, types }
            | Package::SetupInputsReply { recipe, types } => {
                let kind = if matches!(p, Package::SetupOutputsReply { .. }) {
                    PackageType::SetupOutputs
                } else {
                    PackageType::SetupInputs
                };
                Reply::Setup(
                    kind,
                    if recipe == 0 {
                        let index = types
                            .split(|&b| b == b',')
                            .position(|t| t == b"NOT_FOUND" || t == b"IN_USE")
                            .unwrap_or(0);
                        Err(RecipeError::Refused { index })
                    } else {
                        Recipe::from_reply(recipe, types)
                    },
                )
            }
            Package::StartReply(ok) => Reply::StartOrPause(PackageType::Start, ok),
            Package::PauseReply(ok) => Reply::StartOrPause(PackageType::Pause, ok),
            _ => Reply::Accepted(false),
        }
    }
}
