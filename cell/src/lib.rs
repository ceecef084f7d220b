//! # corvid-cell — the cell file
//!
//! One TOML file describes a cell: arms (controller address, base pose, model, rate, CPU,
//! priority), the camera, the tools, the block, the target, walls, and the bus prefix. Every process
//! (arm-driver, vision-in, planner-bridge, corvid-sim, the recorder) reads the same file, so they
//! cannot disagree about the cell.
//!
//! Why it is strict: unknown keys are errors (`deny_unknown_fields`), and [`Cell::validate`]
//! checks the physics (positive sizes, reach, rates, distinct markers) before anything starts. A
//! typo in a robot's cell file should stop the launch with the key's name, not be silently ignored.
//!
//! ```
//! let cell = corvid_cell::Cell::from_toml_str(corvid_cell::EXAMPLE_CELL).unwrap();
//! assert_eq!(cell.cell.bus_prefix, "corvid/paper-dual-ur3");
//! ```

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

use rt_core::ArmId;
use serde::{Deserialize, Serialize};

/// The project's own cell file for the paper's set-up (`deploy/cell.toml`), built in so that a
/// demo needs no file at all.
pub const EXAMPLE_CELL: &str = include_str!("../../deploy/cell.toml");

/// A whole cell file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cell {
    /// Name and bus prefix.
    pub cell: CellInfo,
    /// Table extent and friction.
    pub table: Table,
    /// Arms by name (`right`, `left`).
    pub arms: BTreeMap<String, Arm>,
    /// Tool-holding heights.
    pub gripper: Gripper,
    /// The top-view camera.
    pub camera: Camera,
    /// The manipulandum.
    pub block: Block,
    /// The goal marker.
    pub target: Target,
    /// The tool library.
    #[serde(default)]
    pub tools: Vec<Tool>,
    /// Static walls (pockets, slots).
    #[serde(default)]
    pub walls: Vec<Wall>,
    /// The safety envelope. Required to move a real robot (`corvid run` refuses without it).
    #[serde(default)]
    pub safety: Option<Safety>,
    /// Joint motion limits of the jerk limiter.
    #[serde(default)]
    pub motion: Option<Motion>,
}

/// `[safety]`: the envelope every servo command passes (rt-core's `safety::Envelope`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Safety {
    /// Lowest joint positions (rad).
    pub joint_min: [f64; 6],
    /// Highest joint positions (rad).
    pub joint_max: [f64; 6],
    /// Highest joint speeds (rad/s).
    pub joint_speed_max: [f64; 6],
    /// TCP workspace box in the table frame: lower corner x, y, z (m).
    pub workspace_min: [f64; 3],
    /// TCP workspace box in the table frame: upper corner x, y, z (m).
    pub workspace_max: [f64; 3],
    /// Lowest TCP height above the table (m).
    pub min_height: f64,
    /// Highest TCP speed (m/s).
    pub tcp_speed_max: f64,
    /// Inputs (scene, subtask) older than this make the arm hold (s).
    pub stale_after: f64,
}

/// `[motion]`: per-joint limits of the jerk limiter (below the envelope's speed limits).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Motion {
    /// Joint velocity limits (rad/s).
    pub joint_velocity: [f64; 6],
    /// Joint acceleration limits (rad/s²).
    pub joint_acceleration: [f64; 6],
    /// Joint jerk limits (rad/s³).
    pub joint_jerk: [f64; 6],
}

/// `[cell]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellInfo {
    /// Human name of the cell.
    pub name: String,
    /// Prefix of every bus service name, e.g. `corvid/paper-dual-ur3`.
    pub bus_prefix: String,
}

/// `[table]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Table {
    /// x, y extent (m), centred on the table frame's origin.
    pub size: [f64; 2],
    /// Coulomb friction coefficient block–table.
    pub friction: f64,
}

/// UR model of an arm.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ArmModel {
    /// UR3 on a CB3 controller (RTDE at 125 Hz).
    Ur3,
    /// UR3e on an e-Series controller (RTDE at 500 Hz).
    Ur3e,
}

impl ArmModel {
    /// The controller's RTDE control rate (Hz).
    pub fn control_hz(self) -> f64 {
        match self {
            ArmModel::Ur3 => 125.0,
            ArmModel::Ur3e => 500.0,
        }
    }
}

/// `servo = { lookahead, gain }` of an arm.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Servo {
    /// servoj lookahead time (s), UR accepts 0.03–0.2.
    pub lookahead: f64,
    /// servoj gain, UR accepts 100–2000.
    pub gain: f64,
}

/// `[arms.NAME]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Arm {
    /// UR model.
    pub model: ArmModel,
    /// Controller address.
    pub host: String,
    /// Base pose in the table frame: x, y, yaw.
    pub base: [f64; 3],
    /// Horizontal TCP reach at grasp height (m).
    pub reach: f64,
    /// CPU core of the hard loop.
    pub cpu: usize,
    /// SCHED_FIFO priority of the hard loop (1–99).
    pub priority: u8,
    /// servoj parameters.
    pub servo: Servo,
}

/// `[gripper]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gripper {
    /// TCP height above the table when holding a tool on the table (m).
    pub grasp_height: f64,
    /// TCP height for carrying a tool clear of the block (m).
    pub lift_height: f64,
    /// The TCP (a held tool's grasp point) in the flange frame: x, y, z (m).
    #[serde(default = "default_tcp_offset")]
    pub tcp_offset: [f64; 3],
}

/// A parallel gripper's fingertips about 15 cm out from the flange.
fn default_tcp_offset() -> [f64; 3] {
    [0.0, 0.0, 0.15]
}

/// `[camera]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Camera {
    /// Image width, height (pixels).
    pub size: [u32; 2],
    /// fx, fy, cx, cy (pixels).
    pub intrinsics: [f64; 4],
    /// x, y, z, roll, pitch, yaw of the camera in the table frame.
    pub pose: [f64; 6],
    /// Frames per second.
    pub rate: f64,
    /// Capture-to-delivery latency (s), used by the simulator.
    pub latency: f64,
}

impl Camera {
    /// Bytes of one 8-bit grey frame: the size of the camera topic's slice.
    pub fn frame_bytes(&self) -> usize {
        self.size[0] as usize * self.size[1] as usize
    }
}

/// Block shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BlockShape {
    /// A disc.
    Disc,
    /// A regular hexagon (radius = circumradius).
    Hexagon,
}

/// `[block]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Block {
    /// Shape.
    pub shape: BlockShape,
    /// Radius (m).
    pub radius: f64,
    /// Mass (kg).
    pub mass: f64,
    /// ArUco id.
    pub marker: u32,
}

/// `[target]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Target {
    /// ArUco id.
    pub marker: u32,
}

/// `[[tools]]`: a polyline through the centre of the bar, in the tool frame (origin at the grasp
/// point).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tool {
    /// Name used by the planner (`stick`, `hook`, `y-hook`).
    pub name: String,
    /// ArUco id.
    pub marker: u32,
    /// Bar width (m).
    pub width: f64,
    /// Centre line.
    pub polyline: Vec<[f64; 2]>,
    /// Further polylines branching off (the Y-hook's arms).
    #[serde(default)]
    pub branches: Vec<Vec<[f64; 2]>>,
    /// Where it rests on the table: x, y, yaw.
    pub rest: [f64; 3],
}

impl Tool {
    /// The tool's model for a block of `block_radius` (rt-core's geometric reading; vision-in
    /// computes the same from images).
    pub fn model(&self, block_radius: f64) -> Result<rt_core::ToolModel, rt_core::ToolModelError> {
        let pts = |p: &[[f64; 2]]| -> Vec<rt_core::Vec2> {
            p.iter().map(|&[x, y]| rt_core::Vec2::new(x, y)).collect()
        };
        let main = pts(&self.polyline);
        let branches: Vec<Vec<rt_core::Vec2>> = self.branches.iter().map(|b| pts(b)).collect();
        let refs: Vec<&[rt_core::Vec2]> = branches.iter().map(Vec::as_slice).collect();
        rt_core::ToolModel::from_polyline(&main, &refs, self.width, block_radius)
    }

    /// Number of straight segments (main polyline plus branches).
    pub fn segment_count(&self) -> usize {
        let main = self.polyline.len().saturating_sub(1);
        main + self
            .branches
            .iter()
            .map(|b| b.len().saturating_sub(1))
            .sum::<usize>()
    }
}

/// `[[walls]]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wall {
    /// Name.
    pub name: String,
    /// Inner-face polyline.
    pub polyline: Vec<[f64; 2]>,
    /// Wall thickness (m).
    pub thickness: f64,
}

/// Why a cell file was not accepted.
#[derive(Debug)]
pub enum CellError {
    /// The file could not be read.
    Io {
        /// The path.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Not valid TOML, or not the cell schema (the message names the key and line).
    Parse(String),
    /// Parsed, but physically or structurally wrong.
    Invalid(String),
}

impl fmt::Display for CellError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CellError::Io { path, source } => {
                write!(f, "cannot read cell file {}: {source}", path.display())
            }
            CellError::Parse(m) => write!(f, "cell file is not valid: {m}"),
            CellError::Invalid(m) => write!(f, "cell file is inconsistent: {m}"),
        }
    }
}

impl std::error::Error for CellError {}

/// `true` for a finite number above zero (NaN is not positive).
fn positive(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

/// `true` for a finite number at or above zero.
fn non_negative(x: f64) -> bool {
    x.is_finite() && x >= 0.0
}

impl Cell {
    /// Reads and validates a cell file.
    pub fn load(path: &Path) -> Result<Cell, CellError> {
        let text = std::fs::read_to_string(path).map_err(|source| CellError::Io {
            path: path.to_owned(),
            source,
        })?;
        Cell::from_toml_str(&text)
    }

    /// Reads `path`, or the built-in [`EXAMPLE_CELL`] when `None`.
    pub fn load_or_default(path: Option<&Path>) -> Result<Cell, CellError> {
        match path {
            Some(p) => Cell::load(p),
            None => Cell::from_toml_str(EXAMPLE_CELL),
        }
    }

    /// Parses and validates TOML text.
    pub fn from_toml_str(text: &str) -> Result<Cell, CellError> {
        let cell: Cell = toml::from_str(text).map_err(|e| CellError::Parse(e.to_string()))?;
        cell.validate()?;
        Ok(cell)
    }

    /// The arm configuration for `arm`, if the cell has it.
    pub fn arm(&self, arm: ArmId) -> Option<&Arm> {
        self.arms.get(arm.name())
    }

    /// The safety envelope's limits; an error naming the missing section when there is none.
    pub fn envelope_limits(&self) -> Result<rt_core::safety::EnvelopeLimits, CellError> {
        let s = self.safety.as_ref().ok_or_else(|| {
            CellError::Invalid("the cell file has no [safety] section: no motion without it".into())
        })?;
        Ok(rt_core::safety::EnvelopeLimits {
            joint_min: s.joint_min,
            joint_max: s.joint_max,
            joint_speed_max: s.joint_speed_max,
            workspace_min: s.workspace_min,
            workspace_max: s.workspace_max,
            min_height: s.min_height,
            tcp_speed_max: s.tcp_speed_max,
            stale_after: s.stale_after,
        })
    }

    /// The jerk limiter's per-joint limits; an error when there is no `[motion]` section.
    pub fn limiter_limits(&self) -> Result<[rt_core::limiter::Limits; 6], CellError> {
        let m = self
            .motion
            .as_ref()
            .ok_or_else(|| CellError::Invalid("the cell file has no [motion] section".into()))?;
        Ok(core::array::from_fn(|i| rt_core::limiter::Limits {
            vmax: m.joint_velocity[i],
            amax: m.joint_acceleration[i],
            jmax: m.joint_jerk[i],
        }))
    }

    /// Checks what the types cannot: names, sizes, ranges, uniqueness.
    pub fn validate(&self) -> Result<(), CellError> {
        let bad = |m: String| Err(CellError::Invalid(m));
        let prefix = &self.cell.bus_prefix;
        if prefix.is_empty()
            || prefix.starts_with('/')
            || prefix.ends_with('/')
            || !prefix
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "/-_.".contains(c))
        {
            return bad(format!(
                "cell.bus_prefix {prefix:?} must be non-empty ASCII letters, digits, '/', '-', '_' \
                 or '.', without a leading or trailing '/'"
            ));
        }
        if !(positive(self.table.size[0]) && positive(self.table.size[1])) {
            return bad(format!("table.size {:?} must be positive", self.table.size));
        }
        if !non_negative(self.table.friction) {
            return bad(format!(
                "table.friction {} must be ≥ 0",
                self.table.friction
            ));
        }
        if self.arms.is_empty() {
            return bad("the cell has no [arms.right] or [arms.left]".into());
        }
        for (name, arm) in &self.arms {
            if ArmId::from_name(name).is_none() {
                return bad(format!("arms.{name}: arms are named \"right\" or \"left\""));
            }
            if !positive(arm.reach) {
                return bad(format!("arms.{name}.reach {} must be positive", arm.reach));
            }
            if !(1..=99).contains(&arm.priority) {
                return bad(format!(
                    "arms.{name}.priority {} must be a SCHED_FIFO priority 1–99",
                    arm.priority
                ));
            }
            if !(0.03..=0.2).contains(&arm.servo.lookahead) {
                return bad(format!(
                    "arms.{name}.servo.lookahead {} must be within 0.03–0.2 s (UR's range)",
                    arm.servo.lookahead
                ));
            }
            if !(100.0..=2000.0).contains(&arm.servo.gain) {
                return bad(format!(
                    "arms.{name}.servo.gain {} must be within 100–2000 (UR's range)",
                    arm.servo.gain
                ));
            }
            if arm.host.is_empty() {
                return bad(format!("arms.{name}.host is empty"));
            }
        }
        if !(self.gripper.grasp_height >= 0.0
            && self.gripper.lift_height > self.gripper.grasp_height)
        {
            return bad("gripper.lift_height must be above gripper.grasp_height ≥ 0".into());
        }
        let cam = &self.camera;
        if cam.size[0] == 0 || cam.size[1] == 0 || !positive(cam.rate) || !non_negative(cam.latency)
        {
            return bad("camera.size, camera.rate must be positive, camera.latency ≥ 0".into());
        }
        if !(positive(self.block.radius) && positive(self.block.mass)) {
            return bad("block.radius and block.mass must be positive".into());
        }
        let max_tools = rt_core::capacity::MAX_TOOLS;
        if self.tools.len() > max_tools {
            return bad(format!(
                "{} tools, but a scene holds at most {max_tools}",
                self.tools.len()
            ));
        }
        let mut markers = vec![("block".to_string(), self.block.marker)];
        markers.push(("target".into(), self.target.marker));
        for tool in &self.tools {
            if tool.polyline.len() < 2 {
                return bad(format!("tool {:?}: polyline needs ≥ 2 points", tool.name));
            }
            let max_seg = rt_core::capacity::MAX_SEGMENTS;
            if tool.segment_count() > max_seg {
                return bad(format!(
                    "tool {:?}: {} segments, at most {max_seg}",
                    tool.name,
                    tool.segment_count()
                ));
            }
            if !positive(tool.width) {
                return bad(format!("tool {:?}: width must be positive", tool.name));
            }
            markers.push((format!("tool {:?}", tool.name), tool.marker));
        }
        for (i, (who, id)) in markers.iter().enumerate() {
            if *id >= 50 {
                return bad(format!("{who}: marker {id} is not in DICT_4X4_50 (0–49)"));
            }
            if let Some((other, _)) = markers[..i].iter().find(|(_, o)| o == id) {
                return bad(format!("{who} and {other} share marker {id}"));
            }
        }
        let (max_walls, max_pts) = (
            rt_core::capacity::MAX_WALLS,
            rt_core::capacity::MAX_WALL_POINTS,
        );
        if self.walls.len() > max_walls {
            return bad(format!("{} walls, at most {max_walls}", self.walls.len()));
        }
        for wall in &self.walls {
            if wall.polyline.len() < 2 || wall.polyline.len() > max_pts {
                return bad(format!(
                    "wall {:?}: polyline needs 2–{max_pts} points",
                    wall.name
                ));
            }
        }
        if let Some(sf) = &self.safety {
            for j in 0..6 {
                if !(sf.joint_min[j].is_finite()
                    && sf.joint_max[j].is_finite()
                    && sf.joint_min[j] < sf.joint_max[j])
                {
                    return bad(format!(
                        "safety.joint_min/max of joint {j} must be finite, min < max"
                    ));
                }
                if !positive(sf.joint_speed_max[j]) {
                    return bad(format!(
                        "safety.joint_speed_max of joint {j} must be positive"
                    ));
                }
            }
            for a in 0..3 {
                if !(sf.workspace_min[a].is_finite()
                    && sf.workspace_max[a].is_finite()
                    && sf.workspace_min[a] < sf.workspace_max[a])
                {
                    return bad(format!(
                        "safety.workspace_min/max axis {a} must be finite, min < max"
                    ));
                }
            }
            if !non_negative(sf.min_height)
                || !positive(sf.tcp_speed_max)
                || !positive(sf.stale_after)
            {
                return bad(
                    "safety.min_height ≥ 0, safety.tcp_speed_max and safety.stale_after > 0".into(),
                );
            }
        }
        if let Some(m) = &self.motion {
            for j in 0..6 {
                if !(positive(m.joint_velocity[j])
                    && positive(m.joint_acceleration[j])
                    && positive(m.joint_jerk[j]))
                {
                    return bad(format!("motion limits of joint {j} must be positive"));
                }
                if let Some(sf) = &self.safety
                    && m.joint_velocity[j] > sf.joint_speed_max[j]
                {
                    return bad(format!(
                        "motion.joint_velocity of joint {j} exceeds safety.joint_speed_max: the \
                         envelope would stop every fast move"
                    ));
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shared_example_and_the_deployed_cell_parse() {
        let deployed = Cell::from_toml_str(EXAMPLE_CELL).unwrap();
        assert_eq!(deployed.arms.len(), 2);
        assert_eq!(deployed.tools.len(), 3);
        // The design sketch beside the architecture must stay readable by the real schema.
        let shared = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/cell.example.toml");
        if shared.exists() {
            let sketch = Cell::load(&shared).unwrap();
            assert_eq!(sketch.cell.bus_prefix, deployed.cell.bus_prefix);
        }
    }

    #[test]
    fn safety_and_motion_limits_come_from_the_cell_or_are_refused() {
        let cell = Cell::from_toml_str(EXAMPLE_CELL).unwrap();
        let env = cell.envelope_limits().unwrap();
        assert!(env.min_height > 0.0 && env.stale_after > 0.0);
        let lim = cell.limiter_limits().unwrap();
        assert!(lim.iter().all(|l| l.vmax > 0.0 && l.jmax > l.amax));
        assert_eq!(cell.gripper.tcp_offset, [0.0, 0.0, 0.15]);

        let start = EXAMPLE_CELL.find("[safety]").unwrap();
        let end = EXAMPLE_CELL.find("[motion]").unwrap();
        let no_safety = format!("{}{}", &EXAMPLE_CELL[..start], &EXAMPLE_CELL[end..]);
        let cell = Cell::from_toml_str(&no_safety).unwrap();
        let e = cell.envelope_limits().unwrap_err().to_string();
        assert!(e.contains("[safety]"), "{e}");

        let too_fast = EXAMPLE_CELL.replacen("joint_velocity = [2.0", "joint_velocity = [9.0", 1);
        let e = Cell::from_toml_str(&too_fast).unwrap_err().to_string();
        assert!(e.contains("exceeds safety.joint_speed_max"), "{e}");
    }

    #[test]
    fn every_tool_of_the_cell_has_a_model() {
        let cell = Cell::from_toml_str(EXAMPLE_CELL).unwrap();
        for tool in &cell.tools {
            let m = tool.model(cell.block.radius).unwrap();
            assert_eq!(m.segments.len(), tool.segment_count(), "{}", tool.name);
            assert!(!m.key_points.is_empty(), "{}", tool.name);
        }
    }

    #[test]
    fn typos_and_nonsense_are_named() {
        let typo = EXAMPLE_CELL.replace("friction = 0.35", "fricton = 0.35");
        let e = Cell::from_toml_str(&typo).unwrap_err().to_string();
        assert!(e.contains("fricton"), "{e}");

        let gain = EXAMPLE_CELL.replacen("gain = 500", "gain = 5", 1);
        let e = Cell::from_toml_str(&gain).unwrap_err().to_string();
        assert!(e.contains("servo.gain"), "{e}");

        let dup = EXAMPLE_CELL.replace("marker = 11", "marker = 10");
        let e = Cell::from_toml_str(&dup).unwrap_err().to_string();
        assert!(e.contains("share marker 10"), "{e}");

        let prefix = EXAMPLE_CELL.replace("corvid/paper-dual-ur3\"", "corvid/ bad\"");
        assert!(matches!(
            Cell::from_toml_str(&prefix),
            Err(CellError::Invalid(_))
        ));
        assert!(matches!(
            Cell::from_toml_str("not toml at all ["),
            Err(CellError::Parse(_))
        ));
        assert!(matches!(
            Cell::load(Path::new("/nonexistent/cell.toml")),
            Err(CellError::Io { .. })
        ));
    }
}
