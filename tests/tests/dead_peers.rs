//! A publisher killed with SIGKILL: the subscriber notices, and the next start cleans up.

use std::io::{BufRead, BufReader};
use std::time::Duration;

use corvid_tests::*;
use iceoryx2::service::ipc;
use rt_core::ArmId;
use shm_bus::bus::dead_nodes;
use shm_bus::{IpcBus, Topics};

const PEER: &str = env!("CARGO_BIN_EXE_bus-peer");

fn start_state_peer(prefix: &str) -> KillOnDrop {
    let mut peer = KillOnDrop::spawn(PEER, &["state", prefix]);
    let mut line = String::new();
    BufReader::new(peer.0.stdout.as_mut().unwrap())
        .read_line(&mut line)
        .unwrap();
    assert!(line.starts_with("ready"), "peer said {line:?}");
    peer
}

#[test]
fn a_killed_publisher_is_noticed_and_its_stale_node_cleaned_at_the_next_start() {
    let prefix = unique_prefix("dead");
    let topics = Topics::new(&prefix, TEST_FRAME_BYTES).unwrap();
    let bus = IpcBus::open("test-dead").unwrap();
    let mut sub = bus.subscriber(&topics.arm_state(ArmId::Right)).unwrap();

    let mut peer = start_state_peer(&prefix);
    let pid = peer.pid();
    wait_for(Duration::from_secs(10), || sub.recv().unwrap()).expect("data flows");
    assert_eq!(sub.live_publishers(&bus), 1);

    peer.kill9();
    // The node's shared memory is still there: the process could not clean up.
    assert!(
        dead_nodes::<ipc::Service>()
            .unwrap()
            .iter()
            .any(|d| d.pid == pid),
        "the killed peer left a dead node behind"
    );
    // The subscriber notices: no live publisher any more.
    let noticed = wait_for(Duration::from_secs(5), || {
        (sub.live_publishers(&bus) == 0).then_some(())
    });
    assert!(noticed.is_some(), "the dead publisher is still counted");
    assert!(
        !dead_nodes::<ipc::Service>()
            .unwrap()
            .iter()
            .any(|d| d.pid == pid),
        "noticing it removed its node"
    );

    // Kill another one and let the next start (a new peer process) clean it.
    let mut second = start_state_peer(&prefix);
    let second_pid = second.pid();
    second.kill9();
    assert!(
        dead_nodes::<ipc::Service>()
            .unwrap()
            .iter()
            .any(|d| d.pid == second_pid)
    );
    let third = start_state_peer(&prefix); // Bus::open cleans dead nodes at start
    assert!(
        !dead_nodes::<ipc::Service>()
            .unwrap()
            .iter()
            .any(|d| d.pid == second_pid),
        "the next start removed the stale node"
    );
    while sub.recv().unwrap().is_some() {}
    wait_for(Duration::from_secs(10), || sub.recv().unwrap())
        .expect("the new publisher's data flows");
    assert_eq!(sub.live_publishers(&bus), 1);
    drop(third);
}
