//! corvid's own URScript program (arm-driver `program`) uploaded to the simulated controller on
//! its script port and driven over RTDE with corvid's client, on real sockets: it servos, drives
//! the gripper, stops with its deceleration when targets go stale, and its watchdog stops it when
//! the driver goes quiet.

use std::io::Write;
use std::net::{IpAddr, Ipv4Addr, TcpStream};
use std::time::{Duration, Instant};

use arm_driver::program::{self, reg_in, reg_out, status};
use arm_driver::rtde::{Recipe, RtdeClient, Value};
use sim::controller::{ControllerOptions, Persona, SimController};

const OUTPUTS: [&str; 6] = [
    "timestamp",
    "actual_q",
    "runtime_state",
    "output_int_register_24",
    "output_int_register_25",
    "actual_digital_output_bits",
];

struct Driver {
    rtde: RtdeClient,
    inputs: Recipe,
    watchdog: i32,
    seq: i32,
}

/// The driver's side: one input package per cycle.
impl Driver {
    fn connect(s: &SimController) -> Driver {
        let mut rtde = RtdeClient::connect(s.rtde_addr(), Duration::from_secs(2)).unwrap();
        rtde.setup_outputs(500.0, &OUTPUTS).unwrap();
        let names: Vec<String> = (24..=27)
            .map(|i| format!("input_int_register_{i}"))
            .chain((24..=34).map(|i| format!("input_double_register_{i}")))
            .collect();
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        let inputs = rtde.setup_inputs(&names).unwrap();
        rtde.start().unwrap();
        Driver {
            rtde,
            inputs,
            watchdog: 0,
            seq: 0,
        }
    }

    /// Sends one cycle: mode, gripper, target (a new one when `new_target`).
    fn cycle(&mut self, mode: i32, gripper: i32, q: [f64; 6], new_target: bool) {
        self.watchdog += 1;
        if new_target {
            self.seq += 1;
        }
        let mut v = vec![
            Value::I32(mode),
            Value::I32(self.watchdog),
            Value::I32(gripper),
            Value::I32(self.seq),
        ];
        v.extend(q.iter().map(|&x| Value::F64(x)));
        v.extend([0.002, 0.1, 300.0, 3.0, 25.0].map(Value::F64)); // t, lookahead, gain, decel, stale
        self.rtde.send(&self.inputs, &v).unwrap();
    }

    /// The newest state: (time, q, runtime_state, status, seq seen, digital outputs).
    fn state(&mut self) -> (f64, [f64; 6], u32, i32, i32, u64) {
        let d = self
            .rtde
            .recv_newest(Instant::now() + Duration::from_secs(1))
            .unwrap();
        let bits = match d.get(5) {
            Some(Value::U64(b)) => b,
            _ => 0,
        };
        (
            d.f64(0).unwrap(),
            d.vec6(1).unwrap(),
            d.u32(2).unwrap(),
            d.i32(3).unwrap(),
            d.i32(4).unwrap(),
            bits,
        )
    }
}

fn upload(s: &SimController, script: &str) {
    let mut t = TcpStream::connect(s.script_addr()).unwrap();
    t.write_all(script.as_bytes()).unwrap();
}

#[test]
fn corvid_program_servos_grips_stops_on_stale_targets_and_on_its_watchdog() {
    let s = SimController::start(&ControllerOptions::ephemeral(
        IpAddr::V4(Ipv4Addr::LOCALHOST),
        Persona::Ur3e,
    ))
    .unwrap();
    let mut d = Driver::connect(&s);
    let home = d.state().1;
    d.cycle(0, 0, home, true); // the first inputs before the program runs
    upload(&s, &program::script(50.0));
    // Running and ready.
    let t0 = Instant::now();
    loop {
        d.cycle(0, 0, home, false);
        let (_, _, runtime, st, ..) = d.state();
        if runtime == 2 && st == status::READY {
            break;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(3),
            "the program did not start"
        );
    }

    // Servo along a ramp on joint 0 with the gripper closed.
    let mut target = home;
    let mut last_q = home;
    for k in 0..500 {
        target[0] = home[0] + 0.3 * (k as f64 / 500.0);
        d.cycle(1, 1, target, true);
        let (_, q, runtime, st, seen, bits) = d.state();
        assert_eq!(runtime, 2);
        if k > 50 {
            assert_eq!(st, status::SERVOING, "cycle {k}");
            assert!(seen >= d.seq - 3, "the program sees fresh targets");
            assert_eq!(bits >> 16 & 1, 1, "tool digital out 0 is the gripper");
        }
        last_q = q;
    }
    // servoj lags a moving target by about its lookahead: 0.3 rad/s × 0.1 s = 0.03 rad.
    let lag = target[0] - last_q[0];
    assert!(
        lag > 0.0 && lag < 0.3 * 0.1 + 0.01,
        "tracks with servoj's lag: {lag}"
    );

    // Targets stop coming (same sequence): after the stale limit the program stops the arm.
    let mut stopped_at = None;
    for k in 0..400 {
        d.cycle(1, 1, target, false);
        let (_, _, _, st, ..) = d.state();
        if st == status::STOPPED && stopped_at.is_none() {
            stopped_at = Some(k);
        }
    }
    let k = stopped_at.expect("stale targets stop the arm");
    assert!(
        (20..=60).contains(&k),
        "stopped after {k} cycles (limit 25)"
    );
    assert!(
        s.with_robot(|r| r.qd.iter().all(|v| v.abs() < 1e-9)),
        "at rest"
    );

    // The driver goes quiet: the watchdog (50 Hz) stops the program within its period.
    let quiet = Instant::now();
    let stopped = loop {
        let (_, _, runtime, ..) = d.state();
        if runtime == 1 {
            break quiet.elapsed();
        }
        assert!(
            quiet.elapsed() < Duration::from_secs(1),
            "the watchdog did not fire"
        );
    };
    assert!(
        stopped <= Duration::from_millis(20 + 30),
        "stopped after {stopped:?}"
    );
    assert!(
        s.with_robot(|r| r.last_stop_reason.clone())
            .unwrap()
            .contains("watchdog")
    );
    assert_eq!(reg_out::STATUS, 24);
    assert_eq!(reg_in::MODE, 24);
}

#[test]
fn an_unknown_program_is_refused() {
    let s = SimController::start(&ControllerOptions::ephemeral(
        IpAddr::V4(Ipv4Addr::LOCALHOST),
        Persona::Ur3e,
    ))
    .unwrap();
    let mut watcher = Driver::connect(&s);
    upload(&s, "def hack():\n  movej([0,0,0,0,0,0])\nend\nhack()\n");
    let t0 = Instant::now();
    let reason = loop {
        if let Some(r) = s.with_robot(|r| r.last_stop_reason.clone()) {
            break r;
        }
        assert!(t0.elapsed() < Duration::from_secs(2));
        std::thread::sleep(Duration::from_millis(10));
    };
    assert!(reason.contains("refused"), "{reason}");
    assert_eq!(s.with_robot(|r| r.runtime_state), 1);
    // Every RTDE client is told, as an error-level text message.
    let told = (0..200).find_map(|_| {
        watcher.state();
        watcher.rtde.last_message.clone()
    });
    let (level, text) = told.expect("a text message arrived");
    assert_eq!(level, 1);
    assert!(text.contains("unknown program refused"), "{text}");
}

#[test]
fn the_dashboard_client_and_the_script_sender_work_against_the_simulator() {
    use arm_driver::dashboard::{DashboardClient, send_script};
    let s = SimController::start(&ControllerOptions::ephemeral(
        IpAddr::V4(Ipv4Addr::LOCALHOST),
        Persona::Ur3e,
    ))
    .unwrap();
    let mut dash = DashboardClient::connect(s.dashboard_addr(), Duration::from_secs(2)).unwrap();
    assert!(dash.greeting.contains("Universal Robots Dashboard Server"));
    assert!(
        dash.command("PolyscopeVersion")
            .unwrap()
            .starts_with("URSoftware 5.")
    );
    assert_eq!(dash.command("is in remote control").unwrap(), "true");
    assert_eq!(dash.command("running").unwrap(), "Program running: false");
    // No driver refreshes the watchdog here: a 0.5 Hz watchdog keeps the program up for 2 s.
    send_script(
        s.script_addr(),
        &program::script(0.5),
        Duration::from_secs(2),
    )
    .unwrap();
    let t0 = Instant::now();
    while dash.command("running").unwrap() != "Program running: true" {
        assert!(
            t0.elapsed() < Duration::from_secs(2),
            "the program did not start"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    assert_eq!(dash.command("stop").unwrap(), "Stopped");
    assert_eq!(dash.command("running").unwrap(), "Program running: false");
    assert!(
        dash.command("make coffee")
            .unwrap()
            .starts_with("could not understand")
    );
    // A protective stop, unlocked from the dashboard.
    s.fault("protective-stop");
    assert_eq!(
        dash.command("safetystatus").unwrap(),
        "Safetystatus: PROTECTIVE_STOP"
    );
    assert_eq!(
        dash.command("unlock protective stop").unwrap(),
        "Protective stop releasing"
    );
    assert_eq!(
        dash.command("safetystatus").unwrap(),
        "Safetystatus: NORMAL"
    );
}
