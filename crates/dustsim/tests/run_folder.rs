//! The run folder keeps its data safe: stopped, crashed and killed runs resume to output
//! identical byte for byte to an uninterrupted run (CSV, `.pvd` indexes, final checkpoint);
//! `--force` removes only dustsim's own files; one process per folder; a closed terminal does not
//! stop a run; a scenario that cannot start leaves nothing behind; the folder holds copies of
//! its inputs and notices edits; one log per folder; a finished run can be extended.

mod common;

use common::{dustsim, s, scratch, short_drop_test, short_drop_test_text, stderr};
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

/// The files that must be identical between an interrupted and an uninterrupted run.
const COMPARED: [&str; 6] = [
    "timeseries.csv",
    "vtk/particles.pvd",
    "vtk/wall-plate.pvd",
    "checkpoint.dsc",
    "impacts.csv",
    "impacts-summary.csv",
];

fn assert_same_output(whole: &Path, parts: &Path, what: &str) {
    for file in COMPARED {
        let a = fs::read(whole.join(file)).unwrap();
        let b = fs::read(parts.join(file)).unwrap_or_default();
        assert!(
            a == b,
            "{what}: {file} differs from the uninterrupted run's"
        );
    }
    // Every particle file the index names exists and equals the uninterrupted one.
    let index = fs::read_to_string(whole.join("vtk/particles.pvd")).unwrap();
    for name in index
        .split("file=\"")
        .skip(1)
        .map(|r| &r[..r.find('"').unwrap()])
    {
        let a = fs::read(whole.join("vtk").join(name)).unwrap();
        let b = fs::read(parts.join("vtk").join(name)).unwrap();
        assert!(a == b, "{what}: vtk/{name} differs");
    }
}

/// The `step` column of every CSV row.
fn csv_steps(dir: &Path) -> Vec<u64> {
    fs::read_to_string(dir.join("timeseries.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect()
}

/// A drop test of 60 ms with a checkpoint every 10 ms and ParaView files every 5 ms.
fn scenario_with_checkpoints(dir: &Path) -> PathBuf {
    let path = dir.join("drop.toml");
    let text = short_drop_test_text("60 ms").replace(
        "checkpoint_every = \"0.1 s\"",
        "checkpoint_every = \"10 ms\"",
    );
    fs::write(&path, text).unwrap();
    path
}

/// Runs `scenario` into `out` and stops it (as a Ctrl-C would) after `steps` steps.
fn stop_after(dir: &Path, scenario: &Path, out: &Path, steps: u64) {
    let o = dustsim(
        &[
            "run",
            s(scenario),
            "--out",
            s(out),
            "--stop-after-steps",
            &steps.to_string(),
        ],
        dir,
    );
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
}

fn run_whole(dir: &Path, scenario: &Path) -> PathBuf {
    let whole = dir.join("whole");
    let o = dustsim(&["run", s(scenario), "--out", s(&whole)], dir);
    assert!(o.status.success(), "{}", stderr(&o));
    // The spheres hit the plate and each other before the end (so that the impact tables
    // compared hold counts).
    let summary = fs::read_to_string(whole.join("impacts-summary.csv")).unwrap();
    for kind in ["particle-particle", "plate"] {
        let row = summary.lines().find(|l| l.starts_with(kind)).unwrap();
        let count: u64 = row.split(',').nth(1).unwrap().parse().unwrap();
        assert!(count > 0, "no impacts of {kind}");
    }
    whole
}

#[test]
fn a_stop_at_any_step_resumes_to_the_uninterrupted_output() {
    let dir = scratch("stops");
    let scenario = scenario_with_checkpoints(&dir);
    let whole = run_whole(&dir, &scenario);
    let steps = csv_steps(&whole);
    let on_row = steps[17];
    // On a CSV row, between two rows, on a ParaView output (step 0 of the 5 ms grid is a row
    // too), the step after one, and twice in a row.
    let vtk_step = steps[20];
    let cases: Vec<(String, Vec<u64>)> = vec![
        ("on a CSV row".into(), vec![on_row]),
        ("between two rows".into(), vec![on_row + 3]),
        ("on a ParaView output".into(), vec![vtk_step]),
        ("after a ParaView output".into(), vec![vtk_step + 1]),
        ("twice".into(), vec![on_row, 1000]),
    ];
    for (k, (what, stops)) in cases.iter().enumerate() {
        let parts = dir.join(format!("parts-{k}"));
        let o = dustsim(
            &[
                "run",
                s(&scenario),
                "--out",
                s(&parts),
                "--stop-after-steps",
                &stops[0].to_string(),
            ],
            &dir,
        );
        assert_eq!(o.status.code(), Some(130), "{what}: {}", stderr(&o));
        for more in &stops[1..] {
            let o = dustsim(
                &["resume", s(&parts), "--stop-after-steps", &more.to_string()],
                &dir,
            );
            assert_eq!(o.status.code(), Some(130), "{what}: {}", stderr(&o));
        }
        let o = dustsim(&["resume", s(&parts)], &dir);
        assert!(o.status.success(), "{what}: {}", stderr(&o));
        assert_same_output(&whole, &parts, what);
    }
}

#[test]
fn a_crash_at_random_steps_resumes_to_the_uninterrupted_output() {
    let dir = scratch("crash");
    let scenario = scenario_with_checkpoints(&dir);
    let whole = run_whole(&dir, &scenario);
    let total = *csv_steps(&whole).last().unwrap();
    // Seeded picks between the first checkpoint (10 ms, step 810) and the end.
    let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
    for k in 0..6 {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        let at = 820 + (seed >> 33) % (total - 820);
        let parts = dir.join(format!("crash-{k}"));
        let o = dustsim(
            &[
                "run",
                s(&scenario),
                "--out",
                s(&parts),
                "--abort-after-steps",
                &at.to_string(),
            ],
            &dir,
        );
        assert!(!o.status.success(), "the run at {at} was meant to crash");
        let o = dustsim(&["resume", s(&parts)], &dir);
        assert!(o.status.success(), "crash at {at}: {}", stderr(&o));
        assert_same_output(&whole, &parts, &format!("crash at step {at}"));
    }
    // A crash before the first checkpoint leaves nothing to resume, and says so.
    let early = dir.join("early");
    let o = dustsim(
        &[
            "run",
            s(&scenario),
            "--out",
            s(&early),
            "--abort-after-steps",
            "100",
        ],
        &dir,
    );
    assert!(!o.status.success());
    let o = dustsim(&["resume", s(&early)], &dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no run to resume"), "{}", stderr(&o));
}

/// Starts a long drop test in `out` and waits until it has written rows after its first
/// checkpoint.
#[cfg(unix)]
fn start_long_run(dir: &Path, out: &Path, stderr: Stdio) -> Child {
    let path = dir.join("long.toml");
    let text = short_drop_test_text("1000 s").replace(
        "checkpoint_every = \"0.1 s\"",
        "checkpoint_every = \"10 ms\"",
    );
    fs::write(&path, text).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_dustsim"))
        .args(["run", s(&path), "--out", s(out)])
        .current_dir(dir)
        .stderr(stderr)
        .spawn()
        .unwrap();
    while !(out.join("checkpoint.dsc").exists()
        && fs::read_to_string(out.join("timeseries.csv")).is_ok_and(|c| c.lines().count() > 15))
    {
        std::thread::sleep(std::time::Duration::from_millis(20));
        assert!(child.try_wait().unwrap().is_none(), "the run ended early");
    }
    child
}

#[cfg(unix)]
fn signal(child: &Child, name: &str) {
    let status = Command::new("kill")
        .args([name, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
}

#[cfg(unix)]
#[test]
fn a_killed_run_resumes_without_duplicate_or_empty_rows() {
    let dir = scratch("sigkill");
    let out = dir.join("run");
    let mut child = start_long_run(&dir, &out, Stdio::null());
    signal(&child, "-KILL");
    child.wait().unwrap();
    let o = dustsim(&["resume", s(&out), "--stop-after-steps", "3000"], &dir);
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    let steps = csv_steps(&out);
    assert!(
        steps.windows(2).all(|w| w[0] < w[1]),
        "rows repeat or go back"
    );
    // Rows a millisecond apart, none lost: 81 steps of 12.354 us each, give or take one.
    assert!(
        steps.windows(2).all(|w| (80..=82).contains(&(w[1] - w[0]))),
        "a row is missing"
    );
    let index = fs::read_to_string(out.join("vtk/particles.pvd")).unwrap();
    let mut files: Vec<&str> = index.split("file=\"").skip(1).collect();
    let n = files.len();
    files.dedup();
    assert_eq!(files.len(), n, "the index lists a file twice");
}

#[cfg(unix)]
#[test]
fn one_process_at_a_time_in_a_run_folder() {
    let dir = scratch("lock");
    let out = dir.join("run");
    let mut child = start_long_run(&dir, &out, Stdio::null());
    let o = dustsim(&["resume", s(&out)], &dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let message = stderr(&o);
    assert!(
        message.contains("in use") && message.contains(&format!("pid {}", child.id())),
        "{message}"
    );
    let scenario = short_drop_test(&dir, "10 ms");
    let o = dustsim(&["run", s(&scenario), "--out", s(&out), "--force"], &dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("in use"), "{}", stderr(&o));
    signal(&child, "-TERM");
    assert_eq!(child.wait().unwrap().code(), Some(130));
    let o = dustsim(&["resume", s(&out), "--stop-after-steps", "10"], &dir);
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
}

#[cfg(unix)]
#[test]
fn a_closed_terminal_does_not_stop_a_run() {
    let dir = scratch("closed-stderr");
    let scenario = short_drop_test(&dir, "20 ms");
    let out = dir.join("run");
    let mut child = Command::new(env!("CARGO_BIN_EXE_dustsim"))
        .args(["run", s(&scenario), "--out", s(&out)])
        .current_dir(&dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Close the reading ends at once, as `2>&1 | head -1` does after its line.
    drop(child.stderr.take());
    drop(child.stdout.take());
    let status = child.wait().unwrap();
    assert!(status.success(), "{status:?}");
    assert!(out.join("checkpoint.dsc").exists());
    let log = fs::read_to_string(out.join("run.log")).unwrap();
    assert!(log.contains("status: finished"), "{log}");
}

#[test]
fn force_removes_only_what_dustsim_wrote() {
    let dir = scratch("force");
    let scenario = short_drop_test(&dir, "10 ms");
    let out = dir.join("run");
    let o = dustsim(&["run", s(&scenario), "--out", s(&out)], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    fs::copy(&scenario, out.join("base.toml")).unwrap();
    fs::create_dir_all(out.join("analysis")).unwrap();
    fs::write(out.join("analysis/plot.py"), "print('mine')\n").unwrap();
    fs::write(out.join("vtk/state.pvsm"), "mine").unwrap();
    let o = dustsim(&["run", s(&scenario), "--out", s(&out)], &dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
    let o = dustsim(&["run", s(&scenario), "--out", s(&out), "--force"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        fs::read_to_string(out.join("analysis/plot.py")).unwrap(),
        "print('mine')\n"
    );
    assert_eq!(
        fs::read_to_string(out.join("vtk/state.pvsm")).unwrap(),
        "mine"
    );
    assert!(out.join("base.toml").exists());
    // The run's own files were replaced: one run's rows, not two.
    let steps = csv_steps(&out);
    assert!(steps.windows(2).all(|w| w[0] < w[1]));

    // Running the scenario that lies in the folder, with --force: refused, nothing removed.
    let o = dustsim(
        &[
            "run",
            s(&out.join("base.toml")),
            "--out",
            s(&out),
            "--force",
        ],
        &dir,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("holds the scenario"), "{}", stderr(&o));
    assert!(out.join("timeseries.csv").exists());

    // The current directory, or a folder above it, with --force: refused.
    for target in [".", ".."] {
        let o = dustsim(&["run", s(&scenario), "--out", target, "--force"], &out);
        assert_eq!(o.status.code(), Some(2), "{target}");
        assert!(
            stderr(&o).contains("holds the current directory"),
            "{}",
            stderr(&o)
        );
    }
    assert!(out.join("timeseries.csv").exists() && scenario.exists());

    // A folder of the user's own files: refused without --force, kept with it.
    let mine = dir.join("mine");
    fs::create_dir_all(&mine).unwrap();
    fs::write(mine.join("notes.txt"), "mine").unwrap();
    let o = dustsim(&["run", s(&scenario), "--out", s(&mine)], &dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("notes.txt"), "{}", stderr(&o));
    let o = dustsim(&["run", s(&scenario), "--out", s(&mine), "--force"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(fs::read_to_string(mine.join("notes.txt")).unwrap(), "mine");
}

#[test]
fn a_scenario_that_cannot_start_leaves_nothing_behind() {
    let dir = scratch("failed-start");
    // Ten spheres of 3.8 mm on a lattice in a region 2 mm high: none can be placed.
    let text = short_drop_test_text("10 ms")
        .replace("count = 25", "count = 10\narrangement = \"lattice\"")
        .replace(
            "min = [\"-50 mm\", \"-50 mm\", \"2 mm\"], max = [\"50 mm\", \"50 mm\", \"12 mm\"]",
            "min = [\"-10 mm\", \"-10 mm\", \"1 mm\"], max = [\"10 mm\", \"10 mm\", \"3 mm\"]",
        );
    let scenario = dir.join("lattice.toml");
    fs::write(&scenario, text).unwrap();
    let out = dir.join("run");
    let o = dustsim(&["run", s(&scenario), "--out", s(&out)], &dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("placed only 0 of 10"), "{}", stderr(&o));
    assert!(!out.exists(), "a folder was left behind");
    // Fixed, the same command runs.
    fs::write(&scenario, short_drop_test_text("10 ms")).unwrap();
    let o = dustsim(&["run", s(&scenario), "--out", s(&out)], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// An ASCII STL plate, 200 mm square, in the plane z = 0, facing +z, in millimetres.
const PLATE_STL: &str = "solid plate
facet normal 0 0 1
outer loop
vertex -100 -100 0
vertex 100 -100 0
vertex 100 100 0
endloop
endfacet
facet normal 0 0 1
outer loop
vertex -100 -100 0
vertex 100 100 0
vertex -100 100 0
endloop
endfacet
endsolid plate
";

#[test]
fn a_run_folder_holds_its_inputs_and_notices_edits() {
    let dir = scratch("inputs");
    let geometry = dir.join("geometry");
    fs::create_dir_all(&geometry).unwrap();
    fs::write(geometry.join("plate.stl"), PLATE_STL).unwrap();
    let text = short_drop_test_text("20 ms")
        .replace(
            "[geometry.plate]\nkind = \"plane\"\npoint = [0, 0, 0]\nnormal = [0, 0, 1]",
            "[geometry.plate]\nkind = \"mesh\"\nfile = \"geometry/plate.stl\"\nscale = 0.001",
        )
        // (The drop test's result needs an analytic plate; this run is about the mesh file.)
        .replace("[calibration]\ntest = \"drop\"\nplate = \"plate\"", "")
        .replace("selection = 0.1 ", "# selection = 0.1 ");
    assert!(text.contains("plate.stl"), "the plane was not replaced");
    assert!(!text.contains("[calibration]"));
    let scenario = dir.join("mesh-drop.toml");
    fs::write(&scenario, &text).unwrap();
    let whole = dir.join("whole");
    let o = dustsim(&["run", s(&scenario), "--out", s(&whole)], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = dir.join("run");
    let o = dustsim(
        &[
            "run",
            s(&scenario),
            "--out",
            s(&out),
            "--stop-after-steps",
            "700",
        ],
        &dir,
    );
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert_eq!(
        fs::read_to_string(out.join("inputs/plate.stl")).unwrap(),
        PLATE_STL
    );
    let resolved = fs::read_to_string(out.join("scenario.resolved.toml")).unwrap();
    assert!(
        resolved.contains("file = \"inputs/plate.stl\""),
        "{resolved}"
    );

    // The original moved and edited, the scenario in the folder edited: the run goes on with
    // its copies, and says so.
    fs::write(
        geometry.join("plate.stl"),
        PLATE_STL.replace(" 0\n", " 5\n"),
    )
    .unwrap();
    fs::write(out.join("scenario.toml"), text.replace("20 ms", "30 ms")).unwrap();
    let moved = dir.join("moved");
    fs::rename(&out, &moved).unwrap();
    let o = dustsim(&["resume", s(&moved), "--stop-after-steps", "300"], &dir);
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("plate.stl changed after the run started")
            && e.contains("continues with its copy"),
        "{e}"
    );
    assert!(
        e.contains("scenario.toml was edited after the run started"),
        "{e}"
    );

    // The copy edited: refused, since the run would not continue as it started.
    let copy = moved.join("inputs/plate.stl");
    fs::write(&copy, PLATE_STL.replace(" 0\n", " 5\n")).unwrap();
    let o = dustsim(&["resume", s(&moved)], &dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("is not the file the run started with"),
        "{}",
        stderr(&o)
    );
    fs::write(&copy, PLATE_STL).unwrap();
    let o = dustsim(&["resume", s(&moved)], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    for file in ["timeseries.csv", "vtk/particles.pvd", "checkpoint.dsc"] {
        assert!(
            fs::read(whole.join(file)).unwrap() == fs::read(moved.join(file)).unwrap(),
            "{file} differs after the moved folder resumed"
        );
    }
}

#[test]
fn one_log_per_folder_tells_every_start_and_stop() {
    let dir = scratch("log");
    let scenario = short_drop_test(&dir, "20 ms");
    let out = dir.join("run");
    stop_after(&dir, &scenario, &out, 500);
    let o = dustsim(&["resume", s(&out)], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let log = fs::read_to_string(out.join("run.log")).unwrap();
    let events: Vec<&str> = log
        .lines()
        .filter(|l| l.starts_with("== ") || l.starts_with("status: "))
        .collect();
    assert_eq!(events.len(), 6, "{log}");
    assert!(events[0].contains(" started at ") && events[0].contains("step 0 "));
    assert!(events[2].starts_with("status: interrupted"), "{log}");
    assert!(events[3].contains(" resumed at ") && events[3].contains("step 500 "));
    assert_eq!(events[5], "status: finished", "{log}");
    let other_logs = fs::read_dir(&out)
        .unwrap()
        .filter(|e| {
            let name = e.as_ref().unwrap().file_name();
            let name = name.to_string_lossy();
            name.ends_with(".log") && name != "run.log"
        })
        .count();
    assert_eq!(other_logs, 0);
}

#[test]
fn a_finished_run_can_be_extended() {
    let dir = scratch("extend");
    let longer = dir.join("longer");
    let scenario = short_drop_test(&dir, "40 ms");
    let o = dustsim(&["run", s(&scenario), "--out", s(&longer)], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let scenario = short_drop_test(&dir, "20 ms");
    let out = dir.join("run");
    let o = dustsim(&["run", s(&scenario), "--out", s(&out)], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = dustsim(&["resume", s(&out)], &dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--until"), "{}", stderr(&o));
    let o = dustsim(&["resume", s(&out), "--until", "forty"], &dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("is not a time"), "{}", stderr(&o));
    let o = dustsim(&["resume", s(&out), "--until", "40 ms"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    for file in ["timeseries.csv", "vtk/particles.pvd"] {
        assert!(
            fs::read(longer.join(file)).unwrap() == fs::read(out.join(file)).unwrap(),
            "{file}: 20 ms extended to 40 ms differs from 40 ms in one go"
        );
    }
    let resolved = fs::read_to_string(out.join("scenario.resolved.toml")).unwrap();
    assert!(resolved.contains("duration = 4e-2"), "{resolved}");
}

#[test]
fn a_csv_with_other_columns_is_kept_and_a_new_one_begun() {
    // As a run folder written by an older dustsim, whose CSV had other columns.
    let dir = scratch("old-csv");
    let scenario = short_drop_test(&dir, "20 ms");
    let out = dir.join("run");
    stop_after(&dir, &scenario, &out, 500);
    let old = "time_s,kinetic_translational_J\n0,0\n";
    fs::write(out.join("timeseries.csv"), old).unwrap();
    let o = dustsim(&["resume", s(&out)], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("kept as timeseries-to-step-500.csv"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        fs::read_to_string(out.join("timeseries-to-step-500.csv")).unwrap(),
        old
    );
    let steps = csv_steps(&out);
    assert!(steps[0] > 500 && steps.windows(2).all(|w| w[0] < w[1]));
}
