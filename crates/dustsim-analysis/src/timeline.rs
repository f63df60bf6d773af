//! The drum metrics over time: each vane passage's discharge (where it starts and where the
//! vane is empty), the times at which the sample covers the drum's length, and the summary of a
//! run (docs/drum-test.md).

use serde::{Deserialize, Serialize};

use crate::drum::FrameMetrics;
use crate::tester::{DrumSpec, MetricSettings};

/// One passage of one vane from the bottom round to the bottom, and its discharge.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Passage {
    /// The vane.
    pub vane: usize,
    /// The passage's number for this vane (0: the first turn that starts at the bottom).
    pub turn: u64,
    /// The largest mass the vane held in the passage, kg.
    pub peak_mass: f64,
    /// The vane's angle at that peak, degrees from the bottom in the direction of rotation.
    pub peak_angle: f64,
    /// When the holdup fell below `discharge_start` of the peak, s.
    pub start_time: f64,
    /// The vane's angle then, degrees.
    pub start_angle: f64,
    /// When the holdup fell below `discharge_empty` of the peak, s.
    pub empty_time: f64,
    /// The vane's angle then, degrees.
    pub empty_angle: f64,
}

/// The first crossing below `level` after sample `from` (linear interpolation between the
/// samples): the interpolation weight on the pair (k - 1, k).
fn fall_below(values: &[f64], from: usize, level: f64) -> Option<(usize, f64)> {
    (from + 1..values.len()).find_map(|k| {
        (values[k] < level && values[k - 1] >= level)
            .then(|| (k, (values[k - 1] - level) / (values[k - 1] - values[k])))
    })
}

/// Every complete discharge: passages that start at the bottom within the frames, reach a
/// peak, and fall below both thresholds before the vane is back at the bottom.
pub fn discharges(
    metrics: &[FrameMetrics],
    drum: &DrumSpec,
    settings: &MetricSettings,
) -> Vec<Passage> {
    let tau = std::f64::consts::TAU;
    let mut out = Vec::new();
    for vane in 0..drum.vane_angles.len() {
        // The vane's unwrapped angle from the bottom, and its turn.
        let unwrapped: Vec<f64> = metrics
            .iter()
            .map(|m| drum.vane_angles[vane] + m.drum_angle)
            .collect();
        let mut k = 0;
        while k < metrics.len() {
            let turn = (unwrapped[k] / tau).floor();
            let end = (k..metrics.len())
                .find(|&j| (unwrapped[j] / tau).floor() != turn)
                .unwrap_or(metrics.len());
            let begins_at_bottom = unwrapped[k] - turn * tau < 0.25 * std::f64::consts::PI;
            if begins_at_bottom && end - k >= 3 {
                let mass: Vec<f64> = metrics[k..end]
                    .iter()
                    .map(|m| m.holdup[vane].mass)
                    .collect();
                let (peak_at, peak) =
                    mass.iter().enumerate().fold(
                        (0, 0.0),
                        |best, (j, &m)| if m > best.1 { (j, m) } else { best },
                    );
                let at = |j: usize, w: f64| {
                    let (a, b) = (k + j - 1, k + j);
                    (
                        metrics[a].time + w * (metrics[b].time - metrics[a].time),
                        (unwrapped[a] + w * (unwrapped[b] - unwrapped[a]) - turn * tau)
                            .to_degrees(),
                    )
                };
                if peak > 0.0
                    && let Some((s, ws)) =
                        fall_below(&mass, peak_at, settings.discharge_start * peak)
                    && let Some((e, we)) = fall_below(&mass, s - 1, settings.discharge_empty * peak)
                {
                    let (start_time, start_angle) = at(s, ws);
                    let (empty_time, empty_angle) = at(e, we);
                    out.push(Passage {
                        vane,
                        turn: turn.max(0.0) as u64,
                        peak_mass: peak,
                        peak_angle: (unwrapped[k + peak_at] - turn * tau).to_degrees(),
                        start_time,
                        start_angle,
                        empty_time,
                        empty_angle,
                    });
                }
            }
            k = end;
        }
    }
    out.sort_by(|a, b| a.start_time.total_cmp(&b.start_time));
    out
}

/// The first time at which `values` reach `level` (linear interpolation; the first time when
/// the first value already does).
pub fn first_reach(times: &[f64], values: &[f64], level: f64) -> Option<f64> {
    if values.first().is_some_and(|&v| v >= level) {
        return times.first().copied();
    }
    (1..values.len()).find_map(|k| {
        (values[k] >= level && values[k - 1] < level).then(|| {
            let w = (level - values[k - 1]) / (values[k] - values[k - 1]);
            times[k - 1] + w * (times[k] - times[k - 1])
        })
    })
}

/// A number that JSON writes as `null` when it is NaN, read back as NaN.
fn nan_from_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Option::<f64>::deserialize(d).map(|x| x.unwrap_or(f64::NAN))
}

/// A pair of numbers that JSON writes with `null` for NaN, read back as NaN.
fn nan_pair_from_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<(f64, f64), D::Error> {
    <(Option<f64>, Option<f64>)>::deserialize(d)
        .map(|(a, b)| (a.unwrap_or(f64::NAN), b.unwrap_or(f64::NAN)))
}

/// Mean, standard deviation and number of values (NaN for none).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Spread {
    /// Mean.
    #[serde(deserialize_with = "nan_from_null")]
    pub mean: f64,
    /// Sample standard deviation (0 for one value).
    #[serde(deserialize_with = "nan_from_null")]
    pub std_dev: f64,
    /// Number of values.
    pub n: usize,
}

impl Spread {
    /// Of the finite values.
    pub fn of(values: impl IntoIterator<Item = f64>) -> Self {
        let v: Vec<f64> = values.into_iter().filter(|x| x.is_finite()).collect();
        let n = v.len();
        if n == 0 {
            return Self {
                mean: f64::NAN,
                std_dev: f64::NAN,
                n,
            };
        }
        let mean = v.iter().sum::<f64>() / n as f64;
        let var = if n > 1 {
            v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64
        } else {
            0.0
        };
        Self {
            mean,
            std_dev: var.sqrt(),
            n,
        }
    }

    /// The same values multiplied by `factor` (a change of unit).
    pub fn scaled(&self, factor: f64) -> Self {
        Self {
            mean: factor * self.mean,
            std_dev: factor * self.std_dev,
            n: self.n,
        }
    }
}

/// The drum results of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DrumSummary {
    /// Time at which the drum started, s.
    pub drum_start: f64,
    /// Time of the last frame, s.
    pub last_time: f64,
    /// Angles at which the vanes start to discharge, degrees.
    pub discharge_start_angle: Spread,
    /// Angles at which the vanes are empty, degrees.
    pub discharge_empty_angle: Spread,
    /// Time between one discharge start and the next (any vane), s.
    pub discharge_interval: Spread,
    /// Peak holdup per passage, kg.
    pub peak_holdup: Spread,
    /// Time after the drum's start at which the coverage first reached 50 %, s (None: never).
    pub coverage_50: Option<f64>,
    /// Time after the drum's start at which the coverage first reached 90 %, s.
    pub coverage_90: Option<f64>,
    /// Coverage at the start of the drum and at the last frame.
    #[serde(deserialize_with = "nan_pair_from_null")]
    pub coverage_first_last: (f64, f64),
    /// Axial standard deviation at the drum's start and at the last frame, m.
    #[serde(deserialize_with = "nan_pair_from_null")]
    pub axial_std_first_last: (f64, f64),
    /// Centre-of-mass angle of the bed while the drum turns at full speed, degrees.
    pub bed_centre_angle: Spread,
    /// Dynamic angle of the free surface while the drum turns at full speed, degrees.
    pub bed_surface_angle: Spread,
    /// Share of particles in flight while the drum turns at full speed.
    pub in_flight: Spread,
    /// Mean drive torque per complete revolution after the ramp, N m.
    #[serde(default = "no_spread")]
    pub drive_torque: Spread,
    /// Work the drive does per revolution, J.
    #[serde(default = "no_spread")]
    pub drive_work_per_revolution: Spread,
    /// Energy dissipated per revolution, J.
    #[serde(default = "no_spread")]
    pub dissipated_per_revolution: Spread,
}

fn no_spread() -> Spread {
    Spread::of([])
}

/// The summary of a run's frame metrics.
pub fn summarise(metrics: &[FrameMetrics], passages: &[Passage], drum: &DrumSpec) -> DrumSummary {
    let turning: Vec<&FrameMetrics> = metrics
        .iter()
        .filter(|m| m.time >= drum.start + drum.ramp)
        .collect();
    let since_start: Vec<f64> = metrics.iter().map(|m| m.time - drum.start).collect();
    let coverage: Vec<f64> = metrics.iter().map(|m| m.axial.coverage).collect();
    // Coverage counts from the drum's start (the settled sample), not from the pour.
    let from = since_start
        .iter()
        .position(|&t| t >= 0.0)
        .unwrap_or(metrics.len());
    let reach = |level: f64| {
        first_reach(&since_start[from..], &coverage[from..], level).map(|t| t.max(0.0))
    };
    let first = metrics.get(from);
    let last = metrics.last();
    let starts: Vec<f64> = passages.iter().map(|p| p.start_time).collect();
    DrumSummary {
        drum_start: drum.start,
        last_time: last.map_or(0.0, |m| m.time),
        discharge_start_angle: Spread::of(passages.iter().map(|p| p.start_angle)),
        discharge_empty_angle: Spread::of(passages.iter().map(|p| p.empty_angle)),
        discharge_interval: Spread::of(starts.windows(2).map(|w| w[1] - w[0])),
        peak_holdup: Spread::of(passages.iter().map(|p| p.peak_mass)),
        coverage_50: reach(0.5),
        coverage_90: reach(0.9),
        coverage_first_last: (
            first.map_or(f64::NAN, |m| m.axial.coverage),
            last.map_or(f64::NAN, |m| m.axial.coverage),
        ),
        axial_std_first_last: (
            first.map_or(f64::NAN, |m| m.axial.std_dev),
            last.map_or(f64::NAN, |m| m.axial.std_dev),
        ),
        bed_centre_angle: Spread::of(turning.iter().map(|m| m.bed.centre_angle.to_degrees())),
        bed_surface_angle: Spread::of(turning.iter().map(|m| m.bed.surface_angle.to_degrees())),
        in_flight: Spread::of(turning.iter().map(|m| m.bed.in_flight)),
        drive_torque: no_spread(),
        drive_work_per_revolution: no_spread(),
        dissipated_per_revolution: no_spread(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::drum::tests::en15051;
    use crate::drum::{Axial, Bed, Holdup};

    /// A drum whose every vane holds 10 g from the bottom to 100 degrees, then loses it
    /// linearly to nothing at 140 degrees; sampled every `dt` s from the drum's start.
    fn constructed(dt: f64, duration: f64) -> Vec<FrameMetrics> {
        let drum = en15051();
        let held = |angle_deg: f64| {
            let a = angle_deg.rem_euclid(360.0);
            if a < 100.0 {
                0.01
            } else if a < 140.0 {
                0.01 * (140.0 - a) / 40.0
            } else {
                0.0
            }
        };
        let n = (duration / dt).round() as usize;
        (0..=n)
            .map(|k| {
                let time = drum.start + k as f64 * dt;
                let phi = drum.nominal_angle(time);
                FrameMetrics {
                    time,
                    drum_angle: phi,
                    holdup: (0..8)
                        .map(|v| {
                            let angle = drum.vane_angle(v, phi);
                            Holdup {
                                angle,
                                mass: held(angle.to_degrees()),
                                count: 0,
                            }
                        })
                        .collect(),
                    axial: Axial {
                        coverage: (k as f64 * dt / 20.0).min(1.0),
                        ..Axial::default()
                    },
                    bed: Bed::default(),
                    potential_energy: 0.0,
                    impacts: Vec::new(),
                }
            })
            .collect()
    }

    #[test]
    fn discharge_angles_and_intervals_of_a_constructed_drum() {
        let drum = en15051();
        let settings = MetricSettings::default();
        let metrics = constructed(0.05, 30.0);
        let passages = discharges(&metrics, &drum, &settings);
        // Vanes leave the bottom every 1.875 s; each needs 140 / 24 = 5.83 s to be empty.
        assert!(passages.len() >= 12, "{}", passages.len());
        for p in &passages {
            // 90 % of the peak at 100 + 4 degrees, 5 % at 100 + 38 degrees; the holdup is
            // linear in the angle between samples, so the interpolation is exact.
            assert!((p.start_angle - 104.0).abs() < 1e-6, "{p:?}");
            assert!((p.empty_angle - 138.0).abs() < 1e-6, "{p:?}");
            assert!((p.peak_mass - 0.01).abs() < 1e-15);
            let expected = drum.start
                + (p.turn as f64 * 360.0 + 104.0 - drum.vane_angles[p.vane].to_degrees()) / 24.0;
            assert!((p.start_time - expected).abs() < 1e-6, "{p:?} {expected}");
        }
        let summary = summarise(&metrics, &passages, &drum);
        assert!((summary.discharge_interval.mean - 1.875).abs() < 1e-6);
        assert!(summary.discharge_interval.std_dev < 1e-6);
        // Coverage grows by 5 % a second from the start.
        assert!((summary.coverage_50.unwrap() - 10.0).abs() < 1e-9);
        assert!((summary.coverage_90.unwrap() - 18.0).abs() < 1e-9);
    }

    #[test]
    fn a_vane_that_started_above_the_bottom_or_never_empties_gives_no_passage() {
        let drum = en15051();
        let settings = MetricSettings::default();
        // 4 s: vane 0 reaches 96 degrees but is not empty (needs 5.83 s).
        let metrics = constructed(0.05, 4.5);
        assert!(discharges(&metrics, &drum, &settings).is_empty());
        // Vane 3 starts at 135 degrees with 10 g in this construction, yet its first passage
        // does not start at the bottom: it is left out.
        let metrics = constructed(0.05, 8.0);
        assert!(
            discharges(&metrics, &drum, &settings)
                .iter()
                .all(|p| p.vane != 3 || p.turn > 0)
        );
    }

    #[test]
    fn a_summary_with_nothing_measured_reads_back_from_json() {
        let drum = en15051();
        let summary = summarise(&[], &[], &drum);
        let json = serde_json::to_string(&summary).unwrap();
        let back: DrumSummary = serde_json::from_str(&json).unwrap();
        assert!(back.discharge_start_angle.mean.is_nan() && back.coverage_first_last.0.is_nan());
        assert_eq!(back.discharge_start_angle.n, 0);
    }

    #[test]
    fn first_reach_interpolates() {
        assert_eq!(
            first_reach(&[0.0, 1.0, 2.0], &[0.0, 0.4, 0.8], 0.6),
            Some(1.5)
        );
        assert_eq!(first_reach(&[0.0, 1.0], &[0.7, 0.8], 0.6), Some(0.0));
        assert_eq!(first_reach(&[0.0, 1.0], &[0.1, 0.2], 0.6), None);
    }
}
