//! The dashboard server (29999): a line protocol. A greeting, then one answer line per command;
//! commands the simulation does not model still get an answer line, as UR's do.

use std::io::{BufRead, BufReader, ErrorKind, Write};
use std::net::TcpStream;
use std::sync::atomic::Ordering;
use std::time::Duration;

use super::{Persona, Shared};

fn answer(shared: &Shared, line: &str) -> (String, bool) {
    let mut robot = shared.robot.lock().expect("robot lock");
    let version = shared.persona.version();
    let playing = robot.runtime_state == 2;
    let a = match line {
        "PolyscopeVersion" => format!(
            "URSoftware {}.{}.{}.{} (Dec 01 2023)",
            version[0], version[1], version[2], version[3]
        ),
        "get serial number" => match shared.persona {
            Persona::Ur3e => "20235300001".into(),
            Persona::Ur3 => "2018300001".into(),
        },
        "get robot model" => "UR3".into(),
        "is in remote control" => "true".into(),
        "robotmode" => "Robotmode: RUNNING".into(),
        "safetystatus" => {
            let s = match robot.safety_mode {
                1 => "NORMAL",
                3 => "PROTECTIVE_STOP",
                5 => "SAFEGUARD_STOP",
                6 | 7 => "ROBOT_EMERGENCY_STOP",
                _ => "FAULT",
            };
            format!("Safetystatus: {s}")
        }
        "safetymode" => format!(
            "Safetymode: {}",
            if robot.safety_mode == 1 {
                "NORMAL"
            } else {
                "PROTECTIVE_STOP"
            }
        ),
        "programState" => {
            if playing {
                "PLAYING rtde_control".into()
            } else {
                "STOPPED <unnamed>".into()
            }
        }
        "running" => format!("Program running: {playing}"),
        "stop" => {
            if playing {
                robot.stop_program("dashboard stop");
                "Stopped".into()
            } else {
                "Failed to execute: stop".into()
            }
        }
        "pause" => "Pausing program".into(),
        "play" => "Failed to execute: play".into(),
        "power on" => "Powering on".into(),
        "power off" => "Powering off".into(),
        "brake release" => "Brake releasing".into(),
        "unlock protective stop" => {
            if robot.safety_mode == 3 {
                robot.safety_mode = 1;
                "Protective stop releasing".into()
            } else {
                "Cannot unlock protective stop until 5s after occurrence. Always inspect cause of protective stop before unlocking".into()
            }
        }
        "close safety popup" => "closing safety popup".into(),
        "close popup" => "closing popup".into(),
        "quit" => return ("Disconnected".into(), true),
        other => format!("could not understand: '{other}'"),
    };
    (a, false)
}

pub(crate) fn serve(shared: &Shared, stream: TcpStream) {
    let _ = stream.set_read_timeout(Some(Duration::from_millis(100)));
    let Ok(mut out) = stream.try_clone() else {
        return;
    };
    if out
        .write_all(b"Connected: Universal Robots Dashboard Server\n")
        .is_err()
    {
        return;
    }
    let mut reader = BufReader::new(stream);
    let mut line = String::new();
    while !shared.stop.load(Ordering::SeqCst) {
        match reader.read_line(&mut line) {
            Ok(0) => return,
            Ok(_) => {
                let cmd = line.trim_end_matches(['\r', '\n']).trim().to_owned();
                line.clear();
                let (a, quit) = answer(shared, &cmd);
                if out.write_all(format!("{a}\n").as_bytes()).is_err() || quit {
                    return;
                }
            }
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {}
            Err(_) => return,
        }
    }
}
