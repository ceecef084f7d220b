//! Packages: encoding into caller buffers, decoding that borrows from the receive buffer.

use core::fmt;

/// The largest package: the 16-bit size field (UR's own limit is lower; 4 KiB carries any recipe).
pub const MAX_PACKAGE: usize = u16::MAX as usize;
/// Bytes of the header: size u16 + type u8.
pub const HEADER: usize = 3;
/// UR's limit on a setup's comma-separated name list.
pub const MAX_NAMES: usize = 2048;

/// Package type bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PackageType {
    /// 'V': request protocol version / its reply.
    RequestProtocolVersion = b'V' as isize,
    /// 'v': get controller version / its reply.
    GetUrcontrolVersion = b'v' as isize,
    /// 'M': text message.
    TextMessage = b'M' as isize,
    /// 'U': data package.
    DataPackage = b'U' as isize,
    /// 'O': setup outputs / its reply.
    SetupOutputs = b'O' as isize,
    /// 'I': setup inputs / its reply.
    SetupInputs = b'I' as isize,
    /// 'S': start / its reply.
    Start = b'S' as isize,
    /// 'P': pause / its reply.
    Pause = b'P' as isize,
}

impl PackageType {
    /// The type byte.
    pub const fn byte(self) -> u8 {
        self as u8
    }

    /// Decodes a type byte.
    pub const fn from_byte(b: u8) -> Option<PackageType> {
        Some(match b {
            b'V' => PackageType::RequestProtocolVersion,
            b'v' => PackageType::GetUrcontrolVersion,
            b'M' => PackageType::TextMessage,
            b'U' => PackageType::DataPackage,
            b'O' => PackageType::SetupOutputs,
            b'I' => PackageType::SetupInputs,
            b'S' => PackageType::Start,
            b'P' => PackageType::Pause,
            _ => return None,
        })
    }
}

/// Who sent the bytes being decoded (requests and replies share type bytes).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// A client's requests (decoded by the controller).
    FromClient,
    /// A controller's replies and data (decoded by the client).
    FromController,
}

/// A decoded package, borrowing from the buffer it was decoded from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Package<'a> {
    /// Client: the protocol version it wants.
    RequestProtocolVersion(u16),
    /// Controller: whether it accepted.
    ProtocolVersionAccepted(bool),
    /// Client: asks for the controller version.
    GetUrcontrolVersion,
    /// Controller: its version.
    UrcontrolVersion {
        /// Major.
        major: u32,
        /// Minor.
        minor: u32,
        /// Bugfix.
        bugfix: u32,
        /// Build.
        build: u32,
    },
    /// Text message (v2 layout).
    TextMessage {
        /// The message.
        message: &'a [u8],
        /// Its source.
        source: &'a [u8],
        /// 0 exception, 1 error, 2 warning, 3 info.
        level: u8,
    },
    /// Data package: recipe id and the values' bytes.
    Data {
        /// Recipe id.
        recipe: u8,
        /// Values, packed back to back.
        payload: &'a [u8],
    },
    /// Client: output setup (frequency and names).
    SetupOutputs {
        /// Requested rate (Hz).
        frequency: f64,
        /// Comma-separated names.
        names: &'a [u8],
    },
    /// Controller: output recipe id and types.
    SetupOutputsReply {
        /// Recipe id (0: failed).
        recipe: u8,
        /// Comma-separated types (`NOT_FOUND` for unknown names).
        types: &'a [u8],
    },
    /// Client: input setup (names).
    SetupInputs {
        /// Comma-separated names.
        names: &'a [u8],
    },
    /// Controller: input recipe id and types.
    SetupInputsReply {
        /// Recipe id (0: failed).
        recipe: u8,
        /// Comma-separated types (`NOT_FOUND`, `IN_USE`).
        types: &'a [u8],
    },
    /// Client: start.
    Start,
    /// Controller: whether it started.
    StartReply(bool),
    /// Client: pause.
    Pause,
    /// Controller: whether it paused.
    PauseReply(bool),
}

/// Why bytes are not a package.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CodecError {
    /// Fewer bytes than the package needs (wait for more).
    Incomplete {
        /// Bytes the package (or its header) needs.
        need: usize,
        /// Bytes there are.
        have: usize,
    },
    /// A size field below the header's own 3 bytes.
    BadSize(u16),
    /// An unknown type byte.
    UnknownType(u8),
    /// A payload of the wrong length for its type.
    BadLength {
        /// The type byte.
        ty: u8,
        /// Payload bytes.
        len: usize,
    },
    /// A text field that runs past the package.
    BadText,
    /// The output buffer is too small, or a package would exceed its limits.
    Overflow,
}

impl fmt::Display for CodecError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            CodecError::Incomplete { need, have } => {
                write!(f, "incomplete package: {have} of {need} bytes")
            }
            CodecError::BadSize(s) => write!(f, "package size {s} is below the 3-byte header"),
            CodecError::UnknownType(t) => write!(f, "unknown package type 0x{t:02x}"),
            CodecError::BadLength { ty, len } => write!(
                f,
                "package type '{}' cannot have a {len}-byte payload",
                ty as char
            ),
            CodecError::BadText => f.write_str("text message fields overrun the package"),
            CodecError::Overflow => f.write_str("package does not fit"),
        }
    }
}

impl std::error::Error for CodecError {}

fn be_u16(b: &[u8]) -> u16 {
    u16::from_be_bytes([b[0], b[1]])
}
fn be_u32(b: &[u8]) -> u32 {
    u32::from_be_bytes([b[0], b[1], b[2], b[3]])
}

/// Decodes the package at the start of `buf`; returns it and its length.
/// `Err(Incomplete)` means: read more bytes and call again.
pub fn decode(buf: &[u8], dir: Direction) -> Result<(Package<'_>, usize), CodecError> {
    if buf.len() < HEADER {
        return Err(CodecError::Incomplete {
            need: HEADER,
            have: buf.len(),
        });
    }
    let size = be_u16(buf);
    if (size as usize) < HEADER {
        return Err(CodecError::BadSize(size));
    }
    let size = size as usize;
    if buf.len() < size {
        return Err(CodecError::Incomplete {
            need: size,
            have: buf.len(),
        });
    }
    let ty = buf[2];
    let p = &buf[HEADER..size];
    let bad = || CodecError::BadLength { ty, len: p.len() };
    let kind = PackageType::from_byte(ty).ok_or(CodecError::UnknownType(ty))?;
    use Direction::*;
    use PackageType as T;
    let pkg = match (kind, dir) {
        (T::RequestProtocolVersion, FromClient) => {
            if p.len() != 2 {
                return Err(bad());
            }
            Package::RequestProtocolVersion(be_u16(p))
        }
        (T::RequestProtocolVersion, FromController) => {
            if p.len() != 1 {
                return Err(bad());
            }
            Package::ProtocolVersionAccepted(p[0] != 0)
        }
        (T::GetUrcontrolVersion, FromClient) => {
            if !p.is_empty() {
                return Err(bad());
            }
            Package::GetUrcontrolVersion
        }
        (T::GetUrcontrolVersion, FromController) => {
            if p.len() != 16 {
                return Err(bad());
            }
            Package::UrcontrolVersion {
                major: be_u32(p),
                minor: be_u32(&p[4..]),
                bugfix: be_u32(&p[8..]),
                build: be_u32(&p[12..]),
            }
        }
        (T::TextMessage, _) => {
            // v2: len u8, message, len u8, source, level u8.
            let ml = *p.first().ok_or(CodecError::BadText)? as usize;
            let message = p.get(1..1 + ml).ok_or(CodecError::BadText)?;
            let sl = *p.get(1 + ml).ok_or(CodecError::BadText)? as usize;
            let source = p.get(2 + ml..2 + ml + sl).ok_or(CodecError::BadText)?;
            let level = *p.get(2 + ml + sl).ok_or(CodecError::BadText)?;
            if p.len() != 3 + ml + sl {
                return Err(bad());
            }
            Package::TextMessage {
                message,
                source,
                level,
            }
        }
        (T::DataPackage, _) => {
            let (&recipe, payload) = p.split_first().ok_or_else(bad)?;
            Package::Data { recipe, payload }
        }
        (T::SetupOutputs, FromClient) => {
            if p.len() < 8 {
                return Err(bad());
            }
            Package::SetupOutputs {
                frequency: f64::from_be_bytes(p[..8].try_into().map_err(|_| bad())?),
                names: &p[8..],
            }
        }
        (T::SetupOutputs, FromController) => {
            let (&recipe, types) = p.split_first().ok_or_else(bad)?;
            Package::SetupOutputsReply { recipe, types }
        }
        (T::SetupInputs, FromClient) => Package::SetupInputs { names: p },
        (T::SetupInputs, FromController) => {
            let (&recipe, types) = p.split_first().ok_or_else(bad)?;
            Package::SetupInputsReply { recipe, types }
        }
        (T::Start | T::Pause, FromClient) => {
            if !p.is_empty() {
                return Err(bad());
            }
            if kind == T::Start {
                Package::Start
            } else {
                Package::Pause
            }
        }
        (T::Start | T::Pause, FromController) => {
            if p.len() != 1 {
                return Err(bad());
            }
            if kind == T::Start {
                Package::StartReply(p[0] != 0)
            } else {
                Package::PauseReply(p[0] != 0)
            }
        }
    };
    Ok((pkg, size))
}

/// Writes one package into a caller's buffer (no allocation).
pub struct Writer<'a> {
    buf: &'a mut [u8],
    len: usize,
}

impl<'a> Writer<'a> {
    /// Starts a package of type `ty` in `buf`.
    pub fn new(buf: &'a mut [u8], ty: PackageType) -> Result<Writer<'a>, CodecError> {
        if buf.len() < HEADER {
            return Err(CodecError::Overflow);
        }
        buf[2] = ty.byte();
        Ok(Writer { buf, len: HEADER })
    }

    /// Appends raw bytes.
    pub fn bytes(&mut self, b: &[u8]) -> Result<&mut Self, CodecError> {
        let end = self.len + b.len();
        if end > self.buf.len() || end > MAX_PACKAGE {
            return Err(CodecError::Overflow);
        }
        self.buf[self.len..end].copy_from_slice(b);
        self.len = end;
        Ok(self)
    }

    /// Appends a u8.
    pub fn u8(&mut self, v: u8) -> Result<&mut Self, CodecError> {
        self.bytes(&[v])
    }
    /// Appends a big-endian u16.
    pub fn u16(&mut self, v: u16) -> Result<&mut Self, CodecError> {
        self.bytes(&v.to_be_bytes())
    }
    /// Appends a big-endian u32.
    pub fn u32(&mut self, v: u32) -> Result<&mut Self, CodecError> {
        self.bytes(&v.to_be_bytes())
    }
    /// Appends a big-endian f64.
    pub fn f64(&mut self, v: f64) -> Result<&mut Self, CodecError> {
        self.bytes(&v.to_be_bytes())
    }

    /// Appends a v2 text message body.
    pub fn text(
        &mut self,
        message: &[u8],
        source: &[u8],
        level: u8,
    ) -> Result<&mut Self, CodecError> {
        let (ml, sl) = (message.len().min(255), source.len().min(255));
        self.u8(ml as u8)?
            .bytes(&message[..ml])?
            .u8(sl as u8)?
            .bytes(&source[..sl])?
            .u8(level)
    }

    /// Writes the size field; returns the package's bytes.
    pub fn finish(self) -> &'a [u8] {
        let len = self.len as u16;
        self.buf[..2].copy_from_slice(&len.to_be_bytes());
        &self.buf[..self.len]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn round(pkg_bytes: &[u8], dir: Direction) -> Package<'_> {
        let (p, n) = decode(pkg_bytes, dir).unwrap();
        assert_eq!(n, pkg_bytes.len());
        p
    }

    #[test]
    fn every_package_type_round_trips() {
        let mut b = [0u8; 256];
        let mut w = Writer::new(&mut b, PackageType::RequestProtocolVersion).unwrap();
        w.u16(2).unwrap();
        assert_eq!(
            round(w.finish(), Direction::FromClient),
            Package::RequestProtocolVersion(2)
        );

        let mut w = Writer::new(&mut b, PackageType::RequestProtocolVersion).unwrap();
        w.u8(1).unwrap();
        assert_eq!(
            round(w.finish(), Direction::FromController),
            Package::ProtocolVersionAccepted(true)
        );

        let w = Writer::new(&mut b, PackageType::GetUrcontrolVersion).unwrap();
        assert_eq!(
            round(w.finish(), Direction::FromClient),
            Package::GetUrcontrolVersion
        );
        let mut w = Writer::new(&mut b, PackageType::GetUrcontrolVersion).unwrap();
        w.u32(5)
            .unwrap()
            .u32(13)
            .unwrap()
            .u32(0)
            .unwrap()
            .u32(1234)
            .unwrap();
        assert_eq!(
            round(w.finish(), Direction::FromController),
            Package::UrcontrolVersion {
                major: 5,
                minor: 13,
                bugfix: 0,
                build: 1234
            }
        );

        let mut w = Writer::new(&mut b, PackageType::TextMessage).unwrap();
        w.text(b"hello", b"corvid-sim", 3).unwrap();
        assert_eq!(
            round(w.finish(), Direction::FromController),
            Package::TextMessage {
                message: b"hello",
                source: b"corvid-sim",
                level: 3
            }
        );

        let mut w = Writer::new(&mut b, PackageType::SetupOutputs).unwrap();
        w.f64(500.0).unwrap().bytes(b"timestamp,actual_q").unwrap();
        assert_eq!(
            round(w.finish(), Direction::FromClient),
            Package::SetupOutputs {
                frequency: 500.0,
                names: b"timestamp,actual_q"
            }
        );
        let mut w = Writer::new(&mut b, PackageType::SetupOutputs).unwrap();
        w.u8(1).unwrap().bytes(b"DOUBLE,VECTOR6D").unwrap();
        assert_eq!(
            round(w.finish(), Direction::FromController),
            Package::SetupOutputsReply {
                recipe: 1,
                types: b"DOUBLE,VECTOR6D"
            }
        );
        let mut w = Writer::new(&mut b, PackageType::SetupInputs).unwrap();
        w.bytes(b"input_int_register_24").unwrap();
        assert_eq!(
            round(w.finish(), Direction::FromClient),
            Package::SetupInputs {
                names: b"input_int_register_24"
            }
        );
        let mut w = Writer::new(&mut b, PackageType::SetupInputs).unwrap();
        w.u8(2).unwrap().bytes(b"IN_USE").unwrap();
        assert_eq!(
            round(w.finish(), Direction::FromController),
            Package::SetupInputsReply {
                recipe: 2,
                types: b"IN_USE"
            }
        );
        let mut w = Writer::new(&mut b, PackageType::DataPackage).unwrap();
        w.u8(1).unwrap().f64(1.5).unwrap();
        let bytes = w.finish().to_vec();
        assert_eq!(
            round(&bytes, Direction::FromController),
            Package::Data {
                recipe: 1,
                payload: &1.5f64.to_be_bytes()
            }
        );
        for (t, req, rep) in [
            (
                PackageType::Start,
                Package::Start,
                Package::StartReply(true),
            ),
            (
                PackageType::Pause,
                Package::Pause,
                Package::PauseReply(true),
            ),
        ] {
            let w = Writer::new(&mut b, t).unwrap();
            assert_eq!(round(w.finish(), Direction::FromClient), req);
            let mut w = Writer::new(&mut b, t).unwrap();
            w.u8(1).unwrap();
            assert_eq!(round(w.finish(), Direction::FromController), rep);
        }
    }

    #[test]
    fn malformed_bytes_give_typed_errors() {
        use CodecError::*;
        assert_eq!(
            decode(&[0, 5], Direction::FromClient),
            Err(Incomplete { need: 3, have: 2 })
        );
        assert_eq!(
            decode(&[0, 2, b'V'], Direction::FromClient),
            Err(BadSize(2))
        );
        assert_eq!(
            decode(&[0, 9, b'V', 0], Direction::FromClient),
            Err(Incomplete { need: 9, have: 4 })
        );
        assert_eq!(
            decode(&[0, 3, b'X'], Direction::FromClient),
            Err(UnknownType(b'X'))
        );
        assert_eq!(
            decode(&[0, 4, b'V', 2], Direction::FromClient),
            Err(BadLength { ty: b'V', len: 1 })
        );
        assert_eq!(
            decode(&[0, 3, b'U'], Direction::FromController),
            Err(BadLength { ty: b'U', len: 0 })
        );
        assert_eq!(
            decode(&[0, 5, b'M', 9, b'a'], Direction::FromController),
            Err(BadText)
        );
        let mut tiny = [0u8; 4];
        let mut w = Writer::new(&mut tiny, PackageType::DataPackage).unwrap();
        assert_eq!(w.f64(1.0).err(), Some(Overflow));
    }

    #[test]
    fn random_and_mutated_streams_never_panic() {
        let mut rng = rt_core::rng::SplitMix64::new(99);
        let mut valid = [0u8; 64];
        let mut w = Writer::new(&mut valid, PackageType::SetupOutputs).unwrap();
        w.f64(125.0)
            .unwrap()
            .bytes(b"timestamp,actual_q,robot_mode")
            .unwrap();
        let seed = w.finish().to_vec();
        let mut buf = vec![0u8; 512];
        let (mut ok, mut errs) = (0, 0);
        for i in 0..200_000 {
            let len = (rng.next_u64() % 300) as usize;
            if i % 2 == 0 {
                for b in &mut buf[..len] {
                    *b = rng.next_u64() as u8;
                }
            } else {
                buf[..seed.len()].copy_from_slice(&seed);
                for _ in 0..1 + rng.next_u64() % 4 {
                    let at = (rng.next_u64() as usize) % seed.len();
                    buf[at] = rng.next_u64() as u8;
                }
            }
            let n = if i % 2 == 0 { len } else { seed.len() };
            let dir = if i % 3 == 0 {
                Direction::FromClient
            } else {
                Direction::FromController
            };
            // Decode a whole stream: every package or error, never a panic, always progress.
            let mut at = 0;
            while at < n {
                match decode(&buf[at..n], dir) {
                    Ok((_, used)) => {
                        ok += 1;
                        at += used;
                    }
                    Err(_) => {
                        errs += 1;
                        break;
                    }
                }
            }
        }
        assert!(ok > 1000 && errs > 1000, "{ok} {errs}");
    }
}
