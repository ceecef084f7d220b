//! Conformance with a client nobody here wrote: SDU's ur_rtde 1.6.5 (PyPI `ur-rtde==1.6.5`,
//! installed by `.ci/run`) reads two real `corvid-sim` processes on 127.0.0.1 and 127.0.0.2.
//!
//! Without the Python module the test fails, naming the install command; on a machine where that
//! cannot be done, `CORVID_SKIP_UR_RTDE=1` skips it explicitly (and says so).

use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const SIM: &str = env!("CARGO_BIN_EXE_corvid-sim");

struct Kill(Child);
impl Drop for Kill {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn controller(host: &str, persona: &str) -> Kill {
    let child = Command::new(SIM)
        .args(["controller", "--host", host, "--persona", persona])
        .stdout(Stdio::null())
        .spawn()
        .expect("start corvid-sim");
    // Wait until it accepts connections.
    let start = Instant::now();
    while std::net::TcpStream::connect((host, 30004)).is_err() {
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "corvid-sim on {host} did not come up"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    Kill(child)
}

#[test]
fn ur_rtde_drives_both_simulated_arms() {
    if std::env::var_os("CORVID_SKIP_UR_RTDE").is_some() {
        eprintln!("SKIPPED on request (CORVID_SKIP_UR_RTDE): ur_rtde conformance");
        return;
    }
    let have = Command::new("python3")
        .args(["-c", "import rtde_receive"])
        .status()
        .is_ok_and(|s| s.success());
    assert!(
        have,
        "the conformance peer is missing: pip install ur-rtde==1.6.5 (or set CORVID_SKIP_UR_RTDE=1)"
    );
    let _right = controller("127.0.0.1", "ur3e");
    let _left = controller("127.0.0.2", "ur3");
    for script in ["ur_rtde_receive.py", "ur_rtde_control.py"] {
        let path = format!("{}/tests/peers/{script}", env!("CARGO_MANIFEST_DIR"));
        let out = Command::new("python3")
            .arg(&path)
            .output()
            .expect("run python3");
        let stdout = String::from_utf8_lossy(&out.stdout);
        let stderr = String::from_utf8_lossy(&out.stderr);
        eprintln!("{stdout}{stderr}");
        assert!(out.status.success(), "{script} failed:\n{stdout}{stderr}");
        assert!(stdout.contains("all checks passed"), "{script}");
    }
}
