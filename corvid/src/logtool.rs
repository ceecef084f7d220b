//! `corvid log stats|export`: read a record log back, for people and for other tools.

use std::collections::{BTreeMap, HashMap, HashSet};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;
use std::process::ExitCode;

use serde_json::{Value, json};
use shm_bus::log::{LogError, LogReader, LogTopic, OwnedFrame, TornTail};

use crate::CmdResult;

/// Per-topic figures of a log.
#[derive(Default)]
struct TopicStats {
    messages: u64,
    bytes: u64,
    first_ns: Option<u64>,
    last_ns: u64,
    last_seq: Option<u64>,
    gaps: u64,
}

/// Reads every frame; on corruption, returns what was read before it and the error.
fn read_frames(
    path: &Path,
    mut each: impl FnMut(&LogTopic, &OwnedFrame) -> Result<(), Box<dyn std::error::Error>>,
) -> Result<(LogReader, Option<LogError>), Box<dyn std::error::Error>> {
    let mut reader = LogReader::open(path)?;
    loop {
        match reader.next_frame() {
            Ok(Some(frame)) => {
                let topic = reader
                    .topic(frame.topic)
                    .expect("the reader checks topic ids")
                    .clone();
                each(&topic, &frame)?;
            }
            Ok(None) => return Ok((reader, None)),
            Err(e) => return Ok((reader, Some(e))),
        }
    }
}

fn torn_text(t: Option<TornTail>) -> String {
    match t {
        None => "clean end".into(),
        Some(t) => format!(
            "torn tail: an incomplete last frame of {} bytes at byte {} (writer killed mid-write); \
             every complete frame was kept",
            t.bytes, t.offset
        ),
    }
}

pub fn stats(path: &Path, as_json: bool) -> CmdResult {
    let mut per: BTreeMap<u16, TopicStats> = BTreeMap::new();
    let (reader, error) = read_frames(path, |_, f| {
        let s = per.entry(f.topic).or_default();
        s.messages += 1;
        s.bytes += f.payload.len() as u64;
        s.first_ns.get_or_insert(f.stamp_ns);
        s.last_ns = f.stamp_ns;
        if let Some(last) = s.last_seq
            && f.seq > last + 1
        {
            s.gaps += f.seq - last - 1;
        }
        s.last_seq = Some(f.seq);
        Ok(())
    })?;
    let header = reader.header();
    let total: u64 = per.values().map(|s| s.messages).sum();
    if as_json {
        let topics: Vec<Value> = per
            .iter()
            .map(|(id, s)| {
                let t = reader.topic(*id).expect("listed");
                json!({
                    "name": t.name, "type": t.kind, "messages": s.messages, "bytes": s.bytes,
                    "first_stamp_ns": s.first_ns, "last_stamp_ns": s.last_ns, "missed": s.gaps,
                })
            })
            .collect();
        let torn = reader
            .torn_tail()
            .map(|t| json!({"offset": t.offset, "bytes": t.bytes}));
        println!(
            "{}",
            json!({
                "cell": header.cell, "schema_hash": format!("{:016x}", reader.schema_hash()),
                "frames": total, "topics": topics, "torn_tail": torn,
                "error": error.as_ref().map(|e| e.to_string()),
            })
        );
    } else {
        println!(
            "log {}  cell {:?}  schema {:016x}  {} frames",
            path.display(),
            header.cell,
            reader.schema_hash(),
            total
        );
        println!(
            "{:<44} {:<22} {:>9} {:>11} {:>9} {:>7}",
            "topic", "type", "messages", "bytes", "rate Hz", "missed"
        );
        for (id, s) in &per {
            let t = reader.topic(*id).expect("listed");
            let span = s.last_ns.saturating_sub(s.first_ns.unwrap_or(0)) as f64 * 1e-9;
            let rate = if span > 0.0 && s.messages > 1 {
                format!("{:.1}", (s.messages - 1) as f64 / span)
            } else {
                "-".into()
            };
            println!(
                "{:<44} {:<22} {:>9} {:>11} {:>9} {:>7}",
                t.name,
                t.kind.type_base_name(),
                s.messages,
                s.bytes,
                rate,
                s.gaps
            );
        }
        println!("{}", torn_text(reader.torn_tail()));
    }
    match error {
        None => Ok(ExitCode::SUCCESS),
        Some(e) => Err(format!("{e} ({total} frames before it are intact)").into()),
    }
}

/// Flattens JSON into `(column, value)` pairs: objects as `a.b`, arrays as `a.0`.
fn flatten(prefix: &str, v: &Value, out: &mut Vec<(String, String)>) {
    let key = |k: &str| {
        if prefix.is_empty() {
            k.to_owned()
        } else {
            format!("{prefix}.{k}")
        }
    };
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                flatten(&key(k), x, out);
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                flatten(&key(&i.to_string()), x, out);
            }
        }
        Value::String(s) => out.push((prefix.to_owned(), csv_quote(s))),
        Value::Null => out.push((prefix.to_owned(), String::new())),
        other => out.push((prefix.to_owned(), other.to_string())),
    }
}

fn csv_quote(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_owned()
    }
}

fn file_stem(topic: &LogTopic, cell_prefix_len: usize) -> String {
    let tail = topic.name.get(cell_prefix_len..).unwrap_or(&topic.name);
    tail.trim_start_matches('/').replace('/', ".")
}

fn common_prefix_len(topics: &[LogTopic]) -> usize {
    let names: Vec<&str> = topics.iter().map(|t| t.name.as_str()).collect();
    let Some(first) = names.first() else { return 0 };
    let mut len = first.len();
    for n in &names[1..] {
        len = len.min(
            first
                .bytes()
                .zip(n.bytes())
                .take_while(|(a, b)| a == b)
                .count(),
        );
    }
    first[..len].rfind('/').map_or(0, |i| i + 1)
}

pub fn export_csv(path: &Path, dir: &Path) -> CmdResult {
    // Pass 1: the columns of every topic (the union over its messages, in order of appearance),
    // because fixed-capacity arrays hold different numbers of elements from message to message.
    let mut columns: HashMap<u16, (Vec<String>, HashSet<String>)> = HashMap::new();
    let (reader, error) = read_frames(path, |t, f| {
        let v = t.kind.decode_json(&f.payload).map_err(|e| {
            format!(
                "frame at byte {}: {} does not decode: {e}",
                f.offset, t.name
            )
        })?;
        let mut flat = Vec::new();
        flatten("", &v, &mut flat);
        let (order, seen) = columns.entry(f.topic).or_default();
        for (k, _) in flat {
            if seen.insert(k.clone()) {
                order.push(k);
            }
        }
        Ok(())
    })?;
    if let Some(e) = error {
        return Err(format!("{e}; nothing exported").into());
    }
    std::fs::create_dir_all(dir)?;
    let prefix_len = common_prefix_len(&reader.header().topics);
    let mut files: HashMap<u16, BufWriter<File>> = HashMap::new();
    for (id, (order, _)) in &columns {
        let t = reader.topic(*id).expect("listed");
        let p = dir.join(format!("{}.csv", file_stem(t, prefix_len)));
        let mut w = BufWriter::new(File::create(&p)?);
        writeln!(w, "seq,stamp_ns,{}", order.join(","))?;
        files.insert(*id, w);
    }
    // Pass 2: the rows.
    let mut rows = 0u64;
    read_frames(path, |t, f| {
        let v = t.kind.decode_json(&f.payload)?;
        let mut flat = Vec::new();
        flatten("", &v, &mut flat);
        let values: HashMap<String, String> = flat.into_iter().collect();
        let (order, _) = &columns[&f.topic];
        let w = files.get_mut(&f.topic).expect("opened");
        write!(w, "{},{}", f.seq, f.stamp_ns)?;
        for k in order {
            write!(w, ",{}", values.get(k).map_or("", String::as_str))?;
        }
        writeln!(w)?;
        rows += 1;
        Ok(())
    })?;
    for (_, mut w) in files {
        w.flush()?;
    }
    eprintln!(
        "corvid log export: {rows} rows in {} CSV files under {} ({})",
        columns.len(),
        dir.display(),
        torn_text(reader.torn_tail())
    );
    Ok(ExitCode::SUCCESS)
}

pub fn export_mcap(path: &Path, out: &Path) -> CmdResult {
    let reader = LogReader::open(path)?;
    let header = reader.header().clone();
    drop(reader);
    let file = BufWriter::new(
        std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(out)
            .map_err(|e| format!("cannot create {}: {e}", out.display()))?,
    );
    let mut w = mcap::WriteOptions::new()
        .compression(None)
        .profile("")
        .create(file)?;
    let mut schema_ids: HashMap<&'static str, u16> = HashMap::new();
    let mut channel_ids: HashMap<u16, u16> = HashMap::new();
    for t in &header.topics {
        let name = t.kind.type_base_name();
        let schema_id = match schema_ids.get(name) {
            Some(id) => *id,
            None => {
                let schema = serde_json::to_vec(&t.kind.json_schema())?;
                let id = w.add_schema(name, "jsonschema", &schema)?;
                schema_ids.insert(name, id);
                id
            }
        };
        let metadata = BTreeMap::from([("corvid_type".to_string(), t.type_name.clone())]);
        channel_ids.insert(t.id, w.add_channel(schema_id, &t.name, "json", &metadata)?);
    }
    // Stamps are CLOCK_MONOTONIC; MCAP viewers expect wall time for log_time. The log's creation
    // time anchors the first frame; publish_time keeps the monotonic stamp as it was.
    let mut offset: Option<i128> = None;
    let mut count = 0u64;
    let (reader, error) = read_frames(path, |t, f| {
        let v = t.kind.decode_json(&f.payload)?;
        let off = *offset.get_or_insert(header.created_unix_ns as i128 - f.stamp_ns as i128);
        let log_time = (f.stamp_ns as i128 + off).max(0) as u64;
        w.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id: channel_ids[&f.topic],
                sequence: f.seq as u32,
                log_time,
                publish_time: f.stamp_ns,
            },
            &serde_json::to_vec(&v)?,
        )?;
        count += 1;
        Ok(())
    })?;
    w.finish()?;
    if let Some(e) = error {
        return Err(format!("{e}; the MCAP file holds the {count} frames before it").into());
    }
    eprintln!(
        "corvid log export: {count} messages on {} channels into {} ({})",
        channel_ids.len(),
        out.display(),
        torn_text(reader.torn_tail())
    );
    Ok(ExitCode::SUCCESS)
}
