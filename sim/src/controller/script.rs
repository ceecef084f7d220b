//! The script port (30003): programs arrive as URScript text and are never read back. A program
//! is taken as complete when its sender pauses; recognised programs start, anything else is
//! refused (the reason is kept for the dashboard and the tests).

use std::io::{ErrorKind, Read};
use std::net::TcpStream;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use super::Shared;
use super::program::recognise_with_watchdog;

fn take(shared: &Shared, text: &str) {
    let mut robot = shared.robot.lock().expect("robot lock");
    match recognise_with_watchdog(text) {
        Some((program, watchdog)) => robot.start_program(program, watchdog),
        None => {
            let why = "corvid-sim: unknown program refused (only ur_rtde's control script and corvid's program run)";
            robot.last_stop_reason = Some(why.into());
            drop(robot);
            shared.post(1, why);
        }
    }
}

pub(crate) fn serve(shared: &Shared, mut stream: TcpStream) {
    let _ = stream.set_read_timeout(Some(Duration::from_millis(20)));
    let mut text = Vec::new();
    let mut last = Instant::now();
    let mut chunk = [0u8; 8192];
    while !shared.stop.load(Ordering::SeqCst) {
        match stream.read(&mut chunk) {
            Ok(0) => break,
            Ok(n) => {
                text.extend_from_slice(&chunk[..n]);
                last = Instant::now();
            }
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {
                // A pause after some text: that program is complete.
                if !text.is_empty() && last.elapsed() > Duration::from_millis(50) {
                    take(shared, &String::from_utf8_lossy(&text));
                    text.clear();
                }
            }
            Err(_) => break,
        }
    }
    if !text.is_empty() {
        take(shared, &String::from_utf8_lossy(&text));
    }
}
