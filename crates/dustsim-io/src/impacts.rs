//! The impact statistics of a run as two CSV tables (`dustsim_core::contact::impacts` defines
//! the statistics): [`IMPACTS_FILE`], the histograms in tidy form, one row per kind, quantity
//! and bin ([`HISTOGRAM_COLUMNS`]), and [`IMPACTS_SUMMARY_FILE`], one row per kind with the
//! number of new contacts and the sums ([`SUMMARY_COLUMNS`]). Both hold the totals since the
//! start of the run at one step; a run rewrites them at each checkpoint and at its end.
//!
//! Kinds are named [`PAIR_KIND_NAME`] (particle-particle), then the walls by their scenario
//! names, analytic walls then meshes (as the wall columns of `timeseries.csv`). Numbers are
//! written in Rust's shortest form that reads back to the same f64 (`1e-4`,
//! `1.2589254117941673e-4`); the overflow bins' `bin_high` is `inf`.

use std::io::Write;
use std::path::Path;

use dustsim_core::contact::impacts::{
    ENERGY_BINS, ImpactStatistics, SPEED_BINS, energy_bin_range, speed_bin_range,
};

/// The histogram table of a run folder.
pub const IMPACTS_FILE: &str = "impacts.csv";

/// The per-kind summary table of a run folder.
pub const IMPACTS_SUMMARY_FILE: &str = "impacts-summary.csv";

/// The name of the particle-particle kind (kind 0).
pub const PAIR_KIND_NAME: &str = "particle-particle";

/// The columns of [`IMPACTS_FILE`]: the kind's name, the quantity ([`SPEED_QUANTITY`] or
/// [`ENERGY_QUANTITY`]), the bin's low edge (included) and high edge (excluded) in the
/// quantity's unit (the underflow bin from 0, the overflow bin to `inf`), and the number of new
/// contacts in the bin. For each kind and quantity the counts sum to the kind's `new_contacts`
/// in [`IMPACTS_SUMMARY_FILE`].
pub const HISTOGRAM_COLUMNS: [&str; 5] = ["kind", "quantity", "bin_low", "bin_high", "count"];

/// The quantity of the normal impact speed rows, m/s: 52 bins, 10 per decade from 1e-4 to
/// 10 m/s, plus underflow and overflow.
pub const SPEED_QUANTITY: &str = "normal_speed_m_per_s";

/// The quantity of the impact energy rows, J: 102 bins, 10 per decade from 1e-12 to 1e-2 J,
/// plus underflow and overflow.
pub const ENERGY_QUANTITY: &str = "impact_energy_J";

/// The columns of [`IMPACTS_SUMMARY_FILE`]: the kind's name, its new contacts since the start
/// of the run (count), the sum of their normal impact speeds (m/s) and of their impact energies
/// (J), and the step and simulated time (s) of the statistics.
pub const SUMMARY_COLUMNS: [&str; 6] = [
    "kind",
    "new_contacts",
    "speed_sum_m_per_s",
    "energy_sum_J",
    "step",
    "time_s",
];

/// The names of the contact kinds of a world whose walls (analytic walls, then meshes) are
/// named `wall_names`: [`PAIR_KIND_NAME`], then the walls'.
pub fn kind_names(wall_names: &[String]) -> Vec<String> {
    std::iter::once(PAIR_KIND_NAME.to_string())
        .chain(wall_names.iter().cloned())
        .collect()
}

/// An error when `names` do not name the kinds of `impacts`.
fn check_names(impacts: &ImpactStatistics, names: &[String]) -> std::io::Result<()> {
    if names.len() == impacts.kinds() {
        Ok(())
    } else {
        Err(std::io::Error::other(format!(
            "{} kind names for {} kinds of impacts",
            names.len(),
            impacts.kinds()
        )))
    }
}

/// The text of [`IMPACTS_FILE`] for `impacts`, whose kinds `names` name (header first, one
/// line per kind, quantity and bin).
pub fn histogram_table(impacts: &ImpactStatistics, names: &[String]) -> std::io::Result<String> {
    check_names(impacts, names)?;
    let mut out = HISTOGRAM_COLUMNS.join(",") + "\n";
    for (name, kind) in names.iter().zip(impacts.per_kind()) {
        for bin in 0..SPEED_BINS {
            let (low, high) = speed_bin_range(bin);
            let count = kind.speed_histogram[bin];
            out.push_str(&format!(
                "{name},{SPEED_QUANTITY},{low:e},{high:e},{count}\n"
            ));
        }
        for bin in 0..ENERGY_BINS {
            let (low, high) = energy_bin_range(bin);
            let count = kind.energy_histogram[bin];
            out.push_str(&format!(
                "{name},{ENERGY_QUANTITY},{low:e},{high:e},{count}\n"
            ));
        }
    }
    Ok(out)
}

/// The text of [`IMPACTS_SUMMARY_FILE`] for `impacts` at step `step` and time `time` (s), whose
/// kinds `names` name (header first, one line per kind).
pub fn summary_table(
    impacts: &ImpactStatistics,
    names: &[String],
    step: u64,
    time: f64,
) -> std::io::Result<String> {
    check_names(impacts, names)?;
    let mut out = SUMMARY_COLUMNS.join(",") + "\n";
    for (name, kind) in names.iter().zip(impacts.per_kind()) {
        out.push_str(&format!(
            "{name},{},{:e},{:e},{step},{time:e}\n",
            kind.new_contacts, kind.speed_sum, kind.energy_sum
        ));
    }
    Ok(out)
}

/// Writes [`histogram_table`] to `histograms` and [`summary_table`] to `summary` (each file
/// replaced as a whole).
pub fn write_impacts(
    histograms: &Path,
    summary: &Path,
    impacts: &ImpactStatistics,
    names: &[String],
    step: u64,
    time: f64,
) -> std::io::Result<()> {
    let write = |path: &Path, text: String| {
        let mut file = std::fs::File::create(path)?;
        file.write_all(text.as_bytes())?;
        file.flush()
    };
    write(histograms, histogram_table(impacts, names)?)?;
    write(summary, summary_table(impacts, names, step, time)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use dustsim_core::contact::impacts::{KindImpacts, energy_bin_edges, speed_bin_edges};

    /// Rows of a CSV text below its header, split at the commas.
    fn rows(text: &str, header: &[&str]) -> Vec<Vec<String>> {
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some(header.join(",").as_str()));
        lines
            .map(|l| {
                let row: Vec<String> = l.split(',').map(String::from).collect();
                assert_eq!(row.len(), header.len(), "{l}");
                row
            })
            .collect()
    }

    #[test]
    fn the_tables_read_back_to_what_the_statistics_mean() {
        let mut pairs = KindImpacts::default();
        for v in [-0.3, -0.31, -2e-5, -20.0, 0.2] {
            pairs.record(v, 2e-5);
        }
        let mut plate = KindImpacts::default();
        plate.record(-1.0, 3e-5);
        let impacts = ImpactStatistics::from_kinds(vec![pairs.clone(), plate.clone()]);
        let names = kind_names(&["plate".to_string()]);
        let dir = std::env::temp_dir().join(format!("dustsim-impacts-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (h, s) = (dir.join(IMPACTS_FILE), dir.join(IMPACTS_SUMMARY_FILE));
        write_impacts(&h, &s, &impacts, &names, 1200, 0.012).unwrap();
        let histograms = rows(&std::fs::read_to_string(&h).unwrap(), &HISTOGRAM_COLUMNS);
        let summary = rows(&std::fs::read_to_string(&s).unwrap(), &SUMMARY_COLUMNS);
        let _ = std::fs::remove_dir_all(&dir);

        assert_eq!(histograms.len(), 2 * (SPEED_BINS + ENERGY_BINS));
        assert_eq!(summary.len(), 2);
        for (row, (name, kind)) in summary.iter().zip(names.iter().zip([&pairs, &plate])) {
            assert_eq!(&row[0], name);
            let total: u64 = row[1].parse().unwrap();
            assert_eq!(total, kind.new_contacts);
            assert_eq!(row[2].parse::<f64>().unwrap(), kind.speed_sum);
            assert_eq!(row[3].parse::<f64>().unwrap(), kind.energy_sum);
            assert_eq!((row[4].as_str(), row[5].parse().unwrap()), ("1200", 0.012));
            for (quantity, edges) in [
                (SPEED_QUANTITY, speed_bin_edges()),
                (ENERGY_QUANTITY, energy_bin_edges()),
            ] {
                let bins: Vec<&Vec<String>> = histograms
                    .iter()
                    .filter(|r| &r[0] == name && r[1] == quantity)
                    .collect();
                assert_eq!(bins.len(), edges.len() + 1);
                // The counts sum to the kind's new contacts; the bins tile [0, inf) on the
                // edges, in order.
                let counts: u64 = bins.iter().map(|r| r[4].parse::<u64>().unwrap()).sum();
                assert_eq!(counts, total, "{name} {quantity}");
                let low: Vec<f64> = bins.iter().map(|r| r[2].parse().unwrap()).collect();
                let high: Vec<f64> = bins.iter().map(|r| r[3].parse().unwrap()).collect();
                assert_eq!(low[0], 0.0);
                assert_eq!(&low[1..], edges);
                assert_eq!(&high[..edges.len()], edges);
                assert_eq!(high[edges.len()], f64::INFINITY);
            }
        }
        // The pair at 0.3 m/s is in the bin from 0.251 to 0.316 m/s (and so is the one at 0.31).
        let holds = |r: &&Vec<String>, x: f64| {
            r[2].parse::<f64>().unwrap() <= x && x < r[3].parse::<f64>().unwrap()
        };
        let bin = histograms
            .iter()
            .find(|r| r[0] == PAIR_KIND_NAME && r[1] == SPEED_QUANTITY && holds(r, 0.3))
            .unwrap();
        assert!(holds(&bin, 0.31) && !holds(&bin, 0.32) && holds(&bin, 0.252));
        assert_eq!(bin[4], "2");
        // 2e-5 m/s is below the lowest edge, 20 m/s above the highest, 0.2 m/s moving apart
        // counts as speed 0: the underflow bin holds two, the overflow bin one.
        let speed_rows: Vec<&Vec<String>> = histograms
            .iter()
            .filter(|r| r[0] == PAIR_KIND_NAME && r[1] == SPEED_QUANTITY)
            .collect();
        assert_eq!(speed_rows[0][4], "2");
        assert_eq!(speed_rows[SPEED_BINS - 1][4], "1");
        assert_eq!(speed_rows[SPEED_BINS - 1][3], "inf");
        assert!(histogram_table(&impacts, &names[..1]).is_err());
    }
}
