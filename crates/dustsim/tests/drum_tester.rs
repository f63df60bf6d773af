//! The drum tester end to end: a run of the EN 15051 test with single spheres, its frames and
//! its metrics read back, and their meaning checked against the drum's kinematics.

mod common;

use common::{dustsim, s, scratch, stderr};
use dustsim_analysis::analyse::SummaryFile;
use dustsim_analysis::frames::FramesReader;

/// The EN 15051 test with `count` spheres of 3.7 mm spread along the length, for `duration`.
fn sphere_test(duration: &str, count: u32, frames_every: &str) -> String {
    include_str!("../../../examples/en15051-test/scenario.toml")
        .replace(
            "duration = \"61 s\"          # 1 s of settling, then 60 s of turning",
            &format!("duration = \"{duration}\""),
        )
        .replace(
            "kind = \"clump\"\ntemplate = \"pellet-4s\"     # the paper's models: \"pellet-1s\", \"pellet-2s\", \"pellet-3s\", \"pellet-4s\"\nparticle_mass = \"47 mg\"    # each model keeps the pellet's mass",
            "kind = \"sphere\"\ndiameter = \"3.7 mm\"",
        )
        .replace(
            "bulk_volume = \"35 cm^3\"\nbulk_density = \"560 kg/m^3\"\nplacement = \"front\"",
            &format!("count = {count}\nplacement = \"length\""),
        )
        .replace("vtk_every = \"0.5 s\"", "vtk_every = false")
        .replace(
            "frames_every = \"0.05 s\"",
            &format!("frames_every = \"{frames_every}\""),
        )
}

#[test]
fn the_drum_angle_of_every_frame_is_the_drum_speed_s_and_a_resume_continues_the_frames() {
    let dir = scratch("drum-frames");
    let file = dir.join("test.toml");
    std::fs::write(&file, sphere_test("1.3 s", 100, "0.01 s")).unwrap();
    let whole = dir.join("whole");
    let o = dustsim(&["run", s(&file), "--out", s(&whole)], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let mut frames = FramesReader::open(&whole.join("frames.bin")).unwrap();
    assert_eq!(frames.len(), 131, "a frame every 0.01 s from 0 to 1.3 s");
    let header = frames.header.clone();
    assert_eq!(header.bodies(), 100);
    let drum = header.drum.clone().unwrap();
    let all = frames.read_all().unwrap();
    for f in &all {
        // The frame's angle comes from the drum wall's pose; the nominal angle from the
        // motion (start 1 s, 0.1 s ramp, 4 rpm).
        let nominal = drum.nominal_angle(f.time);
        assert!(
            (f.drum_angle - nominal).abs() < 1e-9,
            "t = {}: {} against {nominal}",
            f.time,
            f.drum_angle
        );
        // Frames fall on the step grid, every 0.01 s to within a step.
        let dt = all[1].time / all[1].step as f64;
        assert!(
            (f.time - f.step as f64 * dt).abs() < 1e-9
                && (f.time * 100.0 - (f.time * 100.0).round()).abs() * 0.01 <= dt
        );
    }
    // Between two frames after the ramp the vanes turn by exactly speed * dt.
    let (a, b) = (&all[120], &all[121]);
    let turned = b.drum_angle - a.drum_angle;
    assert!((turned - drum.speed * (b.time - a.time)).abs() < 1e-12);

    // Stopped and resumed, the frames are those of the uninterrupted run, byte for byte.
    let parts = dir.join("parts");
    let o = dustsim(
        &[
            "run",
            s(&file),
            "--out",
            s(&parts),
            "--stop-after-steps",
            "50000",
        ],
        &dir,
    );
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    let o = dustsim(&["resume", s(&parts)], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(parts.join("frames.bin")).unwrap(),
        std::fs::read(whole.join("frames.bin")).unwrap()
    );
    // The analysis of both is the same, and dustsim analyse recomputes it.
    let summary =
        |d: &std::path::Path| std::fs::read_to_string(d.join("analysis/summary.json")).unwrap();
    assert_eq!(summary(&parts), summary(&whole));
    let o = dustsim(&["analyse", s(&whole), "--axial-bin", "0.02"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let axial = std::fs::read_to_string(whole.join("analysis/axial.csv")).unwrap();
    assert!(axial.starts_with("time_s,bin_from_m,bin_to_m,mass_kg,count\n"));
    let first: Vec<&str> = axial.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(
        (first[1], first[2]),
        ("0", "0.02"),
        "bins of the width asked for"
    );
    // Every frame's bins hold every particle.
    let frame_count: usize = axial
        .lines()
        .skip(1)
        .take(12)
        .map(|l| l.split(',').nth(4).unwrap().parse::<usize>().unwrap())
        .sum();
    assert_eq!(frame_count, 100);
    // Pictures coloured by a chosen field, beside the others; an unknown field is refused
    // with the names of those there are.
    let o = dustsim(&["analyse", s(&whole), "--colour-by", "height"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let pictures: Vec<String> = std::fs::read_dir(whole.join("analysis/pictures"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    let coloured = pictures
        .iter()
        .filter(|p| p.starts_with("axial-height-t"))
        .count();
    let by_speed = pictures
        .iter()
        .filter(|p| p.starts_with("axial-speed-t"))
        .count();
    assert!(coloured > 0 && coloured == by_speed, "{pictures:?}");
    let o = dustsim(&["analyse", s(&whole), "--colour-by", "temperature"], &dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("one of: spin, height, axial"),
        "{}",
        stderr(&o)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn single_spheres_leave_the_vanes_once_per_vane_pitch() {
    let dir = scratch("drum-discharge");
    let file = dir.join("test.toml");
    // The drum starts at 1 s; vane 0 leaves the bottom then and is empty about 4.5 s later,
    // the next every 1.875 s: by 9.5 s three passages are complete.
    std::fs::write(&file, sphere_test("9.5 s", 400, "0.05 s")).unwrap();
    let out = dir.join("run");
    let o = dustsim(&["run", s(&file), "--out", s(&out)], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(out.join("analysis/summary.json")).unwrap();
    let summary: SummaryFile = serde_json::from_str(&text).unwrap();
    let passages = &summary.passages;
    assert!(passages.len() >= 3, "{text}");
    // Consecutive vanes: 0, then 7, 6 (turning positively, the vane behind comes next).
    assert_eq!(
        passages.iter().take(3).map(|p| p.vane).collect::<Vec<_>>(),
        vec![0, 7, 6]
    );
    // The discharges follow each other at the vane period of 15 s / 8 = 1.875 s, within 5 %
    // (each passage's start is read between frames 0.05 s apart, by linear interpolation).
    let interval = summary.summary.discharge_interval;
    assert!(
        (interval.mean - 1.875).abs() < 0.094,
        "{interval:?}: {text}"
    );
    // Each vane discharges after its face has turned past horizontal (90 degrees) and is
    // empty before the top (180 degrees); the sample fills the length at once.
    for p in passages {
        assert!(
            p.start_angle > 60.0 && p.start_angle < p.empty_angle && p.empty_angle < 180.0,
            "{p:?}"
        );
        assert!(p.peak_mass > 0.0 && p.peak_mass < 400.0 * 2.5e-5);
    }
    // Spread along the length, the sample covers it within a second of the start.
    assert!(
        summary.summary.coverage_90.is_some_and(|t| t < 1.0),
        "{text}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_study_runs_its_grid_once_and_tabulates_it() {
    let dir = scratch("drum-study");
    std::fs::write(dir.join("test.toml"), sphere_test("0.4 s", 30, "0.05 s")).unwrap();
    std::fs::write(
        dir.join("study.toml"),
        "base = \"test.toml\"\njobs = 2\nset = { \"simulation.seed\" = 3 }\n\n[[axis]]\nname = \"placement\"\nkey = \"fill[0].placement\"\nvalues = [\"front\", \"middle\"]\n",
    )
    .unwrap();
    let o = dustsim(&["study", "study.toml", "--out", "out"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(dir.join("out/study.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    let header: Vec<&str> = lines[0].split(',').collect();
    assert_eq!(&header[..4], ["point", "placement", "state", "particles"]);
    assert_eq!(lines.len(), 3, "{csv}");
    for (line, placement) in lines[1..].iter().zip(["front", "middle"]) {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), header.len(), "{line}");
        assert_eq!(
            (cells[1], cells[2], cells[3]),
            (placement, "finished", "30")
        );
        // Each point is a scenario a user can run alone, and its run used it.
        let point =
            std::fs::read_to_string(dir.join(format!("out/points/{}.toml", cells[0]))).unwrap();
        assert!(
            point.contains(&format!("placement = \"{placement}\"")) && point.contains("seed = 3")
        );
        let used =
            std::fs::read_to_string(dir.join(format!("out/{}/scenario.toml", cells[0]))).unwrap();
        assert_eq!(used, point);
    }
    // The front heap sits nearer the front end than the middle one: their axial means differ.
    let mean = |name: &str| {
        let m =
            std::fs::read_to_string(dir.join(format!("out/{name}/analysis/metrics.csv"))).unwrap();
        m.lines()
            .last()
            .unwrap()
            .split(',')
            .nth(3)
            .unwrap()
            .parse::<f64>()
            .unwrap()
    };
    assert!(mean("placement-front") < 0.05 && (mean("placement-middle") - 0.115).abs() < 0.02);
    // Run again: nothing to do.
    let o = dustsim(&["study", "study.toml", "--out", "out"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("2 points already finished: skipped"),
        "{}",
        stderr(&o)
    );
    // A point whose scenario changed is refused rather than mixed into the table.
    std::fs::write(dir.join("test.toml"), sphere_test("0.5 s", 30, "0.05 s")).unwrap();
    let o = dustsim(&["study", "study.toml", "--out", "out"], &dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("differs from the one its run"));
    let _ = std::fs::remove_dir_all(&dir);
}
