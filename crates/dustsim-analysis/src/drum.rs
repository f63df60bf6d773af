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

/// Every metric of one frame.
pub fn frame_metrics(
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
    }
}
