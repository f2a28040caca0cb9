//! The fork-join a batch step is split with: the calling thread runs parts of the step
//! itself while helper threads, which spin for a short while between steps before they
//! sleep, take the other parts.
//!
//! Why not rayon's pool (which the crate used before): a step is tens of microseconds and
//! comes back to back from Python. From a thread outside its pool, rayon hands the
//! whole job over and puts the caller to sleep until it is done, and its idle workers go to
//! sleep within microseconds; on this project's 2-core machines the wake-ups cost more than
//! the step, so a parallel step of 1024 small sub-envs was no faster than a serial one (see
//! BENCHMARKS.md). Here the caller works too, takes back any part no helper has claimed,
//! and a helper that was asleep only ever finds nothing left to do.
//!
//! The protocol: one word holds the job's epoch, its number of parts and the next part to
//! claim. A thread claims a part with a compare-and-swap on that word, so each part runs
//! exactly once and only while its job is current; the caller publishes a job only once
//! the previous one is done, and returns only once every part of its job is.

use std::cell::UnsafeCell;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering::*};
use std::sync::{Arc, Condvar, Mutex, OnceLock};
use std::time::{Duration, Instant};

/// How long an idle helper spins, looking for a part, before it sleeps.
const SPIN: Duration = Duration::from_micros(100);
/// Bits of the job word: the next part (low), the number of parts, the epoch (high).
const PART_BITS: u32 = 12;
const PART_MASK: u64 = (1 << PART_BITS) - 1;
/// The most parts a job can have.
pub const MAX_PARTS: usize = PART_MASK as usize;

/// A part of a job: called with the part's index.
type Part<'a> = dyn Fn(usize) + Sync + 'a;

struct Shared {
    /// `epoch << 2 * PART_BITS | parts << PART_BITS | next`.
    word: AtomicU64,
    /// The current job's parts, valid while the job is current (see the module docs).
    job: UnsafeCell<Option<*const Part<'static>>>,
    done: AtomicUsize,
    panicked: AtomicBool,
    sleepers: AtomicUsize,
    lock: Mutex<()>,
    wake: Condvar,
}

// The job pointer is only written by the caller while no part of any job is claimable,
// and only read by a thread that has claimed a part of the current job.
unsafe impl Sync for Shared {}
unsafe impl Send for Shared {}

fn unpack(word: u64) -> (u64, usize, usize) {
    (word >> (2 * PART_BITS), ((word >> PART_BITS) & PART_MASK) as usize, (word & PART_MASK) as usize)
}

impl Shared {
    /// Claims the next part of the current job, if one is left.
    fn claim(&self) -> Option<usize> {
        let mut word = self.word.load(SeqCst);
        loop {
            let (_, parts, next) = unpack(word);
            if next >= parts {
                return None;
            }
            match self.word.compare_exchange_weak(word, word + 1, SeqCst, SeqCst) {
                Ok(_) => return Some(next),
                Err(now) => word = now,
            }
        }
    }

    /// Runs part `i` of the current job (claimed by this thread) and counts it done.
    fn run(&self, i: usize) {
        // SAFETY: this thread holds a claim on the current job, so the caller is inside
        // `Pool::run` with the job alive, and the pointer is not being written.
        let part = unsafe { (*self.job.get()).expect("a claimed job has parts") };
        let part: &Part<'_> = unsafe { &*part };
        if catch_unwind(AssertUnwindSafe(|| part(i))).is_err() {
            self.panicked.store(true, SeqCst);
        }
        self.done.fetch_add(1, SeqCst);
    }

    fn helper(&self) {
        loop {
            if let Some(i) = self.claim() {
                self.run(i);
                continue;
            }
            let start = Instant::now();
            let mut found = false;
            while start.elapsed() < SPIN {
                for _ in 0..64 {
                    std::hint::spin_loop();
                }
                let (_, parts, next) = unpack(self.word.load(SeqCst));
                if next < parts {
                    found = true;
                    break;
                }
            }
            if found {
                continue;
            }
            let guard = self.lock.lock().unwrap_or_else(|e| e.into_inner());
            self.sleepers.fetch_add(1, SeqCst);
            let (_, parts, next) = unpack(self.word.load(SeqCst));
            if next >= parts {
                drop(self.wake.wait(guard).unwrap_or_else(|e| e.into_inner()));
            } else {
                drop(guard);
            }
            self.sleepers.fetch_sub(1, SeqCst);
        }
    }
}

/// Helper threads for splitting batch steps (see the module docs).
pub struct Pool {
    shared: Arc<Shared>,
    helpers: usize,
    /// The process that started the helpers: a child forked from it has none of them (nor
    /// a usable lock, if one was held at the fork) and steps alone.
    pid: u32,
    /// One job at a time: a second caller runs its job alone.
    busy: Mutex<()>,
}

impl Pool {
    /// A pool with `helpers` helper threads (the caller makes one more worker).
    pub fn new(helpers: usize) -> Pool {
        let shared = Arc::new(Shared {
            word: AtomicU64::new(0),
            job: UnsafeCell::new(None),
            done: AtomicUsize::new(0),
            panicked: AtomicBool::new(false),
            sleepers: AtomicUsize::new(0),
            lock: Mutex::new(()),
            wake: Condvar::new(),
        });
        let mut started = 0;
        for k in 0..helpers {
            let s = Arc::clone(&shared);
            let spawned =
                std::thread::Builder::new().name(format!("fastgym-batch-{k}")).spawn(move || s.helper()).is_ok();
            started += usize::from(spawned);
        }
        Pool { shared, helpers: started, pid: std::process::id(), busy: Mutex::new(()) }
    }

    /// The process's pool: `FASTGYM_NUM_THREADS` (else `RAYON_NUM_THREADS`, else the number
    /// of CPUs) workers in all, the calling thread included.
    pub fn global() -> &'static Pool {
        static POOL: OnceLock<Pool> = OnceLock::new();
        POOL.get_or_init(|| Pool::new(threads_wanted().saturating_sub(1)))
    }

    /// Workers in all: the helpers and the calling thread.
    pub fn threads(&self) -> usize {
        self.helpers + 1
    }

    /// Runs `part(0)`, ..., `part(parts - 1)`, each once, across the caller and the
    /// helpers, and returns when all are done. A panic in a part is raised again here.
    pub fn run(&self, parts: usize, part: &(dyn Fn(usize) + Sync)) {
        self.run_waiting(parts, part, false);
    }

    /// [`Pool::run`] for parts that take milliseconds: a caller out of parts to claim
    /// sleeps while the helpers finish theirs (in steps of [`SPIN`]), rather than spin or
    /// yield for those milliseconds, which on a loaded machine takes the core's time from
    /// the very helper it waits for.
    pub fn run_long(&self, parts: usize, part: &(dyn Fn(usize) + Sync)) {
        self.run_waiting(parts, part, true);
    }

    fn run_waiting(&self, parts: usize, part: &(dyn Fn(usize) + Sync), sleep: bool) {
        let alone = self.helpers == 0 || parts <= 1 || std::process::id() != self.pid;
        let busy = match self.busy.try_lock() {
            _ if alone => None,
            Ok(guard) => Some(guard),
            Err(std::sync::TryLockError::Poisoned(p)) => Some(p.into_inner()),
            Err(std::sync::TryLockError::WouldBlock) => None,
        };
        if busy.is_none() {
            (0..parts).for_each(part);
            return;
        }
        assert!(parts <= MAX_PARTS, "at most {MAX_PARTS} parts");
        let s = &*self.shared;
        let (epoch, _, _) = unpack(s.word.load(SeqCst));
        // SAFETY: no part is claimable (the last job is done), so no thread reads `job`;
        // the lifetime is erased only for as long as this call, which outlives every part.
        unsafe {
            let erased: *const Part<'static> = std::mem::transmute::<*const Part<'_>, *const Part<'static>>(part);
            *s.job.get() = Some(erased);
        }
        s.done.store(0, SeqCst);
        s.panicked.store(false, SeqCst);
        s.word.store(((epoch + 1) << (2 * PART_BITS)) | ((parts as u64) << PART_BITS), SeqCst);
        if s.sleepers.load(SeqCst) > 0 {
            let _guard = s.lock.lock().unwrap_or_else(|e| e.into_inner());
            s.wake.notify_all();
        }
        while let Some(i) = s.claim() {
            s.run(i);
        }
        // The helpers' parts take about as long as the caller's; should a helper be
        // preempted mid-part, give it the core rather than spin out the time slice.
        let mut spins = 0u32;
        while s.done.load(SeqCst) < parts {
            if sleep {
                std::thread::sleep(SPIN);
            } else if spins < 1 << 16 {
                spins += 1;
                std::hint::spin_loop();
            } else {
                std::thread::yield_now();
            }
        }
        // SAFETY: every part is done and none is claimable.
        unsafe {
            *s.job.get() = None;
        }
        if s.panicked.load(SeqCst) {
            panic!("a part of a batch step panicked");
        }
    }
}

/// The most workers a pool is given, whatever the environment asks for.
pub const MAX_THREADS: usize = 256;

/// `FASTGYM_NUM_THREADS`, else `RAYON_NUM_THREADS`, else the number of CPUs (a variable that
/// is not a positive integer is passed over), at most [`MAX_THREADS`].
fn threads_wanted() -> usize {
    for var in ["FASTGYM_NUM_THREADS", "RAYON_NUM_THREADS"] {
        if let Some(n) = std::env::var(var).ok().and_then(|v| v.trim().parse::<usize>().ok()).filter(|&n| n > 0) {
            return n.min(MAX_THREADS);
        }
    }
    std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1).min(MAX_THREADS)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicU32;

    #[test]
    fn every_part_runs_once_whatever_the_number_of_helpers() {
        for helpers in [0, 1, 3] {
            let pool = Pool::new(helpers);
            for round in 0..2000 {
                let parts = 1 + round % 9;
                let counts: Vec<AtomicU32> = (0..parts).map(|_| AtomicU32::new(0)).collect();
                let part = |i: usize| {
                    counts[i].fetch_add(1, SeqCst);
                };
                if round % 2 == 0 {
                    pool.run(parts, &part);
                } else {
                    pool.run_long(parts, &part);
                }
                assert!(counts.iter().all(|c| c.load(SeqCst) == 1), "helpers {helpers}, round {round}");
                if round % 500 == 0 {
                    // Let the helpers fall asleep, so that waking them is tested too.
                    std::thread::sleep(SPIN * 3);
                }
            }
        }
    }

    #[test]
    fn a_panicking_part_is_raised_in_the_caller_and_the_pool_goes_on() {
        let pool = Pool::new(1);
        let r = catch_unwind(AssertUnwindSafe(|| pool.run(4, &|i| assert!(i != 2, "part 2"))));
        assert!(r.is_err());
        let n = AtomicU32::new(0);
        pool.run(4, &|_| {
            n.fetch_add(1, SeqCst);
        });
        assert_eq!(n.load(SeqCst), 4);
    }
}
