//! # arm-driver — one arm's hard loop (not built yet: issues #5 and #6)
//!
//! What it will own: the RTDE v2 codec and client (our own: no crate implements RTDE), corvid's
//! URScript program and its register map (24..47), the dashboard client, the 500 Hz servo loop
//! thread paced by the controller's packets (SCHED_FIFO, pinned, memory locked, no allocation),
//! and the supervisor (stale data, protective stop, watchdog, reconnect).
//!
//! Why a process per arm: a fault, a restart or a debugger on one arm leaves the other running,
//! and each loop can be pinned to its own core and priority from the cell file.

pub mod dashboard;
pub mod program;
pub mod rtde;
