//! Plots as PNG pictures: line plots of time series ([`LinePlot`]) and histograms over a
//! logarithmic x axis ([`Histogram`]: impact speed or energy spectra given as bin edges and
//! counts, one series per kind), with axes, tick labels, axis titles with their units and a
//! legend. Drawn with plotters into an [`Image`]; text in the font bundled with the crate.
//!
//! Values are in SI units, as the axes' units say; sizes in pixels.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::numbers::significant;
use crate::raster::{Image, PictureError, WHITE};
use crate::render::group_colour;
use crate::text::{FAMILY, register_with_plotters};

/// An axis: what it shows and in which unit.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Axis {
    /// The quantity ("time", "impact speed").
    pub name: String,
    /// Its unit ("s", "m/s"; empty for a pure number or a count).
    pub unit: String,
}

impl Axis {
    /// An axis of `name` in `unit`.
    pub fn new(name: impl Into<String>, unit: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            unit: unit.into(),
        }
    }

    /// The axis title: "name (unit)", or the name alone without a unit.
    pub fn title(&self) -> String {
        if self.unit.is_empty() {
            self.name.clone()
        } else {
            format!("{} ({})", self.name, self.unit)
        }
    }
}

/// One line of a [`LinePlot`]: its legend name and its points (x, y); points that are not
/// finite are left out.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// The legend's name of the line.
    pub name: String,
    /// The points, in order along the line.
    pub points: Vec<(f64, f64)>,
}

/// A line plot of one or more series (time series of energies, holdups, angles...).
#[derive(Debug, Clone, PartialEq)]
pub struct LinePlot {
    /// The title above the plot.
    pub title: String,
    /// The x axis.
    pub x: Axis,
    /// The y axis.
    pub y: Axis,
    /// The lines, each in its own colour.
    pub series: Vec<Series>,
    /// Width of the picture, pixels.
    pub width: u32,
    /// Height of the picture, pixels.
    pub height: u32,
}

/// Default size of a plot, pixels.
const DEFAULT_SIZE: (u32, u32) = (900, 560);

impl LinePlot {
    /// An empty plot of `title` over axes `x` and `y`, 900 x 560 pixels.
    pub fn new(title: impl Into<String>, x: Axis, y: Axis) -> Self {
        Self {
            title: title.into(),
            x,
            y,
            series: Vec::new(),
            width: DEFAULT_SIZE.0,
            height: DEFAULT_SIZE.1,
        }
    }

    /// The plot with one more line.
    pub fn series(
        mut self,
        name: impl Into<String>,
        points: impl IntoIterator<Item = (f64, f64)>,
    ) -> Self {
        self.series.push(Series {
            name: name.into(),
            points: points.into_iter().collect(),
        });
        self
    }

    /// The plot at `width` x `height` pixels.
    pub fn size(mut self, width: u32, height: u32) -> Self {
        self.width = width;
        self.height = height;
        self
    }

    /// The plot as a picture.
    pub fn render(&self) -> Result<Image, PictureError> {
        let finite = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite();
        let points = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().filter(finite));
        let (x0, x1, y0, y1) = points.fold(
            (
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ),
            |(a, b, c, d), p| (a.min(p.0), b.max(p.0), c.min(p.1), d.max(p.1)),
        );
        // Without a point (a run too short for what the plot shows) the axes are drawn empty,
        // the title saying so.
        let empty = !(x0.is_finite() && y0.is_finite());
        let (x0, x1, y0, y1) = if empty {
            (0.0, 1.0, 0.0, 1.0)
        } else {
            (x0, x1, y0, y1)
        };
        let title = if empty {
            format!("{} (no data)", self.title)
        } else {
            self.title.clone()
        };
        let (x0, x1) = widen(x0, x1, 0.0);
        let (y0, y1) = widen(y0, y1, 0.05);
        draw(self.width, self.height, |root, fs| {
            let mut chart = ChartBuilder::on(root)
                .caption(&title, (FAMILY, 1.25 * fs))
                .margin((0.9 * fs) as i32)
                .x_label_area_size((3.2 * fs) as i32)
                .y_label_area_size((4.8 * fs) as i32)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(drawing)?;
            chart
                .configure_mesh()
                .x_desc(self.x.title())
                .y_desc(self.y.title())
                .label_style((FAMILY, 0.85 * fs))
                .axis_desc_style((FAMILY, fs))
                .x_label_formatter(&|v| significant(*v, 4))
                .y_label_formatter(&|v| significant(*v, 4))
                .bold_line_style(RGBColor(225, 225, 225))
                .light_line_style(RGBColor(243, 243, 243))
                .max_light_lines(4)
                .draw()
                .map_err(drawing)?;
            for (i, s) in self.series.iter().enumerate() {
                let colour = rgb(group_colour(i));
                let style = colour.stroke_width(2);
                chart
                    .draw_series(LineSeries::new(
                        s.points.iter().filter(finite).copied(),
                        style,
                    ))
                    .map_err(drawing)?
                    .label(s.name.clone())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(3))
                    });
            }
            legend(&mut chart, fs, self.series.len())
        })
    }

    /// Writes the plot as a PNG file.
    pub fn save(&self, path: &Path) -> Result<(), PictureError> {
        self.render()?.save_png(path)
    }
}

/// One kind of a [`Histogram`]: its legend name, its bin edges (increasing, positive: the x axis
/// is logarithmic) and the count (or any weight) in each bin (one fewer than the edges).
#[derive(Debug, Clone, PartialEq)]
pub struct HistogramSeries {
    /// The legend's name of the kind.
    pub name: String,
    /// Bin edges, in the x axis's unit.
    pub edges: Vec<f64>,
    /// Counts per bin.
    pub counts: Vec<f64>,
}

/// A histogram over a logarithmic x axis, several kinds overlaid as outlined, lightly filled
/// steps (impact speed or energy spectra by kind of contact).
#[derive(Debug, Clone, PartialEq)]
pub struct Histogram {
    /// The title above the plot.
    pub title: String,
    /// The x axis (logarithmic).
    pub x: Axis,
    /// The y axis (linear, from zero).
    pub y: Axis,
    /// The kinds, each in its own colour.
    pub series: Vec<HistogramSeries>,
    /// Width of the picture, pixels.
    pub width: u32,
    /// Height of the picture, pixels.
    pub height: u32,
}

impl Histogram {
    /// An empty histogram of `title` over axes `x` (logarithmic) and `y`, 900 x 560 pixels.
    pub fn new(title: impl Into<String>, x: Axis, y: Axis) -> Self {
        Self {
            title: title.into(),
            x,
            y,
            series: Vec::new(),
            width: DEFAULT_SIZE.0,
            height: DEFAULT_SIZE.1,
        }
    }

    /// The histogram with one more kind: `edges` (one more than `counts`) and `counts`.
    pub fn series(mut self, name: impl Into<String>, edges: &[f64], counts: &[f64]) -> Self {
        self.series.push(HistogramSeries {
            name: name.into(),
            edges: edges.to_vec(),
            counts: counts.to_vec(),
        });
        self
    }

    /// The histogram at `width` x `height` pixels.
    pub fn size(mut self, width: u32, height: u32) -> Self {
        self.width = width;
        self.height = height;
        self
    }

    fn check(&self) -> Result<(), PictureError> {
        let invalid = |what: String| Err(PictureError::Invalid(format!("{}: {what}", self.title)));
        if self.series.is_empty() {
            return invalid("no series to plot".into());
        }
        for s in &self.series {
            if s.edges.len() != s.counts.len() + 1 || s.counts.is_empty() {
                return invalid(format!(
                    "{} has {} edges for {} bins",
                    s.name,
                    s.edges.len(),
                    s.counts.len()
                ));
            }
            if s.edges.iter().any(|e| !(e.is_finite() && *e > 0.0))
                || s.edges.windows(2).any(|w| w[1] <= w[0])
            {
                return invalid(format!(
                    "{}'s bin edges must be positive and increasing (the x axis is logarithmic)",
                    s.name
                ));
            }
            if s.counts.iter().any(|c| !(c.is_finite() && *c >= 0.0)) {
                return invalid(format!(
                    "{}'s counts must be finite and not negative",
                    s.name
                ));
            }
        }
        Ok(())
    }

    /// The histogram as a picture.
    pub fn render(&self) -> Result<Image, PictureError> {
        self.check()?;
        let edges = self.series.iter().flat_map(|s| s.edges.iter().copied());
        let x0 = edges.clone().fold(f64::INFINITY, f64::min);
        let x1 = edges.fold(f64::NEG_INFINITY, f64::max);
        let top = self
            .series
            .iter()
            .flat_map(|s| s.counts.iter().copied())
            .fold(0.0, f64::max);
        let top = if top > 0.0 { 1.08 * top } else { 1.0 };
        draw(self.width, self.height, |root, fs| {
            let mut chart = ChartBuilder::on(root)
                .caption(&self.title, (FAMILY, 1.25 * fs))
                .margin((0.9 * fs) as i32)
                .x_label_area_size((3.2 * fs) as i32)
                .y_label_area_size((4.8 * fs) as i32)
                .build_cartesian_2d((x0..x1).log_scale(), 0.0..top)
                .map_err(drawing)?;
            chart
                .configure_mesh()
                .x_desc(self.x.title())
                .y_desc(self.y.title())
                .label_style((FAMILY, 0.85 * fs))
                .axis_desc_style((FAMILY, fs))
                .x_label_formatter(&|v| significant(*v, 3))
                .y_label_formatter(&|v| significant(*v, 4))
                .bold_line_style(RGBColor(225, 225, 225))
                .light_line_style(RGBColor(243, 243, 243))
                .max_light_lines(4)
                .draw()
                .map_err(drawing)?;
            for (i, s) in self.series.iter().enumerate() {
                let colour = rgb(group_colour(i));
                chart
                    .draw_series(s.counts.iter().enumerate().map(|(k, c)| {
                        Rectangle::new([(s.edges[k], 0.0), (s.edges[k + 1], *c)], {
                            colour.mix(0.15).filled()
                        })
                    }))
                    .map_err(drawing)?;
                let mut outline = vec![(s.edges[0], 0.0)];
                for (k, c) in s.counts.iter().enumerate() {
                    outline.push((s.edges[k], *c));
                    outline.push((s.edges[k + 1], *c));
                }
                outline.push((s.edges[s.counts.len()], 0.0));
                chart
                    .draw_series(LineSeries::new(outline, colour.stroke_width(2)))
                    .map_err(drawing)?
                    .label(s.name.clone())
                    .legend(move |(x, y)| {
                        Rectangle::new([(x, y - 6), (x + 22, y + 6)], colour.mix(0.5).filled())
                    });
            }
            legend(&mut chart, fs, self.series.len())
        })
    }

    /// Writes the histogram as a PNG file.
    pub fn save(&self, path: &Path) -> Result<(), PictureError> {
        self.render()?.save_png(path)
    }
}

/// `lo..hi` widened by `pad` of its span on each side, and to a non-empty range.
fn widen(lo: f64, hi: f64, pad: f64) -> (f64, f64) {
    if hi > lo {
        let p = pad * (hi - lo);
        (lo - p, hi + p)
    } else {
        let p = if lo != 0.0 { 0.05 * lo.abs() } else { 0.5 };
        (lo - p, hi + p)
    }
}

fn rgb(c: [u8; 3]) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

fn drawing(e: impl std::fmt::Display) -> PictureError {
    PictureError::Drawing(e.to_string())
}

/// A white picture of `width` x `height` drawn by `f` (given the drawing area and the font
/// size in pixels).
pub(crate) fn draw(
    width: u32,
    height: u32,
    f: impl FnOnce(&DrawingArea<BitMapBackend, Shift>, f64) -> Result<(), PictureError>,
) -> Result<Image, PictureError> {
    if width < 100 || height < 80 {
        return Err(PictureError::Invalid(format!(
            "a plot of {width} x {height} pixels is too small (at least 100 x 80)"
        )));
    }
    register_with_plotters();
    let mut image = Image::new(width, height, WHITE);
    let fs = (width.min(2 * height) as f64 / 50.0).clamp(11.0, 30.0);
    {
        let root =
            BitMapBackend::with_buffer(image.data_mut(), (width, height)).into_drawing_area();
        f(&root, fs)?;
        root.present().map_err(drawing)?;
    }
    Ok(image)
}

/// The legend in the upper right corner, when there is a series to name.
fn legend<'a, X, Y>(
    chart: &mut ChartContext<'a, BitMapBackend<'a>, Cartesian2d<X, Y>>,
    fs: f64,
    series: usize,
) -> Result<(), PictureError>
where
    X: Ranged,
    Y: Ranged,
{
    if series == 0 {
        return Ok(());
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .margin((0.6 * fs) as i32)
        .background_style(WHITE_RGB.mix(0.9))
        .border_style(RGBColor(150, 150, 150))
        .label_font((FAMILY, 0.85 * fs))
        .draw()
        .map_err(drawing)
}

/// White for plotters.
const WHITE_RGB: RGBColor = RGBColor(255, 255, 255);

#[cfg(test)]
mod tests {
    use super::*;

    fn out(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("dustsim-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    /// Pixels of the image that are neither white nor grey (the series' colours).
    fn coloured(image: &Image) -> usize {
        image
            .data()
            .chunks_exact(3)
            .filter(|p| p.iter().max().unwrap() - p.iter().min().unwrap() > 40)
            .count()
    }

    #[test]
    fn a_line_plot_is_a_png_of_its_size_with_its_lines() {
        let t: Vec<f64> = (0..200).map(|k| k as f64 * 0.05).collect();
        let plot = LinePlot::new(
            "Kinetic energy",
            Axis::new("time", "s"),
            Axis::new("energy", "J"),
        )
        .series("translation", t.iter().map(|t| (*t, 1e-3 * t.sin().abs())))
        .series(
            "rotation",
            t.iter().map(|t| (*t, 2e-4 * (0.5 * t).cos().abs())),
        )
        .size(640, 400);
        let path = out("line.png");
        plot.save(&path).unwrap();
        let image = Image::read_png(&path).unwrap();
        assert_eq!((image.width(), image.height()), (640, 400));
        assert!(
            image.count_not(WHITE) > 640 * 400 / 50,
            "text, axes and lines"
        );
        assert!(
            coloured(&image) > 500,
            "{} coloured pixels",
            coloured(&image)
        );
        // No data: empty axes, titled so, still a picture.
        let empty = LinePlot::new("empty", Axis::new("t", "s"), Axis::new("y", ""))
            .series("nothing", [(f64::NAN, 1.0)])
            .render()
            .unwrap();
        assert!(empty.count_not(WHITE) > 500);
        std::fs::remove_file(&path).unwrap();
    }

    #[test]
    fn a_histogram_over_a_log_axis_is_a_png_of_its_size() {
        let edges: Vec<f64> = (0..=30)
            .map(|k| 1e-3 * 10f64.powf(k as f64 / 10.0))
            .collect();
        let counts: Vec<f64> = (0..30)
            .map(|k| (-(k as f64 - 15.0).powi(2) / 20.0).exp() * 100.0)
            .collect();
        let wall: Vec<f64> = counts.iter().rev().map(|c| 0.5 * c).collect();
        let plot = Histogram::new(
            "Impact speeds",
            Axis::new("impact speed", "m/s"),
            Axis::new("impacts", ""),
        )
        .series("particle-particle", &edges, &counts)
        .series("particle-wall", &edges, &wall);
        let path = out("histogram.png");
        plot.save(&path).unwrap();
        let image = Image::read_png(&path).unwrap();
        assert_eq!((image.width(), image.height()), DEFAULT_SIZE);
        assert!(
            coloured(&image) > 2000,
            "{} coloured pixels",
            coloured(&image)
        );
        let bad = Histogram::new("bad", Axis::new("v", "m/s"), Axis::new("n", ""));
        assert!(
            bad.clone()
                .series("zero edge", &[0.0, 1.0], &[1.0])
                .render()
                .is_err()
        );
        assert!(
            bad.series("short", &[1.0, 2.0], &[1.0, 2.0])
                .render()
                .is_err()
        );
        std::fs::remove_file(&path).unwrap();
    }
}
