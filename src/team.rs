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
    /// are done, also when a member's piece panics (the panic is then passed on to the caller).
    pub fn run(&self, f: &(dyn Fn(usize) + Sync)) {
        let _one = self.lock.lock().unwrap_or_else(|e| e.into_inner());
        let s = &*self.shared;
        // Erase the lifetime. Invariant: the workers call the job only while `pending` > 0, and
        // `Finish` below waits for `pending` to reach zero before this frame (which owns what `f`
        // borrows) can be left, by a return or by unwinding.
        // SAFETY: the invariant above keeps every use of `job` inside `f`'s lifetime.
        let job: Job = unsafe { std::mem::transmute::<&(dyn Fn(usize) + Sync), Job>(f) };
        // SAFETY: every worker is idle (the previous call waited for them), so none reads `job`.
        unsafe { *s.job.get() = Some(job) };
        s.pending.store(s.threads - 1, Ordering::Relaxed);
        s.generation.fetch_add(1, Ordering::Release);
        for w in &self.workers {
            w.thread().unpark();
        }
        let finish = Finish(s);
        f(0);
        drop(finish);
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

/// Waits for the workers of the current job when dropped: on the normal path and while the
/// leader's own piece unwinds, so that no worker runs a job whose borrows have gone.
struct Finish<'a>(&'a Shared);

impl Drop for Finish<'_> {
    fn drop(&mut self) {
        let s = self.0;
        let mut spins = 0u32;
        while s.pending.load(Ordering::Acquire) != 0 {
            spins += 1;
            if spins < 64 {
                std::hint::spin_loop();
            } else {
                std::thread::yield_now();
            }
        }
        // SAFETY: all workers are done with the job (pending is zero).
        unsafe { *s.job.get() = None };
        if std::thread::panicking() {
            // The leader's panic is the one passed on; a worker's flag must not poison the next job.
            s.panicked.store(false, Ordering::Release);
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
        // The leader wrote `job` before bumping the generation (Release, read above with Acquire)
        // and changes it only after this worker has decremented `pending`.
        // SAFETY: no write to `job` can race this read (above).
        let current = unsafe { *s.job.get() };
        if let Some(job) = current {
            let call = || {
                // The leader waits for `pending` to reach zero (even while unwinding) before its
                // frame, which `job` borrows, is left.
                // SAFETY: so the job outlives this call (above).
                unsafe { (*job)(t) }
            };
            let ran = std::panic::catch_unwind(std::panic::AssertUnwindSafe(call));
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

/// One flag per piece: a piece is handed out at most once in the life of its owner, which is
/// what makes the mutable views below disjoint.
struct TakeOnce(Box<[AtomicBool]>);

impl TakeOnce {
    fn new(count: usize) -> TakeOnce {
        TakeOnce((0..count).map(|_| AtomicBool::new(false)).collect())
    }

    /// Marks piece `p` taken; panics if it was taken before or does not exist.
    fn take(&self, p: usize) {
        let first = !self.0[p].swap(true, Ordering::AcqRel);
        assert!(first, "piece {p} taken twice");
    }
}

/// A slice cut into pieces of `size` (the last may be shorter) that team members may write
/// concurrently: each piece can be taken once, so no two views alias.
pub struct Pieces<'a, T> {
    ptr: *mut T,
    len: usize,
    size: usize,
    taken: TakeOnce,
    _borrow: PhantomData<&'a mut [T]>,
}

// SAFETY: the views handed out are disjoint (`TakeOnce`), so sharing `Pieces` between threads
// only moves `T`s' exclusive access to one thread each.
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
            taken: TakeOnce::new(data.len().div_ceil(size)),
            _borrow: PhantomData,
        }
    }

    pub fn count(&self) -> usize {
        self.len.div_ceil(self.size)
    }

    /// Piece `p` for writing. Panics if piece `p` was taken before from this `Pieces` (make a new
    /// one for each parallel loop) or is out of range.
    #[allow(clippy::mut_from_ref)]
    pub fn piece(&self, p: usize) -> &mut [T] {
        self.taken.take(p);
        let lo = p * self.size;
        let hi = (lo + self.size).min(self.len);
        // SAFETY: lo..hi lies in the borrowed slice, and piece p is handed out only once.
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(lo), hi - lo) }
    }

    /// The one element of piece `p` of a slice cut into pieces of one.
    #[allow(clippy::mut_from_ref)]
    pub fn slot(&self, p: usize) -> &mut T {
        &mut self.piece(p)[0]
    }
}

/// A slice whose elements at the distinct positions `index` may be written concurrently: the
/// index list is cut into pieces of `size`, and each piece, taken once, writes only its own
/// positions.
pub struct Scatter<'a, T> {
    ptr: *mut T,
    index: &'a [u32],
    size: usize,
    taken: TakeOnce,
    _borrow: PhantomData<&'a mut [T]>,
}

// SAFETY: the positions of different pieces are distinct (checked in `new`) and each piece is
// handed out once.
unsafe impl<T: Send> Sync for Scatter<'_, T> {}
unsafe impl<T: Send> Send for Scatter<'_, T> {}

impl<'a, T> Scatter<'a, T> {
    /// Panics unless every entry of `index` is in range and no entry repeats.
    pub fn new(data: &'a mut [T], index: &'a [u32], size: usize) -> Scatter<'a, T> {
        assert!(size > 0);
        let len = data.len();
        assert!(
            index.iter().all(|&k| (k as usize) < len),
            "scatter index out of range"
        );
        // Sorted lists (the usual case) are checked without a scratch mask.
        if !index.windows(2).all(|w| w[0] < w[1]) {
            let mut seen = vec![false; len];
            for &k in index {
                assert!(
                    !std::mem::replace(&mut seen[k as usize], true),
                    "scatter index {k} repeats"
                );
            }
        }
        Scatter {
            ptr: data.as_mut_ptr(),
            index,
            size,
            taken: TakeOnce::new(index.len().div_ceil(size)),
            _borrow: PhantomData,
        }
    }

    pub fn count(&self) -> usize {
        self.index.len().div_ceil(self.size)
    }

    /// Piece `c`: the positions `index[c * size..]` (at most `size` of them). Panics if taken
    /// before or out of range.
    pub fn piece(&self, c: usize) -> ScatterPiece<'_, T> {
        self.taken.take(c);
        let lo = c * self.size;
        let hi = (lo + self.size).min(self.index.len());
        ScatterPiece {
            ptr: self.ptr,
            index: &self.index[lo..hi],
            _borrow: PhantomData,
        }
    }
}

/// The positions of one piece of a `Scatter`, for reading and writing.
pub struct ScatterPiece<'s, T> {
    ptr: *mut T,
    index: &'s [u32],
    _borrow: PhantomData<&'s mut T>,
}

impl<'s, T> ScatterPiece<'s, T> {
    /// The positions this piece owns.
    pub fn positions(&self) -> &'s [u32] {
        self.index
    }

    /// The element at the piece's `k`-th position.
    pub fn get(&self, k: usize) -> T
    where
        T: Copy,
    {
        let e = self.index[k] as usize;
        // SAFETY: position e belongs to this piece alone (distinct index, piece taken once).
        unsafe { *self.ptr.add(e) }
    }

    /// Writes the element at the piece's `k`-th position.
    pub fn set(&mut self, k: usize, v: T) {
        let e = self.index[k] as usize;
        // SAFETY: as in `get`.
        unsafe { *self.ptr.add(e) = v }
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
                        for x in pieces.piece(p) {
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
            for_pieces(4, &|p| *pieces.slot(p) = p as u8 + 1);
        });
        assert_eq!(data, [1, 2, 3, 4]);
    }

    /// The leader's own piece panics while a worker is still busy: `run` must not return (or
    /// unwind past the frame the job borrows) before the worker is done.
    #[test]
    fn a_panic_on_the_calling_thread_waits_for_the_workers() {
        use std::sync::atomic::AtomicU32;
        let worker_done = AtomicBool::new(false);
        let hit = pool(2).install(|| {
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                let borrowed = AtomicU32::new(0);
                for_pieces(2, &|p| {
                    if p == 0 {
                        panic!("piece 0 on the calling thread");
                    }
                    std::thread::sleep(Duration::from_millis(200));
                    borrowed.fetch_add(1, Ordering::SeqCst);
                    worker_done.store(true, Ordering::SeqCst);
                });
            }))
        });
        assert!(hit.is_err());
        assert!(
            worker_done.load(Ordering::SeqCst),
            "the caller unwound while a worker still ran its piece"
        );
        // The team is usable, and not poisoned by the earlier panic.
        let mut data = vec![0u8; 4];
        pool(2).install(|| {
            let pieces = Pieces::new(&mut data, 1);
            for_pieces(4, &|p| *pieces.slot(p) = p as u8 + 1);
        });
        assert_eq!(data, [1, 2, 3, 4]);
    }

    #[test]
    #[should_panic(expected = "taken twice")]
    fn a_piece_cannot_be_taken_twice() {
        let mut data = vec![0u8; 4];
        let pieces = Pieces::new(&mut data, 2);
        let _a = pieces.piece(1);
        let _b = pieces.piece(1);
    }

    #[test]
    #[should_panic(expected = "repeats")]
    fn a_scatter_index_may_not_repeat() {
        let mut data = vec![0u8; 4];
        let _ = Scatter::new(&mut data, &[3, 1, 3], 2);
    }

    #[test]
    fn a_scatter_writes_each_position_of_its_pieces() {
        let mut data = vec![0u32; 10];
        let index = [9u32, 2, 5, 0, 7];
        pool(2).install(|| {
            let sc = Scatter::new(&mut data, &index, 2);
            for_pieces(sc.count(), &|c| {
                let mut piece = sc.piece(c);
                for (k, &e) in piece.positions().iter().enumerate() {
                    piece.set(k, e + 100);
                }
            });
        });
        assert_eq!(data, [100, 0, 102, 0, 0, 105, 0, 107, 0, 109]);
    }
}
