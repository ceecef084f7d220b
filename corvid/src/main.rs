//! `corvid`: the front door. One command for each thing a person does with a cell.
//!
//! Commands that later issues build (`demo`, `run`, `replay`, `experiments`, `bench loop` …)
//! exist already so that scripts and docs can name them, but they say that they are not built yet
//! and exit with status 2: nothing here pretends to work.

mod bench;
mod logtool;
mod record;
mod signals;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "corvid",
    version,
    about = "Real-time control runtime for a dual-arm UR tool-use cell"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The full simulated demo (not built yet: issue #10).
    Demo {
        /// Scenario name.
        #[arg(long)]
        scenario: Option<String>,
        /// Instruction for the planner.
        #[arg(long)]
        instruction: Option<String>,
    },
    /// Run the cell against real controllers (not built yet: issue #10).
    Run {
        /// Cell file.
        #[arg(long)]
        cell: PathBuf,
    },
    /// Record every topic of a cell into a log until Ctrl-C (or --duration).
    Record {
        /// Cell file (default: the built-in paper cell).
        #[arg(long)]
        cell: Option<PathBuf>,
        /// The log to create (never overwritten).
        #[arg(long)]
        out: PathBuf,
        /// Keep camera pixels, not only frame headers (large).
        #[arg(long)]
        frames: bool,
        /// Stop after this many seconds.
        #[arg(long)]
        duration: Option<f64>,
        /// Use this bus prefix instead of the cell's (to isolate a test run).
        #[arg(long)]
        bus_prefix: Option<String>,
    },
    /// Read a record log back.
    Log {
        #[command(subcommand)]
        command: LogCommand,
    },
    /// Re-run a recorded run through the controllers bit for bit (not built yet: issue #10).
    Replay {
        /// The log.
        log: PathBuf,
    },
    /// Benchmarks that print figures.
    Bench {
        #[command(subcommand)]
        command: BenchCommand,
    },
    /// The paper's experiments in simulation (not built yet: issue #10).
    Experiments {
        /// Fewer trials.
        #[arg(long)]
        quick: bool,
        /// JSON on the last line.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Subcommand)]
enum LogCommand {
    /// Per-topic counts, rates, gaps, and whether the tail was torn.
    Stats {
        /// The log.
        log: PathBuf,
        /// One JSON object instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Export to CSV (one file per topic) or MCAP (JSON channels with their schemas).
    Export {
        /// The log.
        log: PathBuf,
        /// Directory for CSV files.
        #[arg(long, conflicts_with = "mcap", required_unless_present = "mcap")]
        csv: Option<PathBuf>,
        /// MCAP file to write.
        #[arg(long)]
        mcap: Option<PathBuf>,
    },
}

#[derive(Subcommand)]
enum BenchCommand {
    /// Publish→receive latency between two processes: iceoryx2 vs UDP loopback vs crossbeam.
    Bus(bench::bus::BusArgs),
    /// The sending side of `bench bus` (started by it as a second process).
    #[command(hide = true)]
    BusPeer(bench::bus::PeerArgs),
    /// The controllers' step() cost (interact now; stepping with issue #3).
    Controllers(bench::controllers::ControllerArgs),
    /// The hard loop's timing (not built yet: issue #6).
    Loop,
    /// The jerk limiter against Ruckig on seeded cases, and its per-cycle cost.
    Limiter(bench::limiter::LimiterArgs),
    /// Camera frame → servo command (not built yet: issue #10).
    E2e,
    /// Every benchmark (not built yet: issue #10).
    All,
}

fn not_built(what: &str, issue: u32) -> ExitCode {
    eprintln!("corvid {what}: not built yet (see issue #{issue}); nothing was started");
    ExitCode::from(2)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Demo { .. } => return not_built("demo", 10),
        Command::Run { .. } => return not_built("run", 10),
        Command::Replay { .. } => return not_built("replay", 10),
        Command::Experiments { .. } => return not_built("experiments", 10),
        Command::Record {
            cell,
            out,
            frames,
            duration,
            bus_prefix,
        } => record::run(record::RecordArgs {
            cell,
            out,
            frames,
            duration,
            bus_prefix,
        }),
        Command::Log { command } => match command {
            LogCommand::Stats { log, json } => logtool::stats(&log, json),
            LogCommand::Export { log, csv, mcap } => match (csv, mcap) {
                (Some(dir), _) => logtool::export_csv(&log, &dir),
                (None, Some(out)) => logtool::export_mcap(&log, &out),
                (None, None) => Err("give --csv DIR or --mcap FILE".into()),
            },
        },
        Command::Bench { command } => match command {
            BenchCommand::Bus(args) => bench::bus::run(&args),
            BenchCommand::BusPeer(args) => bench::bus::peer(&args),
            BenchCommand::Controllers(args) => bench::controllers::run(&args),
            BenchCommand::Loop => return not_built("bench loop", 6),
            BenchCommand::Limiter(args) => bench::limiter::run(&args),
            BenchCommand::E2e => return not_built("bench e2e", 10),
            BenchCommand::All => return not_built("bench all", 10),
        },
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("corvid: {e}");
            ExitCode::FAILURE
        }
    }
}

/// The error type of commands: a message for a person.
pub type CmdResult = Result<ExitCode, Box<dyn std::error::Error>>;
