//! The pictures and plots of a drum run, under `analysis/`: the drum rendered along its axis
//! and from above at chosen times (coloured by speed and by starting location), a contact
//! sheet of them, and a plot of every metric over time.

use std::path::{Path, PathBuf};

use crate::analyse::DrumAnalysis;
use crate::frames::Frame;
use crate::numbers::finite_range;
use crate::plot::{Axis, Histogram, LinePlot};
use crate::raster::PictureError;
use crate::render::{Colouring, RenderOptions, Scene, SheetRow, View, contact_sheet, render};
use crate::tester::DrumSpec;
use glam::DVec3;

/// The times (s after the drum's start) at which the pictures are drawn by default: the start,
/// the paper's 2, 5, 15, 30 and 60 s, within the run.
pub const DEFAULT_PICTURE_TIMES: [f64; 6] = [0.0, 2.0, 5.0, 15.0, 30.0, 60.0];

/// The plots written, relative to the run folder.
pub const PLOT_FILES: [&str; 9] = [
    "analysis/holdup.png",
    "analysis/discharge.png",
    "analysis/coverage.png",
    "analysis/axial.png",
    "analysis/bed.png",
    "analysis/in-flight.png",
    "analysis/drive.png",
    "analysis/impact-speed.png",
    "analysis/impact-energy.png",
];

/// The index of the frame nearest each time (s after the drum's start) that lies within the
/// frames, without repeats.
pub fn picture_frames(analysis: &DrumAnalysis, times: &[f64]) -> Vec<usize> {
    let start = analysis.drum.start;
    let frames = &analysis.metrics;
    let mut out: Vec<usize> = Vec::new();
    let last = frames.last().map_or(0.0, |f| f.time);
    for &t in times {
        let at = start + t;
        if frames.is_empty() || at > last + 1e-9 || at < frames[0].time - 1e-9 {
            continue;
        }
        let k = frames
            .iter()
            .enumerate()
            .min_by(|a, b| (a.1.time - at).abs().total_cmp(&(b.1.time - at).abs()))
            .map(|(k, _)| k)
            .unwrap();
        if !out.contains(&k) {
            out.push(k);
        }
    }
    out
}

/// The picture files of the frames at `times` (s), relative to the run folder: per frame the
/// axial and the top view by speed and the axial view by group, then the contact sheet.
pub fn picture_files(times: &[f64]) -> Vec<String> {
    let mut out = Vec::new();
    for &t in times {
        for kind in ["axial-speed", "top-speed", "axial-group"] {
            out.push(format!("analysis/pictures/{kind}-t{t:07.2}s.png"));
        }
    }
    if !times.is_empty() {
        out.push("analysis/pictures/sheet.png".into());
    }
    out
}

/// A field of the bodies a picture can be coloured by (besides speed and starting location).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Field {
    /// The angular speed of each body, rad/s (from frames that record it).
    Spin,
    /// The height of each body's centre above the drum's lowest line, m (along `-down`).
    Height,
    /// The position of each body's centre along the drum's axis from its inlet end, m.
    Axial,
}

impl Field {
    /// Every field, for listings.
    pub const ALL: [Field; 3] = [Field::Spin, Field::Height, Field::Axial];

    /// Its name on the command line and in file names.
    pub fn name(self) -> &'static str {
        match self {
            Field::Spin => "spin",
            Field::Height => "height",
            Field::Axial => "axial",
        }
    }

    /// The field by its name.
    pub fn from_name(name: &str) -> Option<Field> {
        Field::ALL.into_iter().find(|f| f.name() == name)
    }

    /// What the colour bar says: (quantity, unit).
    pub fn label(self) -> (&'static str, &'static str) {
        match self {
            Field::Spin => ("angular speed", "rad/s"),
            Field::Height => ("height above the drum's bottom", "m"),
            Field::Axial => ("distance along the axis", "m"),
        }
    }

    /// The field's value for every body of `frame` in `drum` (NaN for a removed body).
    pub fn values(self, drum: &DrumSpec, frame: &Frame) -> Vec<f64> {
        let origin = DVec3::from_array(drum.origin);
        let axis = drum.axis();
        let down = DVec3::from_array(drum.down).normalize_or_zero();
        (0..frame.position.len())
            .map(|b| {
                let x = frame.position[b] - origin;
                match self {
                    Field::Spin => frame
                        .angular_velocity
                        .get(b)
                        .map_or(f64::NAN, |w| w.length()),
                    Field::Height => drum.radius + x.dot(-down),
                    Field::Axial => x.dot(axis),
                }
            })
            .collect()
    }
}

/// The pictures of the frames at `times` (s) coloured by `field`, relative to the run folder.
pub fn field_picture_files(times: &[f64], field: Field) -> Vec<String> {
    times
        .iter()
        .map(|t| format!("analysis/pictures/axial-{}-t{t:07.2}s.png", field.name()))
        .collect()
}

fn make_dir(path: &Path) -> Result<(), PictureError> {
    std::fs::create_dir_all(path).map_err(|source| PictureError::Io {
        path: path.display().to_string(),
        source,
    })
}

fn degrees(x: f64) -> f64 {
    x.to_degrees()
}

impl DrumAnalysis {
    /// Writes the plots of the metrics over time ([`PLOT_FILES`]).
    pub fn write_plots(&self, dir: &Path) -> Result<Vec<PathBuf>, PictureError> {
        make_dir(&dir.join("analysis"))?;
        let since = |t: f64| t - self.drum.start;
        let time = || Axis::new("time since the drum started", "s");
        let m = &self.metrics;
        let written = std::cell::RefCell::new(Vec::new());
        let save = |plot: LinePlot, name: &str| -> Result<(), PictureError> {
            let path = dir.join(name);
            plot.save(&path)?;
            written.borrow_mut().push(path);
            Ok(())
        };
        let save_path = |path: PathBuf| written.borrow_mut().push(path);

        // Holdup against the vane's angle, one line per complete passage (the first eight).
        let mut holdup = LinePlot::new(
            "Vane holdup against the vane's angle (from the bottom, in the direction of rotation)",
            Axis::new("vane angle", "deg"),
            Axis::new("holdup", "g"),
        );
        for p in self.passages.iter().take(8) {
            let tau = std::f64::consts::TAU;
            let points = m.iter().filter_map(|f| {
                let a = self.drum.vane_angles[p.vane] + f.drum_angle - p.turn as f64 * tau;
                (a >= 0.0 && a < tau).then(|| (a.to_degrees(), 1e3 * f.holdup[p.vane].mass))
            });
            holdup = holdup.series(format!("vane {} turn {}", p.vane, p.turn), points);
        }
        if self.passages.is_empty() {
            // No complete passage yet: every vane's holdup over the whole run.
            for k in 0..self.drum.vane_angles.len() {
                holdup = holdup.series(
                    format!("vane {k}"),
                    m.iter()
                        .map(|f| (degrees(f.holdup[k].angle), 1e3 * f.holdup[k].mass)),
                );
            }
        }
        save(holdup, PLOT_FILES[0])?;

        let discharge = LinePlot::new(
            "Where each vane passage discharges",
            time(),
            Axis::new("vane angle", "deg"),
        )
        .series(
            "discharge starts",
            self.passages
                .iter()
                .map(|p| (since(p.start_time), p.start_angle)),
        )
        .series(
            "vane empty",
            self.passages
                .iter()
                .map(|p| (since(p.empty_time), p.empty_angle)),
        );
        save(discharge, PLOT_FILES[1])?;

        let coverage = LinePlot::new(
            "Coverage of the drum's length",
            time(),
            Axis::new("share of the bins holding particles", "%"),
        )
        .series(
            "coverage",
            m.iter().map(|f| (since(f.time), 100.0 * f.axial.coverage)),
        );
        save(coverage, PLOT_FILES[2])?;

        let axial = LinePlot::new(
            "The sample along the drum",
            time(),
            Axis::new("axial position from the front end", "mm"),
        )
        .series(
            "mean",
            m.iter().map(|f| (since(f.time), 1e3 * f.axial.mean)),
        )
        .series(
            "standard deviation",
            m.iter().map(|f| (since(f.time), 1e3 * f.axial.std_dev)),
        );
        save(axial, PLOT_FILES[3])?;

        let bed = LinePlot::new("The bed", time(), Axis::new("angle", "deg"))
            .series(
                "centre of mass from the bottom",
                m.iter()
                    .map(|f| (since(f.time), degrees(f.bed.centre_angle))),
            )
            .series(
                "free surface against the horizontal",
                m.iter()
                    .map(|f| (since(f.time), degrees(f.bed.surface_angle))),
            );
        save(bed, PLOT_FILES[4])?;

        let flight = LinePlot::new(
            "Particles in flight",
            time(),
            Axis::new("share of the particles", "%"),
        )
        .series(
            "in flight",
            m.iter().map(|f| (since(f.time), 100.0 * f.bed.in_flight)),
        );
        save(flight, PLOT_FILES[5])?;

        let d = &self.drive;
        let drive = LinePlot::new(
            "The drive: torque on the sample about the axis",
            time(),
            Axis::new("drive torque", "mN m"),
        )
        .series(
            "torque",
            d.time
                .iter()
                .zip(&d.torque)
                .map(|(&t, &q)| (since(t), 1e3 * q)),
        );
        save(drive, PLOT_FILES[6])?;

        let while_turning = if self.collisions.spectra_while_turning {
            "while the drum turns"
        } else {
            "over the whole run"
        };
        for (k, (what, axis, unit)) in [
            (
                "Normal impact speed at first touch",
                "normal impact speed",
                "m/s",
            ),
            ("Impact energy at first touch", "impact energy", "J"),
        ]
        .into_iter()
        .enumerate()
        {
            let mut h = Histogram::new(
                format!("{what}, {while_turning}"),
                Axis::new(axis, unit),
                Axis::new("new contacts", ""),
            );
            for c in &self.collisions.types {
                let (edges, counts) = if k == 0 {
                    (&c.speed_edges, &c.speed_counts)
                } else {
                    (&c.energy_edges, &c.energy_counts)
                };
                if counts.iter().any(|&n| n > 0) {
                    let counts: Vec<f64> = counts.iter().map(|&n| n as f64).collect();
                    h = h.series(c.name.clone(), edges, &counts);
                }
            }
            if h.save(&dir.join(PLOT_FILES[7 + k])).is_err() {
                // No impact yet: empty axes.
                save(
                    LinePlot::new(
                        format!("{what}, {while_turning}"),
                        Axis::new(axis, unit),
                        Axis::new("new contacts", ""),
                    ),
                    PLOT_FILES[7 + k],
                )?;
            } else {
                save_path(dir.join(PLOT_FILES[7 + k]));
            }
        }
        Ok(written.into_inner())
    }

    /// Renders `frames` (those [`picture_frames`] chose, read from the run) into the files of
    /// [`picture_files`].
    pub fn write_pictures(
        &self,
        dir: &Path,
        frames: &[Frame],
    ) -> Result<Vec<PathBuf>, PictureError> {
        let times: Vec<f64> = frames.iter().map(|f| f.time).collect();
        let files = picture_files(&times);
        let chosen: Vec<usize> = (0..frames.len()).collect();
        if chosen.is_empty() {
            return Ok(Vec::new());
        }
        make_dir(&dir.join("analysis/pictures"))?;
        let mut written = Vec::new();
        // One speed scale for every picture of the run.
        let fastest = chosen
            .iter()
            .flat_map(|&k| frames[k].velocity.iter().map(|v| v.length()))
            .fold(0.0, f64::max)
            .max(1e-3);
        let options = |view: View, colouring: Colouring| RenderOptions {
            view,
            colouring,
            range: Some((0.0, fastest)),
            diameter_px: 600,
            ..RenderOptions::default()
        };
        let mut names = files.iter();
        for &k in &chosen {
            let scene = Scene::new(&self.header, &self.drum, &frames[k]);
            for (view, colouring) in [
                (View::Axial, Colouring::Speed),
                (View::Top, Colouring::Speed),
                (View::Axial, Colouring::Group),
            ] {
                let path = dir.join(names.next().expect("a name per picture"));
                render(&scene, &options(view, colouring))?.save_png(&path)?;
                written.push(path);
            }
        }
        let labels: Vec<String> = chosen
            .iter()
            .map(|&k| {
                let turning = (frames[k].time - self.drum.start).max(0.0);
                format!("t = {:.1} s ({turning:.1} s turning)", frames[k].time)
            })
            .collect();
        // The paper's figures: the drum along its axis at each time.
        let rows = [SheetRow {
            label: "along the axis".into(),
            scenes: chosen
                .iter()
                .map(|&k| Scene::new(&self.header, &self.drum, &frames[k]))
                .collect(),
        }];
        let sheet = contact_sheet(
            &rows,
            &labels,
            &RenderOptions {
                diameter_px: 300,
                annotations: false,
                ..options(View::Axial, Colouring::Speed)
            },
        )?;
        let path = dir.join(names.next().expect("the sheet's name"));
        sheet.save_png(&path)?;
        written.push(path);
        Ok(written)
    }

    /// Renders `frames` along the axis coloured by `field` into [`field_picture_files`]
    /// (one colour scale for all of them: the field's range over the frames).
    pub fn write_field_pictures(
        &self,
        dir: &Path,
        frames: &[Frame],
        field: Field,
    ) -> Result<Vec<PathBuf>, PictureError> {
        if field == Field::Spin && !self.header.angular_velocity {
            return Err(PictureError::Invalid(
                "the run's frames.bin does not record angular velocities (written by an older dustsim): no spin to colour by".into(),
            ));
        }
        let times: Vec<f64> = frames.iter().map(|f| f.time).collect();
        let values: Vec<Vec<f64>> = frames.iter().map(|f| field.values(&self.drum, f)).collect();
        let Some((lo, hi)) = finite_range(values.iter().flatten().copied()) else {
            return Err(PictureError::Invalid(format!(
                "no body has a {} in these frames",
                field.label().0
            )));
        };
        make_dir(&dir.join("analysis/pictures"))?;
        let (name, unit) = field.label();
        let options = RenderOptions {
            view: View::Axial,
            colouring: Colouring::Scalar {
                name: name.into(),
                unit: unit.into(),
            },
            range: Some((lo, hi.max(lo + 1e-12))),
            diameter_px: 600,
            ..RenderOptions::default()
        };
        let mut written = Vec::new();
        for ((frame, v), file) in frames
            .iter()
            .zip(&values)
            .zip(field_picture_files(&times, field))
        {
            let scene = Scene::new(&self.header, &self.drum, frame).with_values(v);
            let path = dir.join(file);
            render(&scene, &options)?.save_png(&path)?;
            written.push(path);
        }
        Ok(written)
    }
}

#[cfg(test)]
mod field_tests {
    use super::*;
    use crate::drum::tests::en15051;

    #[test]
    fn the_fields_are_spin_height_above_the_bottom_and_distance_along_the_axis() {
        let drum = en15051();
        let frame = Frame {
            position: vec![DVec3::new(0.05, 0.0, -0.15), DVec3::new(0.2, 0.03, 0.1)],
            angular_velocity: vec![DVec3::new(0.0, 3.0, 4.0), DVec3::ZERO],
            ..Frame::default()
        };
        assert_eq!(Field::Spin.values(&drum, &frame), vec![5.0, 0.0]);
        // Down is -z, the radius 0.15 m: the bottom line is at z = -0.15.
        let h = Field::Height.values(&drum, &frame);
        assert!(h[0].abs() < 1e-15 && (h[1] - 0.25).abs() < 1e-15, "{h:?}");
        assert_eq!(Field::Axial.values(&drum, &frame), vec![0.05, 0.2]);
        // Frames without angular velocities: no spin.
        let old = Frame {
            angular_velocity: Vec::new(),
            ..frame
        };
        assert!(Field::Spin.values(&drum, &old).iter().all(|v| v.is_nan()));
        assert_eq!(Field::from_name("height"), Some(Field::Height));
        assert_eq!(Field::from_name("colour"), None);
    }
}
