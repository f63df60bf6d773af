//! The HTML report as a browser shows it: a report with a rendering and two plots is written to
//! `CARGO_TARGET_TMPDIR/report/`, opened in headless Chromium (`--dump-dom`), and the page's own
//! script must have counted every image as decoded; the summary table's cells must hold
//! numbers; a screenshot (1200 x 2000) must be a PNG that is not blank.
//!
//! Without a `chromium` (or `chromium-browser`) on PATH the test says that it skipped, unless
//! `DUSTSIM_REQUIRE_CHROMIUM=1` (as in CI), where it fails and says how to install one.

use std::path::{Path, PathBuf};
use std::process::Command;

use dustsim_analysis::frames::{BodyShape, Frame, FramesHeader};
use dustsim_analysis::plot::{Axis, Histogram, LinePlot};
use dustsim_analysis::raster::{Image, WHITE};
use dustsim_analysis::render::{RenderOptions, Scene, render};
use dustsim_analysis::report::Report;
use dustsim_analysis::tester::DrumSpec;
use dustsim_core::math::{DQuat, DVec3};

fn find_chromium() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .flat_map(|dir| ["chromium", "chromium-browser"].map(|name| dir.join(name)))
        .find(|p| p.is_file())
}

fn drum() -> DrumSpec {
    DrumSpec {
        origin: [0.0; 3],
        axis: [1.0, 0.0, 0.0],
        down: [0.0, 0.0, -1.0],
        radius: 0.15,
        length: 0.23,
        vane_angles: (0..8)
            .map(|k| k as f64 * std::f64::consts::TAU / 8.0)
            .collect(),
        vane_height: 0.025,
        vane_thickness: 0.002,
        sense: 1.0,
        speed: 0.42,
        start: 0.0,
        ramp: 0.0,
        shell_walls: vec![],
        vane_walls: vec![],
        end_walls: vec![],
    }
}

/// A report with a rendering, a line plot and a histogram, its parameters and summary.
fn report() -> Report {
    let drum = drum();
    let n = 60;
    let header = FramesHeader {
        shapes: vec![BodyShape {
            name: "sphere".into(),
            members: vec![[0.0, 0.0, 0.0, 0.004]],
            sphere: true,
        }],
        shape: vec![0; n],
        mass: vec![1e-4; n],
        size: vec![0.008; n],
        group: vec![0; n],
        groups: vec!["fill 1".into()],
        body_ids: Vec::new(),
        impact_kinds: vec![],
        drum: Some(drum.clone()),
        slump: None,
        bulk: None,
        drop: None,
        tilt: None,
        angular_velocity: false,
        gravity: [0.0, 0.0, -9.81],
        walls: vec![],
        metrics: Default::default(),
    };
    let position: Vec<DVec3> = (0..n)
        .map(|k| {
            let a = -0.6 + 1.2 * (k % 12) as f64 / 11.0;
            let r = 0.14 - 0.008 * (k / 12) as f64;
            DVec3::new(0.115, r * a.sin(), -r * a.cos())
        })
        .collect();
    let frame = Frame {
        step: 1000,
        time: 2.5,
        drum_angle: 1.0,
        impacts: vec![],
        velocity: position.iter().map(|p| 0.42 * DVec3::X.cross(*p)).collect(),
        position,
        orientation: vec![DQuat::IDENTITY; n],
        angular_velocity: vec![DVec3::ZERO; n],
    };
    let picture = render(
        &Scene::new(&header, &drum, &frame),
        &RenderOptions {
            diameter_px: 400,
            ..RenderOptions::default()
        },
    )
    .unwrap();
    let t: Vec<f64> = (0..100).map(|k| 0.1 * k as f64).collect();
    let line = LinePlot::new(
        "Kinetic energy",
        Axis::new("time", "s"),
        Axis::new("energy", "J"),
    )
    .series(
        "translation",
        t.iter().map(|t| (*t, 1e-4 * (1.0 - (-t).exp()))),
    )
    .render()
    .unwrap();
    let edges: Vec<f64> = (0..=20)
        .map(|k| 1e-3 * 10f64.powf(k as f64 / 5.0))
        .collect();
    let counts: Vec<f64> = (0..20)
        .map(|k| (10 - (k as i64 - 10).abs()) as f64)
        .collect();
    let histogram = Histogram::new(
        "Impact speeds",
        Axis::new("impact speed", "m/s"),
        Axis::new("impacts", ""),
    )
    .series("particle-wall", &edges, &counts)
    .render()
    .unwrap();

    let mut r = Report::new("EN 15051 drum: synthetic run");
    r.paragraph("A report written by the test of the report module.")
        .parameter("drum", "EN 15051", "")
        .parameter("inner diameter", 0.3, "m")
        .parameter("speed", 4, "rpm")
        .summary("mean vane holdup", 1.2345, "g", Some("1.1"), "Fig. 7")
        .summary("discharge angle", 97.5, "degree", None, "first vane")
        .summary("impact energy", 2.5e-7, "J", None, "");
    r.section("Pictures")
        .figure(&picture, "The drum at t = 2.5 s, coloured by speed.")
        .unwrap();
    r.section("Plots")
        .figure(&line, "Kinetic energy of translation.")
        .unwrap()
        .paragraph("The spectrum of impact speeds follows.")
        .figure(&histogram, "Impact speeds against the walls.")
        .unwrap();
    r
}

/// The value of the first attribute `name="..."` in `html`.
fn attribute<'a>(html: &'a str, name: &str) -> Option<&'a str> {
    let key = format!("{name}=\"");
    let start = html.find(&key)? + key.len();
    html[start..].split('"').next()
}

/// The texts of the cells `<td class="{class}">` in `html`.
fn cells<'a>(html: &'a str, class: &str) -> Vec<&'a str> {
    let key = format!("<td class=\"{class}\">");
    html.match_indices(&key)
        .filter_map(|(i, _)| html[i + key.len()..].split("</td>").next())
        .collect()
}

fn chromium(binary: &Path, profile: &Path, args: &[&str]) -> std::process::Output {
    let output = Command::new(binary)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            &format!("--user-data-dir={}", profile.display()),
        ])
        .args(args)
        .output()
        .expect("chromium starts");
    assert!(
        output.status.success(),
        "chromium failed ({}): {}",
        output.status,
        String::from_utf8_lossy(&output.stderr)
    );
    output
}

#[test]
fn the_report_opens_in_a_headless_browser() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("report");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("report.html");
    let report = report();
    report.write(&path).unwrap();
    let html = std::fs::read_to_string(&path).unwrap();
    assert_eq!(html.matches("src=\"data:image/png;base64,").count(), 3);

    let Some(binary) = find_chromium() else {
        if std::env::var("DUSTSIM_REQUIRE_CHROMIUM").as_deref() == Ok("1") {
            panic!(
                "DUSTSIM_REQUIRE_CHROMIUM=1 but no chromium or chromium-browser is on PATH: \
                 install it (Debian: sudo apt-get update && sudo apt-get install -y chromium)"
            );
        }
        println!(
            "skipped: no chromium on PATH (apt-get install -y chromium) to open {}",
            path.display()
        );
        return;
    };
    let url = format!("file://{}", path.canonicalize().unwrap().display());
    let profile = dir.join("chromium-profile");

    let dom = chromium(&binary, &profile, &["--dump-dom", &url]);
    let dom = String::from_utf8_lossy(&dom.stdout);
    assert_eq!(
        attribute(&dom, "data-images-total"),
        Some("3"),
        "{dom:.2000}"
    );
    assert_eq!(
        attribute(&dom, "data-images-loaded"),
        Some("3"),
        "every image decodes"
    );
    let summary = &dom[dom.find("<table class=\"summary\">").unwrap()..];
    let summary = &summary[..summary.find("</table>").unwrap()];
    let values: Vec<f64> = cells(summary, "value")
        .iter()
        .map(|c| {
            c.trim()
                .parse()
                .unwrap_or_else(|_| panic!("{c:?} is a number"))
        })
        .collect();
    let expected: Vec<f64> = report.summary_rows().iter().map(|r| r.value).collect();
    assert_eq!(values.len(), expected.len());
    for (v, e) in values.iter().zip(&expected) {
        assert!((v - e).abs() <= 1e-3 * e.abs(), "{v} for {e}");
    }
    let paper = cells(summary, "paper");
    assert_eq!(paper, ["1.1", "", ""]);

    let shot = dir.join("report.png");
    let _ = std::fs::remove_file(&shot);
    chromium(
        &binary,
        &profile,
        &[
            &format!("--screenshot={}", shot.display()),
            "--window-size=1200,2000",
            &url,
        ],
    );
    let image = Image::read_png(&shot).unwrap();
    assert_eq!((image.width(), image.height()), (1200, 2000));
    let inked = image.count_not(WHITE);
    assert!(
        inked > 1200 * 2000 / 20,
        "the screenshot is nearly blank: {inked} pixels not white"
    );
    println!("report and its screenshot in {}", dir.display());
}
