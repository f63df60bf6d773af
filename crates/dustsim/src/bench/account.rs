//! What the team of threads did in a bench's rounds ([`dustsim_core::team::TeamAccount`]):
//! each thread's time in the tasks of the parallel stages, against one thread's, so that a
//! speed-up below the thread count can be read as the engine's (waits, tasks moved between
//! the cores) or the machine's (cores that run slower side by side than alone, lines that
//! pass slowly between them).

use dustsim_core::team::{Team, TeamAccount};

/// Runs `f` with the account of the team of `threads` threads kept (the team the stepping
/// pool of that size uses), and returns its result with what the team did.
pub(super) fn accounted<T>(threads: usize, f: impl FnOnce() -> T) -> (T, TeamAccount) {
    let team = Team::for_threads(threads);
    // (Whatever was counted before is dropped.)
    team.take_account();
    team.set_accounting(true);
    let out = f();
    team.set_accounting(false);
    (out, team.take_account())
}

/// The accounts of one thread count's rounds added up, per step of `steps` steps in all.
#[derive(Debug, Clone, PartialEq)]
struct PerStep {
    /// Each thread's time in tasks, s per step.
    busy: Vec<f64>,
    /// Each thread's time from the jobs' publication to its first task, s per step.
    start: Vec<f64>,
    /// Each thread's tasks taken from another thread's block, per step.
    taken: Vec<f64>,
    /// The caller's wait for the other threads' last tasks, s per step.
    wait: f64,
}

impl PerStep {
    fn of(accounts: &[TeamAccount], steps: u64) -> Self {
        let threads = accounts.iter().map(|a| a.threads.len()).max().unwrap_or(0);
        let per = 1.0 / steps.max(1) as f64;
        let (mut busy, mut start) = (vec![0.0; threads], vec![0.0; threads]);
        let (mut taken, mut wait) = (vec![0.0; threads], 0.0);
        for a in accounts {
            for (k, t) in a.threads.iter().enumerate() {
                busy[k] += t.busy * per;
                start[k] += t.start * per;
                taken[k] += t.taken_tasks as f64 * per;
            }
            wait += a.caller_wait * per;
        }
        Self {
            busy,
            start,
            taken,
            wait,
        }
    }

    fn total(&self) -> f64 {
        self.busy.iter().sum()
    }
}

/// Prints, for each thread count above one, its threads' time in tasks per step against one
/// thread's (in all, and in each round), the tasks taken from another thread's block and the
/// caller's waits. `accounts[k][r]` is thread count `threads[k]`'s account of round `r`, each
/// round of `steps_per_round` steps; nothing is printed without a one-thread count.
pub(super) fn tell_team(
    label: &str,
    threads: &[usize],
    accounts: &[Vec<TeamAccount>],
    steps_per_round: u64,
) {
    let Some(one) = threads.iter().position(|&t| t == 1) else {
        return;
    };
    let rounds = accounts[one].len() as u64;
    let base = PerStep::of(&accounts[one], steps_per_round * rounds);
    if base.total() <= 0.0 {
        return;
    }
    for (&t, rounds_of_t) in threads.iter().zip(accounts) {
        if t == 1 {
            continue;
        }
        let all = PerStep::of(rounds_of_t, steps_per_round * rounds_of_t.len() as u64);
        let each: Vec<String> = rounds_of_t
            .iter()
            .zip(&accounts[one])
            .map(|(many, single)| {
                let many = PerStep::of(std::slice::from_ref(many), steps_per_round);
                let single = PerStep::of(std::slice::from_ref(single), steps_per_round);
                format!("{:.2}", many.total() / single.total())
            })
            .collect();
        let us = |x: &[f64]| {
            x.iter()
                .map(|b| format!("{:.1}", 1e6 * b))
                .collect::<Vec<_>>()
        };
        say!(
            "#   {label}, the team on {t} threads, per step: {} us in tasks (1 thread: {:.1} us), {:.2} times one thread's time in tasks (each round: {}; above 1.0: the cores ran slower side by side than one alone, or lines passed slowly between them); the helpers joined the jobs {} us after they were published; {} tasks taken from another thread's block (by each thread); the caller waited {:.1} us for the others' last tasks (docs/performance.md, \"The team's account\")",
            us(&all.busy).join(" + "),
            1e6 * base.total(),
            all.total() / base.total(),
            each.join(", "),
            us(&all.start[1..]).join(", "),
            all.taken
                .iter()
                .map(|x| format!("{x:.2}"))
                .collect::<Vec<_>>()
                .join(" + "),
            1e6 * all.wait
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dustsim_core::team::ThreadAccount;

    fn account(busy: &[f64], taken: u64, wait: f64) -> TeamAccount {
        TeamAccount {
            jobs: 3,
            threads: busy
                .iter()
                .map(|&b| ThreadAccount {
                    start: 0.5 * b,
                    busy: b,
                    own_tasks: 8,
                    taken_tasks: taken,
                })
                .collect(),
            caller_wait: wait,
        }
    }

    /// Two rounds of 10 steps each: the per-step figures are the sums over the rounds divided
    /// by the 20 steps, per thread.
    #[test]
    fn per_step_figures_add_the_rounds_and_divide_by_their_steps() {
        let rounds = [
            account(&[1e-3, 2e-3], 1, 4e-4),
            account(&[3e-3, 2e-3], 3, 0.0),
        ];
        let p = PerStep::of(&rounds, 20);
        assert_eq!(p.busy, vec![4e-3 / 20.0, 4e-3 / 20.0]);
        assert_eq!(p.start, vec![2e-3 / 20.0, 2e-3 / 20.0]);
        // One task taken by each thread in the first round, three in the second: 4 in 20 steps.
        assert_eq!(p.taken, vec![4.0 / 20.0, 4.0 / 20.0]);
        assert!((p.wait - 4e-4 / 20.0).abs() < 1e-18);
        assert!((p.total() - 8e-3 / 20.0).abs() < 1e-18);
    }
}
