//! `timeseries.csv` says what it holds: for every example the header is as wide as every row,
//! and the named columns hold what their names say (the step of the row's time, the weight of a
//! bed at rest on the plate it rests on, zero power from a wall at rest, and a rotating drum's
//! drive power equal to minus its torque times its angular velocity). `impacts.csv` and
//! `impacts-summary.csv` likewise: each histogram's counts sum to its kind's new contacts, the
//! bins tile the range, and the spheres dropped on the plate hit it, no faster than their fall
//! allows.

mod common;

use common::{dustsim, root, s, scratch, short_drop_test, stderr};
use std::fs;
use std::path::Path;

/// The CSV of a run: header names and rows of numbers.
struct Table {
    names: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Table {
    fn read(dir: &Path) -> Self {
        let text = fs::read_to_string(dir.join("timeseries.csv")).unwrap();
        let mut lines = text.lines();
        let names: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
        let rows: Vec<Vec<f64>> = lines
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        for (k, row) in rows.iter().enumerate() {
            assert_eq!(row.len(), names.len(), "row {k} of {}", dir.display());
        }
        Self { names, rows }
    }

    fn column(&self, name: &str) -> Vec<f64> {
        let k = self
            .names
            .iter()
            .position(|n| n == name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", self.names));
        self.rows.iter().map(|r| r[k]).collect()
    }
}

/// Replaces the value of `key = ...` on its line in a scenario text.
fn set(text: &str, key: &str, value: &str) -> String {
    text.lines()
        .map(|l| {
            if l.starts_with(&format!("{key} = ")) {
                format!("{key} = {value}")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn every_example_writes_a_header_as_wide_as_its_rows() {
    let dir = scratch("csv-examples");
    let mut examples: Vec<_> = fs::read_dir(root().join("examples"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("scenario.toml").exists()) // examples/drum-study holds study files
        .collect();
    examples.sort();
    assert!(examples.len() >= 5);
    for example in examples {
        let name = example.file_name().unwrap().to_string_lossy().to_string();
        let text = fs::read_to_string(example.join("scenario.toml")).unwrap();
        let text = set(&text, "duration", "\"0.6 ms\"");
        let text = set(&text, "csv_every", "\"0.1 ms\"");
        let scenario = dir.join(format!("{name}.toml"));
        fs::write(&scenario, text).unwrap();
        let out = dir.join(&name);
        let o = dustsim(&["run", s(&scenario), "--out", s(&out)], &dir);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let table = Table::read(&out);
        assert!(table.rows.len() >= 5, "{name}");
        // Eight world columns, the last the dropped mesh contacts (none in the examples),
        // then seven columns per wall, each wall's ending in its power.
        let world = 8;
        assert_eq!(table.names[world - 1], "dropped_contacts", "{name}");
        assert!(
            table.column("dropped_contacts").iter().all(|&n| n == 0.0),
            "{name}"
        );
        assert!(!stderr(&o).contains("dropped"), "{name}: {}", stderr(&o));
        let walls = (table.names.len() - world) / 7;
        assert_eq!(table.names.len(), world + 7 * walls, "{name}");
        for w in 0..walls {
            assert!(table.names[world + 7 * w].ends_with("_force_x_N"), "{name}");
            assert!(
                table.names[world + 6 + 7 * w].ends_with("_power_W"),
                "{name}"
            );
        }
    }
}

#[test]
fn the_columns_hold_what_their_names_say_on_a_plate() {
    let dir = scratch("csv-plate");
    // 25 spheres of 3.8 mm, 950 kg/m^3, dropped from at most 12 mm: at rest after 0.4 s.
    let scenario = short_drop_test(&dir, "0.4 s");
    let out = dir.join("run");
    let o = dustsim(&["run", s(&scenario), "--out", s(&out)], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let table = Table::read(&out);
    let (time, step) = (table.column("time_s"), table.column("step"));
    let dt = time[1] / step[1];
    for (t, n) in time.iter().zip(&step) {
        assert!(
            (t - n * dt).abs() <= 1e-9 * t.max(1e-3),
            "time {t} at step {n}"
        );
    }
    assert!(table.column("particles").iter().all(|&n| n == 25.0));
    // The plate is at rest: exactly no power, whatever the load.
    assert!(table.column("plate_power_W").iter().all(|&p| p == 0.0));
    let weight = 25.0 * 950.0 * 4.0 / 3.0 * std::f64::consts::PI * 1.9e-3_f64.powi(3) * 9.81;
    let last = table.rows.len() - 1;
    let load = table.column("plate_force_z_N")[last];
    assert!(
        (load + weight).abs() < 0.01 * weight,
        "the plate carries {load} N, the bed weighs {weight} N"
    );
    assert!(table.column("plate_force_x_N")[last].abs() < 1e-3 * weight);
    assert!(table.column("wall_contacts")[last] >= 25.0);
    assert!(table.column("kinetic_translational_J")[last] < 1e-9);

    // The impact tables, at the last step.
    let read = |file: &str| -> Vec<Vec<String>> {
        let text = fs::read_to_string(out.join(file)).unwrap();
        let mut lines = text.lines();
        let width = lines.next().unwrap().split(',').count();
        lines
            .map(|l| {
                let row: Vec<String> = l.split(',').map(String::from).collect();
                assert_eq!(row.len(), width, "{file}: {l}");
                row
            })
            .collect()
    };
    let header = |file: &str| {
        fs::read_to_string(out.join(file))
            .unwrap()
            .lines()
            .next()
            .unwrap()
            .to_string()
    };
    assert_eq!(
        header("impacts.csv"),
        "kind,quantity,bin_low,bin_high,count"
    );
    assert_eq!(
        header("impacts-summary.csv"),
        "kind,new_contacts,speed_sum_m_per_s,energy_sum_J,step,time_s"
    );
    let summary = read("impacts-summary.csv");
    let histograms = read("impacts.csv");
    let kinds: Vec<&str> = summary.iter().map(|r| r[0].as_str()).collect();
    assert_eq!(kinds, ["particle-particle", "plate"]);
    for row in &summary {
        // At the end of the run: the step of 0.4 s (the last row falls on the step nearest to
        // its time).
        let (at_step, at_time) = (
            row[4].parse::<f64>().unwrap(),
            row[5].parse::<f64>().unwrap(),
        );
        assert!(at_step >= step[last] && (at_time - at_step * dt).abs() < 1e-9);
        assert!((0.4..0.4 + dt).contains(&at_time), "{at_time} s");
        let total: u64 = row[1].parse().unwrap();
        for quantity in ["normal_speed_m_per_s", "impact_energy_J"] {
            let bins: Vec<&Vec<String>> = histograms
                .iter()
                .filter(|r| r[0] == row[0] && r[1] == quantity)
                .collect();
            let counts: u64 = bins.iter().map(|r| r[4].parse::<u64>().unwrap()).sum();
            assert_eq!(counts, total, "{} {quantity}", row[0]);
            assert_eq!(bins[0][2], "0e0");
            assert_eq!(bins[bins.len() - 1][3], "inf");
            for w in bins.windows(2) {
                assert_eq!(w[0][3], w[1][2], "the bins tile the range");
            }
        }
    }
    let plate = &summary[1];
    let hits: u64 = plate[1].parse().unwrap();
    assert!(hits >= 25, "every sphere hits the plate: {hits}");
    // Falls of at most 12 mm: below sqrt(2 g h) = 0.49 m/s.
    let fastest = histograms
        .iter()
        .filter(|r| r[0] == "plate" && r[1] == "normal_speed_m_per_s" && r[4] != "0")
        .map(|r| r[2].parse::<f64>().unwrap())
        .fold(0.0, f64::max);
    assert!(
        fastest < 0.49,
        "a plate impact in the bin from {fastest} m/s"
    );
    let mean = plate[2].parse::<f64>().unwrap() / hits as f64;
    assert!(mean > 0.0 && mean < 0.49, "mean impact speed {mean} m/s");
}

#[test]
fn a_rotating_drum_reports_its_drive_power_in_the_power_column() {
    let dir = scratch("csv-drum");
    let text = fs::read_to_string(root().join("examples/rotating-drum/scenario.toml")).unwrap();
    let text = text.replace("start = \"1 s\", ramp = \"0.5 s\"", "start = \"0 s\"");
    assert!(text.contains("start = \"0 s\""));
    let text = set(&text, "duration", "\"50 ms\"");
    let text = set(&text, "csv_every", "\"1 ms\"");
    let scenario = dir.join("drum.toml");
    fs::write(&scenario, text).unwrap();
    let out = dir.join("run");
    let o = dustsim(&["run", s(&scenario), "--out", s(&out)], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let table = Table::read(&out);
    let omega = 4.0 * 2.0 * std::f64::consts::PI / 60.0; // 4 rpm about +x
    let torque = table.column("drum_torque_x_Nm");
    let power = table.column("drum_power_W");
    assert!(
        torque.iter().any(|&m| m.abs() > 1e-6),
        "no load on the drum"
    );
    for (m, p) in torque.iter().zip(&power) {
        // Nine significant digits are written.
        assert!(
            (p + m * omega).abs() <= 1e-8 * (m * omega).abs() + 1e-15,
            "{p} {m}"
        );
    }
}
