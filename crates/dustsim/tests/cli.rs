//! End-to-end tests of the `dustsim` command: checking, running, refusing to overwrite, output
//! files, bad input (exit status 2 with line and column), and a stopped run that resumes to a
//! final state bitwise identical to an uninterrupted run (contact history included).

mod common;

use common::{dustsim, scratch, short_drop_test, stderr};
use std::path::Path;

#[test]
fn check_prints_the_derived_figures() {
    let dir = scratch("check");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let o = dustsim(
        &[
            "check",
            root.join("examples/rotating-drum/scenario.toml")
                .to_str()
                .unwrap(),
        ],
        &dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    for expected in [
        "particles:",
        "time step:",
        "Rayleigh time:",
        "steps",
        "estimated run:",
        // The trial is long enough to include neighbour rebuilds.
        "1000 steps with",
        "neighbour rebuild",
    ] {
        assert!(out.contains(expected), "missing {expected} in {out}");
    }
}

#[test]
fn bad_input_exits_with_2_and_names_line_and_column() {
    let dir = scratch("bad");
    let path = dir.join("bad.toml");
    std::fs::write(
        &path,
        "[simulation]\nduration = \"60 s\"\ncontact = { law = \"hertz\" }\n",
    )
    .unwrap();
    for command in ["check", "run"] {
        let o = dustsim(&[command, path.to_str().unwrap()], &dir);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        let e = stderr(&o);
        assert!(
            e.contains("bad.toml:3:19: error: simulation.contact.law"),
            "{e}"
        );
        assert!(e.contains("did you mean \"hertz-mindlin\"?"), "{e}");
        assert!(!e.contains("panicked"), "{e}");
    }
    let o = dustsim(&["run", dir.join("missing.toml").to_str().unwrap()], &dir);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn a_run_writes_its_outputs_and_refuses_to_overwrite_them() {
    let dir = scratch("outputs");
    let scenario = short_drop_test(&dir, "20 ms");
    let out = dir.join("run");
    let o = dustsim(
        &[
            "run",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    for file in [
        "scenario.toml",
        "scenario.resolved.toml",
        "run.log",
        "timeseries.csv",
        "checkpoint.dsc",
        "vtk/particles.pvd",
    ] {
        assert!(out.join(file).exists(), "{file} missing");
    }
    let log = std::fs::read_to_string(out.join("run.log")).unwrap();
    assert!(
        log.contains("particle-steps per second") && log.contains("status: finished"),
        "{log}"
    );
    // The log says what the run's speed depends on: the threads and the contact loops'
    // instruction set (the widest this CPU has).
    let isa = dustsim_core::isa::InstructionSet::detected();
    assert!(
        log.contains(&format!("thread, contact loops for {isa}"))
            || log.contains(&format!("threads, contact loops for {isa}")),
        "{log}"
    );
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    assert!(csv.lines().next().unwrap().contains("plate_force_z_N"));
    assert!(csv.lines().count() > 10);
    let again = dustsim(
        &[
            "run",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &dir,
    );
    assert_eq!(again.status.code(), Some(2));
    assert!(stderr(&again).contains("--force"), "{}", stderr(&again));
    let forced = dustsim(
        &[
            "run",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--force",
        ],
        &dir,
    );
    assert!(forced.status.success(), "{}", stderr(&forced));
}

#[test]
fn a_stopped_run_resumes_bitwise_identical_to_an_uninterrupted_one() {
    let dir = scratch("resume");
    let scenario = short_drop_test(&dir, "60 ms");
    let (whole, parts) = (dir.join("whole"), dir.join("parts"));
    let o = dustsim(
        &[
            "run",
            scenario.to_str().unwrap(),
            "--out",
            whole.to_str().unwrap(),
        ],
        &dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let o = dustsim(
        &[
            "run",
            scenario.to_str().unwrap(),
            "--out",
            parts.to_str().unwrap(),
            "--stop-after-steps",
            "2345",
        ],
        &dir,
    );
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(stderr(&o).contains("dustsim resume"), "{}", stderr(&o));
    let o = dustsim(&["resume", parts.to_str().unwrap()], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let a = std::fs::read(whole.join("checkpoint.dsc")).unwrap();
    let b = std::fs::read(parts.join("checkpoint.dsc")).unwrap();
    assert!(a == b, "the final checkpoints differ");
    let csv_a = std::fs::read_to_string(whole.join("timeseries.csv")).unwrap();
    let csv_b = std::fs::read_to_string(parts.join("timeseries.csv")).unwrap();
    assert_eq!(csv_a, csv_b);
}

#[test]
fn a_corrupt_checkpoint_is_refused_clearly() {
    let dir = scratch("corrupt");
    let scenario = short_drop_test(&dir, "10 ms");
    let out = dir.join("run");
    let o = dustsim(
        &[
            "run",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--stop-after-steps",
            "100",
        ],
        &dir,
    );
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    let path = out.join("checkpoint.dsc");
    let mut bytes = std::fs::read(&path).unwrap();
    let middle = bytes.len() / 2;
    bytes[middle] ^= 0x40;
    std::fs::write(&path, &bytes).unwrap();
    let o = dustsim(&["resume", out.to_str().unwrap()], &dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("corrupt"), "{}", stderr(&o));
}

#[cfg(unix)]
#[test]
fn sigterm_writes_a_checkpoint_and_exits_with_130() {
    use std::process::Command;
    let dir = scratch("sigterm");
    let scenario = short_drop_test(&dir, "1000 s");
    let out = dir.join("run");
    let mut child = Command::new(env!("CARGO_BIN_EXE_dustsim"))
        .args([
            "run",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .current_dir(&dir)
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Wait until the run is stepping (its first rows are on disk), then ask it to stop.
    while !std::fs::read_to_string(out.join("timeseries.csv")).is_ok_and(|c| c.lines().count() > 2)
    {
        std::thread::sleep(std::time::Duration::from_millis(50));
        assert!(child.try_wait().unwrap().is_none(), "the run ended early");
    }
    let status = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130));
    assert!(out.join("checkpoint.dsc").exists());
    let log = std::fs::read_to_string(out.join("run.log")).unwrap();
    assert!(log.contains("interrupted"), "{log}");
}

#[test]
fn new_writes_a_template_that_checks() {
    let dir = scratch("new");
    let o = dustsim(&["new", "poured-bed"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.join("poured-bed.toml").exists());
    let o = dustsim(&["new", "poured-bed"], &dir);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn new_to_standard_output_prints_the_template() {
    let dir = scratch("new-stdout");
    let o = dustsim(&["new", "drop-test", "--out", "-"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.starts_with("# Drop test"), "{text}");
    assert!(text.contains("[simulation]"));
    assert!(!dir.join("-").exists(), "a file named - was written");
}

#[test]
fn messages_say_error_once_and_count_in_words() {
    let dir = scratch("wording");
    let path = dir.join("bad.toml");
    std::fs::write(
        &path,
        "[simulation]\nduration = \"60 s\"\ncontact = { law = \"hertz\" }\n",
    )
    .unwrap();
    let o = dustsim(&["run", path.to_str().unwrap()], &dir);
    let e = stderr(&o);
    assert!(
        e.lines().all(|l| l.matches("error:").count() <= 1),
        "a line says error twice: {e}"
    );
    assert!(!e.contains("problem(s)"), "{e}");
    let scenario = short_drop_test(&dir, "5 ms");
    let o = dustsim(
        &[
            "run",
            scenario.to_str().unwrap(),
            "--out",
            dir.join("run").to_str().unwrap(),
        ],
        &dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("25 spheres, 1 wall;"), "{e}");
    let log = std::fs::read_to_string(dir.join("run/run.log")).unwrap();
    assert!(!log.contains("1 threads"), "{log}");
}

#[test]
fn export_writes_the_en15051_drum_as_stl() {
    let dir = scratch("export");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let scenario = root.join("examples/en15051-drum/scenario.toml");
    let o = dustsim(
        &[
            "export",
            scenario.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
        ],
        &dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.join("drum-vanes.stl").exists());
    let triangles = |name: &str| {
        let bytes = std::fs::read(dir.join(name)).unwrap();
        let n = u32::from_le_bytes(bytes[80..84].try_into().unwrap()) as usize;
        assert_eq!(bytes.len(), 84 + 50 * n);
        n
    };
    // The shell is 96 segments of two triangles; the two end discs are rings of cells.
    assert_eq!(triangles("drum.stl"), 192);
    assert!(triangles("drum-ends.stl") > 1000);
}
