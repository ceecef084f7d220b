//! `corvid-sim`: simulated UR controllers on the real wire protocols.
//!
//! `corvid-sim controller --host 127.0.0.1 --persona ur3e` runs one controller alone (no world):
//! RTDE on 30004, the dashboard on 29999 and the script port on 30003 of that address, until
//! SIGINT/SIGTERM. The full cell (`corvid-sim cell`, with
//! the world and the camera) comes with issue #7.

use std::net::IpAddr;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use clap::{Parser, Subcommand};
use sim::controller::{ControllerOptions, Persona, SimController};

#[derive(Parser)]
#[command(
    name = "corvid-sim",
    version,
    about = "Simulated UR controllers and cell"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// One simulated controller, alone.
    Controller {
        /// Address to bind (a loopback address per arm: 127.0.0.1, 127.0.0.2, …).
        #[arg(long, default_value = "127.0.0.1")]
        host: IpAddr,
        /// `ur3e` (e-Series, 500 Hz) or `ur3` (CB3, 125 Hz).
        #[arg(long, default_value = "ur3e")]
        persona: String,
        /// RTDE port.
        #[arg(long, default_value_t = 30004)]
        rtde_port: u16,
        /// Dashboard port.
        #[arg(long, default_value_t = 29999)]
        dashboard_port: u16,
        /// Script port.
        #[arg(long, default_value_t = 30003)]
        script_port: u16,
        /// Serve fault injection (`stall S`, `drop`, `protective-stop`, `estop`, `clear`,
        /// `latency MS`, `clock SCALE`, one per line) on this port of the host.
        #[arg(long)]
        fault_port: Option<u16>,
        /// Start with this much extra latency on every data package (ms).
        #[arg(long)]
        latency_ms: Option<f64>,
        /// Start with the controller clock at this fraction of real time.
        #[arg(long)]
        clock_scale: Option<f64>,
    },
    /// The whole simulated cell (not built yet: issue #7).
    Cell,
}

static STOP: AtomicBool = AtomicBool::new(false);

extern "C" fn on_signal(_: libc::c_int) {
    STOP.store(true, Ordering::SeqCst);
}

fn main() -> ExitCode {
    match Cli::parse().command {
        Command::Cell => {
            eprintln!("corvid-sim cell: not built yet (see issue #7); nothing was started");
            ExitCode::from(2)
        }
        Command::Controller {
            host,
            persona,
            rtde_port,
            dashboard_port,
            script_port,
            fault_port,
            latency_ms,
            clock_scale,
        } => {
            let Some(persona) = Persona::parse(&persona) else {
                eprintln!("corvid-sim: unknown persona {persona:?} (ur3e or ur3)");
                return ExitCode::from(2);
            };
            let handler = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
            // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
            unsafe {
                libc::signal(libc::SIGINT, handler);
                libc::signal(libc::SIGTERM, handler);
            }
            let mut sim = match SimController::start(&ControllerOptions {
                host,
                persona,
                rtde_port,
                dashboard_port,
                script_port,
            }) {
                Ok(s) => s,
                Err(e) => {
                    eprintln!("corvid-sim: cannot bind {host}:{rtde_port}: {e}");
                    return ExitCode::FAILURE;
                }
            };
            for cmd in latency_ms
                .map(|ms| format!("latency {ms}"))
                .into_iter()
                .chain(clock_scale.map(|c| format!("clock {c}")))
            {
                let answer = sim.fault(&cmd);
                if answer.starts_with("error") {
                    eprintln!("corvid-sim: {answer}");
                    return ExitCode::from(2);
                }
            }
            if let Some(port) = fault_port {
                match sim.serve_faults((host, port).into()) {
                    Ok(a) => println!("corvid-sim: fault injection on {a}"),
                    Err(e) => {
                        eprintln!("corvid-sim: cannot bind the fault port {port}: {e}");
                        return ExitCode::FAILURE;
                    }
                }
            }
            println!(
                "corvid-sim: {persona:?} controller: RTDE {}, dashboard {}, script {}",
                sim.rtde_addr(),
                sim.dashboard_addr(),
                sim.script_addr()
            );
            while !STOP.load(Ordering::SeqCst) {
                std::thread::sleep(Duration::from_millis(20));
            }
            sim.stop();
            ExitCode::SUCCESS
        }
    }
}
