//! `[[remove]]`: bodies removed at a time from the run, as a scenario file asks; the removal
//! is in the log, the frames (NaN for a removed body from then on) and the checkpoint, and a
//! run stopped before or after it resumes to the same bits as a run straight through.

mod common;

use common::{dustsim, s, scratch, stderr};
use dustsim_analysis::frames::FramesReader;

/// 100 spheres in two lattice layers 6 mm apart falling onto the plate; those above 9 mm at
/// 20 ms (the upper layer, still falling) are removed.
fn scenario(dir: &std::path::Path) -> std::path::PathBuf {
    let text: String = common::short_drop_test_text("60 ms")
        .replace("count = 25", "count = 50\narrangement = \"lattice\"")
        .replace(
            "region = { box = { min = [\"-50 mm\", \"-50 mm\", \"2 mm\"], max = [\"50 mm\", \"50 mm\", \"12 mm\"] } }",
            "region = { box = { min = [\"-20 mm\", \"-20 mm\", \"1 mm\"], max = [\"20 mm\", \"20 mm\", \"9 mm\"] } }\n\n[[fill]]\nshape = \"pellet\"\ncount = 50\narrangement = \"lattice\"\nregion = { box = { min = [\"-20 mm\", \"-20 mm\", \"12 mm\"], max = [\"20 mm\", \"20 mm\", \"20 mm\"] } }\n\n[[remove]]\nat = \"20 ms\"\nabove = \"9 mm\"",
        )
        .replace("checkpoint_every = \"0.1 s\"", "checkpoint_every = false")
        .replace("frames_every = \"1 ms\"", "frames_every = \"5 ms\"");
    let path = dir.join("remove.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn removed_bodies_leave_the_run_and_a_resume_agrees() {
    let dir = scratch("remove");
    let file = scenario(&dir);
    let whole = dir.join("whole");
    let o = dustsim(
        &["run", s(&file), "--out", s(&whole), "--threads", "1"],
        &dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let log = std::fs::read_to_string(whole.join("run.log")).unwrap();
    assert!(log.contains("removed 50 bodies (50 spheres"), "{log}");

    // The frames: 100 bodies throughout; the upper layer's NaN from the removal on.
    let mut frames = FramesReader::open(&whole.join("frames.bin")).unwrap();
    assert_eq!(frames.header.bodies(), 100);
    assert_eq!(frames.header.body_ids.len(), 100);
    let all = frames.read_all().unwrap();
    for f in &all {
        let gone = f.position.iter().filter(|x| !x.is_finite()).count();
        if f.time < 0.02 - 1e-9 {
            assert_eq!(gone, 0, "t = {}", f.time);
        } else {
            assert_eq!(gone, 50, "t = {}", f.time);
            assert!(
                f.position[..50].iter().all(|x| x.is_finite()),
                "the lower layer stays"
            );
        }
    }

    // Stopped before the removal (step 700), at its step (1 619: it happens before that step's
    // checkpoint), after it (2 119), then on to the end: the same final bits.
    let parts = dir.join("parts");
    for (k, args) in [
        vec![
            "run",
            s(&file),
            "--out",
            s(&parts),
            "--threads",
            "1",
            "--stop-after-steps",
            "700",
        ],
        vec![
            "resume",
            s(&parts),
            "--threads",
            "1",
            "--stop-after-steps",
            "919",
        ],
        vec![
            "resume",
            s(&parts),
            "--threads",
            "1",
            "--stop-after-steps",
            "500",
        ],
        vec!["resume", s(&parts), "--threads", "1"],
    ]
    .into_iter()
    .enumerate()
    {
        let o = dustsim(&args, &dir);
        let expected = if k < 3 { Some(130) } else { Some(0) };
        assert_eq!(o.status.code(), expected, "{args:?}: {}", stderr(&o));
    }
    let a = std::fs::read(whole.join("checkpoint.dsc")).unwrap();
    let b = std::fs::read(parts.join("checkpoint.dsc")).unwrap();
    assert!(a == b, "the final checkpoints differ");
    let fa = std::fs::read(whole.join("frames.bin")).unwrap();
    let fb = std::fs::read(parts.join("frames.bin")).unwrap();
    assert!(fa == fb, "the frames differ");
    let log = std::fs::read_to_string(parts.join("run.log")).unwrap();
    assert_eq!(log.matches("removed 50 bodies").count(), 1, "{log}");
}

#[test]
fn a_bad_removal_is_named() {
    let dir = scratch("remove-bad");
    let file = scenario(&dir);
    let text = std::fs::read_to_string(&file).unwrap();
    std::fs::write(&file, text.replace("at = \"20 ms\"", "at = \"-2 s\"")).unwrap();
    let o = dustsim(&["check", s(&file)], &dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("remove[0].at"), "{}", stderr(&o));
    // After the run's end: a warning, and the run goes on.
    std::fs::write(&file, text.replace("at = \"20 ms\"", "at = \"2 s\"")).unwrap();
    let o = dustsim(&["check", s(&file)], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("after the run's end"), "{}", stderr(&o));
    std::fs::write(&file, text.replace("above = \"9 mm\"", "")).unwrap();
    let o = dustsim(&["check", s(&file)], &dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("remove[0].above"), "{}", stderr(&o));
}
