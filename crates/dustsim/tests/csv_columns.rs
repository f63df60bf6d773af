//! `timeseries.csv` says what it holds: for every example the header is as wide as every row,
//! and the named columns hold what their names say (the step of the row's time, the weight of a
//! bed at rest on the plate it rests on, zero power from a wall at rest, and a rotating drum's
//! drive power equal to minus its torque times its angular velocity).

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
