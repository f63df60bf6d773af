//! The dust proxies: new contacts (impacts) per contact type while the drum turns, as rates per
//! particle and second, and the distributions of normal impact speed and impact energy at first
//! touch. The engine counts every new contact by kind (particle-particle, then each wall); here
//! the kinds are sorted into the drum's contact types by the walls' parts.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::drum::FrameMetrics;
use crate::tester::{DrumPart, DrumSpec};

/// The kind name the run gives particle-particle contacts.
pub const PAIR_KIND: &str = "particle-particle";
/// The run's impact histograms (since its start).
pub const IMPACTS_FILE: &str = "impacts.csv";
/// The same when the drum started.
pub const DRUM_START_IMPACTS_FILE: &str = "impacts-at-drum-start.csv";
/// The quantity names of the histograms.
pub const QUANTITIES: [&str; 2] = ["normal_speed_m_per_s", "impact_energy_J"];

/// The contact type of a kind: particle-particle, particle-shell, particle-vane, particle-end
/// wall, or particle-NAME for a wall that is not the drum's.
pub fn contact_type(kind: &str, drum: &DrumSpec) -> String {
    if kind == PAIR_KIND {
        return kind.into();
    }
    match drum.part_of(kind) {
        Some(DrumPart::Shell) => "particle-shell".into(),
        Some(DrumPart::Vanes) => "particle-vane".into(),
        Some(DrumPart::Ends) => "particle-end wall".into(),
        None => format!("particle-{kind}"),
    }
}

/// One histogram row of `impacts.csv`.
#[derive(Debug, Clone, PartialEq)]
struct Row {
    kind: String,
    quantity: String,
    low: f64,
    high: f64,
    count: u64,
}

fn read_rows(path: &Path) -> Result<Vec<Row>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines = text.lines();
    if lines.next() != Some("kind,quantity,bin_low,bin_high,count") {
        return Err(format!("{}: not an impacts table", path.display()));
    }
    lines
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            let bad = || format!("{}: bad row {l}", path.display());
            if c.len() != 5 {
                return Err(bad());
            }
            Ok(Row {
                kind: c[0].into(),
                quantity: c[1].into(),
                low: c[2].parse().map_err(|_| bad())?,
                high: c[3].parse().map_err(|_| bad())?,
                count: c[4].parse().map_err(|_| bad())?,
            })
        })
        .collect()
}

/// The impacts of one contact type while the drum turned.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TypeImpacts {
    /// The contact type.
    pub name: String,
    /// New contacts from the drum's start to the last frame.
    pub new_contacts: u64,
    /// The same per particle and second, 1/s.
    pub rate_per_particle: f64,
    /// Bin edges of the speed histogram, m/s (the finite bins above the smallest edge).
    pub speed_edges: Vec<f64>,
    /// Counts per speed bin.
    pub speed_counts: Vec<u64>,
    /// Bin edges of the energy histogram, J.
    pub energy_edges: Vec<f64>,
    /// Counts per energy bin.
    pub energy_counts: Vec<u64>,
    /// Impacts below the smallest edge (approach speed under 1e-4 m/s, or energy under
    /// 1e-12 J), counted apart.
    pub below_range: u64,
}

/// The collision metrics of a run.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Collisions {
    /// Whether the spectra count only the impacts after the drum started (false: the run has
    /// no histogram from the start, and the spectra count the whole run, the pour included).
    pub spectra_while_turning: bool,
    /// Per contact type.
    pub types: Vec<TypeImpacts>,
}

/// The collision metrics: rates from the frames' new-contact counts, spectra from the run's
/// histograms (less those at the drum's start, when the run wrote them).
pub fn collisions(
    dir: &Path,
    kinds: &[String],
    metrics: &[FrameMetrics],
    particles: usize,
    drum: &DrumSpec,
) -> Collisions {
    let mut out = Collisions::default();
    let start = metrics.iter().position(|m| m.time >= drum.start - 1e-9);
    let (Some(first), Some(last)) = (start.and_then(|k| metrics.get(k)), metrics.last()) else {
        return out;
    };
    let span = last.time - first.time;
    let mut names: Vec<String> = Vec::new();
    for kind in kinds {
        let t = contact_type(kind, drum);
        if !names.contains(&t) {
            names.push(t);
        }
    }
    let final_rows = read_rows(&dir.join(IMPACTS_FILE)).unwrap_or_default();
    let start_rows = read_rows(&dir.join(DRUM_START_IMPACTS_FILE)).ok();
    out.spectra_while_turning = start_rows.is_some();
    for name in names {
        let of_type: Vec<usize> = (0..kinds.len())
            .filter(|&k| contact_type(&kinds[k], drum) == name)
            .collect();
        let count = |m: &FrameMetrics| -> u64 {
            of_type
                .iter()
                .map(|&k| m.impacts.get(k).copied().unwrap_or(0))
                .sum()
        };
        let new_contacts = count(last).saturating_sub(count(first));
        let histogram = |quantity: &str| -> (Vec<f64>, Vec<u64>, u64) {
            let mut edges = Vec::new();
            let mut counts = Vec::new();
            let mut below = 0;
            for row in final_rows
                .iter()
                .filter(|r| r.quantity == quantity && of_type.iter().any(|&k| kinds[k] == r.kind))
            {
                let before = start_rows.as_ref().map_or(0, |rows| {
                    rows.iter()
                        .find(|s| {
                            s.kind == row.kind && s.quantity == row.quantity && s.low == row.low
                        })
                        .map_or(0, |s| s.count)
                });
                let n = row.count.saturating_sub(before);
                if row.low <= 0.0 {
                    below += n;
                    continue;
                }
                if !row.high.is_finite() {
                    continue;
                }
                match edges.iter().position(|&e| e == row.low) {
                    Some(i) if i < counts.len() => counts[i] += n,
                    _ => {
                        if edges.is_empty() {
                            edges.push(row.low);
                        }
                        edges.push(row.high);
                        counts.push(n);
                    }
                }
            }
            (edges, counts, below)
        };
        let (speed_edges, speed_counts, below) = histogram(QUANTITIES[0]);
        let (energy_edges, energy_counts, _) = histogram(QUANTITIES[1]);
        out.types.push(TypeImpacts {
            name,
            new_contacts,
            rate_per_particle: if span > 0.0 && particles > 0 {
                new_contacts as f64 / (particles as f64 * span)
            } else {
                f64::NAN
            },
            speed_edges,
            speed_counts,
            energy_edges,
            energy_counts,
            below_range: below,
        });
    }
    out
}
