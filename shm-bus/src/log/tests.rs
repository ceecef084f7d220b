use std::path::PathBuf;

use super::*;

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("corvid-log-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    let _ = std::fs::remove_file(&p);
    p
}

fn header() -> LogHeader {
    LogHeader {
        cell: "test".into(),
        created_unix_ns: 1,
        topics: vec![LogTopic {
            id: 0,
            name: "corvid/test/arm/right/state".into(),
            kind: TopicKind::ArmState,
            type_name: TopicKind::ArmState.type_name().into(),
        }],
    }
}

fn state(seq: u64) -> ArmState {
    ArmState {
        seq,
        stamp_ns: 1000 + seq,
        robot_time: seq as f64 * 0.002,
        q: [seq as f64; 6],
        ..Default::default()
    }
}

/// Writes `n` ArmState frames; returns the file and each frame's end offset.
fn write_log(name: &str, n: u64) -> (PathBuf, Vec<u64>) {
    let p = tmp(name);
    let mut w = LogWriter::create(&p, &header()).unwrap();
    let mut ends = Vec::new();
    for i in 1..=n {
        w.append(0, &state(i)).unwrap();
        w.flush().unwrap();
        ends.push(w.bytes_written());
    }
    (p, ends)
}

#[test]
fn round_trip() {
    let (p, _) = write_log("round.log", 5);
    let mut r = LogReader::open(&p).unwrap();
    assert_eq!(r.header(), &header());
    let frames = r.read_all().unwrap();
    assert_eq!(frames.len(), 5);
    for (i, f) in frames.iter().enumerate() {
        assert_eq!(f.decode::<ArmState>().unwrap(), state(i as u64 + 1));
    }
    assert_eq!(r.torn_tail(), None);
}

#[test]
fn a_tail_torn_at_any_byte_keeps_every_complete_frame() {
    let (p, ends) = write_log("torn.log", 4);
    let full = std::fs::read(&p).unwrap();
    let last_start = ends[2];
    for cut in last_start + 1..ends[3] {
        let q = tmp("torn-cut.log");
        std::fs::write(&q, &full[..cut as usize]).unwrap();
        let mut r = LogReader::open(&q).unwrap();
        let frames = r.read_all().unwrap();
        assert_eq!(frames.len(), 3, "cut at {cut}");
        assert_eq!(frames[2].decode::<ArmState>().unwrap(), state(3));
        assert_eq!(
            r.torn_tail(),
            Some(TornTail {
                offset: last_start,
                bytes: cut - last_start
            })
        );
    }
}

#[test]
fn a_header_cut_short_or_foreign_is_a_clear_error() {
    let (p, ends) = write_log("head.log", 1);
    let full = std::fs::read(&p).unwrap();
    let header_end = ends[0] as usize - (full.len() - ends[0] as usize);
    let _ = header_end;
    let q = tmp("head-cut.log");
    for cut in [0usize, 4, 8, 20, FIXED_HEADER_LEN, FIXED_HEADER_LEN + 3] {
        std::fs::write(&q, &full[..cut]).unwrap();
        let e = LogReader::open(&q).err().expect("must fail");
        assert!(matches!(e, LogError::TruncatedHeader { .. }), "{cut}: {e}");
        assert!(e.to_string().contains("nothing was recorded"));
    }
    std::fs::write(&q, b"GARBAGE!GARBAGE!GARBAGE!GARBAGE!").unwrap();
    assert!(matches!(LogReader::open(&q), Err(LogError::BadMagic)));

    let mut other = full.clone();
    other[12] ^= 0xff; // schema hash
    std::fs::write(&q, &other).unwrap();
    let e = LogReader::open(&q).err().unwrap();
    assert!(matches!(e, LogError::SchemaMismatch { .. }), "{e}");
    assert!(e.to_string().contains("other wire types"));
    assert!(LogReader::open_any_schema(&q).is_ok());

    let mut version = full.clone();
    version[8] = 99;
    std::fs::write(&q, &version).unwrap();
    assert!(matches!(
        LogReader::open(&q),
        Err(LogError::UnsupportedVersion { found: 99 })
    ));

    let mut body = full.clone();
    body[FIXED_HEADER_LEN + 1] ^= 0x55;
    std::fs::write(&q, &body).unwrap();
    assert!(matches!(
        LogReader::open(&q),
        Err(LogError::CorruptHeader(_))
    ));
}

#[test]
fn a_bad_checksum_or_length_is_corruption_not_a_torn_tail() {
    let (p, ends) = write_log("crc.log", 3);
    let full = std::fs::read(&p).unwrap();
    let q = tmp("crc-bad.log");

    let mut flipped = full.clone();
    flipped[ends[0] as usize + 12] ^= 0x01; // inside frame 1's body
    std::fs::write(&q, &flipped).unwrap();
    let mut r = LogReader::open(&q).unwrap();
    assert!(r.next_frame().unwrap().is_some()); // frame 0 is fine
    let e = r.next_frame().unwrap_err();
    assert!(
        matches!(e, LogError::BadChecksum { index: 1, offset } if offset == ends[0]),
        "{e}"
    );
    assert!(
        r.next_frame().unwrap().is_none(),
        "reading stops after an error"
    );

    let mut len = full.clone();
    len[ends[0] as usize..ends[0] as usize + 4].copy_from_slice(&u32::MAX.to_le_bytes());
    std::fs::write(&q, &len).unwrap();
    let mut r = LogReader::open(&q).unwrap();
    r.next_frame().unwrap();
    assert!(matches!(
        r.next_frame(),
        Err(LogError::BadLength { index: 1, .. })
    ));
}

#[test]
fn a_payload_of_another_type_is_an_error_naming_the_type() {
    let p = tmp("payload.log");
    let mut w = LogWriter::create(&p, &header()).unwrap();
    w.append_raw(0, 1, 1, &[0xff, 0xff, 0xff]).unwrap();
    drop(w);
    let mut r = LogReader::open(&p).unwrap();
    let f = r.next_frame().unwrap().unwrap();
    let e = f.decode::<ArmState>().unwrap_err().to_string();
    assert!(e.contains("corvid.ArmState"), "{e}");
}

#[test]
fn logs_are_never_overwritten() {
    let (p, _) = write_log("exists.log", 1);
    assert!(matches!(
        LogWriter::create(&p, &header()),
        Err(LogError::Exists(_))
    ));
}
