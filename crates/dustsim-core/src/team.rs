//! The team of threads that runs the parallel stages of a step.
//!
//! [`Team::run`]`(tasks, f)` calls `f(k)` once for every task `k` in `0..tasks`, spread over
//! the team's threads (the calling thread is one of them: it takes tasks too), and returns when
//! all are done. Which thread runs a task does not change what the task computes, so a stage
//! written as tasks gives the same bits for any team size.
//!
//! Why not rayon's fork-join, which the rest of the engine uses: a step of the 60 s EN 15051
//! pellet test (1 668 spheres) takes about 300 us and has five parallel stages of 20-150 us,
//! and every 15-45 steps a neighbour rebuild, separated by short serial work. A rayon worker
//! that finds no work for a few tens of microseconds goes to sleep, and waking it (a futex
//! call and, on a virtual machine, the host scheduling the virtual CPU again) costs as much as
//! a stage: with rayon the rebuild ran no faster on two threads than on one, and a stage
//! split into one task per thread ran slower than on one thread. The team's helpers keep
//! looking for the next job (spinning, then yielding the core to any other thread that wants
//! it) for [`STAY_AWAKE`] after their last task, so that through a run they are awake when the
//! next stage starts, and sleep only when the run pauses (output, the end).
//!
//! A job's tasks are cut into one block of consecutive tasks per thread; each thread takes the
//! tasks of its own block first, in order, then what is left of the others. So a task number
//! (a chunk of particles) goes to the same thread from stage to stage and step to step, and its
//! particles stay in that core's cache, while a thread that falls behind (a busy host) has its
//! tasks taken by the others.
//!
//! One team per thread count ([`Team::for_threads`], [`Team::current`] for the count of the
//! rayon pool the caller runs in, which the command line's `--threads` sets). A team runs one
//! job at a time: a second caller meanwhile (another world stepping on another thread, as tests
//! do) and a task that calls `run` itself run their tasks on their own thread, in order.
//!
//! This is the engine's only unsafe code (the workspace denies it elsewhere): the helpers call
//! a closure that lives on the caller's stack, which is sound because `run` returns only after
//! every task of the job has finished, and [`Parts`] hands tasks `&mut` parts of one slice,
//! sound when no two tasks take the same element (each task takes the parts its task number
//! names).
#![allow(unsafe_code)]

use std::any::Any;
use std::cell::Cell;
use std::marker::PhantomData;
use std::ops::Range;
use std::panic::{self, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicU32, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Condvar, Mutex, OnceLock, TryLockError};
use std::time::{Duration, Instant};

/// How long a helper keeps looking for a new job after its last one before it sleeps.
pub const STAY_AWAKE: Duration = Duration::from_millis(5);

/// Polls of a waiting thread with the processor's spin hint before it yields the core between
/// polls.
const SPINS_BEFORE_YIELD: u32 = 256;

/// The most threads a team has (a larger count is clamped to it).
pub const MAX_THREADS: usize = 256;

thread_local! {
    /// True on a helper thread, and on a caller while it runs tasks: a `run` from there runs
    /// its tasks in order on the thread.
    static IN_TEAM: Cell<bool> = const { Cell::new(false) };
}

/// A team of threads: the caller of [`Team::run`] and `helpers` threads of its own.
pub struct Team {
    helpers: usize,
    shared: &'static Shared,
    /// Held by the caller of a job (one job at a time).
    busy: Mutex<()>,
}

/// The job last published: its number and what its tasks call.
struct Published {
    /// The number of the job last published (0: none yet).
    number: AtomicU32,
    /// The job's task function, as [`call::<F>`], and its closure's address.
    call: AtomicUsize,
    data: AtomicUsize,
    /// When it was published, ns after [`epoch`] (only while accounting).
    published_ns: AtomicU64,
}

/// The instant the team's clock readings count from.
fn epoch() -> Instant {
    static EPOCH: OnceLock<Instant> = OnceLock::new();
    *EPOCH.get_or_init(Instant::now)
}

/// Bits of a block word for its next task and for its end, each.
const TASK_BITS: u32 = 20;

/// The most tasks of one job (more are run as several jobs).
const MAX_TASKS: usize = (1 << TASK_BITS) - 1;

/// A value on cache lines of its own (128 bytes: two 64-byte lines, as the processors that
/// fetch lines in pairs do), so that what one thread writes does not take a line that another
/// thread's value is on away from that thread's core.
#[repr(align(128))]
struct Line<T>(T);

impl<T> std::ops::Deref for Line<T> {
    type Target = T;
    fn deref(&self) -> &T {
        &self.0
    }
}

/// What the team's threads share: the current job and its progress.
///
/// A job's tasks are cut into one block per thread, `k * tasks / threads ..`, and each thread
/// takes the tasks of its own block first, in order, then those left in the others: a task
/// number goes to the same thread from job to job (as long as none falls behind), so the
/// particles of a chunk stay in that core's cache from stage to stage.
///
/// What moves between the cores in a job is kept to a few cache lines: the job (written once
/// by its caller, read once by each helper), each block on its own lines (claimed by its own
/// thread, so its line stays on that core until another thread takes what is left), and the
/// count of pending tasks, which each thread lowers once, by the tasks it ran, when it finds
/// none left.
struct Shared {
    /// The job last published.
    job: Line<Published>,
    /// Per block: the job's number (its bits in [`JOB_MASK`]), the block's next unclaimed
    /// task and its end, packed as [`Block`]: a task is claimed by advancing the word, which
    /// fails once a newer job has replaced the job.
    blocks: Box<[Line<AtomicU64>]>,
    /// Tasks of the job not finished yet.
    pending: Line<AtomicUsize>,
    /// Whether the threads keep their [`Counters`] ([`Team::set_accounting`]).
    accounting: Line<AtomicBool>,
    /// Per thread (the caller's first), what it spent on tasks while accounting was on.
    counters: Box<[Line<Counters>]>,
    /// The payload of the first task of the job that panicked.
    panic: Mutex<Option<Box<dyn Any + Send>>>,
    panicked: AtomicBool,
    /// Helpers asleep or about to sleep, and where they sleep.
    sleepers: AtomicUsize,
    lock: Mutex<()>,
    wake: Condvar,
}

/// The low bits of a job number that a block word holds (the rest of the word holds the next
/// task and the end).
const JOB_MASK: u64 = (1 << (64 - 2 * TASK_BITS)) - 1;

/// A block's word, unpacked.
#[derive(Clone, Copy)]
struct Block {
    job: u32,
    next: usize,
    end: usize,
}

impl Block {
    fn pack(self) -> u64 {
        ((u64::from(self.job) & JOB_MASK) << (2 * TASK_BITS))
            | ((self.next as u64) << TASK_BITS)
            | self.end as u64
    }

    fn unpack(word: u64) -> Self {
        Self {
            job: (word >> (2 * TASK_BITS)) as u32,
            next: ((word >> TASK_BITS) & MAX_TASKS as u64) as usize,
            end: (word & MAX_TASKS as u64) as usize,
        }
    }

    /// True when the word belongs to job number `job`.
    fn of(self, job: u32) -> bool {
        u64::from(self.job) == u64::from(job) & JOB_MASK
    }
}

/// What one thread of a team spent on the tasks of its jobs while accounting was on, as
/// [`ThreadAccount`] in nanoseconds and counts (each thread adds to its own, once per job).
#[derive(Default)]
struct Counters {
    start_ns: AtomicU64,
    busy_ns: AtomicU64,
    own_tasks: AtomicU64,
    taken_tasks: AtomicU64,
    /// The caller's only: jobs run, and its waits for the other threads' last tasks.
    jobs: AtomicU64,
    wait_ns: AtomicU64,
}

/// What one thread of a team spent on the tasks of the jobs run while accounting was on.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ThreadAccount {
    /// Time from each job's publication to its first task of the job, summed over the jobs it
    /// took part in, s (for a helper: how late it joins, a cache line's transfer or more).
    pub start: f64,
    /// Time from its first task of each job to the end of its last, summed over the jobs, s.
    pub busy: f64,
    /// Tasks of its own block run (a thread's block: the same task numbers in every job).
    pub own_tasks: u64,
    /// Tasks of other threads' blocks run (taken when the other thread had not reached them).
    pub taken_tasks: u64,
}

/// What a team's threads did while accounting was on ([`Team::set_accounting`],
/// [`Team::take_account`]): what the parallel stages cost beyond their work, to tell the
/// engine's losses (waits, tasks moved between the cores) from the machine's (cores that run
/// slower side by side than alone, or lines that pass slowly between them).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TeamAccount {
    /// Jobs run ([`Team::run`] calls; one on a one-thread team counts too).
    pub jobs: u64,
    /// Per thread, the caller first.
    pub threads: Vec<ThreadAccount>,
    /// The callers' waits, after their last task of each job, for the other threads' last
    /// tasks, summed over the jobs, s.
    pub caller_wait: f64,
}

/// Runs task `k` of the closure at `data`, an `F`.
///
/// # Safety
/// `data` is the address of a live `F`.
unsafe fn call<F: Fn(usize) + Sync>(data: usize, k: usize) {
    let f = unsafe { &*(data as *const F) };
    f(k);
}

impl Team {
    /// A team of `threads` threads (at least one: the caller), starting `threads - 1` helpers.
    fn new(threads: usize) -> Self {
        let threads = threads.clamp(1, MAX_THREADS);
        let shared: &'static Shared = Box::leak(Box::new(Shared {
            job: Line(Published {
                number: AtomicU32::new(0),
                call: AtomicUsize::new(0),
                data: AtomicUsize::new(0),
                published_ns: AtomicU64::new(0),
            }),
            blocks: (0..threads).map(|_| Line(AtomicU64::new(0))).collect(),
            pending: Line(AtomicUsize::new(0)),
            accounting: Line(AtomicBool::new(false)),
            counters: (0..threads).map(|_| Line(Counters::default())).collect(),
            panic: Mutex::new(None),
            panicked: AtomicBool::new(false),
            sleepers: AtomicUsize::new(0),
            lock: Mutex::new(()),
            wake: Condvar::new(),
        }));
        let mut started = 0;
        for h in 1..threads {
            let spawned = std::thread::Builder::new()
                .name(format!("dustsim-team-{h}"))
                .spawn(move || helper(shared, h));
            // A helper that cannot start leaves a smaller team (the others take its block).
            if spawned.is_ok() {
                started += 1;
            }
        }
        Self {
            helpers: started,
            shared,
            busy: Mutex::new(()),
        }
    }

    /// The team of `threads` threads (clamped to 1..=[`MAX_THREADS`]), started at its first
    /// use and kept for the life of the process.
    pub fn for_threads(threads: usize) -> &'static Team {
        static TEAMS: [OnceLock<Team>; MAX_THREADS] = [const { OnceLock::new() }; MAX_THREADS];
        let threads = threads.clamp(1, MAX_THREADS);
        TEAMS[threads - 1].get_or_init(|| Team::new(threads))
    }

    /// The team with as many threads as the rayon pool the caller runs in.
    pub fn current() -> &'static Team {
        Self::for_threads(rayon::current_num_threads())
    }

    /// Threads of the team, the caller included.
    pub fn threads(&self) -> usize {
        self.helpers + 1
    }

    /// Starts (`true`) or stops keeping the account of the team's jobs ([`Self::take_account`]):
    /// two clock readings per thread and job while on (about 0.1 us a job), none while off.
    pub fn set_accounting(&self, on: bool) {
        self.shared.accounting.store(on, Ordering::Relaxed);
    }

    /// What the team's threads did since the last call (while accounting was on), and its
    /// counts set back to zero. Jobs that ran on a caller's thread alone because another caller
    /// had the team, or inside a task, are not counted.
    pub fn take_account(&self) -> TeamAccount {
        let c = &self.shared.counters;
        let ns = |x: &AtomicU64| x.swap(0, Ordering::Relaxed) as f64 * 1e-9;
        TeamAccount {
            jobs: c[0].jobs.swap(0, Ordering::Relaxed),
            caller_wait: ns(&c[0].wait_ns),
            threads: c
                .iter()
                .map(|t| ThreadAccount {
                    start: ns(&t.start_ns),
                    busy: ns(&t.busy_ns),
                    own_tasks: t.own_tasks.swap(0, Ordering::Relaxed),
                    taken_tasks: t.taken_tasks.swap(0, Ordering::Relaxed),
                })
                .collect(),
        }
    }

    /// Calls `f(k)` for every `k` in `0..tasks`, each once, on the team's threads (the caller
    /// among them), and returns when all calls have returned. A panic in a task is raised
    /// again here, after every task has finished.
    pub fn run<F: Fn(usize) + Sync>(&self, tasks: usize, f: &F) {
        if tasks == 0 {
            return;
        }
        if IN_TEAM.get() {
            run_here(tasks, f);
            return;
        }
        if self.helpers == 0 || tasks == 1 {
            // (The caller's job alone: its tasks are its own block's.)
            let start = self.accounting().then(Instant::now);
            run_here(tasks, f);
            if let Some(start) = start {
                let c = &self.shared.counters[0];
                c.busy_ns
                    .fetch_add(nanos(start.elapsed()), Ordering::Relaxed);
                c.own_tasks.fetch_add(tasks as u64, Ordering::Relaxed);
                c.jobs.fetch_add(1, Ordering::Relaxed);
            }
            return;
        }
        // (A poisoned lock only says that a job's task panicked, which `run` has reported.)
        let _busy = match self.busy.try_lock() {
            Ok(guard) => guard,
            Err(TryLockError::Poisoned(guard)) => guard.into_inner(),
            Err(TryLockError::WouldBlock) => {
                // Another caller has the team: this job runs on the calling thread alone.
                run_here(tasks, f);
                return;
            }
        };
        for first in (0..tasks).step_by(MAX_TASKS) {
            let count = (tasks - first).min(MAX_TASKS);
            if first == 0 && count == tasks {
                self.job(count, f);
            } else {
                self.job(count, &|k| f(first + k));
            }
        }
    }

    /// Whether accounting is on.
    fn accounting(&self) -> bool {
        self.shared.accounting.load(Ordering::Relaxed)
    }

    /// Publishes one job of `tasks` (at most [`MAX_TASKS`]) tasks of `f`, takes tasks of it and
    /// waits for the rest. Called with `busy` held.
    fn job<F: Fn(usize) + Sync>(&self, tasks: usize, f: &F) {
        let s = self.shared;
        let job = s.job.number.load(Ordering::Relaxed).wrapping_add(1).max(1);
        s.job
            .call
            .store(call::<F> as *const () as usize, Ordering::Relaxed);
        s.job.data.store(f as *const F as usize, Ordering::Relaxed);
        s.pending.store(tasks, Ordering::Relaxed);
        let n = s.blocks.len();
        for (b, word) in s.blocks.iter().enumerate() {
            let block = Block {
                job,
                next: b * tasks / n,
                end: (b + 1) * tasks / n,
            };
            // (Release: a claim of the block sees the function, closure and count above.)
            word.store(block.pack(), Ordering::Release);
        }
        if self.accounting() {
            let now = nanos(Instant::now().saturating_duration_since(epoch()));
            s.job.published_ns.store(now, Ordering::Relaxed);
        }
        s.job.number.store(job, Ordering::SeqCst);
        if s.sleepers.load(Ordering::SeqCst) > 0 {
            let _guard = s.lock.lock().unwrap_or_else(|e| e.into_inner());
            s.wake.notify_all();
        }
        IN_TEAM.set(true);
        take_tasks(s, job, 0);
        IN_TEAM.set(false);
        // The closure lives on this frame: wait for every task, the helpers' too.
        let waiting = self.accounting().then(Instant::now);
        let mut polls = 0u32;
        while s.pending.load(Ordering::Acquire) != 0 {
            pause(&mut polls);
        }
        if let Some(since) = waiting {
            let c = &s.counters[0];
            c.wait_ns
                .fetch_add(nanos(since.elapsed()), Ordering::Relaxed);
            c.jobs.fetch_add(1, Ordering::Relaxed);
        }
        if s.panicked.swap(false, Ordering::Acquire) {
            let payload = s.panic.lock().unwrap_or_else(|e| e.into_inner()).take();
            panic::resume_unwind(payload.unwrap_or_else(|| Box::new("a team task panicked")));
        }
    }
}

/// `d` in whole nanoseconds (saturating).
fn nanos(d: Duration) -> u64 {
    u64::try_from(d.as_nanos()).unwrap_or(u64::MAX)
}

/// A waiting thread's poll: the spin hint, then (after [`SPINS_BEFORE_YIELD`] polls) the core
/// given to any other thread that wants it.
#[inline]
fn pause(polls: &mut u32) {
    *polls = polls.saturating_add(1);
    if *polls < SPINS_BEFORE_YIELD {
        std::hint::spin_loop();
    } else {
        std::thread::yield_now();
    }
}

/// Thread `me` claims and runs tasks of job `job`, from its own block and then from the
/// others in turn, until none is left (or a newer job replaced it), and then counts the tasks
/// it ran as done.
fn take_tasks(s: &Shared, job: u32, me: usize) {
    let n = s.blocks.len();
    // The job's function, read at the first task claimed (and the same for all of them).
    let mut task: Option<(usize, usize)> = None;
    let mut done = 0;
    let mut own = 0;
    // (When accounting: from the first task claimed to the end of the last.)
    let accounting = s.accounting.load(Ordering::Relaxed);
    let mut first_claim: Option<Instant> = None;
    for b in (me..n).chain(0..me) {
        let word = &s.blocks[b];
        loop {
            let current = word.load(Ordering::Acquire);
            let block = Block::unpack(current);
            if !block.of(job) || block.next >= block.end {
                break;
            }
            let claimed = Block {
                next: block.next + 1,
                ..block
            };
            if word
                .compare_exchange_weak(current, claimed.pack(), Ordering::AcqRel, Ordering::Relaxed)
                .is_err()
            {
                continue;
            }
            // Task `block.next` of `job` is ours. The job cannot end before this task is
            // counted done, so its caller has not replaced the function and closure, written
            // before the block.
            let (f, data) = *task.get_or_insert_with(|| {
                (
                    s.job.call.load(Ordering::Relaxed),
                    s.job.data.load(Ordering::Relaxed),
                )
            });
            if accounting && first_claim.is_none() {
                let now = Instant::now();
                first_claim = Some(now);
                // (Stored before the job's number, which this thread has read.)
                let published = s.job.published_ns.load(Ordering::Relaxed);
                let at = nanos(now.saturating_duration_since(epoch()));
                s.counters[me]
                    .start_ns
                    .fetch_add(at.saturating_sub(published), Ordering::Relaxed);
            }
            run_task(s, f, data, block.next);
            done += 1;
            own += usize::from(b == me);
        }
    }
    if let Some(start) = first_claim {
        // (Before the tasks are counted done: the caller reads the counters after its job.)
        let c = &s.counters[me];
        c.busy_ns
            .fetch_add(nanos(start.elapsed()), Ordering::Relaxed);
        c.own_tasks.fetch_add(own as u64, Ordering::Relaxed);
        c.taken_tasks
            .fetch_add((done - own) as u64, Ordering::Relaxed);
    }
    if done > 0 {
        s.pending.fetch_sub(done, Ordering::Release);
    }
}

/// Runs task `k` of the job whose function is `f` (as [`call::<F>`]) with the closure at
/// `data`, keeping a panic for the job's caller.
fn run_task(s: &Shared, f: usize, data: usize, k: usize) {
    // SAFETY: `f` is `call::<F>` for the job's closure type F, stored as an address.
    let f: unsafe fn(usize, usize) = unsafe { std::mem::transmute(f) };
    // SAFETY: the closure at `data` lives until every task of the job has finished.
    let outcome = panic::catch_unwind(AssertUnwindSafe(|| unsafe { f(data, k) }));
    if let Err(payload) = outcome {
        let mut first = s.panic.lock().unwrap_or_else(|e| e.into_inner());
        if first.is_none() {
            *first = Some(payload);
        }
        s.panicked.store(true, Ordering::Release);
    }
}

/// The life of helper `me`: wait for a job newer than the last one seen, take tasks of it,
/// again.
fn helper(s: &'static Shared, me: usize) {
    IN_TEAM.set(true);
    let mut seen = 0u32;
    loop {
        seen = wait_for_job(s, seen);
        take_tasks(s, seen, me);
    }
}

/// Waits until a job other than `seen` is published and returns its number: polling for
/// [`STAY_AWAKE`], then asleep until a caller wakes the team.
fn wait_for_job(s: &Shared, seen: u32) -> u32 {
    let since = Instant::now();
    let mut polls = 0u32;
    loop {
        let job = s.job.number.load(Ordering::Acquire);
        if job != seen {
            return job;
        }
        pause(&mut polls);
        if polls.is_multiple_of(64) && since.elapsed() > STAY_AWAKE {
            s.sleepers.fetch_add(1, Ordering::SeqCst);
            let mut guard = s.lock.lock().unwrap_or_else(|e| e.into_inner());
            while s.job.number.load(Ordering::SeqCst) == seen {
                guard = s.wake.wait(guard).unwrap_or_else(|e| e.into_inner());
            }
            drop(guard);
            s.sleepers.fetch_sub(1, Ordering::SeqCst);
            return s.job.number.load(Ordering::Acquire);
        }
    }
}

/// A mutable slice shared by the tasks of one [`Team::run`], each of which takes its own
/// parts of it ([`Parts::part`]).
pub struct Parts<'a, T> {
    ptr: *mut T,
    len: usize,
    _slice: PhantomData<&'a mut [T]>,
}

// SAFETY: a `Parts` hands out disjoint `&mut` parts (the caller of `part` guarantees it), which
// may go to other threads as `&mut [T]` may when T is Send.
unsafe impl<T: Send> Sync for Parts<'_, T> {}
unsafe impl<T: Send> Send for Parts<'_, T> {}

impl<'a, T> Parts<'a, T> {
    /// The slice, to be shared out.
    pub fn new(slice: &'a mut [T]) -> Self {
        Self {
            ptr: slice.as_mut_ptr(),
            len: slice.len(),
            _slice: PhantomData,
        }
    }

    /// Elements in the slice.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when the slice is empty.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The elements `range` (panics when it is not within the slice).
    ///
    /// # Safety
    /// No other part of the same `Parts` that overlaps `range` is alive at the same time (each
    /// task takes the parts its task number names, and no two tasks name the same element).
    #[inline]
    #[allow(clippy::mut_from_ref)]
    pub unsafe fn part(&self, range: Range<usize>) -> &'a mut [T] {
        assert!(
            range.start <= range.end && range.end <= self.len,
            "part {range:?} of a slice of {}",
            self.len
        );
        // SAFETY: within the slice (checked), and not aliased (the caller's guarantee).
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(range.start), range.len()) }
    }

    /// Element `k` (panics when it is out of range).
    ///
    /// # Safety
    /// As [`Parts::part`] for `k..k + 1`.
    #[inline]
    #[allow(clippy::mut_from_ref)]
    pub unsafe fn one(&self, k: usize) -> &'a mut T {
        unsafe { &mut self.part(k..k + 1)[0] }
    }
}

/// [`Team::run`] on the calling thread alone: every task in order, and a panic in one raised
/// again after the others have run (as a job of the team does).
fn run_here<F: Fn(usize)>(tasks: usize, f: &F) {
    let mut first_panic = None;
    for k in 0..tasks {
        if let Err(payload) = panic::catch_unwind(AssertUnwindSafe(|| f(k))) {
            first_panic.get_or_insert(payload);
        }
    }
    if let Some(payload) = first_panic {
        panic::resume_unwind(payload);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_task_runs_once_for_any_team_size() {
        for threads in [1, 2, 3, 4] {
            let team = Team::for_threads(threads);
            assert_eq!(team.threads(), threads);
            for tasks in [0, 1, 2, 7, 100, 1000] {
                let mut counts = vec![0u32; tasks];
                let parts = Parts::new(&mut counts);
                for _ in 0..3 {
                    // SAFETY: task k takes element k only.
                    team.run(tasks, &|k| unsafe { *parts.one(k) += 1 });
                }
                assert!(
                    counts.iter().all(|&c| c == 3),
                    "{threads} threads, {tasks} tasks"
                );
            }
        }
    }

    #[test]
    fn more_tasks_than_one_job_holds_run_as_several_jobs() {
        let team = Team::for_threads(2);
        let tasks = MAX_TASKS + 5;
        let mut seen = vec![false; tasks];
        let parts = Parts::new(&mut seen);
        // SAFETY: task k takes element k only.
        team.run(tasks, &|k| unsafe { *parts.one(k) = true });
        assert!(seen.iter().all(|&s| s));
    }

    #[test]
    fn jobs_after_the_helpers_slept_still_run() {
        let team = Team::for_threads(2);
        let sum = AtomicUsize::new(0);
        team.run(10, &|k| {
            sum.fetch_add(k, Ordering::Relaxed);
        });
        std::thread::sleep(STAY_AWAKE * 3);
        team.run(10, &|k| {
            sum.fetch_add(k, Ordering::Relaxed);
        });
        assert_eq!(sum.load(Ordering::Relaxed), 90);
    }

    #[test]
    fn callers_on_many_threads_and_nested_jobs_get_their_results() {
        let team = Team::for_threads(2);
        std::thread::scope(|scope| {
            for t in 0..4usize {
                scope.spawn(move || {
                    for round in 0..200usize {
                        let mut out = vec![0usize; 16];
                        let parts = Parts::new(&mut out);
                        team.run(16, &|k| {
                            let mut inner = [0usize; 4];
                            let inner_parts = Parts::new(&mut inner);
                            // SAFETY: inner task j takes inner element j only.
                            team.run(4, &|j| unsafe { *inner_parts.one(j) = j });
                            // SAFETY: task k takes element k only.
                            unsafe { *parts.one(k) = k * t + round + inner.iter().sum::<usize>() };
                        });
                        let expected: Vec<usize> = (0..16).map(|k| k * t + round + 6).collect();
                        assert_eq!(out, expected);
                    }
                });
            }
        });
    }

    #[test]
    fn the_account_counts_every_task_and_the_time_spent_in_them() {
        // Teams of their own (other tests run jobs on the shared ones meanwhile).
        for threads in [1, 3] {
            let team = Team::new(threads);
            let pause = Duration::from_millis(2);
            // Off: nothing is counted.
            team.run(6, &|_| std::thread::sleep(pause));
            let nothing = TeamAccount {
                jobs: 0,
                threads: vec![ThreadAccount::default(); threads],
                caller_wait: 0.0,
            };
            assert_eq!(team.take_account(), nothing);
            team.set_accounting(true);
            for _ in 0..4 {
                team.run(6, &|_| std::thread::sleep(pause));
            }
            team.set_accounting(false);
            let account = team.take_account();
            assert_eq!(account.jobs, 4, "{threads} threads");
            assert_eq!(account.threads.len(), threads);
            let tasks: u64 = account
                .threads
                .iter()
                .map(|t| t.own_tasks + t.taken_tasks)
                .sum();
            assert_eq!(tasks, 24, "{threads} threads");
            // Each task sleeps at least `pause`, so the threads' time in tasks adds up to at
            // least that much per task.
            let busy: f64 = account.threads.iter().map(|t| t.busy).sum();
            assert!(busy >= 24.0 * pause.as_secs_f64(), "{busy} s");
            if threads == 1 {
                assert_eq!(account.threads[0].own_tasks, 24);
                assert_eq!(account.caller_wait, 0.0);
            }
            // Taken: the counts start again from zero.
            assert_eq!(team.take_account(), nothing);
        }
    }

    #[test]
    fn a_panicking_task_panics_the_caller_after_the_others_finish() {
        // On a team with helpers, and on the calling thread alone (a one-thread team, the
        // path a job takes when another caller has the team): the same contract.
        for threads in [2, 1] {
            let team = Team::for_threads(threads);
            let done = AtomicUsize::new(0);
            let outcome = panic::catch_unwind(AssertUnwindSafe(|| {
                team.run(50, &|k| {
                    if k == 7 {
                        panic!("task seven");
                    }
                    done.fetch_add(1, Ordering::Relaxed);
                })
            }));
            let payload = outcome.expect_err("the panic reaches the caller");
            assert_eq!(payload.downcast_ref::<&str>(), Some(&"task seven"));
            assert_eq!(done.load(Ordering::Relaxed), 49, "on {threads} thread(s)");
            // The team still works.
            let sum = AtomicUsize::new(0);
            team.run(4, &|k| {
                sum.fetch_add(k, Ordering::Relaxed);
            });
            assert_eq!(sum.load(Ordering::Relaxed), 6);
        }
    }
}
