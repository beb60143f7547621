//! A team of worker threads for the step's short parallel loops.
//!
//! A step of a 10,000-particle specimen has five parallel loops of about 0.1 ms each. Rayon's
//! workers park between them, and waking a parked worker takes about 40 us here (median; 70-100
//! us at the 90th percentile), so the second thread starts late and does less than its half.
//! The team's workers instead wait for the next loop by spinning for `SPIN_FOR` (a pause
//! instruction, no system call), and park after that. Nobody waits for a worker that is parked
//! or has lost its core to another process: each loop is cut into pieces, every member first
//! claims the pieces of its own contiguous range (the same every time for the same count, so a
//! thread keeps its particles and bonds step after step) and then those still unclaimed in the
//! others' ranges, and the caller returns once every piece is claimed and the members that
//! joined are done. Results do not depend on who ran a piece: a piece's output goes to the
//! piece's own slot.

use std::cell::UnsafeCell;
use std::marker::PhantomData;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How long an idle worker spins before it parks: longer than the serial stretches between the
/// loops of a step, short enough that a run between steps (a frame, a checkpoint) or a process
/// idle between runs leaves the core alone.
const SPIN_FOR: Duration = Duration::from_micros(200);

/// A range that nobody can claim from any more (far below overflow of the claims after it).
const EXHAUSTED: usize = usize::MAX / 2;

type Job = *const (dyn Fn(usize) + Sync);

/// A counter on a cache line of its own: the members claim from each other's ranges.
#[repr(align(128))]
struct Padded(AtomicUsize);

struct Shared {
    /// The piece function of the open job. Written by the leader only while no worker is
    /// checked in (`active` is zero after the previous job closed); read by a worker only
    /// after it checked in and saw the job open under the generation it came for.
    job: UnsafeCell<Option<Job>>,
    /// Member t's range of pieces: the next unclaimed one, and its end.
    next: Box<[Padded]>,
    end: Box<[AtomicUsize]>,
    generation: AtomicU64,
    /// The job of the current generation may be joined.
    open: AtomicBool,
    /// Workers checked in to a job (between their check-in and check-out).
    active: AtomicUsize,
    /// A worker's piece panicked (the leader panics in turn).
    panicked: AtomicBool,
    stop: AtomicBool,
    threads: usize,
}

// `job` is guarded by the check-in protocol described at the field; everything else is atomic.
unsafe impl Sync for Shared {}
unsafe impl Send for Shared {}

impl Shared {
    /// The next unclaimed piece for member t: from its own range, else from the others'.
    fn claim(&self, t: usize) -> Option<usize> {
        let n = self.threads;
        for k in 0..n {
            let m = (t + k) % n;
            let end = self.end[m].load(Ordering::Relaxed);
            // Look before the read-modify-write, so that exhausted ranges stay shared in cache.
            if self.next[m].0.load(Ordering::Relaxed) >= end {
                continue;
            }
            let p = self.next[m].0.fetch_add(1, Ordering::Relaxed);
            if p < end {
                return Some(p);
            }
        }
        None
    }

    /// Nobody claims another piece of the open job (after a panic).
    fn exhaust(&self) {
        for c in self.next.iter() {
            c.0.store(EXHAUSTED, Ordering::Relaxed);
        }
    }
}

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
            next: (0..threads).map(|_| Padded(AtomicUsize::new(0))).collect(),
            end: (0..threads).map(|_| AtomicUsize::new(0)).collect(),
            generation: AtomicU64::new(0),
            open: AtomicBool::new(false),
            active: AtomicUsize::new(0),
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

    /// Call `f(p)` once for every piece p in 0..pieces on the members that are at hand (the
    /// caller always among them) and return when all are done, also when a piece panics (the
    /// panic is then passed on to the caller).
    pub fn run(&self, pieces: usize, f: &(dyn Fn(usize) + Sync)) {
        let _one = self.lock.lock().unwrap_or_else(|e| e.into_inner());
        let s = &*self.shared;
        let n = s.threads;
        // Erase the lifetime. Invariant: a worker calls the job only while checked in under its
        // generation, and `Close` below waits until no worker is checked in before this frame
        // (which owns what `f` borrows) can be left, by a return or by unwinding.
        // SAFETY: the invariant above keeps every use of `job` inside `f`'s lifetime.
        let job: Job = unsafe { std::mem::transmute::<&(dyn Fn(usize) + Sync), Job>(f) };
        // No worker is checked in (the previous job's `Close` waited for that), and one checking
        // in now reads `job` only after it sees the job opened below.
        // SAFETY: so this write races no read (above).
        unsafe { *s.job.get() = Some(job) };
        for t in 0..n {
            s.next[t].0.store(t * pieces / n, Ordering::Relaxed);
            s.end[t].store((t + 1) * pieces / n, Ordering::Relaxed);
        }
        s.generation.fetch_add(1, Ordering::SeqCst);
        // Publishes the job and the ranges to the workers that see it open.
        s.open.store(true, Ordering::SeqCst);
        for w in &self.workers {
            // Costs a system call only for a parked worker.
            w.thread().unpark();
        }
        let close = Close(s);
        while let Some(p) = s.claim(0) {
            f(p);
        }
        drop(close);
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

/// Closes the current job when dropped, on the normal path (every piece claimed) and while the
/// leader's own piece unwinds (the rest is then given up): no worker can join any more, and
/// those checked in have finished their pieces, so none runs a job whose borrows have gone.
struct Close<'a>(&'a Shared);

impl Drop for Close<'_> {
    fn drop(&mut self) {
        let s = self.0;
        if std::thread::panicking() {
            s.exhaust();
        }
        s.open.store(false, Ordering::SeqCst);
        // A worker checks in before it looks at `open` (both sequentially consistent), so
        // either it is counted here or it sees the job closed.
        let mut spins = 0u32;
        while s.active.load(Ordering::SeqCst) != 0 {
            spins += 1;
            if spins < 1024 {
                std::hint::spin_loop();
            } else {
                // The worker lost its core in the middle of a piece.
                std::thread::yield_now();
            }
        }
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
            spins = spins.wrapping_add(1);
            // The clock is read every 64 spins only (it is a vDSO call, no system call).
            if !spins.is_multiple_of(64) || idle.elapsed() < SPIN_FOR {
                std::hint::spin_loop();
            } else {
                // The leader unparks every worker after opening a job, and an unpark that comes
                // first makes this return at once.
                std::thread::park_timeout(Duration::from_millis(50));
            }
        };
        seen = g;
        s.active.fetch_add(1, Ordering::SeqCst);
        if s.open.load(Ordering::SeqCst) && s.generation.load(Ordering::SeqCst) == g {
            // Checked in and the job of generation g is open, so the leader wrote
            // `job` before opening it (seen through the SeqCst load of `open`) and does not
            // write or leave its frame until this worker checks out.
            // SAFETY: so no write to `job` races this read, and the job is alive (above).
            let current = unsafe { *s.job.get() };
            if let Some(job) = current {
                while let Some(p) = s.claim(t) {
                    let call = || {
                        // SAFETY: the job outlives this call (above).
                        unsafe { (*job)(p) }
                    };
                    let ran = std::panic::catch_unwind(std::panic::AssertUnwindSafe(call));
                    if ran.is_err() {
                        s.panicked.store(true, Ordering::Release);
                        s.exhaust();
                    }
                }
            }
        }
        // Releases this worker's writes to the leader, which waits for `active` to be zero.
        s.active.fetch_sub(1, Ordering::SeqCst);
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

/// Run `f(piece)` for every piece in 0..pieces: on the team (member t first takes a contiguous
/// run of pieces, the same every time for the same count, then helps with the others'); on one
/// thread in order.
pub fn for_pieces(pieces: usize, f: &(dyn Fn(usize) + Sync)) {
    match current() {
        Some(team) if pieces > 1 => team.run(pieces, f),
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
        // A strictly ascending list (the usual case) is checked in one pass: no entry repeats,
        // and all are in range if the last is.
        if index.windows(2).all(|w| w[0] < w[1]) {
            assert!(
                index.last().is_none_or(|&k| (k as usize) < len),
                "scatter index out of range"
            );
        } else {
            assert!(
                index.iter().all(|&k| (k as usize) < len),
                "scatter index out of range"
            );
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
        let worker_started = AtomicBool::new(false);
        let hit = pool(2).install(|| {
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                let borrowed = AtomicU32::new(0);
                for_pieces(2, &|p| {
                    if p == 0 {
                        // Piece 1 is the worker's (the caller would take it only after this
                        // one): panic once the worker is inside it.
                        let t = Instant::now();
                        while !worker_started.load(Ordering::SeqCst) {
                            assert!(t.elapsed() < Duration::from_secs(10), "no worker came");
                            std::hint::spin_loop();
                        }
                        panic!("piece 0 on the calling thread");
                    }
                    worker_started.store(true, Ordering::SeqCst);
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

    /// A worker that is slow (or parked, or without a core) does not hold the caller up: the
    /// caller takes over the pieces of the worker's range that nobody has claimed yet.
    #[test]
    fn the_caller_takes_over_the_pieces_of_a_slow_worker() {
        let on_caller = AtomicUsize::new(0);
        pool(2).install(|| {
            let caller = std::thread::current().id();
            for_pieces(8, &|_| {
                if std::thread::current().id() == caller {
                    on_caller.fetch_add(1, Ordering::SeqCst);
                } else {
                    std::thread::sleep(Duration::from_millis(200));
                }
            });
        });
        // The caller's own range is pieces 0-3, the worker's 4-7: the caller took over some of
        // the worker's (all but one, unless the caller itself lost its core for 200 ms).
        assert!(
            on_caller.load(Ordering::SeqCst) >= 5,
            "{on_caller:?} pieces on the caller"
        );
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
    #[should_panic(expected = "out of range")]
    fn an_ascending_scatter_index_must_end_in_range() {
        let mut data = vec![0u8; 4];
        let _ = Scatter::new(&mut data, &[0, 2, 4], 2);
    }

    #[test]
    #[should_panic(expected = "out of range")]
    fn an_unsorted_scatter_index_must_lie_in_range() {
        let mut data = vec![0u8; 4];
        let _ = Scatter::new(&mut data, &[5, 1], 2);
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
