//! What the speed examples share: CPU clocks that a loaded machine's waits for a core do not
//! inflate, the FNV-1a checksum that shows two builds stepped the same, and a median. (A
//! module folder, not an example: cargo builds only `examples/*.rs` and `examples/*/main.rs`.)
//! Each example uses a part of it.
#![allow(dead_code)]

/// `struct timespec` of Linux x86-64.
#[repr(C)]
struct Timespec {
    sec: i64,
    nsec: i64,
}

extern "C" {
    fn clock_gettime(clock: i32, t: *mut Timespec) -> i32;
}

/// The clock `clock` (a Linux `CLOCK_*` id) in nanoseconds.
fn clock_ns(clock: i32) -> f64 {
    let mut t = Timespec { sec: 0, nsec: 0 };
    // SAFETY: clock_gettime writes one timespec through a valid pointer.
    let rc = unsafe { clock_gettime(clock, &mut t) };
    assert_eq!(rc, 0);
    t.sec as f64 * 1e9 + t.nsec as f64
}

/// This thread's CPU time in nanoseconds (`CLOCK_THREAD_CPUTIME_ID`).
pub fn thread_ns() -> f64 {
    clock_ns(3)
}

/// The process's CPU time in nanoseconds (`CLOCK_PROCESS_CPUTIME_ID`: every thread).
pub fn process_ns() -> f64 {
    clock_ns(2)
}

/// FNV-1a over 64-bit words.
pub struct Sum(pub u64);

impl Sum {
    pub fn new() -> Self {
        Sum(0xcbf2_9ce4_8422_2325)
    }

    pub fn add(&mut self, word: u64) {
        for byte in word.to_le_bytes() {
            self.0 = (self.0 ^ u64::from(byte)).wrapping_mul(0x100_0000_01b3);
        }
    }
}

pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}
