//! `corvid record` as a real second process: killed with SIGKILL mid-recording, its log keeps
//! every complete frame; `corvid log stats|export` read it back; bad logs give clear errors.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use corvid_tests::{KillOnDrop, unique_prefix, wait_for};
use rt_core::ArmId;
use shm_bus::log::LogReader;
use shm_bus::topics::TopicKind;
use shm_bus::wire::{ArmState, FrameHeader, Scene, pixel_format};
use shm_bus::{IpcBus, Topics};

const CORVID: &str = env!("CARGO_BIN_EXE_corvid");

/// Runs `corvid ARGS…` to completion.
fn corvid(args: &[&std::ffi::OsStr]) -> std::process::Output {
    Command::new(CORVID).args(args).output().unwrap()
}

/// Asserts a successful exit, showing stderr otherwise.
fn assert_ok(out: &std::process::Output) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("corvid-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The default cell's camera size: what `corvid record` sizes the frame topic for.
fn frame_header() -> FrameHeader {
    FrameHeader {
        width: 1280,
        height: 720,
        stride: 1280,
        format: pixel_format::GRAY8,
        ..Default::default()
    }
}

/// Records from a live publisher, kills the recorder with SIGKILL after `run_for`, and returns
/// the log and how many ArmStates were published before the kill.
fn record_then_kill(prefix: &str, out: &Path, run_for: Duration) -> u64 {
    let topics = Topics::new(prefix, 1280 * 720).unwrap();
    let bus = IpcBus::open("test-record-publisher").unwrap();
    let mut states = bus.publisher(&topics.arm_state(ArmId::Right)).unwrap();
    let mut scenes = bus.publisher(&topics.scene()).unwrap();
    let mut frames = bus.frame_publisher(&topics.camera()).unwrap();

    let mut rec = KillOnDrop::spawn(
        CORVID,
        &[
            "record",
            "--bus-prefix",
            prefix,
            "--frames",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    wait_for(Duration::from_secs(20), || {
        (states.subscriber_count() > 0 && out.exists()).then_some(())
    })
    .expect("the recorder subscribed");

    let start = Instant::now();
    let mut published = 0;
    let mut next_frame = Instant::now();
    while start.elapsed() < run_for {
        states.publish(&ArmState::default()).unwrap();
        published += 1;
        if Instant::now() >= next_frame {
            next_frame += Duration::from_millis(33);
            scenes.publish(&Scene::default()).unwrap();
            frames
                .publish_with(frame_header(), |px| px.fill(published as u8))
                .unwrap();
        }
        std::thread::sleep(Duration::from_micros(500));
    }
    rec.kill9();
    published
}

#[test]
fn a_recorder_killed_mid_write_loses_no_complete_frame() {
    let dir = tmpdir("kill");
    let mut torn_seen = 0;
    for (i, ms) in [700u64, 900, 1100].into_iter().enumerate() {
        let prefix = unique_prefix(&format!("kill{i}"));
        let out = dir.join(format!("run{i}.log"));
        let published = record_then_kill(&prefix, &out, Duration::from_millis(ms));
        let file_len = std::fs::metadata(&out).unwrap().len();

        let mut reader = LogReader::open(&out).expect("the header survived");
        let frames = reader.read_all().expect("every complete frame reads back");
        let end = reader.offset();
        match reader.torn_tail() {
            Some(t) => {
                torn_seen += 1;
                assert_eq!(t.offset, end);
                assert_eq!(
                    t.offset + t.bytes,
                    file_len,
                    "torn bytes account for the rest"
                );
            }
            None => assert_eq!(end, file_len, "a clean end is the end of the file"),
        }
        // Every complete frame decodes; the ArmStates are consecutive (nothing in the middle
        // was lost), and most of what was published made it to the file before the kill.
        let mut seqs = Vec::new();
        let mut frames_with_pixels = 0;
        for f in &frames {
            match reader.topic(f.topic).unwrap().kind {
                TopicKind::ArmState => seqs.push(f.decode::<ArmState>().unwrap().seq),
                TopicKind::Frames => {
                    let rf: shm_bus::log::RecordedFrame = postcard::from_bytes(&f.payload).unwrap();
                    assert_eq!(rf.pixels.len(), 1280 * 720);
                    assert!(
                        rf.pixels.iter().all(|&p| p == rf.pixels[0]),
                        "pixels intact"
                    );
                    frames_with_pixels += 1;
                }
                TopicKind::Scene => {
                    f.decode::<Scene>().unwrap();
                }
                other => panic!("unexpected topic kind {other:?}"),
            }
        }
        assert!(
            !seqs.is_empty() && frames_with_pixels > 0,
            "run {i} recorded something"
        );
        let first = seqs[0];
        assert_eq!(
            seqs,
            (first..first + seqs.len() as u64).collect::<Vec<_>>(),
            "no ArmState missing between the first and the last recorded"
        );
        assert!(
            seqs.len() as u64 * 2 >= published,
            "run {i}: {} of {published} ArmStates recorded",
            seqs.len()
        );

        // The CLI says the same.
        let stats = Command::new(CORVID)
            .args(["log", "stats"])
            .arg(&out)
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&stats.stdout);
        assert!(stats.status.success(), "{text}");
        assert!(
            text.contains("clean end") || text.contains("torn tail"),
            "{text}"
        );
    }
    eprintln!("{torn_seen} of 3 kills tore the last frame");
}

#[test]
fn a_log_cut_short_is_reported_torn_and_exports_all_complete_frames() {
    let dir = tmpdir("export");
    let prefix = unique_prefix("export");
    let out = dir.join("run.log");
    record_then_kill(&prefix, &out, Duration::from_millis(600));
    let mut reader = LogReader::open(&out).unwrap();
    let frames = reader.read_all().unwrap();
    let last = frames.last().expect("something was recorded");
    // Cut the file inside its last complete frame, as a power loss would.
    let cut = last.offset + 5;
    let torn = dir.join("torn.log");
    std::fs::write(&torn, &std::fs::read(&out).unwrap()[..cut as usize]).unwrap();
    let kept = frames.len() - 1;

    let stats = Command::new(CORVID)
        .args(["log", "stats", "--json"])
        .arg(&torn)
        .output()
        .unwrap();
    assert!(stats.status.success());
    let json: serde_json::Value = serde_json::from_str(
        String::from_utf8_lossy(&stats.stdout)
            .lines()
            .last()
            .unwrap(),
    )
    .unwrap();
    assert_eq!(json["frames"], kept as u64);
    assert_eq!(json["torn_tail"]["offset"], last.offset);
    assert_eq!(json["torn_tail"]["bytes"], 5);

    let csv = dir.join("csv");
    assert_ok(&corvid(&[
        "log".as_ref(),
        "export".as_ref(),
        torn.as_ref(),
        "--csv".as_ref(),
        csv.as_ref(),
    ]));
    let states = frames[..kept]
        .iter()
        .filter(|f| reader.topic(f.topic).unwrap().kind == TopicKind::ArmState)
        .count();
    let text = std::fs::read_to_string(csv.join("arm.right.state.csv")).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert!(
        header.starts_with("seq,stamp_ns,seq,stamp_ns,robot_time,q.0,"),
        "{header}"
    );
    assert_eq!(lines.count(), states);

    let mcap_path = dir.join("run.mcap");
    assert_ok(&corvid(&[
        "log".as_ref(),
        "export".as_ref(),
        torn.as_ref(),
        "--mcap".as_ref(),
        mcap_path.as_ref(),
    ]));
    let bytes = std::fs::read(&mcap_path).unwrap();
    let mut count = 0;
    let mut topics = std::collections::BTreeSet::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        assert_eq!(m.channel.message_encoding, "json");
        let schema = m
            .channel
            .schema
            .as_ref()
            .expect("every channel has its schema");
        assert_eq!(schema.encoding, "jsonschema");
        let _: serde_json::Value = serde_json::from_slice(&schema.data).unwrap();
        let _: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
        topics.insert(m.channel.topic.clone());
        count += 1;
    }
    assert_eq!(count, kept);
    assert!(topics.contains(&format!("{prefix}/arm/right/state")));
}

#[test]
fn bad_logs_give_clear_errors_and_a_non_zero_exit() {
    let dir = tmpdir("bad");
    let garbage = dir.join("garbage.log");
    std::fs::write(&garbage, b"this is not a corvid log at all").unwrap();
    let empty = dir.join("empty.log");
    std::fs::write(&empty, b"").unwrap();
    for (file, want) in [
        (&garbage, "not a corvid log"),
        (&empty, "nothing was recorded"),
        (&dir.join("missing.log"), "No such file"),
    ] {
        let out = Command::new(CORVID)
            .args(["log", "stats"])
            .arg(file)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(err.contains(want), "{err}");
        assert!(!err.contains("panicked"), "{err}");
    }

    // A real log with one flipped byte in the middle: corruption, with the frames before it.
    let prefix = unique_prefix("flip");
    let out = dir.join("flip.log");
    record_then_kill(&prefix, &out, Duration::from_millis(400));
    let frames = LogReader::open(&out).unwrap().read_all().unwrap();
    assert!(frames.len() > 4);
    let mut bytes = std::fs::read(&out).unwrap();
    let victim = &frames[frames.len() / 2];
    bytes[victim.offset as usize + 10] ^= 0x40;
    let flipped = dir.join("flipped.log");
    std::fs::write(&flipped, &bytes).unwrap();

    // The same log as if written by a build with other wire types (its schema hash differs).
    let mut foreign = std::fs::read(&out).unwrap();
    foreign[12..20].copy_from_slice(&0x0123_4567_89ab_cdefu64.to_le_bytes());
    let other = dir.join("other-schema.log");
    std::fs::write(&other, &foreign).unwrap();
    let res = Command::new(CORVID)
        .args(["log", "stats"])
        .arg(&other)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&res.stderr);
    assert_eq!(res.status.code(), Some(1), "{err}");
    assert!(
        err.contains("other wire types") && err.contains("0123456789abcdef"),
        "{err}"
    );
    let out = Command::new(CORVID)
        .args(["log", "stats"])
        .arg(&flipped)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("checksum mismatch"), "{err}");
    assert!(
        err.contains(&format!("{} frames before it are intact", frames.len() / 2)),
        "{err}"
    );
}

#[test]
fn commands_that_are_not_built_say_so_and_exit_2() {
    for args in [
        vec!["demo"],
        vec!["replay", "x.log"],
        vec!["experiments", "--quick"],
        vec!["bench", "loop"],
        vec!["bench", "e2e"],
        vec!["run", "--cell", "deploy/cell.toml"],
    ] {
        let out = Command::new(CORVID).args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("not built yet"), "{args:?}: {err}");
    }
}

#[test]
fn record_refuses_to_overwrite_a_log_and_rejects_a_bad_prefix() {
    let dir = tmpdir("refuse");
    let existing = dir.join("exists.log");
    std::fs::write(&existing, b"precious").unwrap();
    let out = Command::new(CORVID)
        .args([
            "record",
            "--duration",
            "0.1",
            "--bus-prefix",
            &unique_prefix("refuse"),
            "--out",
        ])
        .arg(&existing)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("never overwritten"));
    assert_eq!(std::fs::read(&existing).unwrap(), b"precious");

    let out = Command::new(CORVID)
        .args(["record", "--bus-prefix", "/bad prefix/", "--out"])
        .arg(dir.join("new.log"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("bus prefix"));
}

#[test]
fn bench_bus_prints_a_table_and_json_with_the_promised_keys() {
    let out = Command::new(CORVID)
        .args(["bench", "bus", "--count", "300", "--warmup", "50", "--json"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("iceoryx2") && text.contains("crossbeam") && text.contains("p99.9"));
    let json: serde_json::Value = serde_json::from_str(text.lines().last().unwrap()).unwrap();
    for key in [
        "iceoryx2_p50_ns",
        "udp_p50_ns",
        "crossbeam_p50_ns",
        "iceoryx2_p99_ns",
        "udp_p99_ns",
    ] {
        assert!(json[key].as_u64().unwrap() > 0, "{key}: {json}");
    }
}

#[test]
fn ctrl_c_stops_the_recorder_with_a_clean_synced_log() {
    let dir = tmpdir("sigint");
    let prefix = unique_prefix("sigint");
    let out = dir.join("run.log");
    let topics = Topics::new(&prefix, 1280 * 720).unwrap();
    let bus = IpcBus::open("test-sigint-publisher").unwrap();
    let mut states = bus.publisher(&topics.arm_state(ArmId::Left)).unwrap();
    let mut rec = KillOnDrop::spawn(
        CORVID,
        &[
            "record",
            "--bus-prefix",
            &prefix,
            "--out",
            out.to_str().unwrap(),
        ],
    );
    wait_for(Duration::from_secs(20), || {
        (states.subscriber_count() > 0).then_some(())
    })
    .expect("the recorder subscribed");
    for _ in 0..200 {
        states.publish(&ArmState::default()).unwrap();
        std::thread::sleep(Duration::from_micros(500));
    }
    // SAFETY: plain syscall on our own child's pid.
    unsafe { libc::kill(rec.pid(), libc::SIGINT) };
    let status = rec.0.wait().unwrap();
    let mut stderr = String::new();
    std::io::Read::read_to_string(rec.0.stderr.as_mut().unwrap(), &mut stderr).unwrap();
    assert!(status.success(), "{stderr}");
    assert!(stderr.contains("200 messages"), "{stderr}");
    let mut reader = LogReader::open(&out).unwrap();
    assert_eq!(reader.read_all().unwrap().len(), 200);
    assert_eq!(reader.torn_tail(), None);
}

#[test]
fn bench_limiter_prints_the_promised_keys() {
    let out = Command::new(CORVID)
        .args([
            "bench", "limiter", "--cases", "5", "--cycles", "500", "--json",
        ])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_str(text.lines().last().unwrap()).unwrap();
    for key in [
        "duration_ratio_p50",
        "duration_ratio_max",
        "max_violation",
        "settle_rate",
        "update_p99_ns",
    ] {
        assert!(json[key].is_number(), "{key}: {json}");
    }
    // The figures themselves, on a handful of cases: optimal and within limits.
    assert!(
        (json["duration_ratio_max"].as_f64().unwrap() - 1.0).abs() < 1e-6,
        "{json}"
    );
    assert!(json["max_violation"].as_f64().unwrap() <= 1e-9, "{json}");
    assert_eq!(json["settle_rate"].as_f64().unwrap(), 1.0, "{json}");
}

#[test]
fn bench_controllers_prints_the_interact_figures() {
    let out = Command::new(CORVID)
        .args(["bench", "controllers", "--cycles", "2000", "--json"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}");
    let json: serde_json::Value = serde_json::from_str(text.lines().last().unwrap()).unwrap();
    assert!(json["interact_p99_ns"].as_u64().unwrap() > 0, "{json}");
    assert_eq!(json["cases"].as_array().unwrap().len(), 3);
}
