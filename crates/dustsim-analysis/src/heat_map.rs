//! A heat map of a value over a grid of two parameters (the source paper's Figure 4: the angle
//! of repose over static and rolling friction): each grid point a cell coloured on the viridis
//! map with its value written in it, contour lines at round levels (marching squares over the
//! grid points, linear interpolation along the cell edges), a colour bar with the value's name
//! and unit.

use std::path::Path;

use plotters::prelude::*;

use crate::numbers::{finite_range, significant, ticks};
use crate::plot::{Axis, draw};
use crate::raster::{Image, PictureError};
use crate::render::viridis;
use crate::text::FAMILY;

/// A heat map over a grid `xs` x `ys` (each increasing); `values[j][i]` is the value at
/// (`xs[i]`, `ys[j]`), NaN where missing.
#[derive(Debug, Clone, PartialEq)]
pub struct HeatMap {
    /// The title above the map.
    pub title: String,
    /// The x axis.
    pub x: Axis,
    /// The y axis.
    pub y: Axis,
    /// The value shown by colour.
    pub value: Axis,
    /// The grid's x coordinates.
    pub xs: Vec<f64>,
    /// The grid's y coordinates.
    pub ys: Vec<f64>,
    /// The values, row by row (one row per y).
    pub values: Vec<Vec<f64>>,
    /// Width of the picture, pixels.
    pub width: u32,
    /// Height of the picture, pixels.
    pub height: u32,
}

/// The segments of the contour at `level` through the grid (marching squares): each a pair of
/// points in the grid's coordinates. A cell with a missing corner has none; a saddle cell is
/// resolved by the mean of its corners.
pub fn contour(xs: &[f64], ys: &[f64], values: &[Vec<f64>], level: f64) -> Vec<[(f64, f64); 2]> {
    let mut out = Vec::new();
    for j in 0..ys.len().saturating_sub(1) {
        for i in 0..xs.len().saturating_sub(1) {
            // Corners anticlockwise from the lower left, and the edges between them.
            let c = [
                (xs[i], ys[j], values[j][i]),
                (xs[i + 1], ys[j], values[j][i + 1]),
                (xs[i + 1], ys[j + 1], values[j + 1][i + 1]),
                (xs[i], ys[j + 1], values[j + 1][i]),
            ];
            if c.iter().any(|p| !p.2.is_finite()) {
                continue;
            }
            let mut cuts = Vec::new();
            for e in 0..4 {
                let (a, b) = (c[e], c[(e + 1) % 4]);
                let (da, db) = (a.2 - level, b.2 - level);
                if (da < 0.0) != (db < 0.0) {
                    let t = da / (da - db);
                    cuts.push((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)));
                }
            }
            match cuts.len() {
                2 => out.push([cuts[0], cuts[1]]),
                4 => {
                    // Edges 0..4 cut in order; pair them so that the centre's side is kept.
                    let centre = c.iter().map(|p| p.2).sum::<f64>() / 4.0;
                    let low_first = (c[0].2 < level) == (centre < level);
                    if low_first {
                        out.push([cuts[0], cuts[1]]);
                        out.push([cuts[2], cuts[3]]);
                    } else {
                        out.push([cuts[3], cuts[0]]);
                        out.push([cuts[1], cuts[2]]);
                    }
                }
                _ => {}
            }
        }
    }
    out
}

fn drawing(e: impl std::fmt::Display) -> PictureError {
    PictureError::Drawing(e.to_string())
}

/// The cell edges of grid coordinates `g`: midpoints between neighbours, the ends half a
/// spacing out (a single coordinate gets a cell of 10 % of itself, or 1, around it).
fn edges(g: &[f64]) -> Vec<f64> {
    if g.len() == 1 {
        let h = if g[0] != 0.0 { 0.1 * g[0].abs() } else { 1.0 };
        return vec![g[0] - h / 2.0, g[0] + h / 2.0];
    }
    let mut e = vec![g[0] - (g[1] - g[0]) / 2.0];
    e.extend(g.windows(2).map(|w| (w[0] + w[1]) / 2.0));
    let n = g.len();
    e.push(g[n - 1] + (g[n - 1] - g[n - 2]) / 2.0);
    e
}

impl HeatMap {
    /// A heat map of `values` over the grid `xs` x `ys`, 900 x 620 pixels.
    pub fn new(
        title: impl Into<String>,
        (x, y, value): (Axis, Axis, Axis),
        xs: Vec<f64>,
        ys: Vec<f64>,
        values: Vec<Vec<f64>>,
    ) -> Self {
        Self {
            title: title.into(),
            x,
            y,
            value,
            xs,
            ys,
            values,
            width: 900,
            height: 620,
        }
    }

    fn check(&self) -> Result<(), PictureError> {
        let bad = |what: &str| Err(PictureError::Invalid(format!("{}: {what}", self.title)));
        if self.xs.is_empty() || self.ys.is_empty() {
            return bad("an empty grid");
        }
        if self.values.len() != self.ys.len()
            || self.values.iter().any(|r| r.len() != self.xs.len())
        {
            return bad("the values do not match the grid");
        }
        let increasing =
            |g: &[f64]| g.iter().all(|v| v.is_finite()) && g.windows(2).all(|w| w[1] > w[0]);
        if !increasing(&self.xs) || !increasing(&self.ys) {
            return bad("grid coordinates must be finite and increasing");
        }
        Ok(())
    }

    /// The range of the finite values (a non-empty one).
    fn range(&self) -> (f64, f64) {
        match finite_range(self.values.iter().flatten().copied()) {
            None => (0.0, 1.0),
            Some((lo, hi)) if hi > lo => (lo, hi),
            Some((lo, hi)) => (lo - 0.5, hi + 0.5),
        }
    }

    /// The contour levels: round values strictly inside the values' range, about six.
    pub fn levels(&self) -> Vec<f64> {
        let (lo, hi) = self.range();
        ticks(lo, hi, 6)
            .0
            .into_iter()
            .filter(|l| *l > lo && *l < hi)
            .collect()
    }

    /// The heat map as a picture.
    pub fn render(&self) -> Result<Image, PictureError> {
        self.check()?;
        let (lo, hi) = self.range();
        let colour = |v: f64| {
            let c = viridis((v - lo) / (hi - lo));
            RGBColor(c[0], c[1], c[2])
        };
        let (ex, ey) = (edges(&self.xs), edges(&self.ys));
        let (width, height) = (self.width, self.height);
        if width < 300 || height < 200 {
            return Err(PictureError::Invalid(format!(
                "a heat map of {width} x {height} pixels is too small (at least 300 x 200)"
            )));
        }
        draw(width, height, |root, fs| {
            let title_h = (2.2 * fs) as u32;
            let (top, body) = root.split_vertically(title_h);
            top.titled(&self.title, (FAMILY, 1.25 * fs))
                .map_err(drawing)?;
            let bar_w = (7.5 * fs) as u32;
            let (main, bar) = body.split_horizontally(width - bar_w);
            let mut chart = ChartBuilder::on(&main)
                .margin((0.9 * fs) as i32)
                .x_label_area_size((3.2 * fs) as i32)
                .y_label_area_size((4.8 * fs) as i32)
                .build_cartesian_2d(ex[0]..ex[ex.len() - 1], ey[0]..ey[ey.len() - 1])
                .map_err(drawing)?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc(self.x.title())
                .y_desc(self.y.title())
                .label_style((FAMILY, 0.85 * fs))
                .axis_desc_style((FAMILY, fs))
                .x_label_formatter(&|v| significant(*v, 4))
                .y_label_formatter(&|v| significant(*v, 4))
                .draw()
                .map_err(drawing)?;
            for (j, row) in self.values.iter().enumerate() {
                for (i, v) in row.iter().enumerate() {
                    let fill = if v.is_finite() {
                        colour(*v).filled()
                    } else {
                        RGBColor(235, 235, 235).filled()
                    };
                    chart
                        .draw_series(std::iter::once(Rectangle::new(
                            [(ex[i], ey[j]), (ex[i + 1], ey[j + 1])],
                            fill,
                        )))
                        .map_err(drawing)?;
                }
            }
            for level in self.levels() {
                let segments = contour(&self.xs, &self.ys, &self.values, level);
                chart
                    .draw_series(segments.into_iter().map(|[a, b]| {
                        PathElement::new(vec![a, b], RGBColor(255, 255, 255).stroke_width(2))
                    }))
                    .map_err(drawing)?;
            }
            // Each cell's value, dark on light cells and light on dark ones.
            for (j, row) in self.values.iter().enumerate() {
                for (i, v) in row.iter().enumerate() {
                    let text = if v.is_finite() {
                        significant(*v, 3)
                    } else {
                        "-".into()
                    };
                    let t = (v - lo) / (hi - lo);
                    let ink = if v.is_finite() && t < 0.6 {
                        WHITE_RGB
                    } else {
                        BLACK
                    };
                    let style = TextStyle::from((FAMILY, 0.9 * fs).into_font())
                        .color(&ink)
                        .pos(plotters::style::text_anchor::Pos::new(
                            plotters::style::text_anchor::HPos::Center,
                            plotters::style::text_anchor::VPos::Center,
                        ));
                    chart
                        .draw_series(std::iter::once(Text::new(
                            text,
                            (self.xs[i], self.ys[j]),
                            style,
                        )))
                        .map_err(drawing)?;
                }
            }
            // The colour bar.
            let mut bar_chart = ChartBuilder::on(&bar)
                .margin_top((0.9 * fs) as i32)
                .margin_bottom((4.1 * fs) as i32)
                .margin_right((0.6 * fs) as i32)
                .y_label_area_size((4.2 * fs) as i32)
                .build_cartesian_2d(0.0..1.0, lo..hi)
                .map_err(drawing)?;
            bar_chart
                .configure_mesh()
                .disable_mesh()
                .disable_x_axis()
                .y_desc(self.value.title())
                .label_style((FAMILY, 0.85 * fs))
                .axis_desc_style((FAMILY, fs))
                .y_label_formatter(&|v| significant(*v, 4))
                .draw()
                .map_err(drawing)?;
            let steps = 100;
            bar_chart
                .draw_series((0..steps).map(|k| {
                    let a = lo + (hi - lo) * k as f64 / steps as f64;
                    let b = lo + (hi - lo) * (k + 1) as f64 / steps as f64;
                    Rectangle::new([(0.0, a), (1.0, b)], colour((a + b) / 2.0).filled())
                }))
                .map_err(drawing)?;
            Ok(())
        })
    }

    /// Writes the heat map as a PNG file.
    pub fn save(&self, path: &Path) -> Result<(), PictureError> {
        self.render()?.save_png(path)
    }
}

const WHITE_RGB: RGBColor = RGBColor(255, 255, 255);

#[cfg(test)]
mod tests {
    use super::*;

    fn plane() -> (Vec<f64>, Vec<f64>, Vec<Vec<f64>>) {
        let xs = vec![0.0, 0.25, 0.5, 0.75, 1.0];
        let ys = vec![0.0, 0.5, 1.0];
        let values = ys
            .iter()
            .map(|y| xs.iter().map(|x| x + 2.0 * y).collect())
            .collect();
        (xs, ys, values)
    }

    #[test]
    fn contours_of_a_plane_lie_on_its_level_lines() {
        let (xs, ys, values) = plane();
        let segments = contour(&xs, &ys, &values, 1.3);
        assert!(!segments.is_empty());
        for s in &segments {
            for (x, y) in s {
                assert!((x + 2.0 * y - 1.3).abs() < 1e-12, "{s:?}");
            }
        }
        // A level outside the values has none; a missing corner removes its cells.
        assert!(contour(&xs, &ys, &values, 5.0).is_empty());
        let mut holed = values.clone();
        holed[1][2] = f64::NAN;
        assert!(contour(&xs, &ys, &holed, 1.3).len() < segments.len());
    }

    #[test]
    fn each_cell_takes_its_value_s_colour_and_the_bar_spans_the_range() {
        let (xs, ys, values) = plane();
        let map = HeatMap::new(
            "angle of repose",
            (
                Axis::new("rolling friction", ""),
                Axis::new("friction", ""),
                Axis::new("angle of repose", "deg"),
            ),
            xs,
            ys,
            values,
        );
        assert_eq!(map.levels(), vec![0.5, 1.0, 1.5, 2.0, 2.5]);
        let image = map.render().unwrap();
        // The lowest cell (value 0, lower left) and the highest (3, upper right): the ends of
        // viridis, looked for as pixels anywhere in the picture.
        let has = |c: [u8; 3]| {
            (0..image.height()).any(|y| (0..image.width()).any(|x| image.pixel(x, y) == c))
        };
        assert!(has(viridis(0.0)) && has(viridis(1.0)));
        assert!(
            has(viridis(0.5)),
            "the middle value's colour (1.5 at x 0.5, y 0.5)"
        );
    }
}
