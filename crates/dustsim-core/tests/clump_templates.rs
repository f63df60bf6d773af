//! Clump templates: mass properties of sphere unions against exact formulas (0.2 %), the
//! numerical path against exact answers, the source paper's pellet models, the cylinder fit and
//! the sphere-list file reader. Run with `--nocapture` to see the measured values.

use dustsim_core::{
    body::clump::*,
    error::DemError,
    math::{DQuat, DVec3},
};
use dustsim_testers::pellets::{
    PELLET_MASS, PELLET_SPHERE_RADIUS, TEMPLATE_NAMES, pellet_template,
};
use std::f64::consts::PI;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn ball(r: f64) -> f64 {
    4.0 / 3.0 * PI * r.powi(3)
}

/// Largest relative error of volume and principal moments of `t` against the expected ones.
fn mass_error(t: &ClumpTemplate, volume: f64, moments: DVec3) -> f64 {
    let m = t.principal_moments_per_density();
    [
        rel(t.volume(), volume),
        rel(m.x, moments.x),
        rel(m.y, moments.y),
        rel(m.z, moments.z),
    ]
    .into_iter()
    .fold(0.0, f64::max)
}

/// The ball of radius r cut at height h (-r < h <= r), keeping z <= h: volume, int z dV,
/// int z^2 dV and int (x^2 + y^2) dV.
fn truncated_ball(r: f64, h: f64) -> [f64; 4] {
    [
        PI * (r * r * h - h.powi(3) / 3.0 + 2.0 * r.powi(3) / 3.0),
        PI * (r * r * h * h / 2.0 - h.powi(4) / 4.0 - r.powi(4) / 4.0),
        PI * (r * r * h.powi(3) / 3.0 - h.powi(5) / 5.0 + 2.0 * r.powi(5) / 15.0),
        PI / 2.0
            * (r.powi(4) * h - 2.0 * r * r * h.powi(3) / 3.0
                + h.powi(5) / 5.0
                + 8.0 * r.powi(5) / 15.0),
    ]
}

/// Exact union of two overlapping balls r1 at 0 and r2 at d on an axis: the volume, the
/// centre's axial coordinate and the (axial, transverse) moments per unit density. The union
/// is ball 1 cut at the plane of the intersection circle plus ball 2 cut at the same plane.
fn two_overlapping(r1: f64, r2: f64, d: f64) -> (f64, f64, DVec3) {
    let a = (d * d + r1 * r1 - r2 * r2) / (2.0 * d);
    let [v1, z1, zz1, p1] = truncated_ball(r1, a);
    let [v2, u2, uu2, p2] = truncated_ball(r2, d - a); // u = d - z
    let v = v1 + v2;
    let zc = (z1 + d * v2 - u2) / v;
    let zz = zz1 + d * d * v2 - 2.0 * d * u2 + uu2 - v * zc * zc;
    let axial = p1 + p2;
    (v, zc, DVec3::new(axial, 0.5 * axial + zz, 0.5 * axial + zz))
}

fn oblique() -> DVec3 {
    DVec3::new(1.0, 2.0, -0.5).normalize()
}

#[test]
fn one_sphere_exact() {
    let r = 1.9e-3;
    let c = DVec3::new(0.3, -1.0, 2.0);
    let t = ClumpTemplate::new(vec![ClumpSphere::new(c, r)]).unwrap();
    let j = 0.4 * ball(r) * r * r;
    let err = mass_error(&t, ball(r), DVec3::splat(j));
    println!(
        "one sphere: relative error {err:.2e}, exact path {}",
        t.is_exact()
    );
    assert!(t.is_exact() && err < 1e-12);
    assert!((t.centre_of_mass() - c).length() < 1e-15);
    assert!((t.mass(950.0) - 950.0 * ball(r)).abs() < 1e-12 * t.mass(950.0));
}

#[test]
fn two_disjoint_spheres_exact() {
    let (r1, r2, d) = (1e-3, 2e-3, 3.5e-3);
    let c1 = DVec3::new(0.01, 0.02, -0.03);
    let c2 = c1 + d * oblique();
    let t = ClumpTemplate::new(vec![ClumpSphere::new(c1, r1), ClumpSphere::new(c2, r2)]).unwrap();
    let (v1, v2) = (ball(r1), ball(r2));
    let axial = 0.4 * (v1 * r1 * r1 + v2 * r2 * r2);
    let transverse = axial + v1 * v2 / (v1 + v2) * d * d;
    let err = mass_error(&t, v1 + v2, DVec3::new(axial, transverse, transverse));
    let com = (v1 * c1 + v2 * c2) / (v1 + v2);
    println!("two disjoint spheres: relative error {err:.2e}");
    assert!(t.is_exact() && err < 1e-12);
    assert!((t.centre_of_mass() - com).length() < 1e-12 * d);
    // The long axis is the first principal axis.
    assert!((t.principal_axes() * DVec3::X).dot(oblique()).abs() > 1.0 - 1e-12);
}

#[test]
fn two_overlapping_spheres_exact_and_lens_volume() {
    for (r1, r2, d) in [
        (1.9e-3, 1.9e-3, 0.48e-3),
        (1e-3, 1.5e-3, 1.8e-3),
        (2e-3, 1e-3, 1.5e-3),
    ] {
        let c1 = DVec3::new(-0.2, 0.1, 0.05);
        let t = ClumpTemplate::new(vec![
            ClumpSphere::new(c1, r1),
            ClumpSphere::new(c1 + d * oblique(), r2),
        ])
        .unwrap();
        let (v, zc, moments) = two_overlapping(r1, r2, d);
        // The lens of two spherical caps, counted once.
        let lens = PI
            * (r1 + r2 - d).powi(2)
            * (d * d + 2.0 * d * r2 - 3.0 * r2 * r2 + 2.0 * d * r1 + 6.0 * r1 * r2 - 3.0 * r1 * r1)
            / (12.0 * d);
        assert!(rel(v, ball(r1) + ball(r2) - lens) < 1e-12);
        let err = mass_error(&t, v, moments);
        let com_err = (t.centre_of_mass() - (c1 + zc * oblique())).length() / d;
        println!(
            "two overlapping ({r1:e}, {r2:e}, d = {d:e}): error {err:.2e}, centre {com_err:.2e}"
        );
        assert!(t.is_exact() && err < 1e-10 && com_err < 1e-10);
    }
}

#[test]
fn contained_sphere_adds_nothing() {
    let big = ClumpSphere::new(DVec3::new(1e-3, 0.0, 0.0), 2e-3);
    let small = ClumpSphere::new(DVec3::new(1.5e-3, 0.5e-3, 0.0), 1e-3);
    let t = ClumpTemplate::new(vec![small, big]).unwrap();
    let j = 0.4 * ball(2e-3) * 4e-6;
    assert!(t.is_exact() && mass_error(&t, ball(2e-3), DVec3::splat(j)) < 1e-12);
    assert!((t.centre_of_mass() - big.centre).length() < 1e-15);
}

#[test]
fn numerical_path_matches_exact_cases() {
    let p3 = pellet_template("pellet-3s").unwrap();
    let turn = DQuat::from_axis_angle(DVec3::new(0.3, -1.0, 0.7).normalize(), 0.9);
    let turned = |t: &ClumpTemplate| -> Vec<ClumpSphere> {
        t.spheres()
            .iter()
            .map(|s| ClumpSphere::new(turn * s.centre, s.radius))
            .collect()
    };
    let cases: Vec<(&str, Vec<ClumpSphere>)> = vec![
        (
            "one sphere",
            vec![ClumpSphere::new(DVec3::new(0.1, 0.2, 0.3), 1.9e-3)],
        ),
        (
            "two overlapping, oblique",
            vec![
                ClumpSphere::new(DVec3::ZERO, 1e-3),
                ClumpSphere::new(1.8e-3 * oblique(), 1.5e-3),
            ],
        ),
        (
            "two disjoint, oblique",
            vec![
                ClumpSphere::new(DVec3::ZERO, 1e-3),
                ClumpSphere::new(3.5e-3 * oblique(), 2e-3),
            ],
        ),
        ("pellet-3s, turned", turned(&p3)),
        (
            "pellet-4s, turned",
            turned(&pellet_template("pellet-4s").unwrap()),
        ),
    ];
    for (name, spheres) in cases {
        let exact = ClumpTemplate::new(spheres.clone()).unwrap();
        assert!(exact.is_exact());
        // Turned or not, a chain's two equal moments come out equal, not a few ulps apart
        // (one sphere: all three).
        let m = exact.principal_moments_per_density();
        assert_eq!(m.y, m.z, "{name}: {m}");
        if spheres.len() == 1 {
            assert_eq!(m.x, m.y, "{name}: {m}");
        }
        print!("{name:>26}: grid ");
        for n in [64, 128, 256, 512, 1024] {
            let num = ClumpTemplate::with_integration(spheres.clone(), Integration::Numerical(n))
                .unwrap();
            let err = mass_error(&num, exact.volume(), exact.principal_moments_per_density());
            print!(" {n}: {err:.1e}");
            if n == DEFAULT_GRID {
                assert!(!num.is_exact() && err < 2e-3, "{name}: {err}");
                let size = exact.bounding_radius();
                assert!((num.centre_of_mass() - exact.centre_of_mass()).length() < 2e-3 * size);
            }
        }
        println!();
    }
}

#[test]
fn numerical_path_converges_on_a_bent_clump() {
    // Three overlapping spheres in an L: no exact formula; the grid is refined until the
    // values settle.
    let spheres = vec![
        ClumpSphere::new(DVec3::new(0.0, 0.0, 0.0), 1.0e-3),
        ClumpSphere::new(DVec3::new(1.2e-3, 0.0, 0.3e-3), 0.8e-3),
        ClumpSphere::new(DVec3::new(0.0, 1.4e-3, -0.2e-3), 0.9e-3),
    ];
    let auto = ClumpTemplate::new(spheres.clone()).unwrap();
    assert!(!auto.is_exact());
    let fine =
        ClumpTemplate::with_integration(spheres.clone(), Integration::Numerical(2048)).unwrap();
    print!("bent 3-sphere clump, difference to grid 2048:");
    for n in [128, 256, 512, 1024] {
        let t =
            ClumpTemplate::with_integration(spheres.clone(), Integration::Numerical(n)).unwrap();
        let err = mass_error(&t, fine.volume(), fine.principal_moments_per_density());
        print!(" {n}: {err:.1e}");
        if n == DEFAULT_GRID {
            assert!(err < 2e-3);
            assert_eq!(t, auto);
        }
    }
    println!();
    let m = fine.principal_moments_per_density();
    assert!(m.x <= m.y && m.y <= m.z && fine.volume() < ball(1e-3) + ball(0.8e-3) + ball(0.9e-3));
}

#[test]
fn principal_frame_is_diagonal_and_maps_back() {
    // Three disjoint spheres of unequal radii, not in any symmetric layout: exact sums.
    let spheres = vec![
        ClumpSphere::new(DVec3::new(0.0, 0.0, 0.0), 1.0e-3),
        ClumpSphere::new(DVec3::new(3.1e-3, 0.4e-3, 0.2e-3), 0.7e-3),
        ClumpSphere::new(DVec3::new(0.5e-3, 2.6e-3, -1.3e-3), 1.2e-3),
    ];
    let t = ClumpTemplate::new(spheres.clone()).unwrap();
    assert!(t.is_exact());
    // The inertia tensor against the sum of parallel-axis terms.
    let vol: f64 = spheres.iter().map(|s| ball(s.radius)).sum();
    let com = spheres
        .iter()
        .map(|s| ball(s.radius) * s.centre)
        .sum::<DVec3>()
        / vol;
    let tensor = t.inertia_per_density();
    let scale = t.principal_moments_per_density().z;
    for i in 0..3 {
        for j in 0..3 {
            let expected: f64 = spheres
                .iter()
                .map(|s| {
                    let (v, d) = (ball(s.radius), (s.centre - com).to_array());
                    let delta = if i == j { 1.0 } else { 0.0 };
                    v * (0.4 * s.radius * s.radius * delta
                        + (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) * delta
                        - d[i] * d[j])
                })
                .sum();
            assert!((tensor[i][j] - expected).abs() < 1e-12 * scale, "({i},{j})");
        }
    }
    for (s, m) in spheres.iter().zip(t.members()) {
        let back = t.principal_axes() * m.centre + t.centre_of_mass();
        assert!((back - s.centre).length() < 1e-15);
    }
    // The members, taken as a template of their own, are principal already.
    let p = ClumpTemplate::new(t.members().to_vec()).unwrap();
    let d = p.inertia_per_density();
    assert!(p.centre_of_mass().length() < 1e-15);
    assert!(d[0][1].abs().max(d[0][2].abs()).max(d[1][2].abs()) < 1e-12 * scale);
    assert!(mass_error(&p, t.volume(), t.principal_moments_per_density()) < 1e-12);
    let m = t.principal_moments_per_density();
    assert!(m.x < m.y && m.y < m.z);
    assert!((d[0][0] - m.x).abs() < 1e-12 * scale && (d[2][2] - m.z).abs() < 1e-12 * scale);
}

#[test]
fn pellet_templates() {
    let r = PELLET_SPHERE_RADIUS;
    let lengths = [3.8e-3, 4.28e-3, 5.1e-3, 5.2e-3];
    assert_eq!(&TEMPLATE_NAMES[..], &TEMPLATE_NAMES);
    println!(
        "template   spheres  length/mm  volume/mm^3  mass(950)/mg  rho(47 mg)  I1, I2, I3 at 47 mg / (kg m^2)"
    );
    for (name, length) in TEMPLATE_NAMES.iter().zip(lengths) {
        let t = pellet_template(name).unwrap();
        let extent = t
            .members()
            .iter()
            .map(|s| s.centre.x.abs() + s.radius)
            .fold(0.0, f64::max);
        let (mass, moments) = DensityConvention::ParticleMass(PELLET_MASS)
            .mass_properties(&t, 950.0)
            .unwrap();
        let rho = DensityConvention::ParticleMass(PELLET_MASS)
            .density(&t, 950.0)
            .unwrap();
        println!(
            "{name:10} {:7}  {:9.4}  {:11.4}  {:12.3}  {rho:10.1}  {:.4e}, {:.4e}, {:.4e}",
            t.spheres().len(),
            2e3 * extent,
            t.volume() * 1e9,
            t.mass(950.0) * 1e6,
            moments.x,
            moments.y,
            moments.z
        );
        assert!(t.is_exact());
        assert!((2.0 * extent - length).abs() < 1e-12, "{name}: {extent}");
        assert!((mass - PELLET_MASS).abs() < 1e-18);
        assert!(t.volume().is_finite() && t.volume() > 0.0);
        assert!(t.volume() <= t.spheres().len() as f64 * ball(r) * (1.0 + 1e-12));
        assert!(moments.is_finite() && moments.x > 0.0);
        assert!(moments.x <= moments.y && moments.y <= moments.z);
        // An exact symmetric top (the integrator turns it by its exact flow).
        assert_eq!(moments.y, moments.z, "{name}: axisymmetric");
        assert_eq!(t.principal_axes(), DQuat::IDENTITY);
        let fit = ClumpTemplate::fit_cylinder(2.0 * r, length, t.spheres().len()).unwrap();
        assert!(mass_error(&fit, t.volume(), t.principal_moments_per_density()) < 1e-12);
    }
    assert!(pellet_template("pellet-5s").is_none());
    // Material density: mass = rho V.
    let t = pellet_template("pellet-2s").unwrap();
    let (m, i) = DensityConvention::Material
        .mass_properties(&t, 950.0)
        .unwrap();
    assert_eq!(
        (m, i),
        (
            950.0 * t.volume(),
            950.0 * t.principal_moments_per_density()
        )
    );
    assert!(
        DensityConvention::ParticleMass(-1.0)
            .mass_properties(&t, 950.0)
            .is_err()
    );
    assert!(
        DensityConvention::Material
            .mass_properties(&t, f64::NAN)
            .is_err()
    );
}

#[test]
fn fit_cylinder_rules() {
    let t = ClumpTemplate::fit_cylinder(2e-3, 10e-3, 5).unwrap();
    let xs: Vec<f64> = t.spheres().iter().map(|s| s.centre.x).collect();
    assert_eq!(xs.len(), 5);
    assert!((xs[4] - xs[0] + 2e-3 - 10e-3).abs() < 1e-15);
    assert!(t.spheres().iter().all(|s| s.radius == 1e-3));
    let one = ClumpTemplate::fit_cylinder(2e-3, 10e-3, 1).unwrap();
    assert_eq!(one.spheres(), &[ClumpSphere::new(DVec3::ZERO, 1e-3)]);
    assert!(ClumpTemplate::fit_cylinder(2e-3, 1e-3, 2).is_err());
    assert!(ClumpTemplate::fit_cylinder(2e-3, 1e-3, 1).is_ok());
    assert!(ClumpTemplate::fit_cylinder(2e-3, 5e-3, 0).is_err());
    assert!(ClumpTemplate::fit_cylinder(0.0, 5e-3, 2).is_err());
}

#[test]
fn bad_spheres_are_refused() {
    assert!(matches!(
        ClumpTemplate::new(vec![]),
        Err(DemError::InvalidParameter { .. })
    ));
    let ok = ClumpSphere::new(DVec3::ZERO, 1e-3);
    for (bad, field) in [
        (
            ClumpSphere::new(DVec3::ZERO, 0.0),
            "clump spheres[1].radius",
        ),
        (
            ClumpSphere::new(DVec3::ZERO, -1e-3),
            "clump spheres[1].radius",
        ),
        (
            ClumpSphere::new(DVec3::ZERO, f64::NAN),
            "clump spheres[1].radius",
        ),
        (
            ClumpSphere::new(DVec3::ZERO, f64::INFINITY),
            "clump spheres[1].radius",
        ),
        (
            ClumpSphere::new(DVec3::new(0.0, f64::INFINITY, 0.0), 1e-3),
            "clump spheres[1].centre.y",
        ),
        (
            ClumpSphere::new(DVec3::new(0.0, 0.0, f64::NAN), 1e-3),
            "clump spheres[1].centre.z",
        ),
    ] {
        match ClumpTemplate::new(vec![ok, bad]) {
            Err(DemError::InvalidParameter { name, .. }) => assert_eq!(name, field),
            other => panic!("{bad:?}: {other:?}"),
        }
    }
    assert!(ClumpTemplate::with_integration(vec![ok], Integration::Numerical(1)).is_err());
}

#[test]
fn sphere_list_reader() {
    let text = "# pellet-2s\n\n  -0.24e-3 0 0 1.9e-3   # left\n0.24e-3 0.0 0.0 0.0019\n";
    let t = ClumpTemplate::from_sphere_list(text).unwrap();
    let p2 = pellet_template("pellet-2s").unwrap();
    assert!(rel(t.volume(), p2.volume()) < 1e-12);
    assert_eq!(t.spheres().len(), 2);

    let bad_number = "0 0 0 1e-3\n0 0 0 1e-3\n0 0.x 0 1e-3\n";
    let e = ClumpTemplate::from_sphere_list(bad_number).unwrap_err();
    println!("{e}");
    assert_eq!(e.line, Some(3));
    assert!(e.to_string().starts_with("line 3: field y"));

    let missing = "# two spheres\n0 0 0 1e-3\n\n1e-3 0 0\n";
    let e = ClumpTemplate::from_sphere_list(missing).unwrap_err();
    println!("{e}");
    assert_eq!(e.line, Some(4));
    assert!(e.to_string().contains("missing field r"));

    for (text, line) in [
        ("0 0 0 1e-3 7\n", 1),
        ("\n0 0 0 -1e-3\n", 2),
        ("0 0 inf 1\n", 1),
    ] {
        let e = ClumpTemplate::from_sphere_list(text).unwrap_err();
        println!("{e}");
        assert_eq!(e.line, Some(line));
    }
    let e = ClumpTemplate::from_sphere_list("# nothing\n\n").unwrap_err();
    assert_eq!(e.line, None);
}
