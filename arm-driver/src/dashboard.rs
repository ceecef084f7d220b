//! The dashboard client (29999): one command line, one answer line, each with a deadline.

use std::io::{BufRead, BufReader, ErrorKind, Write};
use std::net::{SocketAddr, TcpStream};
use std::time::Duration;

/// Why a dashboard exchange failed.
#[derive(Debug)]
pub enum DashboardError {
    /// The connection failed or closed.
    Io(std::io::Error),
    /// No answer line within the deadline.
    Timeout,
    /// The greeting was not the dashboard's.
    NotADashboard(String),
}

impl std::fmt::Display for DashboardError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DashboardError::Io(e) => write!(f, "dashboard: {e}"),
            DashboardError::Timeout => f.write_str("dashboard: no answer in time"),
            DashboardError::NotADashboard(g) => write!(f, "dashboard: unexpected greeting {g:?}"),
        }
    }
}

impl std::error::Error for DashboardError {}

impl From<std::io::Error> for DashboardError {
    fn from(e: std::io::Error) -> Self {
        match e.kind() {
            ErrorKind::WouldBlock | ErrorKind::TimedOut => DashboardError::Timeout,
            _ => DashboardError::Io(e),
        }
    }
}

/// A connected dashboard.
pub struct DashboardClient {
    writer: TcpStream,
    reader: BufReader<TcpStream>,
    /// The greeting line.
    pub greeting: String,
}

impl DashboardClient {
    /// Connects and reads the greeting.
    pub fn connect(addr: SocketAddr, timeout: Duration) -> Result<DashboardClient, DashboardError> {
        let stream = TcpStream::connect_timeout(&addr, timeout)?;
        stream.set_read_timeout(Some(timeout))?;
        let writer = stream.try_clone()?;
        let mut c = DashboardClient {
            writer,
            reader: BufReader::new(stream),
            greeting: String::new(),
        };
        let greeting = c.line()?;
        if !greeting.contains("Dashboard") {
            return Err(DashboardError::NotADashboard(greeting));
        }
        c.greeting = greeting;
        Ok(c)
    }

    fn line(&mut self) -> Result<String, DashboardError> {
        let mut s = String::new();
        if self.reader.read_line(&mut s)? == 0 {
            return Err(DashboardError::Io(std::io::Error::new(
                ErrorKind::UnexpectedEof,
                "the dashboard closed the connection",
            )));
        }
        Ok(s.trim_end().to_owned())
    }

    /// Sends `command` and returns the answer line.
    pub fn command(&mut self, command: &str) -> Result<String, DashboardError> {
        self.writer.write_all(command.as_bytes())?;
        self.writer.write_all(b"\n")?;
        self.line()
    }
}

/// Sends a URScript program to the script port (30003). The controller never answers there.
pub fn send_script(
    addr: SocketAddr,
    script: &str,
    timeout: Duration,
) -> Result<(), std::io::Error> {
    let mut s = TcpStream::connect_timeout(&addr, timeout)?;
    s.set_write_timeout(Some(timeout))?;
    s.write_all(script.as_bytes())?;
    s.flush()
}
