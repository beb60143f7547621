//! A team of spinning worker threads for the step's short parallel loops.
//!
//! A step of a 10,000-particle specimen has five parallel loops of about 0.1 ms each. Rayon's
//! workers park between them, and waking a parked worker takes about 40 us here (median; 70-100
//! us at the 90th percentile), so the second thread starts late and does less than its half.
//! The team's workers instead wait for the next loop by spinning (yielding the core to any other
//! runnable thread), and park only after `PARK_AFTER` without work. Each loop is cut into
//! pieces that go to the threads in a fixed order, so every thread keeps its particles and
//! bonds step after step, and results do not depend on timing: a piece's output goes to the
//! piece's own slot.

use std::cell::UnsafeCell;
use std::marker::PhantomData;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How long an idle worker spins before it parks.
const PARK_AFTER: Duration = Duration::from_millis(2);

type Job = *const (dyn Fn(usize) + Sync);

struct Shared {
    /// The job of the current generation (valid while `pending` > 0).
    job: UnsafeCell<Option<Job>>,
    generation: AtomicU64,
    /// Workers that have not finished the current job.
    pending: AtomicUsize,
    /// A worker's job panicked (the leader panics in turn).
    panicked: AtomicBool,
    stop: AtomicBool,
    threads: usize,
}

// The job pointer is written by the leader before the generation is bumped (Release) and read by
// workers after they see it (Acquire); the leader waits for all workers before it returns.
unsafe impl Sync for Shared {}
unsafe impl Send for Shared {}

/// A leader (the calling thread) and `threads - 1` workers.
pub struct Team {
    shared: Arc<Shared>,
    workers: Vec<JoinHandle<()>>,
    /// One job at a time (tests run scenes concurrently in one process).
    lock: Mutex<()>,
}

impl Team {
    fn new(threads: usize) -> Team {
        let shared = Arc::new(Shared {
            job: UnsafeCell::new(None),
            generation: AtomicU64::new(0),
            pending: AtomicUsize::new(0),
            panicked: AtomicBool::new(false),
            stop: AtomicBool::new(false),
            threads,
        });
        let workers = (1..threads)
            .map(|t| {
                let s = shared.clone();
                std::thread::Builder::new()
                    .name(format!("dempipe-team-{t}"))
                    .spawn(move || work(&s, t))
                    .expect("spawn a team worker")
            })
            .collect();
        Team {
            shared,
            workers,
            lock: Mutex::new(()),
        }
    }

    /// Call `f(t)` on every member t in 0..threads (the caller is member 0) and return when all
    /// are done.
    pub fn run(&self, f: &(dyn Fn(usize) + Sync)) {
        let _one = self.lock.lock().unwrap_or_else(|e| e.into_inner());
        let s = &*self.shared;
        // Erase the lifetime: the workers use the job only until `pending` reaches zero, and we
        // wait for that before returning.
        let job: Job = unsafe { std::mem::transmute::<&(dyn Fn(usize) + Sync), Job>(f) };
        unsafe { *s.job.get() = Some(job) };
        s.pending.store(s.threads - 1, Ordering::Relaxed);
        s.generation.fetch_add(1, Ordering::Release);
        for w in &self.workers {
            w.thread().unpark();
        }
        f(0);
        let mut spins = 0u32;
        while s.pending.load(Ordering::Acquire) != 0 {
            spins += 1;
            if spins < 64 {
                std::hint::spin_loop();
            } else {
                std::thread::yield_now();
            }
        }
        unsafe { *s.job.get() = None };
        if s.panicked.swap(false, Ordering::AcqRel) {
            panic!("a worker thread of the step panicked");
        }
    }

    pub fn threads(&self) -> usize {
        self.shared.threads
    }
}

impl Drop for Team {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Release);
        for w in self.workers.drain(..) {
            w.thread().unpark();
            let _ = w.join();
        }
    }
}

fn work(s: &Shared, t: usize) {
    let mut seen = 0u64;
    loop {
        let idle = Instant::now();
        let mut spins = 0u32;
        let g = loop {
            if s.stop.load(Ordering::Acquire) {
                return;
            }
            let g = s.generation.load(Ordering::Acquire);
            if g != seen {
                break g;
            }
            spins += 1;
            if spins < 64 {
                std::hint::spin_loop();
            } else if idle.elapsed() < PARK_AFTER {
                std::thread::yield_now();
            } else {
                std::thread::park_timeout(Duration::from_millis(50));
            }
        };
        seen = g;
        if let Some(job) = unsafe { *s.job.get() } {
            let ran =
                std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| unsafe { (*job)(t) }));
            if ran.is_err() {
                s.panicked.store(true, Ordering::Release);
            }
        }
        s.pending.fetch_sub(1, Ordering::Release);
    }
}

/// The team for the current rayon pool's thread count, or None on one thread.
pub fn current() -> Option<&'static Team> {
    let n = rayon::current_num_threads();
    if n < 2 {
        return None;
    }
    static TEAMS: OnceLock<Mutex<Vec<&'static Team>>> = OnceLock::new();
    let teams = TEAMS.get_or_init(|| Mutex::new(Vec::new()));
    let mut list = teams.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(t) = list.iter().find(|t| t.threads() == n) {
        return Some(t);
    }
    // Teams live for the process, like rayon's global pool.
    let team: &'static Team = Box::leak(Box::new(Team::new(n)));
    list.push(team);
    Some(team)
}

/// Run `f(piece)` for every piece in 0..pieces: on the team, member t takes a contiguous run of
/// pieces (the same every time for the same count); on one thread in order.
pub fn for_pieces(pieces: usize, f: &(dyn Fn(usize) + Sync)) {
    match current() {
        Some(team) if pieces > 1 => {
            let n = team.threads();
            team.run(&|t| {
                let (lo, hi) = (t * pieces / n, (t + 1) * pieces / n);
                for p in lo..hi {
                    f(p);
                }
            });
        }
        _ => (0..pieces).for_each(f),
    }
}

/// A slice whose disjoint pieces may be written from different team members.
pub struct Pieces<'a, T> {
    ptr: *mut T,
    len: usize,
    size: usize,
    _borrow: PhantomData<&'a mut [T]>,
}

unsafe impl<T: Send> Sync for Pieces<'_, T> {}
unsafe impl<T: Send> Send for Pieces<'_, T> {}

impl<'a, T> Pieces<'a, T> {
    /// Cut `data` into pieces of `size` (the last may be shorter).
    pub fn new(data: &'a mut [T], size: usize) -> Pieces<'a, T> {
        assert!(size > 0);
        Pieces {
            ptr: data.as_mut_ptr(),
            len: data.len(),
            size,
            _borrow: PhantomData,
        }
    }

    pub fn count(&self) -> usize {
        self.len.div_ceil(self.size)
    }

    /// Piece `p` for writing.
    ///
    /// # Safety
    /// Each piece may be taken by one caller at a time (as `for_pieces` does: every piece index
    /// once per call).
    #[allow(clippy::mut_from_ref)]
    pub unsafe fn piece(&self, p: usize) -> &mut [T] {
        let lo = p * self.size;
        let hi = (lo + self.size).min(self.len);
        assert!(lo <= hi && hi <= self.len);
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(lo), hi - lo) }
    }
}

/// A slice whose distinct elements may be written from different team members.
pub struct Scatter<'a, T> {
    ptr: *mut T,
    len: usize,
    _borrow: PhantomData<&'a mut [T]>,
}

unsafe impl<T: Send> Sync for Scatter<'_, T> {}
unsafe impl<T: Send> Send for Scatter<'_, T> {}

impl<'a, T> Scatter<'a, T> {
    pub fn new(data: &'a mut [T]) -> Scatter<'a, T> {
        Scatter {
            ptr: data.as_mut_ptr(),
            len: data.len(),
            _borrow: PhantomData,
        }
    }

    /// Write element `k`.
    ///
    /// # Safety
    /// No two callers may write the same element during one `for_pieces` call.
    pub unsafe fn write(&self, k: usize, v: T) {
        assert!(k < self.len);
        unsafe { *self.ptr.add(k) = v }
    }

    /// Read element `k`.
    ///
    /// # Safety
    /// No other caller may write element `k` during one `for_pieces` call.
    pub unsafe fn read(&self, k: usize) -> T
    where
        T: Copy,
    {
        assert!(k < self.len);
        unsafe { *self.ptr.add(k) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pool(n: usize) -> rayon::ThreadPool {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    }

    #[test]
    fn every_piece_is_done_once_whatever_the_thread_count() {
        for n in [1, 2, 3] {
            let mut data = vec![0u32; 1000];
            pool(n).install(|| {
                for round in 1..=50u32 {
                    let pieces = Pieces::new(&mut data, 7);
                    for_pieces(pieces.count(), &|p| {
                        for x in unsafe { pieces.piece(p) } {
                            *x += round;
                        }
                    });
                }
            });
            assert!(data.iter().all(|&x| x == 50 * 51 / 2), "{n} threads");
        }
    }

    #[test]
    fn a_panic_on_a_worker_reaches_the_caller() {
        let hit = pool(2).install(|| {
            std::panic::catch_unwind(|| {
                for_pieces(2, &|p| {
                    if p == 1 {
                        panic!("piece 1");
                    }
                })
            })
        });
        assert!(hit.is_err());
        // The team still works afterwards.
        let mut data = vec![0u8; 4];
        pool(2).install(|| {
            let pieces = Pieces::new(&mut data, 1);
            for_pieces(4, &|p| unsafe { pieces.piece(p)[0] = p as u8 + 1 });
        });
        assert_eq!(data, [1, 2, 3, 4]);
    }
}
