//! # sim — a UR cell without a robot
//!
//! What it owns: simulated UR controllers that speak the real RTDE, dashboard and script
//! protocols on loopback (127.0.0.1, 127.0.0.2) — RTDE is here now ([`controller`]); the
//! dashboard, the script port and the emulation of the control programs come next (issue #5) —
//! then the planar world (rapier2d), the synthetic top-view camera, the paper's scenarios, fault
//! injection and a lock-step mode (issue #7).
//!
//! Why real protocols: the driver is then tested over the same wire it uses on the robot, and
//! clients nobody here wrote (SDU's ur_rtde) can drive it.

pub mod controller;
