//! How far apart the cores are: the time a cache line takes to go from one thread to another
//! and back, measured by two threads passing a counter between them.
//!
//! The step's team hands its threads' work over through shared cache lines (the job, the
//! claims, the particles at the border between two threads' chunks), so a two-thread step
//! waits on this latency. On a virtual machine it is not a property of the machine alone: the
//! host places the two virtual cores near each other or apart, and moves them while a run
//! goes on (on the development machine about 50 ns on one core complex, about 300 ns on two,
//! and 500-2 000 ns, changing within seconds, while the second core runs only part of the
//! time; the pellet test's two-thread rate is a sixth lower at about 300 ns:
//! docs/performance.md, "How far apart the cores are" and "Chunks of equal size").

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// Round trips timed per measurement (a few milliseconds).
const TRIPS: u64 = 20_000;

/// Polls with the spin hint before a waiting thread yields its core between polls (so that
/// two threads on one core still get through).
const SPINS_BEFORE_YIELD: u32 = 1 << 14;

/// The counter the two threads pass, on cache lines of its own.
#[repr(align(128))]
struct Counter(AtomicU64);

/// Waits until `counter` holds `value`.
fn wait_for(counter: &AtomicU64, value: u64) {
    let mut polls = 0u32;
    while counter.load(Ordering::Acquire) != value {
        polls = polls.saturating_add(1);
        if polls < SPINS_BEFORE_YIELD {
            std::hint::spin_loop();
        } else {
            std::thread::yield_now();
        }
    }
}

/// The mean time of a cache line's round trip between this thread and a second one, or None
/// when the machine has one core (or the second thread cannot start). Waits first until the
/// step's team has gone to sleep (`dustsim_core::team::STAY_AWAKE`), so that no helper
/// spinning for its next job shares a core with the two threads.
pub fn round_trip() -> Option<Duration> {
    if std::thread::available_parallelism().map_or(1, |n| n.get()) < 2 {
        return None;
    }
    std::thread::sleep(2 * dustsim_core::team::STAY_AWAKE);
    let counter = Counter(AtomicU64::new(0));
    let counter = &counter.0;
    std::thread::scope(|scope| {
        let other = std::thread::Builder::new()
            .spawn_scoped(scope, || {
                for trip in 0..TRIPS {
                    wait_for(counter, 2 * trip + 1);
                    counter.store(2 * trip + 2, Ordering::Release);
                }
            })
            .ok()?;
        let start = Instant::now();
        for trip in 0..TRIPS {
            counter.store(2 * trip + 1, Ordering::Release);
            wait_for(counter, 2 * trip + 2);
        }
        let elapsed = start.elapsed();
        other.join().ok()?;
        Some(elapsed / TRIPS as u32)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_round_trip_is_a_positive_time_shorter_than_the_whole_measurement() {
        let start = Instant::now();
        let trip = round_trip();
        let whole = start.elapsed();
        if std::thread::available_parallelism().map_or(1, |n| n.get()) < 2 {
            assert_eq!(trip, None);
            return;
        }
        let trip = trip.expect("two cores: the second thread starts");
        assert!(trip > Duration::ZERO, "{trip:?}");
        // The measurement is TRIPS round trips (and the wait for the team before them).
        assert!(
            trip * TRIPS as u32 <= whole,
            "{trip:?} per trip, {whole:?} in all"
        );
    }
}
