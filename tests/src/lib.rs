//! # corvid-tests — multi-process tests and their peers
//!
//! The tests in `tests/` start real second processes (the `bus-peer` binary here, `corvid`
//! itself) and talk to them through real shared memory and sockets, then kill them with
//! `SIGKILL` to prove what survives. This library holds what both sides must agree on: the sample
//! messages each side checks the other's against, and small process helpers.

use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use rt_core::capacity::MAX_TOOLS;
use rt_core::{
    ArmId, FixedVec, GoalKind, KeyPoint, MotionFunction, NO_ARM, Pose2, Segment, ToolModel, Vec2,
};
use shm_bus::Text;
use shm_bus::wire::*;

/// A bus prefix nobody else uses: tests run in parallel and beside live systems.
pub fn unique_prefix(test: &str) -> String {
    let nanos = shm_bus::monotonic_ns();
    format!("corvid-test/{test}-{}-{nanos}", std::process::id())
}

/// Camera frame bytes in tests (a small frame keeps shared memory small).
pub const TEST_FRAME_BYTES: usize = 160 * 120;

/// A distinctive `ArmState`.
pub fn sample_arm_state(arm: ArmId) -> ArmState {
    ArmState {
        robot_time: 12.5,
        q: [0.1, -1.2, 1.3, -1.6, -1.57, 0.25],
        qd: [0.01, 0.02, 0.03, 0.04, 0.05, 0.06],
        target_q: [0.11, -1.19, 1.31, -1.59, -1.56, 0.26],
        tcp_pose: [0.3, -0.1, 0.02, 3.0, 0.1, 0.0],
        tool_pose: Pose2::new(0.3, 0.1, 1.0),
        tcp_height: 0.02,
        robot_mode: 7,
        safety_mode: 1,
        runtime_state: 2,
        robot_status_bits: 3,
        safety_status_bits: 1,
        fault_bits: fault::STALE_SCENE,
        subtask_id: 77,
        arm: arm.code(),
        gripper: gripper::CLOSED,
        held_tool: 1,
        ..Default::default()
    }
}

/// A distinctive `Scene` with tools, walls and a table.
pub fn sample_scene() -> Scene {
    let mut tools = FixedVec::new();
    for i in 0..MAX_TOOLS as u8 {
        tools
            .push(SceneTool {
                tracked: TrackedPose {
                    pose: Pose2::new(0.1 * i as f64, 0.05, 1.25),
                    seen_ns: 1000 + i as u64,
                    state: track::TRACKED,
                    ..Default::default()
                },
                tool: i,
                holder: if i == 1 { ArmId::Right.code() } else { NO_ARM },
                ..Default::default()
            })
            .expect("capacity");
    }
    let mut walls = FixedVec::new();
    walls
        .push(WallPolyline {
            points: FixedVec::from_slice(&[
                Vec2::new(0.30, 0.20),
                Vec2::new(0.36, 0.26),
                Vec2::new(0.42, 0.20),
            ])
            .expect("capacity"),
            thickness: 0.01,
        })
        .expect("capacity");
    Scene {
        capture_ns: 123_456,
        frame_seq: 9,
        block: TrackedPose {
            pose: Pose2::new(0.2, 0.1, 0.0),
            seen_ns: 123_456,
            state: track::TRACKED,
            ..Default::default()
        },
        block_radius: 0.025,
        tools,
        target: TrackedPose {
            pose: Pose2::new(-0.3, 0.2, 0.0),
            seen_ns: 123_000,
            state: track::STALE,
            ..Default::default()
        },
        walls,
        table_min: Vec2::new(-0.6, -0.35),
        table_max: Vec2::new(0.6, 0.35),
        ..Default::default()
    }
}

/// A distinctive `ToolModelMsg`: an L-hook's two segments and three key points.
pub fn sample_tool_model() -> ToolModelMsg {
    let seg = |a: Vec2, b: Vec2| Segment {
        a,
        b,
        affordance_left: Vec2::new(0.0, 0.12),
        affordance_right: Vec2::new(0.0, -0.12),
    };
    let mut model = ToolModel {
        segments: FixedVec::from_slice(&[
            seg(Vec2::new(0.0, 0.0), Vec2::new(0.24, 0.0)),
            seg(Vec2::new(0.24, 0.0), Vec2::new(0.24, 0.09)),
        ])
        .expect("capacity"),
        grasp: Vec2::ZERO,
        width: 0.02,
        length: 0.33,
        block_radius: 0.025,
        tip_segment: 1,
        ..Default::default()
    };
    for (i, m) in [0.4, 1.0, 0.7].into_iter().enumerate() {
        model
            .key_points
            .push(KeyPoint {
                point: Vec2::new(0.2 + 0.01 * i as f64, 0.035),
                manoeuvrability: m,
                segment: i as u8 % 2,
                side: 0,
                ..Default::default()
            })
            .expect("capacity");
    }
    ToolModelMsg {
        tool: 1,
        model,
        ..Default::default()
    }
}

/// A plan step.
pub fn step(f: MotionFunction, arm: ArmId, tool: u8, goal: GoalKind) -> PlanStep {
    PlanStep {
        function: f.code(),
        arm: arm.code(),
        tool,
        to_arm: NO_ARM,
        goal_kind: goal.code(),
        goal: Pose2::new(-0.3, 0.2, 0.0),
        ..Default::default()
    }
}

/// The paper's single-arm hook plan.
pub fn sample_plan() -> Plan {
    use MotionFunction::*;
    let steps = [
        step(Grasp, ArmId::Right, 1, GoalKind::None),
        step(Approach, ArmId::Right, 1, GoalKind::None),
        step(Interact, ArmId::Right, 1, GoalKind::Target),
        step(Release, ArmId::Right, 1, GoalKind::None),
    ];
    Plan {
        id: 5,
        source: plan_source::LOCAL,
        steps: FixedVec::from_slice(&steps).expect("capacity"),
        ..Default::default()
    }
}

/// A distinctive `Subtask`.
pub fn sample_subtask(arm: ArmId) -> Subtask {
    Subtask {
        id: 31,
        plan_id: 5,
        step_index: 2,
        step: step(MotionFunction::Interact, arm, 1, GoalKind::Target),
        ..Default::default()
    }
}

/// A distinctive `SubtaskStatus`.
pub fn sample_status(arm: ArmId) -> SubtaskStatus {
    SubtaskStatus {
        subtask_id: 31,
        plan_id: 5,
        progress: 0.5,
        distance_to_goal: 0.125,
        arm: arm.code(),
        state: subtask_state::RUNNING,
        reason: failure::NONE,
        ..Default::default()
    }
}

/// A distinctive `LoopStats`.
pub fn sample_loop_stats(arm: ArmId) -> LoopStats {
    LoopStats {
        cycles: 10_000,
        overruns: 1,
        stalls: 2,
        window_cycles: 500,
        compute_ns: [3_000, 9_000, 15_000],
        lateness_ns: [40_000, 90_000, 400_000],
        arm: arm.code(),
        ..Default::default()
    }
}

/// The reply the peer gives to a planning request: the sample plan, and the instruction echoed
/// back in the reason (so the test sees the request arrived intact).
pub fn reply_to(req: &PlanRequest) -> PlanReply {
    PlanReply {
        request_id: req.id,
        status: reply_status::OK,
        plan: sample_plan(),
        reason: Text::truncated(&format!("echo: {}", req.instruction.as_str())),
        ..Default::default()
    }
}

/// Header of the sample frame; its pixels are `pixel(i)`.
pub fn sample_frame_header() -> FrameHeader {
    FrameHeader {
        capture_ns: 777,
        width: 160,
        height: 120,
        stride: 160,
        format: pixel_format::GRAY8,
        ..Default::default()
    }
}

/// Pixel `i` of the sample frame.
pub fn pixel(i: usize) -> u8 {
    (i * 7 % 251) as u8
}

/// Copies the header fields a publisher stamps from `got` into `want`, for comparison.
pub fn with_header<M: shm_bus::Message>(mut want: M, got: &M) -> M {
    want.set_header(got.seq(), got.stamp_ns());
    want
}

/// A child process that is killed (SIGKILL) when dropped, so a failing test leaves none behind.
pub struct KillOnDrop(pub Child);

impl KillOnDrop {
    /// Starts `program args…` with stdin closed and stderr inherited.
    pub fn spawn(program: &str, args: &[&str]) -> KillOnDrop {
        let child = Command::new(program)
            .args(args)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start {program}: {e}"));
        KillOnDrop(child)
    }

    /// The process id.
    pub fn pid(&self) -> i32 {
        self.0.id() as i32
    }

    /// Sends SIGKILL and reaps the process.
    pub fn kill9(&mut self) {
        // SAFETY: plain syscall on our own child's pid.
        unsafe {
            libc::kill(self.pid(), libc::SIGKILL);
        }
        let _ = self.0.wait();
    }
}

impl Drop for KillOnDrop {
    fn drop(&mut self) {
        if matches!(self.0.try_wait(), Ok(None)) {
            self.kill9();
        }
    }
}

/// Polls `f` every millisecond until it returns `Some` or `timeout` passes.
pub fn wait_for<T>(timeout: Duration, mut f: impl FnMut() -> Option<T>) -> Option<T> {
    let start = Instant::now();
    loop {
        if let Some(v) = f() {
            return Some(v);
        }
        if start.elapsed() > timeout {
            return None;
        }
        std::thread::sleep(Duration::from_millis(1));
    }
}
