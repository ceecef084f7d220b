//! corvid's RTDE client allocates nothing in its steady state: `recv_newest` and `send`, every
//! cycle for 5,000 cycles at 500 Hz against the simulated controller (counting allocator, counted
//! on the client's thread only — the simulator's threads allocate as they please).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::net::{IpAddr, Ipv4Addr};
use std::time::{Duration, Instant};

use arm_driver::rtde::{RtdeClient, Value};
use sim::controller::{ControllerOptions, Persona, SimController};

struct Counting;
thread_local! {
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
}
// SAFETY: forwards to the system allocator; only counts calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
        // SAFETY: same contract as ours.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as ours.
        unsafe { System.dealloc(ptr, layout) }
    }
}
#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn the_steady_state_receive_and_send_allocate_nothing() {
    let s = SimController::start(&ControllerOptions::ephemeral(
        IpAddr::V4(Ipv4Addr::LOCALHOST),
        Persona::Ur3e,
    ))
    .unwrap();
    let mut c = RtdeClient::connect(s.rtde_addr(), Duration::from_secs(2)).unwrap();
    c.setup_outputs(
        500.0,
        &[
            "timestamp",
            "actual_q",
            "actual_qd",
            "robot_mode",
            "output_int_register_24",
        ],
    )
    .unwrap();
    let r = c
        .setup_inputs(&[
            "input_int_register_25",
            "input_double_register_24",
            "input_double_register_25",
        ])
        .unwrap();
    c.start().unwrap();
    for _ in 0..50 {
        c.recv_newest(Instant::now() + Duration::from_secs(1))
            .unwrap();
    }
    let before = ALLOCS.with(|a| a.get());
    let mut sum = 0.0;
    for k in 0..5000 {
        let d = c
            .recv_newest(Instant::now() + Duration::from_secs(1))
            .unwrap();
        sum += d.f64(0).unwrap() + d.vec6(1).unwrap()[0];
        c.send(&r, &[Value::I32(k), Value::F64(0.1), Value::F64(0.2)])
            .unwrap();
    }
    let after = ALLOCS.with(|a| a.get());
    assert!(sum.is_finite());
    assert_eq!(after - before, 0, "allocations in 5,000 cycles");
}
