//! Service names and quality of service of every topic of a cell.
//!
//! Names are `<bus_prefix>/<path>`, e.g. `corvid/paper-dual-ur3/arm/right/state`. The QoS of a
//! topic is fixed here, in one place, because iceoryx2 refuses to open a service whose QoS differs
//! from the one it was created with.

use core::marker::PhantomData;

use rt_core::ArmId;
use rt_core::capacity::MAX_TOOLS;

use crate::BusError;
use crate::wire::*;

/// Quality of service of a publish-subscribe topic.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Qos {
    /// Publishers at most.
    pub max_publishers: usize,
    /// Subscribers at most.
    pub max_subscribers: usize,
    /// Largest buffer a subscriber may ask for.
    pub max_buffer: usize,
    /// Samples a late-joining subscriber receives (1: the newest value).
    pub history: usize,
    /// When a subscriber's buffer is full the oldest sample is dropped (never block the publisher).
    pub safe_overflow: bool,
}

impl Qos {
    /// Newest-value topics: state, scene, models, stats. A late joiner gets the newest value.
    pub const STATE: Qos = Qos {
        max_publishers: 2,
        max_subscribers: 16,
        max_buffer: 64,
        history: 1,
        safe_overflow: true,
    };
    /// Commands: a late joiner must not act on an old command, so no history.
    pub const COMMAND: Qos = Qos {
        max_publishers: 2,
        max_subscribers: 16,
        max_buffer: 64,
        history: 0,
        safe_overflow: true,
    };
}

/// A typed publish-subscribe topic.
#[derive(Clone, Debug)]
pub struct Topic<M> {
    /// Full service name.
    pub name: String,
    /// Its QoS.
    pub qos: Qos,
    _m: PhantomData<fn() -> M>,
}

impl<M> Topic<M> {
    /// A topic with a full name and a QoS (for tests and tools; cells use [`Topics`]).
    pub fn new(name: impl Into<String>, qos: Qos) -> Topic<M> {
        Topic {
            name: name.into(),
            qos,
            _m: PhantomData,
        }
    }
}

/// The camera topic: frames as `[u8]` slices behind a [`FrameHeader`].
#[derive(Clone, Debug)]
pub struct FrameTopic {
    /// Full service name.
    pub name: String,
    /// Largest frame in bytes (the cell's camera size).
    pub max_bytes: usize,
}

/// A request-response service.
#[derive(Clone, Debug)]
pub struct ServiceTopic<Req, Rep> {
    /// Full service name.
    pub name: String,
    _m: PhantomData<fn() -> (Req, Rep)>,
}

impl<Req, Rep> ServiceTopic<Req, Rep> {
    /// A service with a full name.
    pub fn new(name: impl Into<String>) -> Self {
        ServiceTopic {
            name: name.into(),
            _m: PhantomData,
        }
    }
}

/// What kind of payload a topic carries, for tools that handle every topic (the recorder).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TopicKind {
    /// [`ArmState`].
    ArmState,
    /// [`Subtask`].
    Subtask,
    /// [`SubtaskStatus`].
    SubtaskStatus,
    /// [`LoopStats`].
    LoopStats,
    /// [`Scene`].
    Scene,
    /// [`ToolModelMsg`].
    ToolModel,
    /// [`Plan`].
    Plan,
    /// Camera frames ([`FrameHeader`] + pixels).
    Frames,
}

/// Every topic of one cell.
#[derive(Clone, Debug)]
pub struct Topics {
    prefix: String,
    frame_bytes: usize,
}

impl Topics {
    /// The topics under `prefix` (the cell's `bus_prefix`); camera frames up to `frame_bytes`.
    pub fn new(prefix: &str, frame_bytes: usize) -> Result<Topics, BusError> {
        let ok = !prefix.is_empty()
            && !prefix.starts_with('/')
            && !prefix.ends_with('/')
            && prefix
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "/-_.".contains(c));
        if !ok {
            return Err(BusError::InvalidName {
                name: prefix.to_owned(),
                reason: "a bus prefix is ASCII letters, digits, '/', '-', '_', '.', \
                         without a leading or trailing '/'",
            });
        }
        Ok(Topics {
            prefix: prefix.to_owned(),
            frame_bytes,
        })
    }

    /// The prefix.
    pub fn prefix(&self) -> &str {
        &self.prefix
    }

    fn name(&self, path: &str) -> String {
        format!("{}/{}", self.prefix, path)
    }

    /// `arm/<arm>/state`: [`ArmState`] every servo cycle.
    pub fn arm_state(&self, arm: ArmId) -> Topic<ArmState> {
        Topic::new(self.name(&format!("arm/{arm}/state")), Qos::STATE)
    }
    /// `arm/<arm>/subtask`: [`Subtask`] commands from the executive.
    pub fn subtask(&self, arm: ArmId) -> Topic<Subtask> {
        Topic::new(self.name(&format!("arm/{arm}/subtask")), Qos::COMMAND)
    }
    /// `arm/<arm>/status`: [`SubtaskStatus`].
    pub fn subtask_status(&self, arm: ArmId) -> Topic<SubtaskStatus> {
        Topic::new(self.name(&format!("arm/{arm}/status")), Qos::STATE)
    }
    /// `arm/<arm>/loop`: [`LoopStats`].
    pub fn loop_stats(&self, arm: ArmId) -> Topic<LoopStats> {
        Topic::new(self.name(&format!("arm/{arm}/loop")), Qos::STATE)
    }
    /// `scene`: [`Scene`].
    pub fn scene(&self) -> Topic<Scene> {
        Topic::new(self.name("scene"), Qos::STATE)
    }
    /// `tool/<index>/model`: [`ToolModelMsg`] of the cell's tool `index`.
    pub fn tool_model(&self, tool: u8) -> Topic<ToolModelMsg> {
        Topic::new(self.name(&format!("tool/{tool}/model")), Qos::STATE)
    }
    /// `plan`: the [`Plan`] being run.
    pub fn plan(&self) -> Topic<Plan> {
        Topic::new(self.name("plan"), Qos::STATE)
    }
    /// `camera/frames`.
    pub fn camera(&self) -> FrameTopic {
        FrameTopic {
            name: self.name("camera/frames"),
            max_bytes: self.frame_bytes,
        }
    }
    /// `planner`: [`PlanRequest`] → [`PlanReply`].
    pub fn planner(&self) -> ServiceTopic<PlanRequest, PlanReply> {
        ServiceTopic::new(self.name("planner"))
    }

    /// Every publish-subscribe topic of the cell with its kind, in a fixed order (the recorder's
    /// topic table). Tool models are listed for every slot up to [`MAX_TOOLS`].
    pub fn all(&self) -> Vec<(String, TopicKind)> {
        let mut v = Vec::new();
        for arm in ArmId::ALL {
            v.push((self.arm_state(arm).name, TopicKind::ArmState));
            v.push((self.subtask(arm).name, TopicKind::Subtask));
            v.push((self.subtask_status(arm).name, TopicKind::SubtaskStatus));
            v.push((self.loop_stats(arm).name, TopicKind::LoopStats));
        }
        v.push((self.scene().name, TopicKind::Scene));
        for tool in 0..MAX_TOOLS as u8 {
            v.push((self.tool_model(tool).name, TopicKind::ToolModel));
        }
        v.push((self.plan().name, TopicKind::Plan));
        v.push((self.camera().name, TopicKind::Frames));
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_under_the_prefix_and_unique() {
        let t = Topics::new("corvid/cell-a", 100).unwrap();
        assert_eq!(
            t.arm_state(ArmId::Left).name,
            "corvid/cell-a/arm/left/state"
        );
        let all = t.all();
        let mut names: Vec<_> = all.iter().map(|(n, _)| n.clone()).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), all.len());
        assert!(names.iter().all(|n| n.starts_with("corvid/cell-a/")));
        for bad in ["", "/corvid", "corvid/", "corvid cell", "corvid/ü"] {
            assert!(Topics::new(bad, 1).is_err(), "{bad:?}");
        }
    }
}
