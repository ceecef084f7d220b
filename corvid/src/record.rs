//! `corvid record`: every topic of a cell into a log.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use corvid_cell::Cell;
use shm_bus::recorder::{RecordOptions, Recorder};
use shm_bus::{IpcBus, Topics};

use crate::{CmdResult, signals};

pub struct RecordArgs {
    pub cell: Option<PathBuf>,
    pub out: PathBuf,
    pub frames: bool,
    pub duration: Option<f64>,
    pub bus_prefix: Option<String>,
}

pub fn run(args: RecordArgs) -> CmdResult {
    let cell = Cell::load_or_default(args.cell.as_deref())?;
    let prefix = args
        .bus_prefix
        .clone()
        .unwrap_or_else(|| cell.cell.bus_prefix.clone());
    let topics = Topics::new(&prefix, cell.camera.frame_bytes())?;
    signals::install();
    let bus = IpcBus::open("corvid-recorder")?;
    let cleaned = bus.startup_cleanup();
    if cleaned.removed > 0 {
        eprintln!(
            "corvid record: removed the leftovers of {} dead process(es)",
            cleaned.removed
        );
    }
    let mut recorder = Recorder::new(
        &bus,
        &cell.cell.name,
        &topics,
        &args.out,
        RecordOptions {
            pixels: args.frames,
            ..Default::default()
        },
    )?;
    eprintln!(
        "corvid record: recording {prefix}/* into {} (Ctrl-C stops)",
        args.out.display()
    );
    let stop = Arc::new(AtomicBool::new(false));
    let deadline = args
        .duration
        .map(|s| Instant::now() + Duration::from_secs_f64(s.max(0.0)));
    while !stop.load(Ordering::Relaxed) {
        recorder.poll_once()?;
        std::thread::sleep(Duration::from_millis(1));
        signals::forward_to(&stop);
        if deadline.is_some_and(|d| Instant::now() >= d) {
            stop.store(true, Ordering::Relaxed);
        }
    }
    recorder.run(&stop)?; // drains the last samples and syncs the file
    let mut total_missed = 0;
    for c in recorder.counts().iter().filter(|c| c.messages > 0) {
        total_missed += c.missed;
        eprintln!(
            "  {:<48} {:>9} messages {:>6} missed",
            c.name, c.messages, c.missed
        );
    }
    eprintln!(
        "corvid record: {} frames written, {} messages missed",
        recorder.frames(),
        total_missed
    );
    Ok(ExitCode::SUCCESS)
}
