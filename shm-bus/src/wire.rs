//! The messages every corvid process shares: fixed-size, `#[repr(C)]`, zero-copy.
//!
//! Each message is declared once with [`wire_message!`], which generates the struct, the
//! compile-time check that every field is [`Plain`](rt_core::Plain), the JSON Schema, and the
//! iceoryx2 type name `corvid.<Name>@<layout id>` (see [`crate::schema`]). Every message starts
//! with `seq` and `stamp_ns`, stamped by the publisher.
//!
//! Fields named `pad` are explicit padding: part of the layout (and so of the layout id through
//! size and alignment), but not of the serialised form or the JSON Schema.
//!
//! Enumerations travel as `u8` codes with typed getters; flags as `u8`/bit sets. The wrong way
//! and the right way for a shared-memory field:
//!
//! ```text
//! pub state: SubtaskState,   // wrong: a foreign byte that is no variant is undefined behaviour
//! pub state: u8,             // right: SubtaskStatus::state() -> Result<SubtaskState, BadCode>
//! ```

use rt_core::capacity::{MAX_PLAN_STEPS, MAX_TOOLS, MAX_WALL_POINTS, MAX_WALLS};
use rt_core::{ArmId, FixedVec, GoalKind, MotionFunction, NO_TOOL, Pose2, ToolModel, Vec2};

use crate::Text;

/// A message type of the bus: plain, self-describing, with a stable layout-checked type name.
pub trait Message:
    rt_core::Plain
    + iceoryx2::prelude::ZeroCopySend
    + core::fmt::Debug
    + Default
    + PartialEq
    + serde::Serialize
    + serde::de::DeserializeOwned
    + crate::schema::JsonSchema
    + Send
    + 'static
{
    /// The short name, `corvid.ArmState`.
    const NAME: &'static str;
    /// Sequence number (stamped by the publisher).
    fn seq(&self) -> u64;
    /// Monotonic publish time in ns (stamped by the publisher).
    fn stamp_ns(&self) -> u64;
    /// Sets both header fields.
    fn set_header(&mut self, seq: u64, stamp_ns: u64);
    /// The full iceoryx2 type name, `corvid.ArmState@<16 hex digits>`.
    fn type_name() -> &'static str {
        // SAFETY: `type_name` has no preconditions; it is `unsafe` only to implement.
        unsafe { <Self as iceoryx2::prelude::ZeroCopySend>::type_name() }
    }
}

/// Declares a plain struct for use inside messages: `#[repr(C)]`, `Copy`, serde, JSON Schema,
/// and a compile-time check that every field is [`Plain`](rt_core::Plain).
///
/// The crate using it needs `serde` among its dependencies.
#[macro_export]
macro_rules! wire_struct {
    (
        $(#[$meta:meta])*
        $vis:vis struct $name:ident {
            $( $(#[$fmeta:meta])* $fvis:vis $field:ident : $fty:ty ),* $(,)?
        }
    ) => {
        $(#[$meta])*
        #[repr(C)]
        #[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
        $vis struct $name { $( $(#[$fmeta])* $fvis $field : $fty ),* }

        const _: () = {
            const fn assert_plain<T: $crate::__rt::Plain>() {}
            $( assert_plain::<$fty>(); )*
        };

        // SAFETY: `#[repr(C)]` and every field is `Plain` (checked at compile time just above).
        unsafe impl $crate::__rt::Plain for $name {}

        impl $crate::schema::JsonSchema for $name {
            fn json_schema() -> $crate::__json::Value {
                $crate::schema::object_schema(
                    stringify!($name),
                    &[ $( (stringify!($field), <$fty as $crate::schema::JsonSchema>::json_schema()) ),* ],
                )
            }
        }
    };
}

/// Declares a bus message: a [`wire_struct!`] with `seq` and `stamp_ns` in front, the
/// [`Message`] impl and the layout-checked iceoryx2 type name `"<name>@<layout id>"`.
#[macro_export]
macro_rules! wire_message {
    (
        $(#[$meta:meta])*
        $vis:vis struct $name:ident : $tname:literal {
            $( $(#[$fmeta:meta])* $fvis:vis $field:ident : $fty:ty ),* $(,)?
        }
    ) => {
        $crate::wire_struct! {
            $(#[$meta])*
            $vis struct $name {
                /// Sequence number, stamped by the publisher (consecutive per publisher).
                pub seq: u64,
                /// Monotonic publish time (ns, `CLOCK_MONOTONIC`), stamped by the publisher.
                pub stamp_ns: u64,
                $( $(#[$fmeta])* $fvis $field : $fty ),*
            }
        }

        // SAFETY: `#[repr(C)]`, plain fields only (checked by `wire_struct!`), no pointers; the type
        // name carries the layout id, so a process with another layout cannot connect.
        unsafe impl $crate::__iox::prelude::ZeroCopySend for $name {
            unsafe fn type_name() -> &'static str {
                static NAME: std::sync::OnceLock<String> = std::sync::OnceLock::new();
                NAME.get_or_init(|| {
                    format!("{}@{:016x}", $tname, $crate::schema::layout_id::<$name>())
                })
            }
        }

        impl $crate::wire::Message for $name {
            const NAME: &'static str = $tname;
            fn seq(&self) -> u64 { self.seq }
            fn stamp_ns(&self) -> u64 { self.stamp_ns }
            fn set_header(&mut self, seq: u64, stamp_ns: u64) {
                self.seq = seq;
                self.stamp_ns = stamp_ns;
            }
        }
    };
}

/// A wire code that is not one of its enumeration's values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BadCode {
    /// Which field.
    pub field: &'static str,
    /// The byte found.
    pub code: u8,
}

impl core::fmt::Display for BadCode {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "field {} holds unknown code {}", self.field, self.code)
    }
}

impl std::error::Error for BadCode {}

fn arm_code(field: &'static str, code: u8) -> Result<ArmId, BadCode> {
    ArmId::from_code(code).ok_or(BadCode { field, code })
}

/// Bits of [`ArmState::fault_bits`].
pub mod fault {
    /// The newest Scene is older than the staleness limit: holding.
    pub const STALE_SCENE: u32 = 1 << 0;
    /// The controller's packets stopped for longer than the stall limit.
    pub const STALL: u32 = 1 << 1;
    /// The controller reports a protective stop.
    pub const PROTECTIVE_STOP: u32 = 1 << 2;
    /// The controller reports an emergency stop.
    pub const EMERGENCY_STOP: u32 = 1 << 3;
    /// The RTDE connection is down.
    pub const DISCONNECTED: u32 = 1 << 4;
    /// The program on the controller stopped (watchdog or script exit).
    pub const PROGRAM_STOPPED: u32 = 1 << 5;
    /// The safety envelope is holding the arm.
    pub const ENVELOPE_HOLD: u32 = 1 << 6;
    /// No safe inverse-kinematics solution for the target.
    pub const IK_FAILED: u32 = 1 << 7;
}

/// Gripper state codes of [`ArmState::gripper`].
pub mod gripper {
    /// Open.
    pub const OPEN: u8 = 0;
    /// Closed.
    pub const CLOSED: u8 = 1;
    /// Not known yet (no packet from the controller).
    pub const UNKNOWN: u8 = 2;
}

wire_message! {
    /// One arm's state, published by its arm-driver every servo cycle.
    pub struct ArmState : "corvid.ArmState" {
        /// Controller time (RTDE `timestamp`, s since controller start). Never mixed with stamps.
        pub robot_time: f64,
        /// Actual joint positions (rad).
        pub q: [f64; 6],
        /// Actual joint velocities (rad/s).
        pub qd: [f64; 6],
        /// Joint target sent this cycle (rad).
        pub target_q: [f64; 6],
        /// Actual TCP pose in the base frame: x, y, z, rotation vector (m, rad).
        pub tcp_pose: [f64; 6],
        /// Planar pose of the held tool's grasp point in the table frame.
        pub tool_pose: Pose2,
        /// TCP height above the table (m).
        pub tcp_height: f64,
        /// RTDE `robot_mode` (7: running).
        pub robot_mode: i32,
        /// RTDE `safety_mode` (1 normal, 3 protective stop, 5 safeguard stop, 6/7 e-stop).
        pub safety_mode: i32,
        /// RTDE `runtime_state` (1 stopped, 2 playing).
        pub runtime_state: u32,
        /// RTDE `robot_status_bits`.
        pub robot_status_bits: u32,
        /// RTDE `safety_status_bits`.
        pub safety_status_bits: u32,
        /// [`fault`] bits.
        pub fault_bits: u32,
        /// Id of the subtask being run (0: none).
        pub subtask_id: u32,
        /// [`ArmId`] code.
        pub arm: u8,
        /// [`gripper`] code.
        pub gripper: u8,
        /// Index of the held tool in the cell's tool list, or [`NO_TOOL`].
        pub held_tool: u8,
        /// Explicit padding.
        #[serde(skip)]
        pub pad: [u8; 5],
    }
}

impl ArmState {
    /// Which arm.
    pub fn arm(&self) -> Result<ArmId, BadCode> {
        arm_code("ArmState.arm", self.arm)
    }
    /// The held tool's index, if any.
    pub fn held_tool(&self) -> Option<u8> {
        (self.held_tool != NO_TOOL).then_some(self.held_tool)
    }
}

/// Tracking state codes of [`TrackedPose::state`].
pub mod track {
    /// Never seen.
    pub const UNSEEN: u8 = 0;
    /// Seen in the newest frame (or within the tracker's tolerance).
    pub const TRACKED: u8 = 1;
    /// Seen before, not recently: the pose is the last known one.
    pub const STALE: u8 = 2;
}

wire_struct! {
    /// A tracked pose in the table frame with its validity.
    pub struct TrackedPose {
        /// The pose.
        pub pose: Pose2,
        /// Capture time (monotonic ns) of the frame it was last seen in.
        pub seen_ns: u64,
        /// [`track`] code.
        pub state: u8,
        /// Explicit padding.
        #[serde(skip)]
        pub pad: [u8; 7],
    }
}

impl TrackedPose {
    /// `true` when seen in the newest frames.
    pub fn is_tracked(&self) -> bool {
        self.state == track::TRACKED
    }
}

wire_struct! {
    /// A tool as the camera sees it.
    pub struct SceneTool {
        /// Where it is and whether it is seen.
        pub tracked: TrackedPose,
        /// Index in the cell's tool list.
        pub tool: u8,
        /// [`ArmId`] code of the arm holding it, or [`rt_core::NO_ARM`].
        pub holder: u8,
        /// Explicit padding.
        #[serde(skip)]
        pub pad: [u8; 6],
    }
}

wire_struct! {
    /// A static wall: its inner-face polyline.
    pub struct WallPolyline {
        /// Vertices in the table frame.
        pub points: FixedVec<Vec2, MAX_WALL_POINTS>,
        /// Thickness (m).
        pub thickness: f64,
    }
}

wire_message! {
    /// What the camera sees, in the table frame; published by vision-in per processed frame.
    pub struct Scene : "corvid.Scene" {
        /// Capture time of the frame this scene comes from (monotonic ns).
        pub capture_ns: u64,
        /// Sequence number of that frame.
        pub frame_seq: u64,
        /// The block.
        pub block: TrackedPose,
        /// Block radius (m).
        pub block_radius: f64,
        /// The tools.
        pub tools: FixedVec<SceneTool, MAX_TOOLS>,
        /// The target marker.
        pub target: TrackedPose,
        /// Walls.
        pub walls: FixedVec<WallPolyline, MAX_WALLS>,
        /// Table corner with the smallest x and y.
        pub table_min: Vec2,
        /// Table corner with the largest x and y.
        pub table_max: Vec2,
    }
}

wire_message! {
    /// The analysed model of one tool; published by vision-in when a tool is (re)analysed.
    pub struct ToolModelMsg : "corvid.ToolModel" {
        /// Index of the tool in the cell's tool list.
        pub tool: u8,
        /// Explicit padding.
        #[serde(skip)]
        pub pad: [u8; 7],
        /// The model (tool frame).
        pub model: ToolModel,
    }
}

wire_struct! {
    /// One motion function with its arguments.
    pub struct PlanStep {
        /// [`MotionFunction`] code.
        pub function: u8,
        /// [`ArmId`] code of the arm that acts.
        pub arm: u8,
        /// Tool index in the cell's tool list ([`NO_TOOL`] where none applies).
        pub tool: u8,
        /// [`ArmId`] code of the receiving arm of a `pass`, else [`rt_core::NO_ARM`].
        pub to_arm: u8,
        /// [`GoalKind`] code.
        pub goal_kind: u8,
        /// Explicit padding.
        #[serde(skip)]
        pub pad: [u8; 3],
        /// Goal pose where the goal kind needs one (`Point`, `Handover`).
        pub goal: Pose2,
    }
}

impl PlanStep {
    /// The motion function.
    pub fn function(&self) -> Result<MotionFunction, BadCode> {
        MotionFunction::from_code(self.function).ok_or(BadCode {
            field: "PlanStep.function",
            code: self.function,
        })
    }
    /// The acting arm.
    pub fn arm(&self) -> Result<ArmId, BadCode> {
        arm_code("PlanStep.arm", self.arm)
    }
    /// The goal kind.
    pub fn goal_kind(&self) -> Result<GoalKind, BadCode> {
        GoalKind::from_code(self.goal_kind).ok_or(BadCode {
            field: "PlanStep.goal_kind",
            code: self.goal_kind,
        })
    }
}

wire_message! {
    /// A subtask for one arm: one step of a plan, sent by the executive to that arm's driver.
    pub struct Subtask : "corvid.Subtask" {
        /// Unique id (non-zero); a driver runs each id at most once.
        pub id: u32,
        /// The plan it belongs to.
        pub plan_id: u32,
        /// Index of the step in the plan.
        pub step_index: u32,
        /// Explicit padding.
        #[serde(skip)]
        pub pad: u32,
        /// What to do.
        pub step: PlanStep,
    }
}

/// Subtask state codes of [`SubtaskStatus::state`].
pub mod subtask_state {
    /// Nothing to do.
    pub const IDLE: u8 = 0;
    /// Running.
    pub const RUNNING: u8 = 1;
    /// Finished within tolerance.
    pub const DONE: u8 = 2;
    /// Failed; see the reason.
    pub const FAILED: u8 = 3;
}

/// Failure reason codes of [`SubtaskStatus::reason`].
pub mod failure {
    /// No failure.
    pub const NONE: u8 = 0;
    /// The RTDE connection was lost.
    pub const CONNECTION_LOST: u8 = 1;
    /// The controller went into a protective stop.
    pub const PROTECTIVE_STOP: u8 = 2;
    /// The controller went into an emergency stop.
    pub const EMERGENCY_STOP: u8 = 3;
    /// The camera data went stale for too long.
    pub const STALE_SCENE: u8 = 4;
    /// The goal or block is out of the arm's reach.
    pub const UNREACHABLE: u8 = 5;
    /// Contact with the block was lost and could not be regained.
    pub const CONTACT_LOST: u8 = 6;
    /// The subtask did not finish in its time limit.
    pub const TIMEOUT: u8 = 7;
    /// No safe inverse-kinematics solution.
    pub const IK_FAILED: u8 = 8;
    /// The subtask needs a tool the arm does not hold.
    pub const TOOL_NOT_HELD: u8 = 9;
    /// The subtask's fields do not decode.
    pub const INVALID_SUBTASK: u8 = 10;
    /// Cancelled by the executive.
    pub const CANCELLED: u8 = 11;
}

wire_message! {
    /// How a subtask is going; published by the arm-driver.
    pub struct SubtaskStatus : "corvid.SubtaskStatus" {
        /// The subtask's id (0: none).
        pub subtask_id: u32,
        /// Its plan.
        pub plan_id: u32,
        /// Progress in `[0, 1]`.
        pub progress: f64,
        /// Distance of the block (or tool) to the subtask's goal (m); NaN where none.
        pub distance_to_goal: f64,
        /// [`ArmId`] code.
        pub arm: u8,
        /// [`subtask_state`] code.
        pub state: u8,
        /// [`failure`] code.
        pub reason: u8,
        /// Explicit padding.
        #[serde(skip)]
        pub pad: [u8; 5],
    }
}

/// Plan source codes of [`Plan::source`].
pub mod plan_source {
    /// The embedded local planner.
    pub const LOCAL: u8 = 0;
    /// An OpenAI-compatible endpoint.
    pub const LLM: u8 = 1;
}

wire_message! {
    /// A validated plan; published by planner-bridge when it starts running one.
    pub struct Plan : "corvid.Plan" {
        /// Plan id (non-zero).
        pub id: u32,
        /// [`plan_source`] code.
        pub source: u8,
        /// Explicit padding.
        #[serde(skip)]
        pub pad: [u8; 3],
        /// The motion functions in order.
        pub steps: FixedVec<PlanStep, MAX_PLAN_STEPS>,
    }
}

wire_message! {
    /// Loop statistics of one arm's hard loop; published by the arm-driver about once a second.
    pub struct LoopStats : "corvid.LoopStats" {
        /// Cycles run since start.
        pub cycles: u64,
        /// Cycles whose compute overran its budget.
        pub overruns: u64,
        /// Controller packets that did not arrive in time (stalls).
        pub stalls: u64,
        /// Cycles in this window.
        pub window_cycles: u64,
        /// Compute time of the window: p50, p99, max (ns).
        pub compute_ns: [u64; 3],
        /// Wake-up lateness after the packet's arrival in the window: p50, p99, max (ns).
        pub lateness_ns: [u64; 3],
        /// [`ArmId`] code.
        pub arm: u8,
        /// Explicit padding.
        #[serde(skip)]
        pub pad: [u8; 7],
    }
}

/// Capacity of an instruction or a reason text.
pub const TEXT_CAPACITY: usize = 256;

wire_message! {
    /// A planning request: a person's sentence; planner-bridge answers with a [`PlanReply`].
    pub struct PlanRequest : "corvid.PlanRequest" {
        /// Request id (non-zero).
        pub id: u32,
        /// Explicit padding.
        #[serde(skip)]
        pub pad: u32,
        /// The instruction, e.g. "push the block to the target".
        pub instruction: Text<TEXT_CAPACITY>,
    }
}

/// Reply status codes of [`PlanReply::status`].
pub mod reply_status {
    /// A valid, optimal plan.
    pub const OK: u8 = 0;
    /// No plan exists; the reason says why.
    pub const NO_PLAN: u8 = 1;
    /// The instruction was not understood.
    pub const NOT_UNDERSTOOD: u8 = 2;
    /// The backend failed (timeout, garbage answer); the reason says how.
    pub const BACKEND_ERROR: u8 = 3;
}

wire_message! {
    /// planner-bridge's answer to a [`PlanRequest`].
    pub struct PlanReply : "corvid.PlanReply" {
        /// The request's id.
        pub request_id: u32,
        /// [`reply_status`] code.
        pub status: u8,
        /// Explicit padding.
        #[serde(skip)]
        pub pad: [u8; 3],
        /// The plan (empty unless the status is OK).
        pub plan: Plan,
        /// Why not, or notes.
        pub reason: Text<TEXT_CAPACITY>,
    }
}

/// Pixel format codes of [`FrameHeader::format`].
pub mod pixel_format {
    /// 8-bit grey, one byte a pixel.
    pub const GRAY8: u32 = 0;
    /// 8-bit RGB, three bytes a pixel.
    pub const RGB8: u32 = 1;
}

wire_message! {
    /// The user header of a camera frame; the pixels follow as the sample's `[u8]` slice.
    pub struct FrameHeader : "corvid.FrameHeader" {
        /// Capture time (monotonic ns).
        pub capture_ns: u64,
        /// Width (pixels).
        pub width: u32,
        /// Height (pixels).
        pub height: u32,
        /// Bytes a row.
        pub stride: u32,
        /// [`pixel_format`] code.
        pub format: u32,
    }
}

impl FrameHeader {
    /// Bytes the pixels take.
    pub fn data_len(&self) -> usize {
        self.stride as usize * self.height as usize
    }
}
