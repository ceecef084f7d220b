//! Allocations on the hard loop's bus path, counted by a global allocator: the newest-value
//! reads allocate nothing; a publish allocates exactly what iceoryx2 itself does.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use rt_core::ArmId;
use shm_bus::wire::*;
use shm_bus::{LocalBus, Topics};

struct Counting;

thread_local! {
    // Per thread, so tests running in parallel do not count each other's allocations.
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
}

fn count_one() {
    let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
}

// SAFETY: forwards to the system allocator; only counts calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count_one();
        // SAFETY: same contract as ours.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as ours.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new: usize) -> *mut u8 {
        count_one();
        // SAFETY: same contract as ours.
        unsafe { System.realloc(ptr, layout, new) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocs() -> u64 {
    ALLOCS.with(|c| c.get())
}

#[test]
fn newest_value_reads_allocate_nothing() {
    let t = Topics::new(&format!("corvid-test/noalloc-{}", std::process::id()), 16).unwrap();
    let bus = LocalBus::open("noalloc").unwrap();
    let mut scene_pub = bus.publisher(&t.scene()).unwrap();
    let mut model_pub = bus.publisher(&t.tool_model(0)).unwrap();
    let mut subtask_pub = bus.publisher(&t.subtask(ArmId::Right)).unwrap();
    let mut scene_sub = bus.subscriber_with_buffer(&t.scene(), 2).unwrap();
    let mut model_sub = bus.subscriber_with_buffer(&t.tool_model(0), 2).unwrap();
    let mut subtask_sub = bus
        .subscriber_with_buffer(&t.subtask(ArmId::Right), 2)
        .unwrap();

    let scene = Scene::default();
    for _ in 0..10 {
        scene_pub.publish(&scene).unwrap();
        let _ = scene_sub.latest().unwrap();
        let _ = model_sub.latest().unwrap();
        let _ = subtask_sub.latest().unwrap();
    }

    // Only the loop's reads are counted; the publishes stand in for other processes.
    let mut in_reads = 0u64;
    let mut fresh = 0u64;
    for cycle in 0..10_000u64 {
        if cycle % 16 == 0 {
            scene_pub.publish(&scene).unwrap(); // the camera, every 16th cycle
        }
        if cycle % 1000 == 0 {
            model_pub.publish(&ToolModelMsg::default()).unwrap();
            subtask_pub.publish(&Subtask::default()).unwrap();
        }
        let before = allocs();
        if scene_sub.latest().unwrap().is_some() {
            fresh += 1;
        }
        let _ = model_sub.latest().unwrap();
        let _ = subtask_sub.latest().unwrap();
        let _ = scene_sub.newest();
        in_reads += allocs() - before;
    }
    assert_eq!(fresh, 625, "every camera scene was seen exactly once");
    assert_eq!(
        in_reads, 0,
        "allocations in 10,000 cycles of newest-value reads"
    );
}

/// iceoryx2 0.10 creates one small reference-counted handle on the heap for every loaned sample
/// (upstream issue eclipse-iceoryx/iceoryx2#101, open). corvid's publish path adds nothing to it.
/// This test pins that figure: if it grows, corvid added an allocation; if upstream removes it,
/// the test says so and the hard loop's publish path becomes allocation-free.
#[test]
fn publishing_allocates_only_iceoryx2s_sample_handle() {
    let t = Topics::new(&format!("corvid-test/puballoc-{}", std::process::id()), 16).unwrap();
    let bus = LocalBus::open("puballoc").unwrap();
    let mut state_pub = bus.publisher(&t.arm_state(ArmId::Right)).unwrap();
    let mut status_pub = bus.publisher(&t.subtask_status(ArmId::Right)).unwrap();
    let mut state_sub = bus
        .subscriber_with_buffer(&t.arm_state(ArmId::Right), 2)
        .unwrap();
    for _ in 0..10 {
        state_pub.publish(&ArmState::default()).unwrap();
        status_pub.publish(&SubtaskStatus::default()).unwrap();
        let _ = state_sub.latest().unwrap();
    }
    let n = 10_000u64;
    let before = allocs();
    let mut state = ArmState::default();
    for cycle in 0..n {
        state.robot_time = cycle as f64 * 0.002;
        state_pub.publish(&state).unwrap();
        status_pub.publish(&SubtaskStatus::default()).unwrap();
        let _ = state_sub.latest().unwrap();
    }
    let per_publish = (allocs() - before) as f64 / (2 * n) as f64;
    assert!(
        per_publish <= 1.0,
        "{per_publish} allocations per publish: corvid added some"
    );
    assert!(
        per_publish > 0.0,
        "iceoryx2 no longer allocates per sample: update this test and the arm-driver notes"
    );
}

/// A `fmt::Write` into a fixed stack buffer (what a real-time logger would use).
struct StackText {
    buf: [u8; 256],
    len: usize,
}

impl core::fmt::Write for StackText {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        let end = self.len + s.len();
        if end > self.buf.len() {
            return Err(core::fmt::Error);
        }
        self.buf[self.len..end].copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

#[test]
fn formatting_a_hot_path_error_allocates_nothing() {
    use core::fmt::Write as _;
    let errors = [
        shm_bus::BusError::Receive(iceoryx2::port::ReceiveError::ExceedsMaxBorrows),
        shm_bus::BusError::Send(iceoryx2::port::SendError::ConnectionCorrupted),
        shm_bus::BusError::Loan(iceoryx2::port::LoanError::OutOfMemory),
        shm_bus::BusError::FrameTooLarge { len: 10, max: 5 },
    ];
    let before = allocs();
    let mut total = 0;
    for e in &errors {
        let mut out = StackText {
            buf: [0; 256],
            len: 0,
        };
        write!(out, "{e}").unwrap();
        total += out.len;
    }
    assert_eq!(allocs() - before, 0);
    assert!(total > 40);
}
