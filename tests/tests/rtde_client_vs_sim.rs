//! corvid's RTDE client against the simulated controller, over real TCP sockets on loopback.

use std::net::{IpAddr, Ipv4Addr, TcpStream};
use std::time::{Duration, Instant};

use arm_driver::rtde::{RecipeError, RtdeClient, RtdeError, Value};
use sim::controller::{ControllerOptions, Persona, SimController};

fn sim(persona: Persona) -> SimController {
    SimController::start(&ControllerOptions::ephemeral(
        IpAddr::V4(Ipv4Addr::LOCALHOST),
        persona,
    ))
    .expect("bind a free port")
}

fn client(s: &SimController) -> RtdeClient {
    RtdeClient::connect(s.rtde_addr(), Duration::from_secs(2)).expect("connect")
}

/// Streams for `secs` and returns the timestamps of every package.
fn stream(c: &mut RtdeClient, secs: f64) -> (Vec<f64>, u64) {
    let start = Instant::now();
    let before = c.packages;
    let mut stamps = Vec::new();
    while start.elapsed().as_secs_f64() < secs {
        let d = c
            .recv_newest(Instant::now() + Duration::from_millis(500))
            .expect("data");
        stamps.push(d.f64(0).unwrap());
    }
    (stamps, c.packages - before)
}

#[test]
fn ur3e_streams_500_hz_for_10_s_without_losing_a_package() {
    let s = sim(Persona::Ur3e);
    let mut c = client(&s);
    assert_eq!(c.controller_version[0], 5);
    c.setup_outputs(
        500.0,
        &["timestamp", "actual_q", "robot_mode", "runtime_state"],
    )
    .unwrap();
    c.start().unwrap();
    let (stamps, packages) = stream(&mut c, 10.0);
    let span = stamps.last().unwrap() - stamps.first().unwrap();
    // Every package the controller produced arrived: the count matches the time they span.
    let expected = (span / 0.002).round() as u64 + 1;
    assert!(
        packages >= expected,
        "{packages} packages for {expected} ticks"
    );
    assert!(expected > 4500, "{expected}: the controller kept its rate");
    let d = c
        .recv_newest(Instant::now() + Duration::from_secs(1))
        .unwrap();
    assert_eq!(d.i32(2), Some(7));
    assert_eq!(d.vec6(1).unwrap()[1], -core::f64::consts::FRAC_PI_2);
}

#[test]
fn cb3_streams_at_125_hz_and_a_lower_rate_is_decimated() {
    let s = sim(Persona::Ur3);
    let mut c = client(&s);
    assert_eq!(c.controller_version[0], 3);
    c.setup_outputs(125.0, &["timestamp"]).unwrap();
    c.start().unwrap();
    let (stamps, _) = stream(&mut c, 0.5);
    for w in stamps.windows(2) {
        let step = ((w[1] - w[0]) / 0.008).round();
        assert!(step >= 1.0, "{w:?}");
    }
    let s2 = sim(Persona::Ur3e);
    let mut c2 = client(&s2);
    c2.setup_outputs(100.0, &["timestamp"]).unwrap();
    c2.start().unwrap();
    let mut last: Option<f64> = None;
    for _ in 0..50 {
        let t = c2
            .recv_newest(Instant::now() + Duration::from_secs(1))
            .unwrap()
            .f64(0)
            .unwrap();
        if let Some(l) = last {
            let k = (t - l) / 0.010;
            assert!(
                (k - k.round()).abs() < 1e-6 && k.round() >= 1.0,
                "step {}",
                t - l
            );
        }
        last = Some(t);
    }
}

#[test]
fn unknown_fields_and_taken_inputs_are_refused_by_name() {
    let s = sim(Persona::Ur3e);
    let mut c = client(&s);
    match c.setup_outputs(500.0, &["timestamp", "no_such_field"]) {
        Err(RtdeError::Setup(RecipeError::Refused { index: 1 })) => {}
        other => panic!("{:?}", other.map(|_| ())),
    }
    // Trailing commas are ignored, as ur_rtde sends them.
    let mut a = client(&s);
    a.setup_outputs(500.0, &["timestamp", ""]).unwrap();
    let r = a
        .setup_inputs(&["input_int_register_24", "input_double_register_24"])
        .unwrap();
    assert_eq!(r.id, 1, "input recipes are numbered per connection from 1");
    let r2 = a.setup_inputs(&["input_int_register_25"]).unwrap();
    assert_eq!(r2.id, 2);
    let mut b = client(&s);
    match b.setup_inputs(&["input_int_register_24"]) {
        Err(RtdeError::Setup(RecipeError::Refused { index: 0 })) => {}
        other => panic!("IN_USE expected: {:?}", other.map(|_| ())),
    }
    assert_eq!(b.setup_inputs(&["input_int_register_26"]).unwrap().id, 1);
    drop(a);
    // Released when its owner disconnects.
    let ok = (0..100).any(|_| {
        std::thread::sleep(Duration::from_millis(20));
        let mut c = client(&s);
        c.setup_inputs(&["input_int_register_24"]).is_ok()
    });
    assert!(ok, "the register is free again");
    // The 2048-byte name-list limit.
    let long: Vec<String> = (0..200)
        .map(|i| format!("output_double_register_{}", i % 48))
        .collect();
    let names: Vec<&str> = long.iter().map(String::as_str).collect();
    assert!(c.setup_outputs(500.0, &names).is_err());
}

#[test]
fn inputs_sent_before_start_are_applied_and_read_back() {
    let s = sim(Persona::Ur3e);
    let mut c = client(&s);
    c.setup_outputs(
        500.0,
        &[
            "timestamp",
            "input_int_register_30",
            "input_double_register_31",
        ],
    )
    .unwrap();
    let r = c
        .setup_inputs(&["input_int_register_30", "input_double_register_31"])
        .unwrap();
    c.send(&r, &[Value::I32(-42), Value::F64(2.5)]).unwrap();
    c.start().unwrap();
    let got = (0..100).find_map(|_| {
        let d = c
            .recv_newest(Instant::now() + Duration::from_secs(1))
            .unwrap();
        (d.i32(1) == Some(-42)).then(|| d.f64(2).unwrap())
    });
    assert_eq!(got, Some(2.5));
    assert!(s.with_robot(|r| r.input_int[30] == -42));
    // A value of the wrong type is refused by the client, not sent.
    assert!(c.send(&r, &[Value::F64(1.0), Value::F64(2.5)]).is_err());
}

#[test]
fn a_stall_is_a_timeout_and_a_dropped_link_a_clean_error_then_reconnects() {
    let s = sim(Persona::Ur3e);
    let mut c = client(&s);
    c.setup_outputs(500.0, &["timestamp"]).unwrap();
    c.start().unwrap();
    let t0 = c
        .recv_newest(Instant::now() + Duration::from_secs(1))
        .unwrap()
        .f64(0)
        .unwrap();
    s.stall(Duration::from_millis(300));
    std::thread::sleep(Duration::from_millis(20));
    // Drain what was sent before the stall, then the stream is silent.
    let mut timed_out = false;
    for _ in 0..50 {
        match c.recv_newest(Instant::now() + Duration::from_millis(50)) {
            Ok(_) => {}
            Err(RtdeError::Timeout { waited }) => {
                assert!(waited >= Duration::from_millis(45));
                timed_out = true;
                break;
            }
            Err(e) => panic!("{e}"),
        }
    }
    assert!(timed_out, "the stall shows as a timeout");
    // After the stall the stream resumes where the controller's clock stood.
    let t1 = c
        .recv_newest(Instant::now() + Duration::from_secs(2))
        .unwrap()
        .f64(0)
        .unwrap();
    assert!(t1 > t0);

    s.drop_connections();
    let err = (0..200)
        .find_map(|_| {
            c.recv_newest(Instant::now() + Duration::from_millis(50))
                .err()
                .filter(|e| !matches!(e, RtdeError::Timeout { .. }))
        })
        .expect("the drop is noticed");
    assert!(matches!(err, RtdeError::Closed | RtdeError::Io(_)), "{err}");
    assert!(!err.to_string().is_empty());
    let mut again = client(&s);
    again.setup_outputs(500.0, &["timestamp"]).unwrap();
    again.start().unwrap();
    assert!(
        again
            .recv_newest(Instant::now() + Duration::from_secs(1))
            .is_ok()
    );
}

#[test]
fn garbage_from_a_client_closes_only_that_connection() {
    use std::io::{Read, Write};
    let s = sim(Persona::Ur3e);
    let mut good = client(&s);
    good.setup_outputs(500.0, &["timestamp"]).unwrap();
    good.start().unwrap();
    let mut rng = rt_core::rng::SplitMix64::new(5);
    for i in 0..300 {
        let mut bad = TcpStream::connect(s.rtde_addr()).unwrap();
        let len = 3 + (rng.next_u64() % 200) as usize;
        let mut bytes: Vec<u8> = (0..len).map(|_| rng.next_u64() as u8).collect();
        if i % 2 == 0 {
            bytes[0] = 0;
            bytes[1] = 2; // a size below the header: always malformed
        }
        let _ = bad.write_all(&bytes);
        // End of stream: an incomplete package then meets EOF instead of waiting for more.
        let _ = bad.shutdown(std::net::Shutdown::Write);
        let _ = bad.set_read_timeout(Some(Duration::from_millis(200)));
        let mut sink = [0u8; 512];
        let _ = bad.read(&mut sink); // a text message, then the close
    }
    // The well-behaved client never noticed.
    for _ in 0..20 {
        good.recv_newest(Instant::now() + Duration::from_secs(1))
            .unwrap();
    }
}
