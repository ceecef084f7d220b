//! `corvid bench bus`: one-way publish→receive latency of an `ArmState`-sized and a
//! `Scene`-sized message, iceoryx2 between two processes against UDP on loopback between two
//! processes and a crossbeam channel between two threads, in one run.
//!
//! How it measures: the sender stamps `CLOCK_MONOTONIC` into the message just before it sends;
//! the receiver busy-polls and subtracts the stamp from its own reading of the same clock (one
//! clock for every process on the host). Sender on CPU 0, receiver on CPU 1 — the 2-core robot
//! PC layout, where the arm loops own core 1 and everything else shares core 0. Every transport
//! sends the same number of bytes at the same rate; the receiver of each copies the message out.
//!
//! The headline keys compare like with like: the iceoryx2 figure covers the whole publish path
//! (loan, write, hand-over) and the UDP figure a receiver that polls the same way the iceoryx2
//! subscriber does. Two more figures say where time goes: `iceoryx2-handover` (stamped after the
//! loan; iceoryx2 0.10 allocates a small handle per loan) and `udp-blocking` (a receiver asleep
//! in `recv`, as UDP consumers usually are, which adds the scheduler's wake-up).

use std::net::UdpSocket;
use std::process::{Child, Command, ExitCode, Stdio};
use std::time::{Duration, Instant};

use serde_json::json;
use shm_bus::wire::{ArmState, Scene};
use shm_bus::{IpcBus, Message, Qos, Topic, monotonic_ns};

use super::stats::{Summary, summarize};
use crate::CmdResult;

/// Options of `corvid bench bus`.
#[derive(clap::Args, Clone, Debug)]
pub struct BusArgs {
    /// Messages measured per transport and size.
    #[arg(long, default_value_t = 20_000)]
    pub count: u64,
    /// Messages sent first and not measured.
    #[arg(long, default_value_t = 2_000)]
    pub warmup: u64,
    /// Time between two sends (µs).
    #[arg(long, default_value_t = 50)]
    pub interval_us: u64,
    /// CPU of the sender.
    #[arg(long, default_value_t = 0)]
    pub sender_cpu: usize,
    /// CPU of the receiver (the hard loop's core on a 2-core robot PC).
    #[arg(long, default_value_t = 1)]
    pub receiver_cpu: usize,
    /// Print one JSON object on the last line.
    #[arg(long)]
    pub json: bool,
}

/// Options of the sending peer process.
#[derive(clap::Args, Clone, Debug)]
pub struct PeerArgs {
    /// `iceoryx2` or `udp`.
    #[arg(long)]
    transport: String,
    /// `arm-state` or `scene`.
    #[arg(long)]
    size: String,
    /// Service name (iceoryx2) or `127.0.0.1:PORT` (UDP).
    #[arg(long)]
    target: String,
    /// Messages to send.
    #[arg(long)]
    total: u64,
    /// Time between sends (µs).
    #[arg(long)]
    interval_us: u64,
    /// CPU to pin to.
    #[arg(long)]
    cpu: usize,
    /// iceoryx2: stamp before the loan (`publish`, the whole publish path) or just before the
    /// hand-over (`send`).
    #[arg(long, default_value = "publish")]
    stamp: String,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Size {
    ArmState,
    Scene,
}

impl Size {
    fn name(self) -> &'static str {
        match self {
            Size::ArmState => "arm-state",
            Size::Scene => "scene",
        }
    }
    fn bytes(self) -> usize {
        match self {
            Size::ArmState => size_of::<ArmState>(),
            Size::Scene => size_of::<Scene>(),
        }
    }
    fn parse(s: &str) -> Result<Size, String> {
        match s {
            "arm-state" => Ok(Size::ArmState),
            "scene" => Ok(Size::Scene),
            _ => Err(format!("unknown size {s:?}")),
        }
    }
}

/// Spins until `deadline` (a sleep would add the scheduler's wake-up latency to the pacing).
fn spin_until(deadline: Instant) {
    while Instant::now() < deadline {
        std::hint::spin_loop();
    }
}

/// The bytes a UDP datagram carries: the message's size, seq and stamp in the first 16 bytes.
fn udp_datagram(buf: &mut [u8], seq: u64) {
    buf[..8].copy_from_slice(&seq.to_le_bytes());
    buf[8..16].copy_from_slice(&monotonic_ns().to_le_bytes());
}

fn send_iceoryx2<M: Message>(
    target: &str,
    total: u64,
    interval: Duration,
    stamp_at_send: bool,
) -> CmdResult {
    let bus = IpcBus::open("corvid-bench-sender")?;
    let mut publ = bus.publisher(&Topic::<M>::new(target, Qos::STATE))?;
    let start = Instant::now();
    while publ.subscriber_count() == 0 {
        if start.elapsed() > Duration::from_secs(10) {
            return Err("no receiver subscribed within 10 s".into());
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    std::thread::sleep(Duration::from_millis(50));
    let msg = M::default();
    let mut next = Instant::now();
    for _ in 0..total {
        next += interval;
        spin_until(next);
        if stamp_at_send {
            publ.publish_stamp_at_send(&msg)?;
        } else {
            publ.publish(&msg)?; // stamps before the loan: the whole publish path
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The sending side, in its own process.
pub fn peer(args: &PeerArgs) -> CmdResult {
    super::pin_current_thread(args.cpu);
    let size = Size::parse(&args.size)?;
    let interval = Duration::from_micros(args.interval_us);
    let at_send = args.stamp == "send";
    match args.transport.as_str() {
        "iceoryx2" => match size {
            Size::ArmState => {
                send_iceoryx2::<ArmState>(&args.target, args.total, interval, at_send)
            }
            Size::Scene => send_iceoryx2::<Scene>(&args.target, args.total, interval, at_send),
        },
        "udp" => {
            let sock = UdpSocket::bind("127.0.0.1:0")?;
            sock.connect(&args.target)?;
            std::thread::sleep(Duration::from_millis(50));
            let mut buf = vec![0u8; size.bytes()];
            let mut next = Instant::now();
            for seq in 1..=args.total {
                next += interval;
                spin_until(next);
                udp_datagram(&mut buf, seq);
                sock.send(&buf)?;
            }
            Ok(ExitCode::SUCCESS)
        }
        other => Err(format!("unknown transport {other:?}").into()),
    }
}

fn spawn_peer(
    args: &BusArgs,
    transport: &str,
    size: Size,
    target: &str,
    stamp: &str,
) -> std::io::Result<Child> {
    Command::new(std::env::current_exe()?)
        .args([
            "bench",
            "bus-peer",
            "--transport",
            transport,
            "--size",
            size.name(),
        ])
        .args(["--stamp", stamp])
        .args(["--target", target])
        .args(["--total", &(args.count + args.warmup).to_string()])
        .args(["--interval-us", &args.interval_us.to_string()])
        .args(["--cpu", &args.sender_cpu.to_string()])
        .stdin(Stdio::null())
        .spawn()
}

fn expected_duration(args: &BusArgs) -> Duration {
    Duration::from_micros(args.interval_us * (args.count + args.warmup)) + Duration::from_secs(15)
}

/// `true` when nothing more can come: the sender exited and the queue has been quiet for a while
/// (a dropped last sample must not stall the benchmark), or the deadline passed.
fn sender_done(child: &mut Child, quiet_since: Instant, deadline: Instant) -> bool {
    let exited = matches!(child.try_wait(), Ok(Some(_)));
    (exited && quiet_since.elapsed() > Duration::from_millis(200)) || Instant::now() > deadline
}

fn finish(mut child: Child, what: &str) -> Result<(), Box<dyn std::error::Error>> {
    let status = child.wait()?;
    if !status.success() {
        return Err(format!("the {what} sender failed: {status}").into());
    }
    Ok(())
}

fn recv_iceoryx2<M: Message>(
    args: &BusArgs,
    size: Size,
    stamp: &str,
) -> Result<Vec<u64>, Box<dyn std::error::Error>> {
    let bus = IpcBus::open("corvid-bench-receiver")?;
    let name = format!(
        "corvid-bench/{}/{}/{stamp}",
        std::process::id(),
        size.name()
    );
    // The QoS of the real state topics (history 1, safe overflow).
    let mut sub = bus.subscriber(&Topic::<M>::new(&name, Qos::STATE))?;
    let mut child = spawn_peer(args, "iceoryx2", size, &name, stamp)?;
    let total = args.count + args.warmup;
    let mut lat = Vec::with_capacity(args.count as usize);
    let deadline = Instant::now() + expected_duration(args);
    let mut last_seq = 0u64;
    let mut quiet_since = Instant::now();
    while last_seq < total {
        match sub.recv()? {
            Some(m) => {
                let now = monotonic_ns();
                quiet_since = Instant::now();
                last_seq = m.seq();
                if m.seq() > args.warmup {
                    lat.push(now.saturating_sub(m.stamp_ns()));
                }
            }
            None => {
                if sender_done(&mut child, quiet_since, deadline) {
                    break; // the last samples were dropped: report what came
                }
                std::hint::spin_loop();
            }
        }
    }
    finish(child, "iceoryx2")?;
    Ok(lat)
}

/// UDP receiver: `polled` spins on a non-blocking socket (like-for-like with the polled iceoryx2
/// subscriber); otherwise it blocks in `recv` (how a UDP consumer thread is usually written).
fn recv_udp(
    args: &BusArgs,
    size: Size,
    polled: bool,
) -> Result<Vec<u64>, Box<dyn std::error::Error>> {
    let sock = UdpSocket::bind("127.0.0.1:0")?;
    sock.set_nonblocking(polled)?;
    if !polled {
        sock.set_read_timeout(Some(Duration::from_millis(100)))?;
    }
    let target = sock.local_addr()?.to_string();
    let mut child = spawn_peer(args, "udp", size, &target, "publish")?;
    let total = args.count + args.warmup;
    let mut buf = vec![0u8; size.bytes().max(16)];
    let mut lat = Vec::with_capacity(args.count as usize);
    let deadline = Instant::now() + expected_duration(args);
    let mut last_seq = 0;
    let mut quiet_since = Instant::now();
    while last_seq < total {
        match sock.recv(&mut buf) {
            Ok(n) if n >= 16 => {
                let now = monotonic_ns();
                quiet_since = Instant::now();
                let seq = u64::from_le_bytes(buf[..8].try_into()?);
                let stamp = u64::from_le_bytes(buf[8..16].try_into()?);
                last_seq = seq;
                if seq > args.warmup {
                    lat.push(now.saturating_sub(stamp));
                }
            }
            Ok(_) => return Err("udp: short datagram".into()),
            Err(e)
                if e.kind() == std::io::ErrorKind::WouldBlock
                    || e.kind() == std::io::ErrorKind::TimedOut =>
            {
                if sender_done(&mut child, quiet_since, deadline) {
                    break; // loopback UDP may drop under load: report what came
                }
                std::hint::spin_loop();
            }
            Err(e) => return Err(e.into()),
        }
    }
    finish(child, "udp")?;
    Ok(lat)
}

fn recv_crossbeam<M: Message>(args: &BusArgs) -> Vec<u64> {
    let (tx, rx) = crossbeam_channel::bounded::<M>(64);
    let total = args.count + args.warmup;
    let interval = Duration::from_micros(args.interval_us);
    let cpu = args.sender_cpu;
    let sender = std::thread::spawn(move || {
        super::pin_current_thread(cpu);
        let mut m = M::default();
        let mut next = Instant::now();
        for seq in 1..=total {
            next += interval;
            spin_until(next);
            m.set_header(seq, monotonic_ns());
            if tx.send(m).is_err() {
                return;
            }
        }
    });
    let mut lat = Vec::with_capacity(args.count as usize);
    let mut got = 0;
    while got < total {
        match rx.try_recv() {
            Ok(m) => {
                let now = monotonic_ns();
                got = m.seq();
                if m.seq() > args.warmup {
                    lat.push(now.saturating_sub(m.stamp_ns()));
                }
            }
            Err(crossbeam_channel::TryRecvError::Empty) => std::hint::spin_loop(),
            Err(crossbeam_channel::TryRecvError::Disconnected) => break,
        }
    }
    let _ = sender.join();
    lat
}

struct Case {
    transport: &'static str,
    size: Size,
    summary: Summary,
}

pub fn run(args: &BusArgs) -> CmdResult {
    let cpus = super::cpu_count();
    let pinned = args.receiver_cpu < cpus && args.sender_cpu < cpus;
    if pinned {
        super::pin_current_thread(args.receiver_cpu);
    }
    let mut cases = Vec::new();
    for size in [Size::ArmState, Size::Scene] {
        let ice = |stamp| match size {
            Size::ArmState => recv_iceoryx2::<ArmState>(args, size, stamp),
            Size::Scene => recv_iceoryx2::<Scene>(args, size, stamp),
        };
        let mut ice_publish = ice("publish")?;
        let mut ice_send = ice("send")?;
        let mut udp = recv_udp(args, size, true)?;
        let mut udp_blocking = recv_udp(args, size, false)?;
        let mut cb = match size {
            Size::ArmState => recv_crossbeam::<ArmState>(args),
            Size::Scene => recv_crossbeam::<Scene>(args),
        };
        for (transport, samples) in [
            ("iceoryx2", &mut ice_publish),
            ("iceoryx2-handover", &mut ice_send),
            ("udp", &mut udp),
            ("udp-blocking", &mut udp_blocking),
            ("crossbeam", &mut cb),
        ] {
            cases.push(Case {
                transport,
                size,
                summary: summarize(samples),
            });
        }
    }
    let kernel = std::fs::read_to_string("/proc/sys/kernel/osrelease").unwrap_or_default();
    println!(
        "bus latency, publish→receive (ns); sender CPU {}, receiver CPU {}{}; {} cpus; kernel {}",
        args.sender_cpu,
        args.receiver_cpu,
        if pinned {
            ""
        } else {
            " (not pinned: too few CPUs)"
        },
        cpus,
        kernel.trim()
    );
    println!(
        "{:<18} {:<10} {:>6} {:>7} {:>6} {:>8} {:>8} {:>8} {:>8} {:>9}",
        "transport", "message", "bytes", "N", "lost", "p50", "p90", "p99", "p99.9", "max"
    );
    for c in &cases {
        let s = c.summary;
        println!(
            "{:<18} {:<10} {:>6} {:>7} {:>6} {:>8} {:>8} {:>8} {:>8} {:>9}",
            c.transport,
            c.size.name(),
            c.size.bytes(),
            s.n,
            args.count.saturating_sub(s.n as u64),
            s.p50,
            s.p90,
            s.p99,
            s.p999,
            s.max
        );
    }
    let find = |t: &str, size: Size| {
        cases
            .iter()
            .find(|c| c.transport == t && c.size == size)
            .map(|c| c.summary)
            .unwrap_or_default()
    };
    let (ice, udp, cb) = (
        find("iceoryx2", Size::ArmState),
        find("udp", Size::ArmState),
        find("crossbeam", Size::ArmState),
    );
    let handover = find("iceoryx2-handover", Size::ArmState);
    let udp_blocking = find("udp-blocking", Size::ArmState);
    let ratio = udp.p50 as f64 / ice.p50.max(1) as f64;
    println!(
        "arm-state p50 ratios: polled UDP / iceoryx2 {ratio:.1}x (whole publish path), {:.1}x \
         (hand-over only); blocking UDP / iceoryx2 {:.1}x",
        udp.p50 as f64 / handover.p50.max(1) as f64,
        udp_blocking.p50 as f64 / ice.p50.max(1) as f64
    );
    println!(
        "iceoryx2: stamped before the loan (whole publish path) and just before the hand-over; \
         udp: both receivers on the same socket type, polled and blocking; crossbeam: two threads"
    );
    if args.json {
        let all: Vec<_> = cases
            .iter()
            .map(|c| {
                json!({
                    "transport": c.transport, "message": c.size.name(), "bytes": c.size.bytes(),
                    "lost": args.count.saturating_sub(c.summary.n as u64), "summary": c.summary,
                })
            })
            .collect();
        println!(
            "{}",
            json!({
                "iceoryx2_p50_ns": ice.p50, "udp_p50_ns": udp.p50, "crossbeam_p50_ns": cb.p50,
                "iceoryx2_p99_ns": ice.p99, "udp_p99_ns": udp.p99,
                "udp_over_iceoryx2_p50": ratio,
                "iceoryx2_handover_p50_ns": handover.p50,
                "udp_blocking_p50_ns": udp_blocking.p50,
                "scene": {
                    "iceoryx2_p50_ns": find("iceoryx2", Size::Scene).p50,
                    "udp_p50_ns": find("udp", Size::Scene).p50,
                    "crossbeam_p50_ns": find("crossbeam", Size::Scene).p50,
                },
                "sender_cpu": args.sender_cpu, "receiver_cpu": args.receiver_cpu, "pinned": pinned,
                "cases": all,
            })
        );
    }
    Ok(ExitCode::SUCCESS)
}
