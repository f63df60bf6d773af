//! The drum tester's metrics of one frame: vane holdup, the axial distribution, the bed (its
//! centre-of-mass angle, the dynamic angle of its free surface, the share in flight). The
//! definitions are in docs/drum-test.md; every threshold is a [`MetricSettings`] field.

use dustsim_core::math::DVec3;

use crate::frames::{Frame, FramesHeader};
use crate::tester::{DrumSpec, MetricSettings};

/// What one vane holds at one frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Holdup {
    /// Angle of the vane from the bottom in the direction of rotation, rad, in [0, 2 pi).
    pub angle: f64,
    /// Mass held, kg.
    pub mass: f64,
    /// Number of particles held.
    pub count: usize,
}

/// The sample's distribution along the drum at one frame.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Axial {
    /// Mass in each bin from the front end, kg (bins of `axial_bin` m; the last may be
    /// shorter).
    pub mass: Vec<f64>,
    /// Number of particles in each bin.
    pub count: Vec<usize>,
    /// Mass-weighted mean axial position, m from the front end.
    pub mean: f64,
    /// Mass-weighted standard deviation of the axial position, m.
    pub std_dev: f64,
    /// Share of the bins that hold at least `coverage_share` of the particles.
    pub coverage: f64,
}

/// The bed at one frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Bed {
    /// Angle of the sample's centre of mass about the axis from the bottom in the direction of
    /// rotation, rad.
    pub centre_angle: f64,
    /// Dynamic angle of repose: the slope of the bed's free surface against the horizontal in
    /// the cross-section, rad, positive when the surface rises in the direction in which the
    /// drum's bottom moves (NaN when the surface cannot be fitted).
    pub surface_angle: f64,
    /// Share of the particles (by count) in flight: touching no other particle and no wall.
    pub in_flight: f64,
}

/// The metrics of one frame.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FrameMetrics {
    /// Time, s.
    pub time: f64,
    /// Drum rotation angle, rad.
    pub drum_angle: f64,
    /// Per vane.
    pub holdup: Vec<Holdup>,
    /// Along the drum.
    pub axial: Axial,
    /// The bed.
    pub bed: Bed,
    /// The sample's potential energy in gravity (zero at the drum's front-end centre), J.
    pub potential_energy: f64,
    /// New contacts since the run's start, per impact kind (the frame's counts).
    pub impacts: Vec<u64>,
}

/// Whether each body is held by a vane (the vane's index) at this frame.
pub fn held_by(
    frame: &Frame,
    header: &FramesHeader,
    drum: &DrumSpec,
    settings: &MetricSettings,
) -> Vec<Option<usize>> {
    let n_vanes = drum.vane_angles.len();
    let omega = drum.angular_speed(frame.time);
    if n_vanes == 0 || omega <= 0.0 {
        return vec![None; header.bodies()];
    }
    let tau = std::f64::consts::TAU;
    let vane_angle: Vec<f64> = (0..n_vanes)
        .map(|k| drum.vane_angle(k, frame.drum_angle))
        .collect();
    // The sector of each vane: from it to the next vane ahead in the direction of rotation.
    let ahead: Vec<f64> = (0..n_vanes)
        .map(|k| {
            (0..n_vanes)
                .filter(|&j| j != k)
                .map(|j| (vane_angle[j] - vane_angle[k]).rem_euclid(tau))
                .fold(tau, f64::min)
        })
        .collect();
    (0..header.bodies())
        .map(|b| {
            let x = frame.position[b];
            let (s, r, theta) = drum.cylindrical(x);
            let size = settings.holdup_particle_size.unwrap_or(header.size[b]);
            if r <= drum.radius - drum.vane_height - size || s < 0.0 || s > drum.length {
                return None;
            }
            // Moving with the drum: the tangential speed within the tolerance of the wall's.
            let tangent = drum.forward_at(theta);
            let wall_speed = omega * r;
            let v_t = frame.velocity[b].dot(tangent);
            if (v_t - wall_speed).abs() > settings.holdup_speed_tolerance * wall_speed {
                return None;
            }
            (0..n_vanes).find(|&k| {
                let from = (theta - vane_angle[k]).rem_euclid(tau);
                from > 0.0 && from < ahead[k]
            })
        })
        .collect()
}

/// Holdup per vane from [`held_by`].
pub fn holdup(
    frame: &Frame,
    header: &FramesHeader,
    drum: &DrumSpec,
    held: &[Option<usize>],
) -> Vec<Holdup> {
    let mut out: Vec<Holdup> = (0..drum.vane_angles.len())
        .map(|k| Holdup {
            angle: drum.vane_angle(k, frame.drum_angle),
            ..Holdup::default()
        })
        .collect();
    for (b, h) in held.iter().enumerate() {
        if let Some(k) = *h {
            out[k].mass += header.mass[b];
            out[k].count += 1;
        }
    }
    out
}

/// The distribution along the drum.
pub fn axial(
    frame: &Frame,
    header: &FramesHeader,
    drum: &DrumSpec,
    settings: &MetricSettings,
) -> Axial {
    let bins = ((drum.length / settings.axial_bin) - 1e-9).ceil().max(1.0) as usize;
    let mut out = Axial {
        mass: vec![0.0; bins],
        count: vec![0; bins],
        ..Axial::default()
    };
    let (mut m, mut ms, mut mss) = (0.0, 0.0, 0.0);
    for b in 0..header.bodies() {
        let (s, _, _) = drum.cylindrical(frame.position[b]);
        let k = ((s / settings.axial_bin).floor().max(0.0) as usize).min(bins - 1);
        let mass = header.mass[b];
        out.mass[k] += mass;
        out.count[k] += 1;
        m += mass;
        ms += mass * s;
        mss += mass * s * s;
    }
    if m > 0.0 {
        out.mean = ms / m;
        out.std_dev = (mss / m - out.mean * out.mean).max(0.0).sqrt();
    }
    let n = header.bodies() as f64;
    let covered = out
        .count
        .iter()
        .filter(|&&c| c > 0 && c as f64 >= settings.coverage_share * n)
        .count();
    out.coverage = covered as f64 / bins as f64;
    out
}

/// Whether each body touches nothing: no other body's sphere and no wall of the drum within
/// `flight_gap` times its size.
pub fn in_flight(
    frame: &Frame,
    header: &FramesHeader,
    drum: &DrumSpec,
    settings: &MetricSettings,
) -> Vec<bool> {
    let spheres: Vec<(usize, DVec3, f64)> = (0..header.bodies())
        .flat_map(|b| {
            header
                .spheres_of(b, frame.position[b], frame.orientation[b])
                .map(move |(x, r)| (b, x, r))
        })
        .collect();
    let gap_of = |b: usize| settings.flight_gap * header.size[b];
    let max_reach = spheres
        .iter()
        .map(|&(b, _, r)| 2.0 * r + gap_of(b))
        .fold(0.0, f64::max)
        .max(1e-12);
    // A cell list over the sphere centres, cells as wide as the longest reach.
    let cell = |x: DVec3| (x / max_reach).floor().as_ivec3();
    let mut cells: std::collections::HashMap<glam::IVec3, Vec<usize>> = Default::default();
    for (k, &(_, x, _)) in spheres.iter().enumerate() {
        cells.entry(cell(x)).or_default().push(k);
    }
    let mut touching = vec![false; header.bodies()];
    let n_vanes = drum.vane_angles.len();
    for (k, &(b, x, r)) in spheres.iter().enumerate() {
        if touching[b] {
            continue;
        }
        let gap = gap_of(b);
        let (s, rho, _) = drum.cylindrical(x);
        let mut touches =
            rho + r >= drum.radius - gap || s - r <= gap || s + r >= drum.length - gap;
        for v in 0..n_vanes {
            if touches {
                break;
            }
            // A vane is a radial plate from the shell to R - h, of the given thickness.
            let a = drum.vane_angle(v, frame.drum_angle);
            let along = drum.down_at(a);
            let across = drum.forward_at(a);
            let d = x - drum.origin_vec();
            let radial = d.dot(along);
            let side = d.dot(across).abs() - 0.5 * drum.vane_thickness;
            let inside = drum.radius - drum.vane_height - radial;
            let dist = DVec3::new(side.max(0.0), inside.max(0.0), 0.0).length();
            touches = dist <= r + gap;
        }
        let c = cell(x);
        'search: for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if touches {
                        break 'search;
                    }
                    let Some(list) = cells.get(&(c + glam::IVec3::new(dx, dy, dz))) else {
                        continue;
                    };
                    for &j in list {
                        let (bj, xj, rj) = spheres[j];
                        if bj != b && j != k && (x - xj).length() <= r + rj + gap {
                            touches = true;
                            touching[bj] = true;
                            break;
                        }
                    }
                }
            }
        }
        touching[b] |= touches;
    }
    touching.into_iter().map(|t| !t).collect()
}

/// The bed: its centre-of-mass angle, its surface angle (fitted to the highest particles of
/// the bodies neither held by a vane nor in flight), and the share in flight.
pub fn bed(
    frame: &Frame,
    header: &FramesHeader,
    drum: &DrumSpec,
    held: &[Option<usize>],
    flying: &[bool],
) -> Bed {
    let n = header.bodies();
    if n == 0 {
        return Bed::default();
    }
    let origin = drum.origin_vec();
    let (down, forward) = (drum.down(), drum.forward());
    let mut centre = DVec3::ZERO;
    let mut mass = 0.0;
    for b in 0..n {
        centre += header.mass[b] * frame.position[b];
        mass += header.mass[b];
    }
    let (_, _, centre_angle) = drum.cylindrical(centre / mass);
    // The free surface: in the cross-section (u along `forward`, w up), the highest bed
    // particle per strip two mean sizes wide, fitted by least squares over the middle 60 % of
    // the bed's width.
    let bed: Vec<(f64, f64)> = (0..n)
        .filter(|&b| held[b].is_none() && !flying[b])
        .map(|b| {
            let d = frame.position[b] - origin;
            (d.dot(forward), -d.dot(down) + 0.5 * header.size[b])
        })
        .collect();
    let mean_size = header.size.iter().sum::<f64>() / n as f64;
    let surface_angle = surface_slope(&bed, 2.0 * mean_size).atan();
    Bed {
        centre_angle,
        surface_angle,
        in_flight: flying.iter().filter(|&&f| f).count() as f64 / n as f64,
    }
}

/// The least-squares slope of the highest points per strip of `width` over the middle 60 % of
/// the points' extent (NaN with fewer than three strips).
pub fn surface_slope(points: &[(f64, f64)], width: f64) -> f64 {
    if points.len() < 3 || width <= 0.0 {
        return f64::NAN;
    }
    let lo = points.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
    let hi = points.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max);
    let strips = (((hi - lo) / width).ceil() as usize).max(1);
    let mut top = vec![f64::NEG_INFINITY; strips];
    for &(u, w) in points {
        let k = (((u - lo) / width) as usize).min(strips - 1);
        top[k] = top[k].max(w);
    }
    let (from, to) = (0.2 * strips as f64, 0.8 * strips as f64);
    let fit: Vec<(f64, f64)> = top
        .iter()
        .enumerate()
        .filter(|&(k, w)| w.is_finite() && (k as f64 + 0.5) >= from && (k as f64 + 0.5) <= to)
        .map(|(k, &w)| (lo + (k as f64 + 0.5) * width, w))
        .collect();
    if fit.len() < 3 {
        return f64::NAN;
    }
    let n = fit.len() as f64;
    let (su, sw) = fit.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
    let (mu, mw) = (su / n, sw / n);
    let (suu, suw) = fit.iter().fold((0.0, 0.0), |a, p| {
        (a.0 + (p.0 - mu).powi(2), a.1 + (p.0 - mu) * (p.1 - mw))
    });
    suw / suu
}

/// Every metric of one frame, over the bodies it holds (those removed during the run,
/// recorded as NaN, are left out).
pub fn frame_metrics(
    frame: &Frame,
    header: &FramesHeader,
    drum: &DrumSpec,
    settings: &MetricSettings,
) -> FrameMetrics {
    if frame.position.iter().all(|x| x.is_finite()) {
        return present_metrics(frame, header, drum, settings);
    }
    let (frame, header) = present_bodies(frame, header);
    present_metrics(&frame, &header, drum, settings)
}

/// The frame and header of the bodies a frame holds (its finite positions).
pub fn present_bodies(frame: &Frame, header: &FramesHeader) -> (Frame, FramesHeader) {
    let keep: Vec<usize> = (0..header.bodies())
        .filter(|&b| frame.position[b].is_finite())
        .collect();
    let pick = |v: &[f64]| keep.iter().map(|&b| v[b]).collect::<Vec<_>>();
    let header = FramesHeader {
        shape: keep.iter().map(|&b| header.shape[b]).collect(),
        mass: pick(&header.mass),
        size: pick(&header.size),
        group: keep.iter().map(|&b| header.group[b]).collect(),
        body_ids: keep
            .iter()
            .filter_map(|&b| header.body_ids.get(b).copied())
            .collect(),
        ..header.clone()
    };
    let frame = Frame {
        position: keep.iter().map(|&b| frame.position[b]).collect(),
        velocity: keep.iter().map(|&b| frame.velocity[b]).collect(),
        orientation: keep.iter().map(|&b| frame.orientation[b]).collect(),
        angular_velocity: keep
            .iter()
            .filter_map(|&b| frame.angular_velocity.get(b).copied())
            .collect(),
        ..frame.clone()
    };
    (frame, header)
}

fn present_metrics(
    frame: &Frame,
    header: &FramesHeader,
    drum: &DrumSpec,
    settings: &MetricSettings,
) -> FrameMetrics {
    let held = held_by(frame, header, drum, settings);
    let flying = in_flight(frame, header, drum, settings);
    FrameMetrics {
        time: frame.time,
        drum_angle: frame.drum_angle,
        holdup: holdup(frame, header, drum, &held),
        axial: axial(frame, header, drum, settings),
        bed: bed(frame, header, drum, &held, &flying),
        potential_energy: {
            let g = DVec3::from_array(header.gravity);
            (0..header.bodies())
                .map(|b| -header.mass[b] * g.dot(frame.position[b] - drum.origin_vec()))
                .sum()
        },
        impacts: frame.impacts.clone(),
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::frames::BodyShape;
    use dustsim_core::math::DQuat;

    pub(crate) fn en15051() -> DrumSpec {
        DrumSpec {
            origin: [0.0; 3],
            axis: [1.0, 0.0, 0.0],
            down: [0.0, 0.0, -1.0],
            radius: 0.15,
            length: 0.23,
            vane_angles: (0..8)
                .map(|k| k as f64 * std::f64::consts::FRAC_PI_4)
                .collect(),
            vane_height: 0.025,
            vane_thickness: 0.002,
            sense: 1.0,
            speed: 4.0 * std::f64::consts::TAU / 60.0,
            start: 1.0,
            ramp: 0.0,
            shell_walls: vec!["drum".into()],
            vane_walls: vec!["drum-vanes".into()],
            end_walls: vec!["drum-ends".into()],
        }
    }

    /// Spheres of 4 mm and 1 g each (mass 1 + k mg for body k, to tell them apart).
    pub(crate) fn header(n: usize) -> FramesHeader {
        FramesHeader {
            shapes: vec![BodyShape {
                name: "ball".into(),
                members: vec![[0.0, 0.0, 0.0, 0.002]],
                sphere: true,
            }],
            shape: vec![0; n],
            mass: (0..n).map(|k| 1e-3 + 1e-6 * k as f64).collect(),
            size: vec![0.004; n],
            group: vec![0; n],
            groups: vec!["all".into()],
            body_ids: Vec::new(),
            impact_kinds: Vec::new(),
            drum: Some(en15051()),
            slump: None,
            bulk: None,
            drop: None,
            tilt: None,
            angular_velocity: false,
            gravity: [0.0, 0.0, -9.81],
            walls: Vec::new(),
            metrics: MetricSettings::default(),
        }
    }

    /// A body at axial position s, radius r, angle theta (from the bottom in the direction of
    /// rotation), moving tangentially at `v` m/s.
    pub(crate) fn at(drum: &DrumSpec, s: f64, r: f64, theta: f64, v: f64) -> (DVec3, DVec3) {
        (
            drum.origin_vec() + s * drum.axis() + r * drum.down_at(theta),
            v * drum.forward_at(theta),
        )
    }

    pub(crate) fn frame(time: f64, drum_angle: f64, bodies: &[(DVec3, DVec3)]) -> Frame {
        Frame {
            step: 0,
            time,
            drum_angle,
            impacts: Vec::new(),
            position: bodies.iter().map(|b| b.0).collect(),
            velocity: bodies.iter().map(|b| b.1).collect(),
            orientation: vec![DQuat::IDENTITY; bodies.len()],
            angular_velocity: vec![DVec3::ZERO; bodies.len()],
        }
    }

    #[test]
    fn a_vane_holds_what_lies_ahead_of_it_near_the_shell_and_moves_with_the_drum() {
        let drum = en15051();
        let settings = MetricSettings::default();
        let phi = 0.3;
        let vane2 = drum.vane_angle(2, phi); // 90 deg + 0.3 rad
        let omega = drum.speed;
        let r = 0.14; // in the annulus r > 0.15 - 0.025 - 0.004 = 0.121
        let wall = |r: f64| omega * r;
        let bodies = [
            // Three held by vane 2: just ahead of it, in the middle of its sector, near the next.
            at(&drum, 0.1, r, vane2 + 0.05, wall(r)),
            at(&drum, 0.05, 0.125, vane2 + 0.4, 1.2 * wall(0.125)),
            at(&drum, 0.2, r, vane2 + 0.75, 0.8 * wall(r)),
            // In the sector but at rest (sliding off): not held.
            at(&drum, 0.1, r, vane2 + 0.2, 0.0),
            // In the sector but too near the axis: not held.
            at(&drum, 0.1, 0.11, vane2 + 0.2, wall(0.11)),
            // Behind vane 2: held by vane 1.
            at(&drum, 0.1, r, vane2 - 0.05, wall(r)),
            // Too fast (1.35 times the wall): not held.
            at(&drum, 0.1, r, vane2 + 0.3, 1.35 * wall(r)),
        ];
        let h = header(bodies.len());
        let f = frame(5.0, phi, &bodies);
        let held = held_by(&f, &h, &drum, &settings);
        assert_eq!(
            held,
            vec![Some(2), Some(2), Some(2), None, None, Some(1), None]
        );
        let holdup = holdup(&f, &h, &drum, &held);
        assert_eq!(holdup[2].count, 3);
        assert!((holdup[2].mass - (3e-3 + 3e-6)).abs() < 1e-15);
        assert!((holdup[2].angle - (std::f64::consts::FRAC_PI_2 + 0.3)).abs() < 1e-12);
        assert_eq!((holdup[1].count, holdup[0].count), (1, 0));
        // Before the drum starts nothing is held.
        let still = frame(0.5, 0.0, &bodies);
        assert!(
            held_by(&still, &h, &drum, &settings)
                .iter()
                .all(Option::is_none)
        );
    }

    #[test]
    fn axial_bins_mean_spread_and_coverage_of_a_known_distribution() {
        let drum = en15051();
        let settings = MetricSettings::default();
        // 10 bodies in the first bin (s = 5 mm), 10 in bin 11 (s = 115 mm): 2 of 23 bins.
        let mut bodies: Vec<(DVec3, DVec3)> =
            (0..10).map(|_| at(&drum, 0.005, 0.1, 0.0, 0.0)).collect();
        bodies.extend((0..10).map(|_| at(&drum, 0.115, 0.1, 0.0, 0.0)));
        let mut h = header(bodies.len());
        h.mass = vec![1e-3; bodies.len()];
        let a = axial(&frame(0.0, 0.0, &bodies), &h, &drum, &settings);
        assert_eq!(a.mass.len(), 23);
        assert_eq!(
            (a.count[0], a.count[11], a.count.iter().sum::<usize>()),
            (10, 10, 20)
        );
        assert!((a.mean - 0.06).abs() < 1e-12);
        assert!((a.std_dev - 0.055).abs() < 1e-12);
        assert!((a.coverage - 2.0 / 23.0).abs() < 1e-15);
        // A bin holding less than 1 % of the particles is not covered: one body of 200.
        let mut many: Vec<(DVec3, DVec3)> =
            (0..199).map(|_| at(&drum, 0.005, 0.1, 0.0, 0.0)).collect();
        many.push(at(&drum, 0.225, 0.1, 0.0, 0.0));
        let a = axial(&frame(0.0, 0.0, &many), &header(200), &drum, &settings);
        assert_eq!(a.count[22], 1);
        assert!((a.coverage - 1.0 / 23.0).abs() < 1e-15);
    }

    #[test]
    fn in_flight_means_touching_no_particle_and_no_wall() {
        let drum = en15051();
        let settings = MetricSettings::default();
        let bodies = [
            // Alone near the axis: in flight.
            at(&drum, 0.1, 0.02, 1.0, 0.0),
            // Two touching (centres 4.1 mm apart, within 5 % of 4 mm): not in flight.
            at(&drum, 0.1, 0.08, 0.0, 0.0),
            (
                at(&drum, 0.1, 0.08, 0.0, 0.0).0 + DVec3::new(0.0041, 0.0, 0.0),
                DVec3::ZERO,
            ),
            // On the shell.
            at(&drum, 0.1, 0.148, 2.0, 0.0),
            // Against the back end wall.
            at(&drum, 0.2281, 0.05, 2.5, 0.0),
            // On the face of vane 4 (at 180 degrees, the top): 1 mm + 2 mm from its centre
            // plane, within the annulus of the vane.
            (
                drum.origin_vec()
                    + 0.1 * drum.axis()
                    + 0.135 * drum.down_at(std::f64::consts::PI)
                    + 0.003 * drum.forward_at(std::f64::consts::PI),
                DVec3::ZERO,
            ),
            // 6 mm from the vane's face: clear of it and of the sphere on the face.
            (
                drum.origin_vec()
                    + 0.1 * drum.axis()
                    + 0.135 * drum.down_at(std::f64::consts::PI)
                    + 0.009 * drum.forward_at(std::f64::consts::PI),
                DVec3::ZERO,
            ),
        ];
        let flying = in_flight(
            &frame(2.0, 0.0, &bodies),
            &header(bodies.len()),
            &drum,
            &settings,
        );
        assert_eq!(flying, vec![true, false, false, false, false, false, true]);
    }

    #[test]
    fn the_surface_slope_is_that_of_the_highest_points() {
        // A bed whose top follows w = 0.5 u - 0.1, with points below it.
        let mut points = Vec::new();
        for k in 0..100 {
            let u = -0.1 + 0.002 * k as f64;
            points.push((u, 0.5 * u - 0.1));
            points.push((u, 0.5 * u - 0.13));
        }
        assert!((surface_slope(&points, 0.002) - 0.5).abs() < 1e-9);
        assert!(surface_slope(&points[..4], 0.002).is_nan());
    }

    #[test]
    fn the_bed_centre_angle_is_that_of_the_centre_of_mass() {
        let drum = en15051();
        let bodies = [at(&drum, 0.1, 0.1, 0.5, 0.0), at(&drum, 0.1, 0.1, 0.7, 0.0)];
        let h = header(2);
        let f = frame(2.0, 0.0, &bodies);
        let b = bed(&f, &h, &drum, &[None, None], &[false, false]);
        // Nearly equal masses: the centre lies at about 0.6 rad.
        assert!((b.centre_angle - 0.6).abs() < 1e-3, "{}", b.centre_angle);
    }
}
