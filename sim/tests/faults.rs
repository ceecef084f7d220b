//! Fault injection of a `corvid-sim` process, driven over its fault port, seen by corvid's RTDE
//! client: a stall, a protective stop, an e-stop, a slowed clock, added latency, a dropped link.

use std::io::{BufRead, BufReader, Write};
use std::net::TcpStream;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use arm_driver::rtde::{RtdeClient, RtdeError};

const SIM: &str = env!("CARGO_BIN_EXE_corvid-sim");

struct Kill(Child);
impl Drop for Kill {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// A controller on 127.0.0.3 with free ports; returns it, its RTDE port and its fault port.
fn start(rtde: u16, fault: u16) -> Kill {
    let child = Command::new(SIM)
        .args(["controller", "--host", "127.0.0.3", "--persona", "ur3e"])
        .args([
            "--rtde-port",
            &rtde.to_string(),
            "--dashboard-port",
            &(rtde + 1).to_string(),
        ])
        .args([
            "--script-port",
            &(rtde + 2).to_string(),
            "--fault-port",
            &fault.to_string(),
        ])
        .stdout(Stdio::null())
        .spawn()
        .expect("start corvid-sim");
    let t = Instant::now();
    while TcpStream::connect(("127.0.0.3", fault)).is_err() {
        assert!(
            t.elapsed() < Duration::from_secs(10),
            "corvid-sim did not come up"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    Kill(child)
}

fn fault(port: u16, cmd: &str) -> String {
    let mut s = TcpStream::connect(("127.0.0.3", port)).unwrap();
    s.write_all(format!("{cmd}\n").as_bytes()).unwrap();
    let mut line = String::new();
    BufReader::new(s).read_line(&mut line).unwrap();
    line.trim().to_owned()
}

fn client(rtde: u16) -> RtdeClient {
    let mut c = RtdeClient::connect(([127, 0, 0, 3], rtde).into(), Duration::from_secs(2)).unwrap();
    c.setup_outputs(500.0, &["timestamp", "safety_mode", "runtime_state"])
        .unwrap();
    c.start().unwrap();
    c
}

fn newest(c: &mut RtdeClient) -> (f64, i32) {
    let d = c
        .recv_newest(Instant::now() + Duration::from_secs(2))
        .unwrap();
    (d.f64(0).unwrap(), d.i32(1).unwrap())
}

#[test]
fn faults_injected_over_the_control_port_show_on_the_wire() {
    let (rtde, port) = (31_404, 31_499);
    let _sim = start(rtde, port);
    let mut c = client(rtde);
    assert_eq!(newest(&mut c).1, 1);

    // A stall: no package for its duration.
    assert!(fault(port, "stall 0.3").starts_with("ok"));
    std::thread::sleep(Duration::from_millis(30));
    while c
        .recv_newest(Instant::now() + Duration::from_millis(5))
        .is_ok()
    {}
    let t = Instant::now();
    let e = c
        .recv_newest(Instant::now() + Duration::from_millis(150))
        .err();
    assert!(matches!(e, Some(RtdeError::Timeout { .. })), "{e:?}");
    let (after, _) = newest(&mut c);
    assert!(t.elapsed() >= Duration::from_millis(150));
    assert!(after > 0.0);

    // Protective stop and e-stop show in safety_mode; clear brings it back.
    assert!(fault(port, "protective-stop").starts_with("ok"));
    std::thread::sleep(Duration::from_millis(20));
    assert_eq!(newest(&mut c).1, 3);
    assert!(fault(port, "estop").starts_with("ok"));
    std::thread::sleep(Duration::from_millis(20));
    assert_eq!(newest(&mut c).1, 7);
    assert!(fault(port, "clear").starts_with("ok"));
    std::thread::sleep(Duration::from_millis(20));
    assert_eq!(newest(&mut c).1, 1);

    // A clock at half speed: controller time advances half as fast as wall time.
    assert!(fault(port, "clock 0.5").starts_with("ok"));
    std::thread::sleep(Duration::from_millis(50));
    let (t0, _) = newest(&mut c);
    let w0 = Instant::now();
    std::thread::sleep(Duration::from_millis(600));
    let (t1, _) = newest(&mut c);
    let ratio = (t1 - t0) / w0.elapsed().as_secs_f64();
    assert!((ratio - 0.5).abs() < 0.1, "controller/wall time {ratio}");
    assert!(fault(port, "clear").starts_with("ok"));

    // Nonsense is refused with the list of faults.
    let a = fault(port, "melt");
    assert!(a.starts_with("error") && a.contains("stall"), "{a}");

    // A dropped link: the client gets a clean error and can reconnect.
    assert!(fault(port, "drop").starts_with("ok"));
    let e = (0..100)
        .find_map(
            |_| match c.recv_newest(Instant::now() + Duration::from_millis(50)) {
                Err(RtdeError::Timeout { .. }) | Ok(_) => None,
                Err(e) => Some(e),
            },
        )
        .expect("the drop is noticed");
    assert!(matches!(e, RtdeError::Closed | RtdeError::Io(_)), "{e}");
    let mut again = client(rtde);
    newest(&mut again);
}
