//! # sim — a UR cell without a robot (not built yet: issues #5 and #7)
//!
//! What it will own: simulated UR controllers that speak the real RTDE, dashboard and script
//! protocols on loopback (127.0.0.1, 127.0.0.2), the planar world (rapier2d) with Coulomb table
//! friction and force-capped tools, the synthetic top-view camera that renders ArUco markers, the
//! paper's scenarios as cell files, fault injection and a lock-step mode.
//!
//! Why real protocols: the driver is then tested over the same wire it uses on the robot.
