//! The RTDE side of the simulated controller: one thread per connection.
//!
//! What it reproduces of a real controller: protocol version 2; per-connection recipe numbering
//! (outputs and inputs each 1, 2, 3… in setup order); `NOT_FOUND` for unknown names, `IN_USE`
//! for inputs another connection owns (released when it disconnects); trailing commas; the
//! 2048-byte name-list limit; output decimation `floor(control_hz / f)`; inputs accepted before
//! start. A malformed package gets a text message and the connection is closed.

use std::io::{ErrorKind, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::Duration;

use arm_driver::rtde::codec::{HEADER, MAX_NAMES};
use arm_driver::rtde::{
    CodecError, Direction, FieldDirection, Package, PackageType, Recipe, ValueType, Writer, decode,
    lookup,
};

use super::Shared;
use super::robot::{InputField, OutputField, input_field, output_field};

pub(crate) fn accept_loop(shared: &Arc<Shared>, listener: TcpListener) {
    let mut next_id = 0u64;
    let mut handles = Vec::new();
    while !shared.stop.load(Ordering::SeqCst) {
        match listener.accept() {
            Ok((stream, _)) => {
                next_id += 1;
                let (s, id) = (shared.clone(), next_id);
                handles.push(std::thread::spawn(move || {
                    let mut c = Connection::new(id, stream, s);
                    c.run();
                    c.release_inputs();
                }));
            }
            Err(e) if e.kind() == ErrorKind::WouldBlock => {
                std::thread::sleep(Duration::from_millis(5));
            }
            Err(_) => std::thread::sleep(Duration::from_millis(5)),
        }
        handles.retain(|h| !h.is_finished());
    }
    for h in handles {
        let _ = h.join();
    }
}

struct OutputSetup {
    recipe: Recipe,
    fields: Vec<(OutputField, ValueType)>,
    decimation: u64,
}

struct InputSetup {
    recipe: Recipe,
    fields: Vec<InputField>,
}

/// One client's session. Generic over the stream so its package handling can be driven without
/// a socket (the fuzz test).
pub(crate) struct Connection<S: Write> {
    id: u64,
    stream: S,
    shared: Arc<Shared>,
    rx: Vec<u8>,
    tx: Vec<u8>,
    outputs: Vec<OutputSetup>,
    inputs: Vec<InputSetup>,
    version_ok: bool,
    started: bool,
    last_tick: u64,
    generation: u64,
    message_seen: u64,
}

impl Connection<TcpStream> {
    fn run(&mut self) {
        if self.stream.set_nonblocking(true).is_err() {
            return;
        }
        let _ = self.stream.set_nodelay(true);
        let mut chunk = [0u8; 4096];
        self.generation = self.shared.generation.load(Ordering::SeqCst);
        self.last_tick = *self.shared.tick.lock().expect("tick lock");
        self.message_seen = self.shared.message.lock().expect("message lock").0;
        while !self.shared.stop.load(Ordering::SeqCst) {
            if self.shared.generation.load(Ordering::SeqCst) != self.generation {
                return; // fault injection: the link drops
            }
            // Take in what arrived.
            loop {
                match self.stream.read(&mut chunk) {
                    Ok(0) => return, // the client closed
                    Ok(n) => self.rx.extend_from_slice(&chunk[..n]),
                    Err(e) if e.kind() == ErrorKind::WouldBlock => break,
                    Err(e) if e.kind() == ErrorKind::Interrupted => {}
                    Err(_) => return,
                }
            }
            if !self.process() {
                return;
            }
            // Controller messages (a refused program, …) reach every client once.
            let (n, level, text) = self.shared.message.lock().expect("message lock").clone();
            if n != self.message_seen {
                self.message_seen = n;
                self.text(text.as_bytes(), level);
            }
            // Wait for the robot's next tick, then stream.
            let tick = {
                let guard = self.shared.tick.lock().expect("tick lock");
                let (guard, _) = self
                    .shared
                    .ticked
                    .wait_timeout_while(guard, Duration::from_millis(2), |t| *t == self.last_tick)
                    .expect("tick lock");
                *guard
            };
            if tick != self.last_tick {
                let prev = self.last_tick;
                self.last_tick = tick;
                if self.started && !self.stream_data(prev, tick) {
                    return;
                }
            }
        }
    }
}

impl<S: Write> Connection<S> {
    pub(crate) fn new(id: u64, stream: S, shared: Arc<Shared>) -> Connection<S> {
        Connection {
            id,
            stream,
            shared,
            rx: Vec::with_capacity(8192),
            tx: vec![0u8; 8192],
            outputs: Vec::new(),
            inputs: Vec::new(),
            version_ok: false,
            started: false,
            last_tick: 0,
            generation: 0,
            message_seen: 0,
        }
    }

    /// Feeds bytes as if they arrived from the client and handles them; `false` closes.
    #[cfg(test)]
    pub(crate) fn feed(&mut self, bytes: &[u8]) -> bool {
        self.rx.extend_from_slice(bytes);
        self.process()
    }

    /// Handles every complete package; `false` closes the connection.
    fn process(&mut self) -> bool {
        let mut used = 0;
        loop {
            let rx = std::mem::take(&mut self.rx);
            let step = match decode(&rx[used..], Direction::FromClient) {
                Ok((pkg, n)) => {
                    let ok = self.handle(pkg);
                    used += n;
                    Some(ok)
                }
                Err(CodecError::Incomplete { .. }) => None,
                Err(e) => {
                    let msg = format!("corvid-sim: malformed package: {e}");
                    self.text(msg.as_bytes(), 1);
                    Some(false)
                }
            };
            self.rx = rx;
            match step {
                Some(true) => continue,
                Some(false) => return false,
                None => break,
            }
        }
        self.rx.drain(..used);
        true
    }

    fn reply(
        &mut self,
        ty: PackageType,
        fill: impl FnOnce(&mut Writer<'_>) -> Result<(), CodecError>,
    ) -> bool {
        let mut tx = std::mem::take(&mut self.tx);
        let ok = match Writer::new(&mut tx, ty) {
            Ok(mut w) => {
                fill(&mut w).is_ok() && {
                    let bytes = w.finish();
                    send_all(&mut self.stream, bytes)
                }
            }
            Err(_) => false,
        };
        self.tx = tx;
        ok
    }

    fn text(&mut self, msg: &[u8], level: u8) {
        let _ = self.reply(PackageType::TextMessage, |w| {
            w.text(msg, b"corvid-sim", level)?;
            Ok(())
        });
    }

    fn handle(&mut self, pkg: Package<'_>) -> bool {
        match pkg {
            Package::RequestProtocolVersion(v) => {
                self.version_ok = v == 2;
                let ok = self.version_ok;
                self.reply(PackageType::RequestProtocolVersion, |w| {
                    w.u8(ok as u8)?;
                    Ok(())
                })
            }
            Package::GetUrcontrolVersion => {
                let [a, b, c, d] = self.shared.persona.version();
                self.reply(PackageType::GetUrcontrolVersion, |w| {
                    w.u32(a)?.u32(b)?.u32(c)?.u32(d)?;
                    Ok(())
                })
            }
            Package::SetupOutputs { frequency, names } => self.setup_outputs(frequency, names),
            Package::SetupInputs { names } => self.setup_inputs(names),
            Package::Start => {
                self.started = !self.outputs.is_empty();
                let ok = self.started;
                self.reply(PackageType::Start, |w| {
                    w.u8(ok as u8)?;
                    Ok(())
                })
            }
            Package::Pause => {
                self.started = false;
                self.reply(PackageType::Pause, |w| {
                    w.u8(1)?;
                    Ok(())
                })
            }
            Package::Data { recipe, payload } => {
                self.apply_inputs(recipe, payload);
                true
            }
            Package::TextMessage { .. } => true,
            // Replies never come from a client: decode() cannot produce these from it.
            _ => true,
        }
    }

    fn setup_outputs(&mut self, frequency: f64, names: &[u8]) -> bool {
        let hz = self.shared.persona.control_hz() as f64;
        let mut types = String::new();
        let mut fields = Vec::new();
        let mut ok = names.len() <= MAX_NAMES && frequency.is_finite() && frequency > 0.0;
        for name in names.split(|&b| b == b',').filter(|n| !n.is_empty()) {
            let name = String::from_utf8_lossy(name);
            if !types.is_empty() {
                types.push(',');
            }
            match lookup(&name) {
                Some((t, FieldDirection::Output | FieldDirection::Both)) => {
                    types.push_str(t.name());
                    fields.push((output_field(&name), t));
                }
                _ => {
                    types.push_str("NOT_FOUND");
                    ok = false;
                }
            }
        }
        let recipe_types: Vec<ValueType> = fields.iter().map(|f| f.1).collect();
        let id = if ok && !fields.is_empty() {
            match Recipe::new(self.outputs.len() as u8 + 1, &recipe_types) {
                Ok(recipe) => {
                    let decimation = ((hz / frequency.min(hz)).floor() as u64).max(1);
                    self.outputs.push(OutputSetup {
                        recipe,
                        fields,
                        decimation,
                    });
                    self.outputs.len() as u8
                }
                Err(_) => 0,
            }
        } else {
            0
        };
        if names.len() > MAX_NAMES {
            self.text(b"output setup: the name list exceeds 2048 bytes", 1);
        }
        self.reply(PackageType::SetupOutputs, |w| {
            w.u8(id)?.bytes(types.as_bytes())?;
            Ok(())
        })
    }

    fn setup_inputs(&mut self, names: &[u8]) -> bool {
        let mut types = String::new();
        let mut fields = Vec::new();
        let mut taken = Vec::new();
        let mut ok = names.len() <= MAX_NAMES;
        {
            let owners = self.shared.input_owners.lock().expect("owners lock");
            for name in names.split(|&b| b == b',').filter(|n| !n.is_empty()) {
                let name = String::from_utf8_lossy(name).into_owned();
                if !types.is_empty() {
                    types.push(',');
                }
                let in_use = owners.iter().any(|(n, o)| *n == name && *o != self.id);
                match lookup(&name) {
                    Some((_, FieldDirection::Output)) | None => {
                        types.push_str("NOT_FOUND");
                        ok = false;
                    }
                    Some(_) if in_use => {
                        types.push_str("IN_USE");
                        ok = false;
                    }
                    Some((t, _)) => {
                        types.push_str(t.name());
                        fields.push((input_field(&name), t));
                        taken.push(name);
                    }
                }
            }
        }
        let recipe_types: Vec<ValueType> = fields.iter().map(|f| f.1).collect();
        let id = if ok && !fields.is_empty() {
            match Recipe::new(self.inputs.len() as u8 + 1, &recipe_types) {
                Ok(recipe) => {
                    self.inputs.push(InputSetup {
                        recipe,
                        fields: fields.into_iter().map(|f| f.0).collect(),
                    });
                    let mut owners = self.shared.input_owners.lock().expect("owners lock");
                    for n in taken {
                        if !owners.iter().any(|(o, _)| *o == n) {
                            owners.push((n, self.id));
                        }
                    }
                    self.inputs.len() as u8
                }
                Err(_) => 0,
            }
        } else {
            0
        };
        self.reply(PackageType::SetupInputs, |w| {
            w.u8(id)?.bytes(types.as_bytes())?;
            Ok(())
        })
    }

    fn apply_inputs(&mut self, recipe: u8, payload: &[u8]) {
        let Some(setup) = recipe
            .checked_sub(1)
            .and_then(|i| self.inputs.get(i as usize))
        else {
            return;
        };
        if setup.recipe.check(recipe, payload).is_err() {
            return;
        }
        // Masks first: a masked output takes the mask sent in the same package.
        let (mut std_mask, mut tool_mask) = (0xffu8, 0xffu8);
        for (i, f) in setup.fields.iter().enumerate() {
            match (f, setup.recipe.get(payload, i)) {
                (InputField::StandardMask, Some(arm_driver::rtde::Value::U8(m))) => std_mask = m,
                (InputField::ToolMask, Some(arm_driver::rtde::Value::U8(m))) => tool_mask = m,
                _ => {}
            }
        }
        let mut robot = self.shared.robot.lock().expect("robot lock");
        for (i, f) in setup.fields.iter().enumerate() {
            let field = match *f {
                InputField::StandardOut { .. } => InputField::StandardOut { mask: std_mask },
                InputField::ToolOut { .. } => InputField::ToolOut { mask: tool_mask },
                other => other,
            };
            if let Some(v) = setup.recipe.get(payload, i) {
                robot.input(&field, &v);
            }
        }
    }

    /// Sends the data package of every output recipe for every tick in (prev, tick] it is due
    /// at, from the robot's state at that tick.
    fn stream_data(&mut self, prev: u64, tick: u64) -> bool {
        let mut tx = std::mem::take(&mut self.tx);
        let mut ok = true;
        // Usually one tick; ticks older than the history are lost, as a real link would lose them.
        let due: Vec<(u64, super::RobotState)> = self
            .shared
            .history
            .lock()
            .expect("history lock")
            .iter()
            .filter(|(n, _)| *n > prev && *n <= tick)
            .cloned()
            .collect();
        'ticks: for (t, robot) in &due {
            let t = *t;
            for out in &self.outputs {
                if t % out.decimation != 0 {
                    continue;
                }
                let size = HEADER + 1 + out.recipe.payload_size();
                if tx.len() < size {
                    tx.resize(size, 0);
                }
                {
                    let payload = &mut tx[HEADER + 1..size];
                    for (i, (field, ty)) in out.fields.iter().enumerate() {
                        out.recipe.set(payload, i, &robot.output(field, *ty));
                    }
                }
                tx[..2].copy_from_slice(&(size as u16).to_be_bytes());
                tx[2] = PackageType::DataPackage.byte();
                tx[3] = out.recipe.id;
                let latency = self.shared.latency_us.load(Ordering::SeqCst);
                if latency > 0 {
                    std::thread::sleep(Duration::from_micros(latency)); // a slow link
                }
                if !send_all(&mut self.stream, &tx[..size]) {
                    ok = false;
                    break 'ticks;
                }
            }
        }
        self.tx = tx;
        ok
    }

    pub(crate) fn release_inputs(&self) {
        let mut owners = self.shared.input_owners.lock().expect("owners lock");
        owners.retain(|(_, o)| *o != self.id);
    }
}

/// Writes everything on a non-blocking socket, waiting briefly when the client's window is full.
fn send_all(stream: &mut impl Write, mut bytes: &[u8]) -> bool {
    let mut spins = 0;
    while !bytes.is_empty() {
        match stream.write(bytes) {
            Ok(0) => return false,
            Ok(n) => bytes = &bytes[n..],
            Err(e) if e.kind() == ErrorKind::WouldBlock => {
                spins += 1;
                if spins > 2000 {
                    return false; // the client stopped reading for seconds: drop it
                }
                std::thread::sleep(Duration::from_micros(500));
            }
            Err(e) if e.kind() == ErrorKind::Interrupted => {}
            Err(_) => return false,
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::{Persona, RobotState};
    use std::collections::VecDeque;
    use std::sync::atomic::{AtomicBool, AtomicU64};
    use std::sync::{Condvar, Mutex};

    fn shared() -> Arc<Shared> {
        Arc::new(Shared {
            persona: Persona::Ur3e,
            robot: Mutex::new(RobotState::new(Persona::Ur3e)),
            tick: Mutex::new(0),
            ticked: Condvar::new(),
            stop: AtomicBool::new(false),
            input_owners: Mutex::new(Vec::new()),
            history: Mutex::new(VecDeque::new()),
            generation: AtomicU64::new(0),
            latency_us: AtomicU64::new(0),
            clock_ppm: AtomicU64::new(1_000_000),
            message: Mutex::new((0, 3, String::new())),
        })
    }

    fn package(ty: PackageType, body: &[u8]) -> Vec<u8> {
        let mut b = vec![0u8; 3 + body.len()];
        let mut w = Writer::new(&mut b, ty).unwrap();
        w.bytes(body).unwrap();
        w.finish().to_vec()
    }

    #[test]
    fn random_and_mutated_client_streams_never_panic_the_server() {
        let shared = shared();
        // A valid session to mutate: version, outputs, inputs, an input package, start.
        let mut session = package(PackageType::RequestProtocolVersion, &2u16.to_be_bytes());
        let mut out = 500.0f64.to_be_bytes().to_vec();
        out.extend_from_slice(b"timestamp,actual_q,input_int_register_24,");
        session.extend(package(PackageType::SetupOutputs, &out));
        session.extend(package(
            PackageType::SetupInputs,
            b"input_int_register_24,tool_digital_output_mask,tool_digital_output",
        ));
        session.extend(package(PackageType::DataPackage, &[1, 0, 0, 0, 5, 1, 1]));
        session.extend(package(PackageType::Start, &[]));
        let mut rng = rt_core::rng::SplitMix64::new(77);
        let (mut closed, mut kept) = (0, 0);
        for i in 0..100_000u32 {
            let mut bytes = if i % 2 == 0 {
                let n = (rng.next_u64() % 256) as usize;
                (0..n).map(|_| rng.next_u64() as u8).collect::<Vec<u8>>()
            } else {
                let mut b = session.clone();
                for _ in 0..1 + rng.next_u64() % 6 {
                    let at = (rng.next_u64() as usize) % b.len();
                    b[at] = rng.next_u64() as u8;
                }
                b
            };
            if i % 7 == 0 {
                bytes.truncate((rng.next_u64() as usize) % (bytes.len() + 1));
            }
            let mut conn = Connection::new(i as u64 + 1, Vec::<u8>::new(), shared.clone());
            // Fed in two chunks, as a socket may deliver them.
            let cut = (rng.next_u64() as usize) % (bytes.len() + 1);
            let alive = conn.feed(&bytes[..cut]) && conn.feed(&bytes[cut..]);
            if alive {
                kept += 1
            } else {
                closed += 1
            }
            // Whatever the server wrote back is a sequence of well-formed packages.
            let mut at = 0;
            while at < conn.stream.len() {
                let (_, n) = decode(&conn.stream[at..], Direction::FromController)
                    .expect("the server only writes well-formed packages");
                at += n;
            }
            conn.release_inputs();
        }
        assert!(closed > 1000 && kept > 1000, "closed {closed}, kept {kept}");
        assert!(shared.input_owners.lock().unwrap().is_empty());
    }
}
