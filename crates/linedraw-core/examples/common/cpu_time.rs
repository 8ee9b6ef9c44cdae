//! CPU time for the cost examples (`batch_cost`, `prepare_cost`): CPU time stays comparable
//! on a machine that other work shares, where wall time does not.

/// `clock_gettime`'s clock of the calling thread's CPU time.
#[allow(dead_code)]
pub const THREAD: i32 = 3;
/// `clock_gettime`'s clock of the whole process's CPU time.
#[allow(dead_code)]
pub const PROCESS: i32 = 2;

/// CPU time of `clock` ([`THREAD`] or [`PROCESS`]) in nanoseconds, or `None` where it cannot
/// be read (other systems than 64-bit Linux).
#[cfg(all(target_os = "linux", target_pointer_width = "64"))]
pub fn cpu_ns(clock: i32) -> Option<u64> {
    #[repr(C)]
    struct Timespec {
        sec: i64,
        nsec: i64,
    }
    unsafe extern "C" {
        fn clock_gettime(clock: i32, tp: *mut Timespec) -> i32;
    }
    let mut t = Timespec { sec: 0, nsec: 0 };
    // SAFETY: `t` is a valid, writable timespec (64-bit Linux layout).
    let rc = unsafe { clock_gettime(clock, &mut t) };
    (rc == 0).then(|| t.sec as u64 * 1_000_000_000 + t.nsec as u64)
}

/// CPU time is not read on this system.
#[cfg(not(all(target_os = "linux", target_pointer_width = "64")))]
pub fn cpu_ns(_clock: i32) -> Option<u64> {
    None
}
