//! The drive and the energy the sample dissipates: the drive torque and power of the drum's
//! walls from `timeseries.csv`, the work done per revolution, and the energy dissipated per
//! revolution (the work less the change of the sample's kinetic and potential energy).

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::tester::DrumSpec;

/// The drive's time series, from `timeseries.csv`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DriveSeries {
    /// Time, s.
    pub time: Vec<f64>,
    /// Torque the drum exerts on the sample about its axis, in the direction of rotation, N m
    /// (minus the sum of the loads' torques on the drum's walls).
    pub torque: Vec<f64>,
    /// Power the drum delivers to the sample, W (the sum of its walls' power).
    pub power: Vec<f64>,
    /// Kinetic energy of the sample (translational and rotational), J.
    pub kinetic: Vec<f64>,
}

/// One revolution of the drum.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Revolution {
    /// Its number from the drum's start (0: the first).
    pub number: u32,
    /// When it began and ended, s.
    pub from: f64,
    /// When it ended, s.
    pub to: f64,
    /// Work the drive did on the sample, J.
    pub drive_work: f64,
    /// Change of the sample's kinetic plus potential energy, J.
    pub energy_change: f64,
    /// Energy dissipated in the contacts, J: the work less the change.
    pub dissipated: f64,
    /// Mean drive torque, N m.
    pub mean_torque: f64,
}

/// Reads the drive from `timeseries.csv` of a run folder: the drum's walls by name.
pub fn read_drive(dir: &Path, drum: &DrumSpec) -> Result<DriveSeries, String> {
    let path = dir.join("timeseries.csv");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name);
    let walls: Vec<&String> = drum
        .shell_walls
        .iter()
        .chain(&drum.vane_walls)
        .chain(&drum.end_walls)
        .collect();
    let missing = |name: &str| format!("{}: no column {name}", path.display());
    let time = column("time_s").ok_or_else(|| missing("time_s"))?;
    let kt = column("kinetic_translational_J").ok_or_else(|| missing("kinetic_translational_J"))?;
    let kr = column("kinetic_rotational_J").ok_or_else(|| missing("kinetic_rotational_J"))?;
    let mut power = Vec::new();
    let mut torque = Vec::new();
    for w in &walls {
        let p = format!("{w}_power_W");
        power.push(column(&p).ok_or_else(|| missing(&p))?);
        let t: Vec<usize> = ["x", "y", "z"]
            .iter()
            .map(|c| {
                let name = format!("{w}_torque_{c}_Nm");
                column(&name).ok_or_else(|| missing(&name))
            })
            .collect::<Result<_, _>>()?;
        torque.push(t);
    }
    let axis = drum.axis();
    let mut out = DriveSeries::default();
    for line in lines {
        let cells: Vec<f64> = line
            .split(',')
            .map(|c| c.parse().unwrap_or(f64::NAN))
            .collect();
        if cells.len() != header.len() {
            continue;
        }
        out.time.push(cells[time]);
        out.kinetic.push(cells[kt] + cells[kr]);
        out.power.push(power.iter().map(|&k| cells[k]).sum());
        out.torque.push(
            -drum.sense
                * torque
                    .iter()
                    .map(|t| {
                        dustsim_core::math::DVec3::new(cells[t[0]], cells[t[1]], cells[t[2]])
                            .dot(axis)
                    })
                    .sum::<f64>(),
        );
    }
    Ok(out)
}

/// The drum's complete revolutions after its ramp, with the work, the change of the sample's
/// energy (`potential(t)`: its potential energy at time t, J) and their difference.
pub fn revolutions(
    drive: &DriveSeries,
    drum: &DrumSpec,
    potential: impl Fn(f64) -> f64,
) -> Vec<Revolution> {
    let period = std::f64::consts::TAU / drum.speed.max(1e-300);
    let first = drum.start + drum.ramp;
    let last = drive.time.last().copied().unwrap_or(0.0);
    let mut out = Vec::new();
    let mut number = 0u32;
    while first + (number + 1) as f64 * period <= last + 1e-9 {
        let (from, to) = (
            first + number as f64 * period,
            first + (number + 1) as f64 * period,
        );
        // Trapezoids over the rows inside the revolution (rows every csv_every).
        let mut work = 0.0;
        let mut torque = 0.0;
        let mut span = 0.0;
        for k in 1..drive.time.len() {
            let (t0, t1) = (drive.time[k - 1], drive.time[k]);
            if t0 >= from - 1e-12 && t1 <= to + 1e-12 {
                work += 0.5 * (drive.power[k - 1] + drive.power[k]) * (t1 - t0);
                torque += 0.5 * (drive.torque[k - 1] + drive.torque[k]) * (t1 - t0);
                span += t1 - t0;
            }
        }
        let at = |t: f64| {
            let k = drive
                .time
                .iter()
                .enumerate()
                .min_by(|a, b| (a.1 - t).abs().total_cmp(&(b.1 - t).abs()))
                .map_or(0, |(k, _)| k);
            drive.kinetic.get(k).copied().unwrap_or(f64::NAN) + potential(drive.time[k])
        };
        let change = at(to) - at(from);
        out.push(Revolution {
            number,
            from,
            to,
            drive_work: work,
            energy_change: change,
            dissipated: work - change,
            mean_torque: if span > 0.0 { torque / span } else { f64::NAN },
        });
        number += 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::drum::tests::en15051;

    #[test]
    fn a_steady_drive_dissipates_its_work_each_revolution() {
        let mut drum = en15051();
        drum.start = 1.0;
        drum.ramp = 0.0;
        let period = std::f64::consts::TAU / drum.speed;
        // A constant torque of 0.02 N m at 4 rpm: power 0.02 omega; the energy oscillates.
        let mut d = DriveSeries::default();
        let n = 4000;
        for k in 0..=n {
            let t = k as f64 * (1.0 + 2.5 * period) / n as f64;
            d.time.push(t);
            d.torque.push(0.02);
            d.power.push(if t >= 1.0 { 0.02 * drum.speed } else { 0.0 });
            d.kinetic.push(1e-4 * (1.0 + (t * 3.0).sin()));
        }
        let revs = revolutions(&d, &drum, |t| 1e-3 * t.cos());
        assert_eq!(revs.len(), 2);
        for r in &revs {
            let expected = 0.02 * std::f64::consts::TAU;
            assert!((r.drive_work - expected).abs() < 1e-3 * expected, "{r:?}");
            assert!((r.dissipated - (r.drive_work - r.energy_change)).abs() < 1e-15);
            assert!((r.mean_torque - 0.02).abs() < 1e-9);
        }
    }
}
