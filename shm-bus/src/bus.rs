//! Typed publish/subscribe and request/response over iceoryx2.
//!
//! [`Bus<ipc::Service>`](IpcBus) connects processes through shared memory;
//! [`Bus<local::Service>`](LocalBus) does the same inside one process (deterministic unit tests).
//!
//! The hard loop reads with [`Subscriber::latest`]: it drains whatever arrived, keeps only the
//! newest sample, never blocks and never allocates. The wrong way and the right way:
//!
//! ```text
//! while let Some(s) = sub.recv()? { handle(s) }   // wrong in the loop: a burst costs a burst
//! if let Some(scene) = sub.latest()? { ... }      // right: O(pending) cheap drops, one copy
//! ```
//!
//! Opening a [`Bus`] first removes the shared-memory leftovers of dead processes (a `kill -9`, a
//! crash), so a restart after a crash needs no manual clean-up.

use core::fmt;
use core::marker::PhantomData;
use std::time::{Duration, Instant};

use iceoryx2::node::NodeView as _;
use iceoryx2::prelude::*;

use crate::clock::monotonic_ns;
use crate::topics::{FrameTopic, ServiceTopic, Topic};
use crate::wire::{FrameHeader, Message};

/// The bus between processes (shared memory).
pub type IpcBus = Bus<ipc::Service>;
/// The bus inside one process.
pub type LocalBus = Bus<local::Service>;

/// What went wrong on the bus. Errors of the per-cycle path (`Receive`, `Send`, `Loan`) carry
/// only iceoryx2's small error values: creating and formatting them allocates nothing.
#[derive(Debug)]
pub enum BusError {
    /// A service, node or prefix name is not acceptable.
    InvalidName {
        /// The name.
        name: String,
        /// Why.
        reason: &'static str,
    },
    /// The service exists with another payload type or layout: the two processes were built from
    /// different wire types.
    IncompatibleType {
        /// Service name.
        service: String,
        /// This process's full type name (`corvid.ArmState@<layout id>`).
        type_name: &'static str,
    },
    /// The service exists with a different QoS or messaging pattern, or cannot be opened.
    Open {
        /// Service name.
        service: String,
        /// iceoryx2's reason.
        detail: String,
    },
    /// A port (publisher, subscriber, client, server) could not be created.
    Port {
        /// Service name.
        service: String,
        /// iceoryx2's reason.
        detail: String,
    },
    /// The node could not be created.
    Node(String),
    /// Receiving failed.
    Receive(iceoryx2::port::ReceiveError),
    /// Sending failed.
    Send(iceoryx2::port::SendError),
    /// Loaning a sample failed.
    Loan(iceoryx2::port::LoanError),
    /// A frame is larger than the topic's maximum.
    FrameTooLarge {
        /// Bytes offered.
        len: usize,
        /// Bytes allowed.
        max: usize,
    },
    /// A request got no reply in time.
    Timeout {
        /// Service name.
        service: String,
        /// How long it waited.
        waited: Duration,
    },
    /// A request-response call failed.
    Request(String),
}

impl fmt::Display for BusError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BusError::InvalidName { name, reason } => write!(f, "invalid name {name:?}: {reason}"),
            BusError::IncompatibleType { service, type_name } => write!(
                f,
                "service {service:?} carries another layout than this process's {type_name} \
                 (the processes were built from different wire types; rebuild both, or use \
                 another bus prefix)"
            ),
            BusError::Open { service, detail } => {
                write!(f, "cannot open service {service:?}: {detail}")
            }
            BusError::Port { service, detail } => {
                write!(f, "cannot create a port on {service:?}: {detail}")
            }
            BusError::Node(d) => write!(f, "cannot create the bus node: {d}"),
            BusError::Receive(e) => write!(f, "receive failed: {e:?}"),
            BusError::Send(e) => write!(f, "send failed: {e:?}"),
            BusError::Loan(e) => write!(f, "loan failed: {e:?}"),
            BusError::FrameTooLarge { len, max } => {
                write!(f, "frame of {len} bytes exceeds the topic's {max}")
            }
            BusError::Timeout { service, waited } => {
                write!(f, "no reply on {service:?} within {waited:?}")
            }
            BusError::Request(d) => write!(f, "request failed: {d}"),
        }
    }
}

impl std::error::Error for BusError {}

/// A node that died without cleaning up (found by [`dead_nodes`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DeadNode {
    /// Its process id.
    pub pid: i32,
    /// Its node name.
    pub name: String,
}

/// The result of a dead-node clean-up.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Cleanup {
    /// Dead nodes whose resources were removed.
    pub removed: u64,
    /// Dead nodes that could not be removed (permissions, or another process is at it).
    pub failed: u64,
}

/// Lists nodes whose process is gone but whose shared memory is still there.
pub fn dead_nodes<S: iceoryx2::service::Service>() -> Result<Vec<DeadNode>, BusError> {
    let mut dead = Vec::new();
    Node::<S>::list(Config::global_config(), |state| {
        if let NodeState::Dead(view) = &state {
            let (pid, name) = match view.details() {
                Some(d) => (d.process_id().value(), d.name().as_str().to_owned()),
                None => (-1, String::new()),
            };
            dead.push(DeadNode { pid, name });
        }
        CallbackProgression::Continue
    })
    .map_err(|e| BusError::Node(format!("{e:?}")))?;
    Ok(dead)
}

/// One process's (or one test's) connection to the bus: an iceoryx2 node.
pub struct Bus<S: iceoryx2::service::Service> {
    node: Node<S>,
    last_cleanup: Cleanup,
}

impl<S: iceoryx2::service::Service> fmt::Debug for Bus<S> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Bus")
            .field("node", &self.node.name().as_str())
            .finish()
    }
}

/// Maps an iceoryx2 port-creation error to [`BusError::Port`] on `service`.
fn port_error<E: fmt::Debug>(service: &str) -> impl FnOnce(E) -> BusError + '_ {
    move |e| BusError::Port {
        service: service.to_owned(),
        detail: format!("{e:?}"),
    }
}

/// Maps an iceoryx2 service-open error to [`BusError::Open`] on `service`.
fn open_error<E: fmt::Debug>(service: &str) -> impl FnOnce(E) -> BusError + '_ {
    move |e| BusError::Open {
        service: service.to_owned(),
        detail: format!("{e:?}"),
    }
}

fn service_name(name: &str) -> Result<ServiceName, BusError> {
    ServiceName::new(name).map_err(|_| BusError::InvalidName {
        name: name.to_owned(),
        reason: "not a valid iceoryx2 service name",
    })
}

impl<S: iceoryx2::service::Service> Bus<S> {
    /// Opens the bus as node `name`, after removing the resources of dead nodes.
    ///
    /// iceoryx2's default configuration also removes dead nodes when a node is created
    /// (`global.node.cleanup_dead_nodes_on_creation`); corvid does it explicitly as well, so that a
    /// site's iceoryx2 config file cannot turn it off, and so that [`Bus::startup_cleanup`] can
    /// say what was removed.
    ///
    /// Signals are left to the process (iceoryx2's own SIGINT/SIGTERM handler is off), so a
    /// program decides itself how it stops.
    pub fn open(name: &str) -> Result<Bus<S>, BusError> {
        init_logging();
        let node_name = NodeName::new(name).map_err(|_| BusError::InvalidName {
            name: name.to_owned(),
            reason: "not a valid iceoryx2 node name",
        })?;
        let node = NodeBuilder::new()
            .name(&node_name)
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<S>()
            .map_err(|e| BusError::Node(format!("{e:?}")))?;
        let mut bus = Bus {
            node,
            last_cleanup: Cleanup::default(),
        };
        bus.last_cleanup = bus.cleanup_dead_nodes();
        Ok(bus)
    }

    /// What the clean-up at [`Bus::open`] removed.
    pub fn startup_cleanup(&self) -> Cleanup {
        self.last_cleanup
    }

    /// Removes the shared-memory resources of every dead node (and their ports from services).
    /// Not for the hard loop: it walks the node directory.
    pub fn cleanup_dead_nodes(&self) -> Cleanup {
        let s = self.node.try_cleanup_dead_nodes();
        Cleanup {
            removed: s.cleanups,
            failed: s.failed_cleanups,
        }
    }

    /// A publisher on `topic`.
    pub fn publisher<M: Message>(&self, topic: &Topic<M>) -> Result<Publisher<S, M>, BusError> {
        let service = self.open_pubsub(topic)?;
        let port = service
            .publisher_builder()
            .create()
            .map_err(port_error(&topic.name))?;
        Ok(Publisher {
            port,
            service,
            seq: 0,
        })
    }

    /// A subscriber on `topic` with the topic's largest buffer (for the recorder and tools that
    /// want every sample).
    pub fn subscriber<M: Message>(&self, topic: &Topic<M>) -> Result<Subscriber<S, M>, BusError> {
        self.subscriber_with_buffer(topic, topic.qos.max_buffer)
    }

    /// A subscriber with a buffer of `buffer` samples (≤ the topic's `max_buffer`); a hard loop
    /// that only wants the newest value takes a small one.
    pub fn subscriber_with_buffer<M: Message>(
        &self,
        topic: &Topic<M>,
        buffer: usize,
    ) -> Result<Subscriber<S, M>, BusError> {
        let service = self.open_pubsub(topic)?;
        let port = service
            .subscriber_builder()
            .buffer_size(buffer.max(1))
            .create()
            .map_err(port_error(&topic.name))?;
        Ok(Subscriber {
            port,
            service,
            newest: M::default(),
            has_newest: false,
        })
    }

    fn open_pubsub<M: Message>(
        &self,
        topic: &Topic<M>,
    ) -> Result<iceoryx2::service::port_factory::publish_subscribe::PortFactory<S, M, ()>, BusError>
    {
        let q = topic.qos;
        self.node
            .service_builder(&service_name(&topic.name)?)
            .publish_subscribe::<M>()
            .max_publishers(q.max_publishers)
            .max_subscribers(q.max_subscribers)
            .subscriber_max_buffer_size(q.max_buffer)
            .subscriber_max_borrowed_samples(4)
            .history_size(q.history)
            .enable_safe_overflow(q.safe_overflow)
            .open_or_create()
            .map_err(|e| {
                use iceoryx2::service::builder::publish_subscribe::{
                    PublishSubscribeOpenError as O, PublishSubscribeOpenOrCreateError as E,
                };
                match e {
                    E::PublishSubscribeOpenError(O::IncompatibleTypes) => {
                        BusError::IncompatibleType {
                            service: topic.name.clone(),
                            type_name: <M as Message>::type_name(),
                        }
                    }
                    other => BusError::Open {
                        service: topic.name.clone(),
                        detail: format!("{other:?}"),
                    },
                }
            })
    }

    fn open_frames(
        &self,
        topic: &FrameTopic,
    ) -> Result<
        iceoryx2::service::port_factory::publish_subscribe::PortFactory<S, [u8], FrameHeader>,
        BusError,
    > {
        self.node
            .service_builder(&service_name(&topic.name)?)
            .publish_subscribe::<[u8]>()
            .user_header::<FrameHeader>()
            .max_publishers(1)
            .max_subscribers(8)
            .subscriber_max_buffer_size(4)
            .subscriber_max_borrowed_samples(2)
            .history_size(1)
            .enable_safe_overflow(true)
            .open_or_create()
            .map_err(open_error(&topic.name))
    }

    /// The camera publisher (one per cell).
    pub fn frame_publisher(&self, topic: &FrameTopic) -> Result<FramePublisher<S>, BusError> {
        let service = self.open_frames(topic)?;
        let port = service
            .publisher_builder()
            .initial_max_slice_len(topic.max_bytes)
            .allocation_strategy(AllocationStrategy::Static)
            .create()
            .map_err(port_error(&topic.name))?;
        Ok(FramePublisher {
            port,
            max_bytes: topic.max_bytes,
            seq: 0,
        })
    }

    /// A camera subscriber.
    pub fn frame_subscriber(&self, topic: &FrameTopic) -> Result<FrameSubscriber<S>, BusError> {
        let service = self.open_frames(topic)?;
        let port = service
            .subscriber_builder()
            .buffer_size(4)
            .create()
            .map_err(port_error(&topic.name))?;
        Ok(FrameSubscriber { port, service })
    }

    fn open_rr<Req: Message, Rep: Message>(
        &self,
        topic: &ServiceTopic<Req, Rep>,
    ) -> Result<
        iceoryx2::service::port_factory::request_response::PortFactory<S, Req, (), Rep, ()>,
        BusError,
    > {
        self.node
            .service_builder(&service_name(&topic.name)?)
            .request_response::<Req, Rep>()
            .max_clients(8)
            .max_servers(1)
            .max_active_requests_per_client(4)
            .max_response_buffer_size(4)
            .enable_safe_overflow_for_requests(false)
            .open_or_create()
            .map_err(open_error(&topic.name))
    }

    /// A client of a request-response service.
    pub fn client<Req: Message, Rep: Message>(
        &self,
        topic: &ServiceTopic<Req, Rep>,
    ) -> Result<Client<S, Req, Rep>, BusError> {
        let service = self.open_rr(topic)?;
        let port = service
            .client_builder()
            .create()
            .map_err(port_error(&topic.name))?;
        Ok(Client {
            port,
            name: topic.name.clone(),
            seq: 0,
        })
    }

    /// The server of a request-response service.
    pub fn server<Req: Message, Rep: Message>(
        &self,
        topic: &ServiceTopic<Req, Rep>,
    ) -> Result<Server<S, Req, Rep>, BusError> {
        let service = self.open_rr(topic)?;
        let port = service
            .server_builder()
            .create()
            .map_err(port_error(&topic.name))?;
        Ok(Server { port, seq: 0 })
    }
}

fn init_logging() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    // iceoryx2 logs warnings about dead nodes it is cleaning up: routine for corvid, not news.
    ONCE.call_once(|| iceoryx2::prelude::set_log_level_from_env_or(LogLevel::Error));
}

/// A typed publisher: stamps `seq` (consecutive) and `stamp_ns` (monotonic) on every message.
pub struct Publisher<S: iceoryx2::service::Service, M: Message> {
    port: iceoryx2::port::publisher::Publisher<S, M, ()>,
    service: iceoryx2::service::port_factory::publish_subscribe::PortFactory<S, M, ()>,
    seq: u64,
}

impl<S: iceoryx2::service::Service, M: Message> Publisher<S, M> {
    /// Publishes a copy of `msg` with a fresh header; returns the sequence number it got.
    pub fn publish(&mut self, msg: &M) -> Result<u64, BusError> {
        let mut m = *msg;
        self.seq += 1;
        m.set_header(self.seq, monotonic_ns());
        self.send(m)?;
        Ok(self.seq)
    }

    /// Publishes `msg` with the header the caller set (replay, benchmarks).
    pub fn publish_stamped(&mut self, msg: &M) -> Result<(), BusError> {
        self.send(*msg)
    }

    /// Like [`Publisher::publish`], but takes the stamp after the sample is loaned and written,
    /// just before it is handed over (what a benchmark of the hand-over itself wants).
    pub fn publish_stamp_at_send(&mut self, msg: &M) -> Result<u64, BusError> {
        self.seq += 1;
        let sample = self.port.loan_uninit().map_err(BusError::Loan)?;
        let mut sample = sample.write_payload(*msg);
        sample.payload_mut().set_header(self.seq, monotonic_ns());
        sample.send().map_err(BusError::Send)?;
        Ok(self.seq)
    }

    fn send(&self, m: M) -> Result<(), BusError> {
        let sample = self.port.loan_uninit().map_err(BusError::Loan)?;
        sample.write_payload(m).send().map_err(BusError::Send)?;
        Ok(())
    }

    /// Hands the history (the newest value) to subscribers that joined since the last send.
    ///
    /// iceoryx2 delivers history when the publisher acts, not when a subscriber joins: a
    /// publisher of rarely changing state (tool models, the plan) calls this periodically so that
    /// a process started later still gets the value.
    pub fn update_connections(&self) -> Result<(), BusError> {
        use iceoryx2::port::update_connections::UpdateConnections as _;
        self.port
            .update_connections()
            .map_err(|e| BusError::Receive(iceoryx2::port::ReceiveError::ConnectionFailure(e)))
    }

    /// Subscribers connected to the service now (dead ones count until a clean-up).
    pub fn subscriber_count(&self) -> usize {
        self.service.dynamic_config().number_of_subscribers()
    }
}

/// A typed subscriber.
pub struct Subscriber<S: iceoryx2::service::Service, M: Message> {
    port: iceoryx2::port::subscriber::Subscriber<S, M, ()>,
    service: iceoryx2::service::port_factory::publish_subscribe::PortFactory<S, M, ()>,
    newest: M,
    has_newest: bool,
}

impl<S: iceoryx2::service::Service, M: Message> Subscriber<S, M> {
    /// Drains what arrived and returns the newest of it, or `None` if nothing new came.
    /// Never blocks, never allocates; older pending samples are dropped unread.
    pub fn latest(&mut self) -> Result<Option<&M>, BusError> {
        let mut last = None;
        while let Some(sample) = self.port.receive().map_err(BusError::Receive)? {
            last = Some(sample); // the previous sample is released here
        }
        match last {
            Some(sample) => {
                self.newest = *sample.payload();
                self.has_newest = true;
                Ok(Some(&self.newest))
            }
            None => Ok(None),
        }
    }

    /// The newest value ever received (by [`Subscriber::latest`]), fresh or not.
    pub fn newest(&self) -> Option<&M> {
        self.has_newest.then_some(&self.newest)
    }

    /// The next sample in order, copied out (the recorder, tools; not the hard loop).
    pub fn recv(&mut self) -> Result<Option<M>, BusError> {
        Ok(self
            .port
            .receive()
            .map_err(BusError::Receive)?
            .map(|s| *s.payload()))
    }

    /// Publishers of this topic that are alive: removes dead nodes first, so a publisher that
    /// was killed (`kill -9`) stops counting. Not for the hard loop (it walks the node directory).
    pub fn live_publishers(&self, bus: &Bus<S>) -> usize {
        bus.cleanup_dead_nodes();
        self.service.dynamic_config().number_of_publishers()
    }

    /// Waits (polling every millisecond) until a sample arrives; for tests and tools.
    pub fn wait_recv(&mut self, timeout: Duration) -> Result<Option<M>, BusError> {
        let start = Instant::now();
        loop {
            if let Some(m) = self.recv()? {
                return Ok(Some(m));
            }
            if start.elapsed() >= timeout {
                return Ok(None);
            }
            std::thread::sleep(Duration::from_millis(1));
        }
    }
}

/// Publishes camera frames: a [`FrameHeader`] and the pixels, written straight into shared memory.
pub struct FramePublisher<S: iceoryx2::service::Service> {
    port: iceoryx2::port::publisher::Publisher<S, [u8], FrameHeader>,
    max_bytes: usize,
    seq: u64,
}

impl<S: iceoryx2::service::Service> FramePublisher<S> {
    /// Publishes a frame; `fill` writes the `header.data_len()` pixel bytes in place (no copy
    /// through an intermediate buffer). Returns the frame's sequence number.
    pub fn publish_with(
        &mut self,
        mut header: FrameHeader,
        fill: impl FnOnce(&mut [u8]),
    ) -> Result<u64, BusError> {
        let len = header.data_len();
        if len > self.max_bytes {
            return Err(BusError::FrameTooLarge {
                len,
                max: self.max_bytes,
            });
        }
        self.seq += 1;
        header.set_header(self.seq, monotonic_ns());
        let mut sample = self.port.loan_slice_uninit(len).map_err(BusError::Loan)?;
        *sample.user_header_mut() = header;
        let mut sample = sample.write_from_fn(|_| 0u8);
        fill(sample.payload_mut());
        sample.send().map_err(BusError::Send)?;
        Ok(self.seq)
    }

    /// Publishes a frame from a slice of pixels.
    pub fn publish(&mut self, header: FrameHeader, pixels: &[u8]) -> Result<u64, BusError> {
        if pixels.len() != header.data_len() {
            return Err(BusError::FrameTooLarge {
                len: pixels.len(),
                max: header.data_len(),
            });
        }
        self.publish_with(header, |dst| dst.copy_from_slice(pixels))
    }
}

/// Receives camera frames without copying them.
pub struct FrameSubscriber<S: iceoryx2::service::Service> {
    port: iceoryx2::port::subscriber::Subscriber<S, [u8], FrameHeader>,
    service: iceoryx2::service::port_factory::publish_subscribe::PortFactory<S, [u8], FrameHeader>,
}

impl<S: iceoryx2::service::Service> FrameSubscriber<S> {
    /// Drains pending frames and lends the newest to `f` (in shared memory, no copy).
    pub fn latest_with<R>(
        &mut self,
        f: impl FnOnce(&FrameHeader, &[u8]) -> R,
    ) -> Result<Option<R>, BusError> {
        let mut last = None;
        while let Some(sample) = self.port.receive().map_err(BusError::Receive)? {
            last = Some(sample);
        }
        Ok(last.map(|s| f(s.user_header(), s.payload())))
    }

    /// Lends the next frame in order to `f`.
    pub fn recv_with<R>(
        &mut self,
        f: impl FnOnce(&FrameHeader, &[u8]) -> R,
    ) -> Result<Option<R>, BusError> {
        Ok(self
            .port
            .receive()
            .map_err(BusError::Receive)?
            .map(|s| f(s.user_header(), s.payload())))
    }

    /// Live publishers (after a dead-node clean-up).
    pub fn live_publishers(&self, bus: &Bus<S>) -> usize {
        bus.cleanup_dead_nodes();
        self.service.dynamic_config().number_of_publishers()
    }
}

/// The client side of a request-response service.
pub struct Client<S: iceoryx2::service::Service, Req: Message, Rep: Message> {
    port: iceoryx2::port::client::Client<S, Req, (), Rep, ()>,
    name: String,
    seq: u64,
}

/// A request in flight.
pub struct Pending<S: iceoryx2::service::Service, Req: Message, Rep: Message> {
    inner: iceoryx2::pending_response::PendingResponse<S, Req, (), Rep, ()>,
    _m: PhantomData<Rep>,
}

impl<S: iceoryx2::service::Service, Req: Message, Rep: Message> Pending<S, Req, Rep> {
    /// The reply, if it has come.
    pub fn try_reply(&self) -> Result<Option<Rep>, BusError> {
        Ok(self
            .inner
            .receive()
            .map_err(BusError::Receive)?
            .map(|r| *r.payload()))
    }

    /// Servers that saw the request (0: nobody is serving).
    pub fn servers(&self) -> usize {
        self.inner.number_of_server_connections()
    }
}

impl<S: iceoryx2::service::Service, Req: Message, Rep: Message> Client<S, Req, Rep> {
    /// Sends a request (header stamped); the reply comes through the returned [`Pending`].
    pub fn request(&mut self, req: &Req) -> Result<Pending<S, Req, Rep>, BusError> {
        let mut r = *req;
        self.seq += 1;
        r.set_header(self.seq, monotonic_ns());
        let inner = self
            .port
            .send_copy(r)
            .map_err(|e| BusError::Request(format!("{e:?}")))?;
        Ok(Pending {
            inner,
            _m: PhantomData,
        })
    }

    /// Sends a request and waits up to `timeout` for its reply.
    pub fn call(&mut self, req: &Req, timeout: Duration) -> Result<Rep, BusError> {
        let pending = self.request(req)?;
        let start = Instant::now();
        loop {
            if let Some(rep) = pending.try_reply()? {
                return Ok(rep);
            }
            if start.elapsed() >= timeout {
                return Err(BusError::Timeout {
                    service: self.name.clone(),
                    waited: timeout,
                });
            }
            std::thread::sleep(Duration::from_millis(1));
        }
    }
}

/// The server side of a request-response service.
pub struct Server<S: iceoryx2::service::Service, Req: Message, Rep: Message> {
    port: iceoryx2::port::server::Server<S, Req, (), Rep, ()>,
    seq: u64,
}

/// A received request that can be answered.
pub struct Request<S: iceoryx2::service::Service, Req: Message, Rep: Message> {
    inner: iceoryx2::active_request::ActiveRequest<S, Req, (), Rep, ()>,
}

impl<S: iceoryx2::service::Service, Req: Message, Rep: Message> Request<S, Req, Rep> {
    /// The request.
    pub fn payload(&self) -> &Req {
        self.inner.payload()
    }
}

impl<S: iceoryx2::service::Service, Req: Message, Rep: Message> Server<S, Req, Rep> {
    /// The next request, if any.
    pub fn receive(&mut self) -> Result<Option<Request<S, Req, Rep>>, BusError> {
        Ok(self
            .port
            .receive()
            .map_err(BusError::Receive)?
            .map(|inner| Request { inner }))
    }

    /// Answers `request` (header stamped).
    pub fn reply(&mut self, request: &Request<S, Req, Rep>, rep: &Rep) -> Result<(), BusError> {
        let mut r = *rep;
        self.seq += 1;
        r.set_header(self.seq, monotonic_ns());
        request.inner.send_copy(r).map_err(BusError::Send)
    }
}
