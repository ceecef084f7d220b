//! A simulated UR controller that speaks UR's real protocols on loopback: RTDE (30004), the
//! dashboard (29999) and the script port (30003), where ur_rtde's control program is recognised
//! and its register protocol run natively ([`program`]).
//!
//! One robot thread ticks at the persona's control rate (500 Hz e-Series, 125 Hz CB3) on an
//! absolute schedule, advancing `timestamp` by exactly one period a tick. Every RTDE connection
//! has its own thread; streaming connections send one data package every `decimation` ticks.

mod dashboard;
pub mod program;
mod robot;
mod rtde_server;
mod script;

pub use robot::RobotState;

use std::net::{IpAddr, SocketAddr, TcpListener};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use rt_core::kinematics::UrModel;

/// Which controller is simulated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Persona {
    /// UR3e on an e-Series controller: 500 Hz, software 5.x.
    Ur3e,
    /// UR3 on a CB3 controller: 125 Hz, software 3.x.
    Ur3,
}

impl Persona {
    /// Control rate (Hz).
    pub fn control_hz(self) -> u32 {
        match self {
            Persona::Ur3e => 500,
            Persona::Ur3 => 125,
        }
    }
    /// The version the controller reports: major, minor, bugfix, build.
    pub fn version(self) -> [u32; 4] {
        match self {
            Persona::Ur3e => [5, 15, 0, 118_600],
            Persona::Ur3 => [3, 15, 8, 106_339],
        }
    }
    /// The arm's kinematics.
    pub fn model(self) -> UrModel {
        match self {
            Persona::Ur3e => UrModel::Ur3e,
            Persona::Ur3 => UrModel::Ur3,
        }
    }
    /// Parses `ur3e` / `ur3`.
    pub fn parse(s: &str) -> Option<Persona> {
        match s {
            "ur3e" => Some(Persona::Ur3e),
            "ur3" => Some(Persona::Ur3),
            _ => None,
        }
    }
}

/// Where and what to simulate.
#[derive(Clone, Debug)]
pub struct ControllerOptions {
    /// Address to bind (127.0.0.1 for the right arm, 127.0.0.2 for the left).
    pub host: IpAddr,
    /// The persona.
    pub persona: Persona,
    /// RTDE port (30004 on a real controller; 0 picks a free one, for tests).
    pub rtde_port: u16,
    /// Dashboard port (29999 on a real controller; 0 picks a free one).
    pub dashboard_port: u16,
    /// Script port (30003 on a real controller; 0 picks a free one).
    pub script_port: u16,
}

impl ControllerOptions {
    /// UR's ports on `host`.
    pub fn standard(host: IpAddr, persona: Persona) -> ControllerOptions {
        ControllerOptions {
            host,
            persona,
            rtde_port: 30004,
            dashboard_port: 29999,
            script_port: 30003,
        }
    }

    /// Free ports picked by the system (tests that run side by side).
    pub fn ephemeral(host: IpAddr, persona: Persona) -> ControllerOptions {
        ControllerOptions {
            host,
            persona,
            rtde_port: 0,
            dashboard_port: 0,
            script_port: 0,
        }
    }
}

/// State shared by the robot thread and the connections.
pub(crate) struct Shared {
    pub persona: Persona,
    pub robot: Mutex<RobotState>,
    /// Tick counter and its wake-up.
    pub tick: Mutex<u64>,
    pub ticked: Condvar,
    pub stop: AtomicBool,
    /// Owner connection of every input field that is set up (IN_USE across connections).
    pub input_owners: Mutex<Vec<(String, u64)>>,
    /// The robot's state at each of the last ticks, so a connection that wakes late still sends
    /// every cycle's package (a real controller does).
    pub history: Mutex<std::collections::VecDeque<(u64, RobotState)>>,
    /// Bumped to drop every connection (fault injection).
    pub generation: std::sync::atomic::AtomicU64,
    /// Extra delay before each data package leaves (µs; fault injection: a slow link).
    pub latency_us: std::sync::atomic::AtomicU64,
    /// Controller clock rate relative to real time, in millionths (1e6: normal; lower: slow).
    pub clock_ppm: std::sync::atomic::AtomicU64,
    /// The newest controller message (number, level, text) every RTDE connection forwards once
    /// as a text message — what a real controller shows as a popup.
    pub message: Mutex<(u64, u8, String)>,
}

impl Shared {
    /// Posts a message to every RTDE client (level 0 exception, 1 error, 2 warning, 3 info).
    pub(crate) fn post(&self, level: u8, text: &str) {
        let mut m = self.message.lock().expect("message lock");
        *m = (m.0 + 1, level, text.to_owned());
    }

    /// Applies one fault command of the control interface; the answer line.
    pub(crate) fn fault(&self, line: &str) -> String {
        let mut words = line.split_whitespace();
        let (cmd, arg) = (words.next().unwrap_or(""), words.next());
        let num = |a: Option<&str>| {
            a.and_then(|v| v.parse::<f64>().ok())
                .filter(|v| v.is_finite() && *v >= 0.0)
        };
        match (cmd, num(arg)) {
            ("stall", Some(s)) => {
                self.robot.lock().expect("robot lock").stalled_until =
                    Some(Instant::now() + Duration::from_secs_f64(s));
                format!("ok: stalled for {s} s")
            }
            ("drop", _) => {
                self.generation.fetch_add(1, Ordering::SeqCst);
                "ok: connections dropped".into()
            }
            ("protective-stop", _) => {
                let mut r = self.robot.lock().expect("robot lock");
                r.safety_mode = 3;
                r.stop_program("protective stop");
                "ok: protective stop".into()
            }
            ("estop", _) => {
                let mut r = self.robot.lock().expect("robot lock");
                r.safety_mode = 7;
                r.stop_program("emergency stop");
                "ok: emergency stop".into()
            }
            ("clear", _) => {
                self.robot.lock().expect("robot lock").safety_mode = 1;
                self.latency_us.store(0, Ordering::SeqCst);
                self.clock_ppm.store(1_000_000, Ordering::SeqCst);
                "ok: faults cleared".into()
            }
            ("latency", Some(ms)) => {
                self.latency_us
                    .store((ms * 1000.0) as u64, Ordering::SeqCst);
                format!("ok: latency {ms} ms")
            }
            ("clock", Some(scale)) if scale > 0.0 => {
                self.clock_ppm.store((scale * 1e6) as u64, Ordering::SeqCst);
                format!("ok: clock at {scale} of real time")
            }
            _ => format!(
                "error: unknown fault {line:?} (stall S | drop | protective-stop | estop | clear | latency MS | clock SCALE)"
            ),
        }
    }
}

/// Ticks of state kept for late connections (a quarter of a second at 500 Hz).
pub(crate) const HISTORY: usize = 128;

/// A running simulated controller; dropping it stops every thread.
pub struct SimController {
    shared: Arc<Shared>,
    rtde_addr: SocketAddr,
    dashboard_addr: SocketAddr,
    script_addr: SocketAddr,
    threads: Vec<JoinHandle<()>>,
}

impl SimController {
    /// Binds the ports and starts the robot and the listeners.
    pub fn start(options: &ControllerOptions) -> std::io::Result<SimController> {
        let listener = TcpListener::bind((options.host, options.rtde_port))?;
        let rtde_addr = listener.local_addr()?;
        let dashboard = TcpListener::bind((options.host, options.dashboard_port))?;
        let dashboard_addr = dashboard.local_addr()?;
        let script = TcpListener::bind((options.host, options.script_port))?;
        let script_addr = script.local_addr()?;
        dashboard.set_nonblocking(true)?;
        script.set_nonblocking(true)?;
        let shared = Arc::new(Shared {
            persona: options.persona,
            robot: Mutex::new(RobotState::new(options.persona)),
            tick: Mutex::new(0),
            ticked: Condvar::new(),
            stop: AtomicBool::new(false),
            input_owners: Mutex::new(Vec::new()),
            history: Mutex::new(std::collections::VecDeque::with_capacity(HISTORY)),
            generation: std::sync::atomic::AtomicU64::new(0),
            latency_us: std::sync::atomic::AtomicU64::new(0),
            clock_ppm: std::sync::atomic::AtomicU64::new(1_000_000),
            message: Mutex::new((0, 3, String::new())),
        });
        let mut threads = Vec::new();
        let s = shared.clone();
        threads.push(std::thread::spawn(move || robot_loop(&s)));
        let s = shared.clone();
        listener.set_nonblocking(true)?;
        threads.push(std::thread::spawn(move || {
            rtde_server::accept_loop(&s, listener);
        }));
        let s = shared.clone();
        threads.push(std::thread::spawn(move || {
            accept_loop(&s, dashboard, dashboard::serve)
        }));
        let s = shared.clone();
        threads.push(std::thread::spawn(move || {
            accept_loop(&s, script, script::serve)
        }));
        Ok(SimController {
            shared,
            rtde_addr,
            dashboard_addr,
            script_addr,
            threads,
        })
    }

    /// The RTDE address actually bound.
    pub fn rtde_addr(&self) -> SocketAddr {
        self.rtde_addr
    }

    /// The dashboard address actually bound.
    pub fn dashboard_addr(&self) -> SocketAddr {
        self.dashboard_addr
    }

    /// The script-port address actually bound.
    pub fn script_addr(&self) -> SocketAddr {
        self.script_addr
    }

    /// Applies a fault command (`stall S`, `drop`, `protective-stop`, `estop`, `clear`,
    /// `latency MS`, `clock SCALE`); returns the answer line.
    pub fn fault(&self, command: &str) -> String {
        self.shared.fault(command)
    }

    /// Serves the fault commands as a line protocol on `addr` (for tests in another process).
    pub fn serve_faults(&mut self, addr: SocketAddr) -> std::io::Result<SocketAddr> {
        let listener = TcpListener::bind(addr)?;
        let bound = listener.local_addr()?;
        listener.set_nonblocking(true)?;
        let s = self.shared.clone();
        self.threads
            .push(std::thread::spawn(move || faults_loop(&s, listener)));
        Ok(bound)
    }

    /// Runs `f` on the robot state (fault injection, inspection in tests).
    pub fn with_robot<R>(&self, f: impl FnOnce(&mut RobotState) -> R) -> R {
        f(&mut self.shared.robot.lock().expect("robot lock"))
    }

    /// Stalls the controller for `d`: its clock and its stream stand still (fault injection).
    pub fn stall(&self, d: Duration) {
        self.with_robot(|r| r.stalled_until = Some(Instant::now() + d));
    }

    /// Closes every RTDE connection (fault injection: a dropped link).
    pub fn drop_connections(&self) {
        self.shared.generation.fetch_add(1, Ordering::SeqCst);
    }

    /// Stops everything and waits for the threads.
    pub fn stop(mut self) {
        self.shutdown();
    }

    fn shutdown(&mut self) {
        self.shared.stop.store(true, Ordering::SeqCst);
        self.shared.ticked.notify_all();
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}

impl Drop for SimController {
    fn drop(&mut self) {
        self.shutdown();
    }
}

/// Accepts connections on a non-blocking listener and serves each on its own thread until stop.
fn accept_loop(
    shared: &Arc<Shared>,
    listener: TcpListener,
    serve: fn(&Shared, std::net::TcpStream),
) {
    let mut handles: Vec<JoinHandle<()>> = Vec::new();
    while !shared.stop.load(Ordering::SeqCst) {
        match listener.accept() {
            Ok((stream, _)) => {
                let s = shared.clone();
                handles.push(std::thread::spawn(move || serve(&s, stream)));
            }
            Err(_) => std::thread::sleep(Duration::from_millis(5)),
        }
        handles.retain(|h| !h.is_finished());
    }
    for h in handles {
        let _ = h.join();
    }
}

fn faults_loop(shared: &Shared, listener: TcpListener) {
    use std::io::{BufRead, BufReader, Write};
    while !shared.stop.load(Ordering::SeqCst) {
        let Ok((stream, _)) = listener.accept() else {
            std::thread::sleep(Duration::from_millis(10));
            continue;
        };
        let _ = stream.set_nonblocking(false);
        let _ = stream.set_read_timeout(Some(Duration::from_secs(5)));
        let Ok(mut out) = stream.try_clone() else {
            continue;
        };
        for line in BufReader::new(stream).lines() {
            let Ok(line) = line else { break };
            let answer = shared.fault(line.trim());
            if out.write_all(format!("{answer}\n").as_bytes()).is_err() {
                break;
            }
        }
    }
}

/// The robot's clock: one tick per control period on an absolute schedule, so the stream keeps
/// its rate however long a tick's work takes.
fn robot_loop(shared: &Shared) {
    let hz = shared.persona.control_hz();
    let mut tick: u64 = 0;
    let mut due = Instant::now();
    while !shared.stop.load(Ordering::SeqCst) {
        // A slowed clock (fault injection) stretches the real time of one controller period.
        let ppm = shared.clock_ppm.load(Ordering::SeqCst).max(1);
        due += Duration::from_nanos(1_000_000_000_000_000 / (hz as u64 * ppm));
        let now = Instant::now();
        if due > now {
            std::thread::sleep(due - now);
        }
        let snapshot = {
            let mut robot = shared.robot.lock().expect("robot lock");
            if robot.stalled_until.is_some_and(|t| Instant::now() < t) {
                continue; // a stalled controller neither advances nor sends
            }
            robot.stalled_until = None;
            robot.tick(1.0 / hz as f64);
            robot.clone()
        };
        tick += 1;
        {
            let mut h = shared.history.lock().expect("history lock");
            if h.len() == HISTORY {
                h.pop_front();
            }
            h.push_back((tick, snapshot));
        }
        *shared.tick.lock().expect("tick lock") = tick;
        shared.ticked.notify_all();
    }
}
