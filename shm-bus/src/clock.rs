//! The one clock of corvid's stamps: `CLOCK_MONOTONIC` in nanoseconds.
//!
//! It is the same clock in every process on the host, so a stamp taken by one process can be
//! compared with `now` in another (that is how `corvid bench bus` measures one-way latency).
//! Robot time (RTDE `timestamp`) is a different clock and is carried beside stamps, never mixed.

/// Nanoseconds of `CLOCK_MONOTONIC`.
pub fn monotonic_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; CLOCK_MONOTONIC always exists on Linux.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    debug_assert_eq!(rc, 0);
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

#[cfg(test)]
mod tests {
    #[test]
    fn monotonic_never_goes_back() {
        let a = super::monotonic_ns();
        let b = super::monotonic_ns();
        assert!(b >= a && a > 0);
    }
}
