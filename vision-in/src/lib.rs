//! # vision-in — what the camera sees (not built yet: issue #8)
//!
//! What it will own: frame sources (shared-memory frames from the simulator, image files, V4L2),
//! a pure-Rust ArUco DICT_4X4_50 detector, table-plane poses from calibrated intrinsics, the scene
//! tracker, and the paper's tool analysis (segments → affordances → manoeuvrability → key points)
//! that produces each tool's `ToolModel`.
//!
//! Why out of the hard loop: detection and analysis take milliseconds; the loop only reads their
//! newest result from the bus.
