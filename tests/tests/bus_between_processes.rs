//! Two real processes exchange every message type through iceoryx2 shared memory.

use std::time::Duration;

use corvid_tests::*;
use rt_core::ArmId;
use shm_bus::wire::*;
use shm_bus::{IpcBus, Message, Qos, Text, Topic, Topics};

const PEER: &str = env!("CARGO_BIN_EXE_bus-peer");
const WAIT: Duration = Duration::from_secs(10);

fn first<M: Message>(sub: &mut shm_bus::bus::Subscriber<iceoryx2::service::ipc::Service, M>) -> M {
    wait_for(WAIT, || sub.recv().unwrap()).unwrap_or_else(|| panic!("no {} arrived", M::NAME))
}

#[test]
fn every_message_type_crosses_between_processes() {
    let prefix = unique_prefix("all-types");
    let topics = Topics::new(&prefix, TEST_FRAME_BYTES).unwrap();
    let bus = IpcBus::open("test-all-types").unwrap();
    // Subscribe before the peer starts, so nothing is missed.
    let mut states: Vec<_> = ArmId::ALL
        .iter()
        .map(|&a| (a, bus.subscriber(&topics.arm_state(a)).unwrap()))
        .collect();
    let mut stats: Vec<_> = ArmId::ALL
        .iter()
        .map(|&a| (a, bus.subscriber(&topics.loop_stats(a)).unwrap()))
        .collect();
    let mut subtasks: Vec<_> = ArmId::ALL
        .iter()
        .map(|&a| (a, bus.subscriber(&topics.subtask(a)).unwrap()))
        .collect();
    let mut scene = bus.subscriber(&topics.scene()).unwrap();
    let mut model = bus.subscriber(&topics.tool_model(1)).unwrap();
    let mut plan = bus.subscriber(&topics.plan()).unwrap();
    let mut frames = bus.frame_subscriber(&topics.camera()).unwrap();
    let mut statuses: Vec<_> = ArmId::ALL
        .iter()
        .map(|&a| (a, bus.subscriber(&topics.subtask_status(a)).unwrap()))
        .collect();

    let _peer = KillOnDrop::spawn(PEER, &["all", &prefix]);

    for (arm, sub) in &mut states {
        let got = first(sub);
        assert_eq!(got, with_header(sample_arm_state(*arm), &got));
        assert!(got.seq >= 1 && got.stamp_ns > 0);
    }
    for (arm, sub) in &mut stats {
        let got = first(sub);
        assert_eq!(got, with_header(sample_loop_stats(*arm), &got));
    }
    for (arm, sub) in &mut subtasks {
        let got = first(sub);
        assert_eq!(got, with_header(sample_subtask(*arm), &got));
    }
    let got = first(&mut scene);
    assert_eq!(got, with_header(sample_scene(), &got));
    let got = first(&mut model);
    assert_eq!(got, with_header(sample_tool_model(), &got));
    let got = first(&mut plan);
    assert_eq!(got, with_header(sample_plan(), &got));

    let (header, ok) = wait_for(WAIT, || {
        frames
            .recv_with(|h, px| (*h, px.iter().enumerate().all(|(i, &p)| p == pixel(i))))
            .unwrap()
    })
    .expect("a frame arrived");
    assert!(ok, "frame pixels intact");
    assert_eq!(header.data_len(), TEST_FRAME_BYTES);
    let want = with_header(sample_frame_header(), &header);
    assert_eq!(header, want);

    // The other direction: subtasks from this process, statuses echoed by the peer.
    for (i, (arm, status_sub)) in statuses.iter_mut().enumerate() {
        let echo = Topic::<Subtask>::new(format!("{prefix}/echo/{arm}/subtask"), Qos::COMMAND);
        let mut p = bus.publisher(&echo).unwrap();
        let id = 1000 + i as u32;
        let echoed = wait_for(WAIT, || {
            p.publish(&Subtask {
                id,
                ..sample_subtask(*arm)
            })
            .unwrap();
            std::thread::sleep(Duration::from_millis(5));
            let mut found = None;
            while let Some(s) = status_sub.recv().unwrap() {
                if s.subtask_id == id {
                    found = Some(s);
                }
            }
            found
        })
        .expect("the peer echoed the subtask as a status");
        let mut want = sample_status(*arm);
        want.subtask_id = id;
        assert_eq!(echoed, with_header(want, &echoed));
    }

    // Request-response: a planning request and its reply.
    let mut client = bus.client(&topics.planner()).unwrap();
    let req = PlanRequest {
        id: 9,
        instruction: Text::new("push the block to the target").unwrap(),
        ..Default::default()
    };
    let reply = wait_for(WAIT, || client.call(&req, Duration::from_millis(200)).ok())
        .expect("the peer answered");
    assert_eq!(reply.request_id, 9);
    assert_eq!(reply.status, reply_status::OK);
    assert_eq!(reply.reason.as_str(), "echo: push the block to the target");
    assert_eq!(reply.plan, with_header(sample_plan(), &reply.plan));
}

#[test]
fn a_peer_with_another_layout_is_refused_and_told_the_type() {
    let prefix = unique_prefix("layout");
    let topics = Topics::new(&prefix, TEST_FRAME_BYTES).unwrap();
    let bus = IpcBus::open("test-layout").unwrap();
    let _publ = bus.publisher(&topics.arm_state(ArmId::Right)).unwrap();
    let out = std::process::Command::new(PEER)
        .args(["old-layout", &prefix])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("carries another layout"), "{stderr}");
    assert!(stderr.contains("corvid.ArmState@"), "{stderr}");
    assert!(
        stderr.contains(&topics.arm_state(ArmId::Right).name),
        "{stderr}"
    );
}
