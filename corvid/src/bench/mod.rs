//! Benchmarks that print figures (never timed unit tests: this kind of machine is a noisy shared
//! VM, so what is reported is percentiles and ratios measured side by side in one run).

pub mod bus;
pub mod controllers;
pub mod limiter;
pub mod stats;

/// Pins the calling thread to `cpu`; `false` (and a note) when the machine has no such CPU.
pub fn pin_current_thread(cpu: usize) -> bool {
    // SAFETY: a zeroed cpu_set_t is a valid empty set; CPU_SET writes inside it; the call only
    // reads it.
    unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        libc::CPU_SET(cpu, &mut set);
        libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set) == 0
    }
}

/// Online CPUs.
pub fn cpu_count() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}
