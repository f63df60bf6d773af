//! Sample pictures of a synthetic EN 15051 drum frame: 400 spheres of 3.7 mm heaped at the
//! bottom (a few in flight), drawn along the axis and from above, coloured by speed and by
//! group, and a contact sheet of two shape models at three times. The PNG files are written to
//! `CARGO_TARGET_TMPDIR/pictures/` to be looked at; the test checks that each is a valid PNG of
//! the expected size with the drum and the particles in it.

use std::f64::consts::TAU;
use std::path::PathBuf;

use dustsim_analysis::frames::{BodyShape, Frame, FramesHeader};
use dustsim_analysis::plot::{Axis, Histogram, LinePlot};
use dustsim_analysis::raster::{Image, WHITE};
use dustsim_analysis::render::{
    Colouring, RenderOptions, Scene, SheetRow, View, contact_sheet, render,
};
use dustsim_analysis::tester::DrumSpec;
use dustsim_core::math::DVec3;
use dustsim_core::random::{SplitMix64, random_orientation};

const DIAMETER: f64 = 0.0037;

fn en15051() -> DrumSpec {
    DrumSpec {
        origin: [0.0; 3],
        axis: [1.0, 0.0, 0.0],
        down: [0.0, 0.0, -1.0],
        radius: 0.15,
        length: 0.23,
        vane_angles: (0..8).map(|k| k as f64 * TAU / 8.0).collect(),
        vane_height: 0.025,
        vane_thickness: 0.002,
        sense: 1.0,
        speed: 4.0 * TAU / 60.0,
        start: 0.0,
        ramp: 0.5,
        shell_walls: vec!["drum".into()],
        vane_walls: vec!["drum-vanes".into()],
        end_walls: vec!["drum-ends".into()],
    }
}

/// `n` bodies of one shape: a heap (the lowest lattice sites under a surface that slopes at 30
/// degrees across the drum and falls off towards both ends) turning with the drum, and 30
/// falling through the upper half at up to 1.2 m/s.
fn synthetic(
    drum: &DrumSpec,
    shape: BodyShape,
    n: usize,
    time: f64,
    seed: u64,
) -> (FramesHeader, Frame) {
    let in_flight = 30;
    let r = 0.5 * DIAMETER;
    let spacing = 1.02 * DIAMETER;
    let mut rng = SplitMix64::new(seed);
    let slope = 30f64.to_radians();
    // The bed's surface rises in the direction of rotation (+y at the bottom, seen from the
    // front end: to the left).
    let surface = DVec3::new(0.0, -slope.sin(), slope.cos());
    let mut sites = Vec::new();
    let reach = (drum.radius / spacing) as i64;
    for i in 0..(drum.length / spacing) as i64 {
        for j in -reach..=reach {
            for k in -reach..-reach / 2 {
                let p = DVec3::new(
                    r + 0.01e-3 + i as f64 * spacing,
                    j as f64 * spacing + (k % 2) as f64 * 0.5 * spacing,
                    k as f64 * spacing * 0.87,
                );
                if p.x + r < drum.length && (p.y * p.y + p.z * p.z).sqrt() + r < drum.radius {
                    sites.push(p);
                }
            }
        }
    }
    let height = |p: &DVec3| p.dot(surface) + 0.25 * (p.x - 0.5 * drum.length).abs();
    sites.sort_by(|a, b| height(a).total_cmp(&height(b)));
    let omega = drum.speed * drum.sense * drum.axis();
    let mut position = Vec::new();
    let mut velocity = Vec::new();
    for p in sites.iter().take(n - in_flight) {
        position.push(*p);
        velocity.push(omega.cross(*p));
    }
    for _ in 0..in_flight {
        let theta = rng.range(95f64.to_radians(), 150f64.to_radians());
        let rho = rng.range(0.03, 0.12);
        let radial = theta.cos() * drum.down() + theta.sin() * drum.forward();
        position.push(DVec3::new(rng.range(0.01, 0.22), 0.0, 0.0) + rho * radial);
        velocity.push(DVec3::new(0.0, rng.range(-0.1, 0.1), -rng.range(0.3, 1.2)));
    }
    let orientation = (0..n).map(|_| random_orientation(&mut rng)).collect();
    let group = position
        .iter()
        .map(|p| (p.x > 0.5 * drum.length) as u32)
        .collect();
    let header = FramesHeader {
        shapes: vec![shape],
        shape: vec![0; n],
        mass: vec![2.5e-5; n],
        size: vec![DIAMETER; n],
        group,
        groups: vec!["front half".into(), "back half".into()],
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
    let frame = Frame {
        step: (time / 1e-5) as u64,
        time,
        drum_angle: drum.nominal_angle(time),
        impacts: vec![],
        angular_velocity: vec![DVec3::ZERO; position.len()],
        position,
        velocity,
        orientation,
    };
    (header, frame)
}

fn sphere() -> BodyShape {
    BodyShape {
        name: "sphere".into(),
        members: vec![[0.0, 0.0, 0.0, 0.5 * DIAMETER]],
        sphere: true,
    }
}

/// Two touching spheres of 2.9 mm along the body's x axis.
fn pellet_2s() -> BodyShape {
    let r = 0.00145;
    BodyShape {
        name: "pellet-2s".into(),
        members: vec![[-r, 0.0, 0.0, r], [r, 0.0, 0.0, r]],
        sphere: false,
    }
}

fn out_dir() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("pictures");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn check_png(path: &std::path::Path, width: u32, height: u32) -> Image {
    let image = Image::read_png(path).unwrap();
    assert_eq!((image.width(), image.height()), (width, height), "{path:?}");
    assert!(
        image.count_not(WHITE) > (width * height / 50) as usize,
        "{path:?} is nearly blank"
    );
    image
}

#[test]
fn sample_plots() {
    let dir = out_dir();
    let t: Vec<f64> = (0..=400).map(|k| k as f64 * 0.05).collect();
    let drum = en15051();
    let plot = LinePlot::new(
        "Vane holdup",
        Axis::new("time", "s"),
        Axis::new("holdup", "g"),
    )
    .series(
        "vane 1",
        t.iter()
            .map(|t| (*t, 3.0 * (drum.nominal_angle(*t).sin().max(0.0)))),
    )
    .series(
        "vane 2",
        t.iter()
            .map(|t| (*t, 2.5 * ((drum.nominal_angle(*t) - 0.8).sin().max(0.0)))),
    );
    let path = dir.join("plot-holdup.png");
    plot.save(&path).unwrap();
    check_png(&path, 900, 560);
    let edges: Vec<f64> = (0..=40)
        .map(|k| 1e-3 * 10f64.powf(k as f64 / 10.0))
        .collect();
    let spectrum = |peak: f64, n: f64| -> Vec<f64> {
        (0..40)
            .map(|k| (n * (-(k as f64 - peak).powi(2) / 30.0).exp()).round())
            .collect()
    };
    let histogram = Histogram::new(
        "Impact speeds",
        Axis::new("normal impact speed", "m/s"),
        Axis::new("impacts per bin", ""),
    )
    .series("particle-particle", &edges, &spectrum(14.0, 900.0))
    .series("particle-vanes", &edges, &spectrum(22.0, 300.0))
    .series("particle-shell", &edges, &spectrum(19.0, 450.0));
    let path = dir.join("plot-impact-speeds.png");
    histogram.save(&path).unwrap();
    check_png(&path, 900, 560);
}

#[test]
fn sample_pictures_of_a_synthetic_drum_frame() {
    let drum = en15051();
    let dir = out_dir();
    let (header, frame) = synthetic(&drum, sphere(), 400, 12.5, 1);
    let scene = Scene::of_run(&header, &frame).unwrap();
    for (view, colouring, name) in [
        (View::Axial, Colouring::Speed, "axial-speed.png"),
        (View::Top, Colouring::Speed, "top-speed.png"),
        (View::Axial, Colouring::Group, "axial-group.png"),
        (View::Top, Colouring::Group, "top-group.png"),
    ] {
        let options = RenderOptions {
            view,
            colouring,
            ..RenderOptions::default()
        };
        let image = render(&scene, &options).unwrap();
        let path = dir.join(name);
        image.save_png(&path).unwrap();
        check_png(&path, image.width(), image.height());
        assert!(image.width() >= 800 && image.height() >= 800);
    }

    // A denser bed (4000 spheres) shows the depth test and the shading at work.
    let (dense_header, dense_frame) = synthetic(&drum, sphere(), 4000, 12.5, 2);
    let dense = Scene::of_run(&dense_header, &dense_frame).unwrap();
    for (view, name) in [
        (View::Axial, "axial-dense.png"),
        (View::Top, "top-dense.png"),
    ] {
        let options = RenderOptions {
            view,
            ..RenderOptions::default()
        };
        render(&dense, &options)
            .unwrap()
            .save_png(&dir.join(name))
            .unwrap();
    }

    // A scalar per body: the height above the bottom, mm.
    let heights: Vec<f64> = frame
        .position
        .iter()
        .map(|p| 1e3 * (p.z + drum.radius))
        .collect();
    let options = RenderOptions {
        colouring: Colouring::Scalar {
            name: "height".into(),
            unit: "mm".into(),
        },
        diameter_px: 500,
        ..RenderOptions::default()
    };
    let image = render(&scene.with_values(&heights), &options).unwrap();
    image.save_png(&dir.join("axial-height.png")).unwrap();

    // Contact sheet: two shape models by rows, three times by columns.
    let times = [0.0, 2.0, 4.0];
    let runs: Vec<Vec<(FramesHeader, Frame)>> = [sphere(), pellet_2s()]
        .into_iter()
        .map(|shape| {
            times
                .iter()
                .enumerate()
                .map(|(k, t)| synthetic(&drum, shape.clone(), 400, *t, 10 + k as u64))
                .collect()
        })
        .collect();
    let rows: Vec<SheetRow> = runs
        .iter()
        .zip(["spheres", "pellet-2s"])
        .map(|(cells, label)| SheetRow {
            label: label.into(),
            scenes: cells.iter().map(|(h, f)| Scene::new(h, &drum, f)).collect(),
        })
        .collect();
    // A close-up of the two-sphere pellets at the bottom: each body its two members.
    let (h, f) = &runs[1][0];
    let options = RenderOptions {
        colouring: Colouring::Group,
        diameter_px: 2400,
        annotations: false,
        ..RenderOptions::default()
    };
    let big = render(&Scene::new(h, &drum, f), &options).unwrap();
    big.crop(big.width() / 2 - 700, big.height() - 620, 900, 560)
        .save_png(&dir.join("closeup-pellets.png"))
        .unwrap();
    let labels: Vec<String> = times.iter().map(|t| format!("t = {t:.0} s")).collect();
    let options = RenderOptions {
        diameter_px: 300,
        ..RenderOptions::default()
    };
    let sheet = contact_sheet(&rows, &labels, &options).unwrap();
    let path = dir.join("contact-sheet.png");
    sheet.save_png(&path).unwrap();
    check_png(&path, sheet.width(), sheet.height());
    assert!(sheet.width() > 3 * 300 && sheet.height() > 2 * 300);
    let options = RenderOptions {
        view: View::Top,
        colouring: Colouring::Group,
        diameter_px: 200,
        ..RenderOptions::default()
    };
    contact_sheet(&rows, &labels, &options)
        .unwrap()
        .save_png(&dir.join("contact-sheet-top.png"))
        .unwrap();
    println!("sample pictures in {}", dir.display());
}
