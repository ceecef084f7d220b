//! `bus-peer`: the second process of the bus tests.
//!
//! * `bus-peer all PREFIX` — publishes every message type (the samples of `corvid_tests`) every
//!   5 ms, serves the planner service, and answers each `Subtask` with a `SubtaskStatus` echoing
//!   its id; runs until killed or 30 s pass.
//! * `bus-peer state PREFIX` — publishes `ArmState` of the right arm every millisecond.
//! * `bus-peer old-layout PREFIX` — subscribes to the right arm's state with another `ArmState`
//!   layout; prints the error and exits 3 (it must never connect).

use std::process::ExitCode;
use std::time::{Duration, Instant};

use corvid_tests::*;
use rt_core::ArmId;
use shm_bus::wire::*;
use shm_bus::{IpcBus, Qos, Topic, Topics};

shm_bus::wire_message! {
    /// `ArmState` as another build might define it: the same name, fewer fields.
    pub struct OldArmState : "corvid.ArmState" {
        pub robot_time: f64,
        pub q: [f64; 6],
    }
}

fn all(topics: &Topics) -> Result<(), Box<dyn std::error::Error>> {
    let bus = IpcBus::open("bus-peer-all")?;
    let mut states = Vec::new();
    let mut statuses = Vec::new();
    let mut stats = Vec::new();
    let mut subtask_pubs = Vec::new();
    let mut subtask_subs = Vec::new();
    for arm in ArmId::ALL {
        states.push((arm, bus.publisher(&topics.arm_state(arm))?));
        statuses.push((arm, bus.publisher(&topics.subtask_status(arm))?));
        stats.push((arm, bus.publisher(&topics.loop_stats(arm))?));
        subtask_pubs.push((arm, bus.publisher(&topics.subtask(arm))?));
    }
    // Echo: subtasks arrive on "<prefix>/echo/<arm>/subtask", statuses go back on the real topic.
    for arm in ArmId::ALL {
        let echo = Topic::<Subtask>::new(
            format!("{}/echo/{arm}/subtask", topics.prefix()),
            Qos::COMMAND,
        );
        subtask_subs.push((arm, bus.subscriber(&echo)?));
    }
    let mut scene = bus.publisher(&topics.scene())?;
    let mut model = bus.publisher(&topics.tool_model(1))?;
    let mut plan = bus.publisher(&topics.plan())?;
    let mut frames = bus.frame_publisher(&topics.camera())?;
    let mut server = bus.server(&topics.planner())?;
    let start = Instant::now();
    let mut next = Instant::now();
    while start.elapsed() < Duration::from_secs(30) {
        if Instant::now() >= next {
            next += Duration::from_millis(5);
            for (arm, p) in &mut states {
                p.publish(&sample_arm_state(*arm))?;
            }
            for (arm, p) in &mut stats {
                p.publish(&sample_loop_stats(*arm))?;
            }
            for (arm, p) in &mut subtask_pubs {
                p.publish(&sample_subtask(*arm))?;
            }
            scene.publish(&sample_scene())?;
            model.publish(&sample_tool_model())?;
            plan.publish(&sample_plan())?;
            frames.publish_with(sample_frame_header(), |px| {
                for (i, p) in px.iter_mut().enumerate() {
                    *p = pixel(i);
                }
            })?;
        }
        for ((arm, sub), (_, status)) in subtask_subs.iter_mut().zip(statuses.iter_mut()) {
            while let Some(t) = sub.recv()? {
                let mut s = sample_status(*arm);
                s.subtask_id = t.id;
                status.publish(&s)?;
            }
        }
        while let Some(req) = server.receive()? {
            let reply = reply_to(req.payload());
            server.reply(&req, &reply)?;
        }
        std::thread::sleep(Duration::from_micros(500));
    }
    Ok(())
}

fn state(topics: &Topics) -> Result<(), Box<dyn std::error::Error>> {
    let bus = IpcBus::open("bus-peer-state")?;
    let mut p = bus.publisher(&topics.arm_state(ArmId::Right))?;
    println!("ready {}", std::process::id());
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(30) {
        p.publish(&sample_arm_state(ArmId::Right))?;
        std::thread::sleep(Duration::from_millis(1));
    }
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    let (Some(mode), Some(prefix)) = (args.get(1), args.get(2)) else {
        eprintln!("usage: bus-peer all|state|old-layout PREFIX");
        return ExitCode::from(2);
    };
    let topics = match Topics::new(prefix, TEST_FRAME_BYTES) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("bus-peer: {e}");
            return ExitCode::from(2);
        }
    };
    let result = match mode.as_str() {
        "all" => all(&topics),
        "state" => state(&topics),
        "old-layout" => {
            let bus = match IpcBus::open("bus-peer-old") {
                Ok(b) => b,
                Err(e) => {
                    eprintln!("bus-peer: {e}");
                    return ExitCode::from(2);
                }
            };
            let name = topics.arm_state(ArmId::Right).name;
            return match bus.subscriber(&Topic::<OldArmState>::new(name, Qos::STATE)) {
                Ok(_) => {
                    eprintln!("bus-peer: connected with another layout (must not happen)");
                    ExitCode::from(1)
                }
                Err(e) => {
                    eprintln!("bus-peer: {e}");
                    ExitCode::from(3)
                }
            };
        }
        other => Err(format!("unknown mode {other:?}").into()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("bus-peer: {e}");
            ExitCode::FAILURE
        }
    }
}
