//! # shm-bus — corvid's wire types, zero-copy bus and record log
//!
//! Every corvid process talks to the others through this crate:
//!
//! * [`wire`]: the messages (`ArmState`, `Scene`, `ToolModelMsg`, `Subtask`, `SubtaskStatus`,
//!   `Plan`, `LoopStats`, `PlanRequest`/`PlanReply`, camera frames). Fixed size, `#[repr(C)]`,
//!   pointer-free, with iceoryx2 type names that carry a **layout id**, so two processes built
//!   from different wire types refuse to connect instead of misreading each other.
//! * [`bus`]: typed publish/subscribe and request/response over iceoryx2 — shared memory between
//!   processes (`ipc`), or inside one process (`local`) for tests. A non-blocking, allocation-free
//!   "newest value" read for the hard loop; dead-node clean-up on every start.
//! * [`topics`]: the service names (`<bus_prefix>/arm/right/state`, …) and their QoS, in one place.
//! * [`log`]: the append-only record log (postcard frames with length and CRC), its torn-tail-safe
//!   reader, and the [`recorder`] that writes every topic of a cell into it.
//!
//! Why iceoryx2: publish→receive between processes costs a few hundred nanoseconds and does not
//! grow with the payload, because nothing is copied or serialised on the way; a hard loop at
//! 500 Hz can read a camera-derived `Scene` without a syscall. Postcard is used only at rest (the
//! log), never on the live path.
#![warn(missing_docs)]

pub mod bus;
pub mod clock;
pub mod log;
pub mod recorder;
pub mod schema;
pub mod text;
pub mod topics;
pub mod wire;

pub use bus::{Bus, BusError, IpcBus, LocalBus};
pub use clock::monotonic_ns;
pub use text::Text;
pub use topics::{Qos, Topic, TopicKind, Topics};
pub use wire::Message;

#[doc(hidden)]
pub use iceoryx2 as __iox;
#[doc(hidden)]
pub use rt_core as __rt;
#[doc(hidden)]
pub use serde_json as __json;
