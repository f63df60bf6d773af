//! `dustsim bench --scenario` and `--from-checkpoint`: a real scenario timed on each thread
//! count, through the stepping `dustsim run` uses, with results checked equal.

mod common;

use common::{dustsim, s, scratch, short_drop_test, stderr};

/// The number after `key` in `text` (up to the next space).
fn number_after(text: &str, key: &str) -> f64 {
    let start = text
        .find(key)
        .unwrap_or_else(|| panic!("{key:?} in {text}"))
        + key.len();
    text[start..]
        .split_whitespace()
        .next()
        .unwrap()
        .trim_matches(|c: char| matches!(c, '(' | ')' | ',' | ';'))
        .parse()
        .unwrap_or_else(|e| panic!("a number after {key:?} in {text}: {e}"))
}

/// The spread over the rounds a bench line reports: "median M, R rounds from A to B" (R > 1).
struct Spread {
    median: f64,
    rounds: f64,
    min: f64,
    max: f64,
}

impl Spread {
    /// True when min <= median <= max and `value` lies in the range (to `rounding`, relative:
    /// the figures are printed rounded).
    fn holds(&self, value: f64, rounding: f64) -> bool {
        let slack = |x: f64| rounding * x.abs();
        self.min <= self.median
            && self.median <= self.max
            && value >= self.min - slack(self.min)
            && value <= self.max + slack(self.max)
    }
}

fn spread_in(line: &str) -> Spread {
    let rounds_text = &line[line
        .find(" rounds from ")
        .unwrap_or_else(|| panic!("{line}"))..];
    let before = &line[..line.len() - rounds_text.len()];
    Spread {
        median: number_after(line, "median "),
        rounds: before.rsplit(' ').next().unwrap().parse().unwrap(),
        min: number_after(line, " rounds from "),
        max: number_after(rounds_text, " to "),
    }
}

#[test]
fn a_checkpoint_is_timed_on_each_thread_count_with_equal_results() {
    let dir = scratch("bench-checkpoint");
    let file = short_drop_test(&dir, "5 ms");
    let out = dir.join("run");
    let o = dustsim(&["run", s(&file), "--out", s(&out)], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let checkpoint = std::fs::read(out.join("checkpoint.dsc")).unwrap();

    let o = dustsim(
        &[
            "bench",
            "--from-checkpoint",
            s(&out),
            "--threads",
            "1,2",
            "--steps",
            "40",
            "--rounds",
            "4",
        ],
        &dir,
    );
    let (stdout, err) = (String::from_utf8_lossy(&o.stdout).to_string(), stderr(&o));
    assert!(o.status.success(), "{err}");
    // The header names the spheres; each rate line's time per step is spheres / rate, and its
    // spread over the rounds holds it (the rate over all rounds is a mean of the rounds').
    let spheres = number_after(&err, "bodies, ");
    assert!(spheres >= 1.0, "{err}");
    for threads in ["1-thread:", "2-threads:"] {
        let line = stdout
            .lines()
            .find(|l| l.contains(&format!("/{threads}")))
            .unwrap_or_else(|| panic!("a line for {threads} in {stdout}"));
        let rate = number_after(line, threads);
        let per_step = number_after(line, "sphere-steps/s (");
        assert!(rate > 0.0, "{line}");
        let expected = 1e6 * spheres / rate;
        assert!(
            (per_step - expected).abs() <= 1e-3 * expected + 0.05,
            "{line}: {per_step} us per step, {spheres} spheres at {rate} make {expected}"
        );
        assert!(line.contains("over 40 steps"), "{line}");
        let spread = spread_in(line);
        assert!(spread.rounds == 4.0, "{line}");
        assert!(spread.holds(rate, 1e-3), "{line}");
    }
    // The speed-up, and each round's own ratio (the two counts one after the other in it).
    let line = stdout
        .lines()
        .find(|l| l.contains("/speed-up: "))
        .unwrap_or_else(|| panic!("a speed-up line in {stdout}"));
    let speed_up = number_after(line, "speed-up: ");
    assert!(speed_up > 0.0, "{stdout}");
    let spread = spread_in(line);
    assert!(spread.rounds == 4.0, "{line}");
    assert!(spread.holds(speed_up, 0.01), "{line}");
    assert!(
        stdout.contains("results on every thread count: bitwise equal"),
        "{stdout}"
    );
    // Before each round, the cores' distance: a round trip per round, in nanoseconds (on a
    // machine of more than one core).
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let trip = err
        .lines()
        .find(|l| l.contains("round trip between two threads"));
    if cores > 1 {
        let trip = trip.unwrap_or_else(|| panic!("a round trip line in {err}"));
        let spread = spread_in(trip);
        assert!(spread.rounds == 4.0, "{trip}");
        assert!(
            spread.min > 0.0 && spread.holds(spread.median, 0.0),
            "{trip}"
        );
        assert!(
            trip.contains(" ns to ") && trip.ends_with("are\")"),
            "{trip}"
        );
        // Each round's speed-up beside its round trip, in order of the round trip, inside the
        // speed-up line's range.
        let key = "speed-up after its round trip, by round trip: ";
        let by_trip = err
            .lines()
            .find(|l| l.contains(key))
            .unwrap_or_else(|| panic!("the rounds by round trip in {err}"));
        let pairs: Vec<(f64, f64)> = by_trip[by_trip.find(key).unwrap() + key.len()..]
            .split(", ")
            .map(|pair| {
                let (trip, ratio) = pair.split_once(" ns ").expect("'T ns R'");
                (trip.parse().unwrap(), ratio.parse().unwrap())
            })
            .collect();
        assert_eq!(pairs.len(), 4, "{by_trip}");
        assert!(pairs.windows(2).all(|w| w[0].0 <= w[1].0), "{by_trip}");
        let speed_up = stdout.lines().find(|l| l.contains("/speed-up: ")).unwrap();
        let range = spread_in(speed_up);
        for (trip, ratio) in pairs {
            assert!(trip > 0.0 && range.holds(ratio, 0.01), "{by_trip}");
        }
        // The team's account: each of the two threads' time in tasks per step, and one
        // thread's, none longer than a step there (the steps' time includes the serial work
        // between the jobs); their ratio as printed, and one per round.
        let team = err
            .lines()
            .find(|l| l.contains("the team on 2 threads, per step: "))
            .unwrap_or_else(|| panic!("the team's account in {err}"));
        let per_step = |threads: &str| {
            let line = stdout.lines().find(|l| l.contains(threads)).unwrap();
            number_after(line, "sphere-steps/s (")
        };
        let (step_1, step_2) = (per_step("/1-thread:"), per_step("/2-threads:"));
        let caller = number_after(team, "per step: ");
        let helper = number_after(team, &format!("per step: {caller:.1} + "));
        let single = number_after(team, "(1 thread: ");
        // (The helper may have run nothing: this small world is one chunk, one task a job.)
        assert!(caller > 0.0 && helper >= 0.0 && single > 0.0, "{team}");
        for (busy, step) in [(caller, step_2), (helper, step_2), (single, step_1)] {
            // (Both printed to one decimal: 0.05 us of rounding each.)
            assert!(busy <= step + 0.1, "{team}: {busy} of {step} us");
        }
        // The ratio printed to two decimals, from times before their rounding to one decimal
        // (each within 0.05 us of the figure printed).
        let ratio = number_after(team, "us), ");
        let lowest = (caller + helper - 0.1).max(0.0) / (single + 0.05);
        let highest = (caller + helper + 0.1) / (single - 0.05).max(1e-9);
        assert!(
            (lowest - 0.005..=highest + 0.005).contains(&ratio),
            "{team}: {ratio} outside {lowest}..{highest}"
        );
        let each = &team[team.find("each round: ").unwrap() + "each round: ".len()..];
        let each = &each[..each.find(';').unwrap()];
        assert_eq!(each.split(", ").count(), 4, "{team}");
        assert!(
            team.contains("tasks taken from another thread's block"),
            "{team}"
        );
    } else {
        assert!(trip.is_none(), "{err}");
    }
    // Every stage's share, each stage named.
    let stages = err
        .lines()
        .find(|l| l.contains("stages: "))
        .unwrap_or_else(|| panic!("a line of stage shares in {err}"));
    for stage in dustsim_core::pipeline::Stage::ALL {
        assert!(stages.contains(&format!("{} ", stage.name())), "{stages}");
    }
    // The header says what is timed: the contact loops' instruction set (the widest this CPU
    // has, chosen at run time) and the build (this test binary is built as the program is).
    let build = if cfg!(target_feature = "avx2") {
        "built for AVX2"
    } else {
        "baseline build"
    };
    let isa = dustsim_core::isa::InstructionSet::detected();
    assert!(
        err.contains(&format!("threads (contact loops for {isa}, {build})")),
        "{err}"
    );
    // Timing reads the run; it writes nothing into it.
    assert_eq!(
        std::fs::read(out.join("checkpoint.dsc")).unwrap(),
        checkpoint
    );
}

#[test]
fn a_scenario_file_is_run_on_before_timing_and_bad_options_are_named() {
    let dir = scratch("bench-scenario");
    let file = short_drop_test(&dir, "5 ms");
    let o = dustsim(
        &[
            "bench",
            "--scenario",
            s(&file),
            "--after",
            "2 ms",
            "--threads",
            "1",
            "--steps",
            "20",
        ],
        &dir,
    );
    let (stdout, err) = (String::from_utf8_lossy(&o.stdout).to_string(), stderr(&o));
    assert!(o.status.success(), "{err}");
    assert!(stdout.contains("/1-thread: "), "{stdout}");
    // It ran on to 2 ms before timing (and 20 warm-up steps before the timed ones).
    let t = number_after(&err, "reached t = ");
    assert!(t >= 0.002, "{err}");

    let o = dustsim(&["bench", "--scenario", s(&file), "--after", "soon"], &dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--after \"soon\""), "{}", stderr(&o));

    let o = dustsim(&["bench", "--scenario", s(&file), "--threads", "0"], &dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--threads 0"), "{}", stderr(&o));
    // The built-in cases refuse it too (before building anything).
    let o = dustsim(&["bench", "--case", "bed-10k", "--threads", "1,0"], &dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--threads 0: give thread counts of 1 or more"),
        "{}",
        stderr(&o)
    );

    let o = dustsim(&["bench", "--scenario", s(&file), "--rounds", "0"], &dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("'0' for '--rounds <ROUNDS>': `0` is not a number of rounds"),
        "{}",
        stderr(&o)
    );

    // `--isa` picks the contact loops' instruction set, said in the header; a name that is
    // none is refused with the names.
    let o = dustsim(
        &[
            "bench",
            "--scenario",
            s(&file),
            "--threads",
            "1",
            "--steps",
            "20",
            "--isa",
            "baseline",
        ],
        &dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("(contact loops for baseline, "),
        "{}",
        stderr(&o)
    );
    let o = dustsim(&["bench", "--scenario", s(&file), "--isa", "sse9"], &dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("`sse9` is none of baseline, avx2, avx512"),
        "{}",
        stderr(&o)
    );

    let missing = dir.join("no-such-run");
    let o = dustsim(&["bench", "--from-checkpoint", s(&missing)], &dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--from-checkpoint"), "{}", stderr(&o));
}
