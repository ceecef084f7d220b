//! The bus inside one process (`local::Service`): semantics of the typed ports.

use std::time::Duration;

use rt_core::ArmId;
use shm_bus::wire::*;
use shm_bus::{LocalBus, Qos, Text, Topic, Topics};

fn topics(test: &str) -> Topics {
    Topics::new(
        &format!("corvid-test/{test}-{}", std::process::id()),
        64 * 48,
    )
    .unwrap()
}

#[test]
fn latest_keeps_only_the_newest_and_publisher_stamps_headers() {
    let bus = LocalBus::open("latest").unwrap();
    let t = topics("latest").arm_state(ArmId::Right);
    let mut publ = bus.publisher(&t).unwrap();
    let mut sub = bus.subscriber_with_buffer(&t, 8).unwrap();
    assert!(sub.latest().unwrap().is_none());
    for i in 0..5 {
        let s = ArmState {
            robot_time: i as f64,
            ..Default::default()
        };
        assert_eq!(publ.publish(&s).unwrap(), i + 1);
    }
    let newest = *sub.latest().unwrap().expect("something arrived");
    assert_eq!(newest.robot_time, 4.0);
    assert_eq!(newest.seq, 5);
    assert!(newest.stamp_ns > 0);
    assert!(sub.latest().unwrap().is_none(), "nothing new");
    assert_eq!(
        sub.newest().unwrap().seq,
        5,
        "the newest value stays readable"
    );
}

#[test]
fn a_late_subscriber_gets_the_newest_state_but_no_old_command() {
    let bus = LocalBus::open("late").unwrap();
    let t = topics("late");
    let mut models = bus.publisher(&t.tool_model(1)).unwrap();
    let mut subtasks = bus.publisher(&t.subtask(ArmId::Left)).unwrap();
    models
        .publish(&ToolModelMsg {
            tool: 1,
            ..Default::default()
        })
        .unwrap();
    subtasks
        .publish(&Subtask {
            id: 7,
            ..Default::default()
        })
        .unwrap();
    let mut model_sub = bus.subscriber(&t.tool_model(1)).unwrap();
    let mut subtask_sub = bus.subscriber(&t.subtask(ArmId::Left)).unwrap();
    assert!(
        model_sub.latest().unwrap().is_none(),
        "history waits for the publisher"
    );
    models.update_connections().unwrap();
    subtasks.update_connections().unwrap();
    assert_eq!(model_sub.latest().unwrap().unwrap().tool, 1);
    assert!(subtask_sub.latest().unwrap().is_none());
}

#[test]
fn request_response_round_trip() {
    let bus = LocalBus::open("rr").unwrap();
    let t = topics("rr").planner();
    let mut server = bus.server(&t).unwrap();
    let mut client = bus.client(&t).unwrap();
    let req = PlanRequest {
        id: 42,
        instruction: Text::new("push the block to the target").unwrap(),
        ..Default::default()
    };
    let pending = client.request(&req).unwrap();
    assert_eq!(pending.servers(), 1);
    let got = server.receive().unwrap().expect("request arrived");
    assert_eq!(
        got.payload().instruction.as_str(),
        "push the block to the target"
    );
    let mut reply = PlanReply {
        request_id: got.payload().id,
        status: reply_status::OK,
        ..Default::default()
    };
    reply.plan.steps.push(PlanStep::default()).unwrap();
    server.reply(&got, &reply).unwrap();
    let rep = pending.try_reply().unwrap().expect("reply arrived");
    assert_eq!(rep.request_id, 42);
    assert_eq!(rep.plan.steps.len(), 1);
}

#[test]
fn a_call_nobody_answers_times_out() {
    let bus = LocalBus::open("rr-timeout").unwrap();
    let t = topics("rr-timeout").planner();
    let mut client = bus.client::<PlanRequest, PlanReply>(&t).unwrap();
    let e = client
        .call(&PlanRequest::default(), Duration::from_millis(20))
        .unwrap_err();
    assert!(e.to_string().contains("no reply"), "{e}");
}

#[test]
fn frames_travel_as_slices_with_a_header_and_are_bounded() {
    let bus = LocalBus::open("frames").unwrap();
    let t = topics("frames").camera();
    let mut publ = bus.frame_publisher(&t).unwrap();
    let mut sub = bus.frame_subscriber(&t).unwrap();
    let header = FrameHeader {
        width: 64,
        height: 48,
        stride: 64,
        format: pixel_format::GRAY8,
        capture_ns: 9,
        ..Default::default()
    };
    publ.publish_with(header, |px| {
        for (i, p) in px.iter_mut().enumerate() {
            *p = i as u8;
        }
    })
    .unwrap();
    let (h, sum) = sub
        .latest_with(|h, px| (*h, px.iter().map(|&b| b as u64).sum::<u64>()))
        .unwrap()
        .expect("frame arrived");
    assert_eq!((h.width, h.height, h.capture_ns, h.seq), (64, 48, 9, 1));
    assert_eq!(sum, (0..64 * 48).map(|i| (i as u8) as u64).sum::<u64>());
    let too_big = FrameHeader {
        height: 49,
        ..header
    };
    assert!(publ.publish_with(too_big, |_| {}).is_err());
}

#[test]
fn a_subscriber_of_another_layout_is_refused_with_the_type_name() {
    shm_bus::wire_message! {
        /// ArmState as an older build might have had it: same name, other fields.
        pub struct OldArmState : "corvid.ArmState" {
            pub robot_time: f64,
            pub q: [f64; 6],
        }
    }
    let bus = LocalBus::open("layout").unwrap();
    let name = topics("layout").arm_state(ArmId::Right).name;
    let _publ = bus
        .publisher(&Topic::<ArmState>::new(&name, Qos::STATE))
        .unwrap();
    let e = bus
        .subscriber(&Topic::<OldArmState>::new(&name, Qos::STATE))
        .err()
        .expect("a different layout must not connect");
    let text = e.to_string();
    assert!(text.contains("corvid.ArmState@"), "{text}");
    assert!(matches!(e, shm_bus::BusError::IncompatibleType { .. }));
}

#[test]
fn type_names_carry_distinct_layout_ids() {
    use shm_bus::Message;
    let names = [
        <ArmState as Message>::type_name(),
        <Scene as Message>::type_name(),
        <ToolModelMsg as Message>::type_name(),
        <Subtask as Message>::type_name(),
        <SubtaskStatus as Message>::type_name(),
        <Plan as Message>::type_name(),
        <LoopStats as Message>::type_name(),
        <PlanRequest as Message>::type_name(),
        <PlanReply as Message>::type_name(),
        <FrameHeader as Message>::type_name(),
    ];
    for n in names {
        assert!(
            n.starts_with("corvid.") && n.len() == n.find('@').unwrap() + 17,
            "{n}"
        );
    }
    let mut sorted = names.to_vec();
    sorted.sort();
    sorted.dedup();
    assert_eq!(sorted.len(), names.len());
}

#[test]
fn bad_wire_codes_are_rejected_not_trusted() {
    let step = PlanStep {
        function: 99,
        arm: 7,
        goal_kind: 200,
        ..Default::default()
    };
    assert_eq!(step.function().unwrap_err().code, 99);
    assert!(step.arm().is_err());
    assert!(step.goal_kind().is_err());
    let ok = PlanStep {
        function: rt_core::MotionFunction::Interact.code(),
        arm: ArmId::Left.code(),
        goal_kind: rt_core::GoalKind::Target.code(),
        ..Default::default()
    };
    assert_eq!(ok.function().unwrap(), rt_core::MotionFunction::Interact);
    assert_eq!(ok.arm().unwrap(), ArmId::Left);
}
