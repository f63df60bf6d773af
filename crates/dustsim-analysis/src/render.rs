//! Pictures of the drum: a z-buffered sphere rasteriser that draws one [`Frame`] as an RGB
//! [`Image`] (orthographic projection, Lambert-shaded spheres, a depth test per pixel), seen along
//! the axis from the front end ([`View::Axial`]: the shell's circle and the vanes at their pose)
//! or from above ([`View::Top`]: the drum's outline, its end walls and optionally its vanes).
//! A clump is drawn as its member spheres. Particles are coloured by speed, by group (the fill
//! they came from) or by a scalar per body the caller passes, with a colour bar or a legend and
//! the time in the picture. [`contact_sheet`] puts renderings side by side in a grid with row
//! and column labels (shape models by rows, times by columns), with one shared colour scale.
//!
//! Lengths are in metres, speeds in m/s, times in seconds and angles in radians; image sizes
//! are in pixels.

use dustsim_core::math::DVec3;

use crate::frames::{Frame, FramesHeader};
use crate::numbers::{tick_label, ticks};
use crate::raster::{Image, PictureError, WHITE};
use crate::tester::DrumSpec;
use crate::text::{self, Anchor};

/// Colour of the shell and the end walls.
const SHELL: [u8; 3] = [55, 55, 55];
/// Colour of the vanes seen along the axis (their whole length stands in front of the view).
const VANE: [u8; 3] = [95, 95, 95];
/// Colour of the vanes seen from above (a band behind the particles).
const VANE_TOP: [u8; 3] = [232, 232, 232];
/// Colour of a vane's tip seen from above.
const VANE_TIP: [u8; 3] = [160, 160, 160];
/// Colour of the text.
const INK: [u8; 3] = [0, 0, 0];
/// Colour of secondary text (the view's name).
const GREY_INK: [u8; 3] = [90, 90, 90];
/// Colour of a body whose value is not a number.
const NO_VALUE: [u8; 3] = [150, 150, 150];

/// Ambient part of the shading (a surface facing away from the light keeps this fraction).
const AMBIENT: f64 = 0.3;
/// Diffuse (Lambert) part of the shading.
const DIFFUSE: f64 = 0.7;

/// The fixed light, in camera coordinates (x right, y up, z towards the viewer): from the upper
/// left, in front.
fn light() -> DVec3 {
    DVec3::new(-0.35, 0.45, 0.82).normalize()
}

/// `colour` lit on a surface of camera-frame unit normal `normal` (Lambert with an ambient
/// part).
fn shade(colour: [u8; 3], normal: DVec3) -> [u8; 3] {
    let k = AMBIENT + DIFFUSE * normal.dot(light()).max(0.0);
    colour.map(|c| (c as f64 * k).round().clamp(0.0, 255.0) as u8)
}

/// The viridis colour map (perceptually uniform, readable in grey and by the colour blind), as
/// eleven stops between which colours are interpolated linearly.
const VIRIDIS: [[u8; 3]; 11] = [
    [68, 1, 84],
    [72, 36, 117],
    [65, 68, 135],
    [53, 95, 141],
    [42, 120, 142],
    [33, 145, 140],
    [34, 168, 132],
    [68, 191, 112],
    [122, 209, 81],
    [189, 223, 38],
    [253, 231, 37],
];

/// The viridis colour of `t` in [0, 1] (0 dark purple, 1 yellow; values outside are clamped).
pub fn viridis(t: f64) -> [u8; 3] {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let x = t * (VIRIDIS.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    std::array::from_fn(|c| (a[c] as f64 + f * (b[c] as f64 - a[c] as f64)).round() as u8)
}

/// The categorical palette of groups (Tableau 10), repeated past ten groups.
const PALETTE: [[u8; 3]; 10] = [
    [78, 121, 167],
    [242, 142, 43],
    [225, 87, 89],
    [118, 183, 178],
    [89, 161, 79],
    [237, 201, 72],
    [176, 122, 161],
    [255, 157, 167],
    [156, 117, 95],
    [186, 176, 172],
];

/// The colour of group number `g` (0-based) in the categorical palette.
pub fn group_colour(g: usize) -> [u8; 3] {
    PALETTE[g % PALETTE.len()]
}

/// Which way the drum is seen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum View {
    /// Along the axis, from the front end: the cross-section with the shell's circle and the
    /// vanes; `down` points down in the picture.
    #[default]
    Axial,
    /// From above, looking along `down`: the drum's length across the picture (front end at
    /// the left), its diameter up the picture.
    Top,
}

/// What the particles' colour shows.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Colouring {
    /// The speed of each body's centre of mass, m/s, on the viridis map.
    #[default]
    Speed,
    /// The group (fill or placement) each body came from, in the categorical palette, with a
    /// legend of the group names.
    Group,
    /// A value per body that the caller passes with the scene ([`Scene::with_values`]), on the
    /// viridis map.
    Scalar {
        /// What the value is ("impact energy").
        name: String,
        /// Its unit ("J"; empty for a pure number).
        unit: String,
    },
}

/// How to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderOptions {
    /// Which way the drum is seen.
    pub view: View,
    /// What the colours show.
    pub colouring: Colouring,
    /// The values at the bottom and the top of the colour map (for speed and scalars); `None`
    /// for automatic: from zero to the largest speed, or from the smallest to the largest
    /// scalar (over all the pictures of a contact sheet).
    pub range: Option<(f64, f64)>,
    /// The drum's inner diameter in the picture, pixels (sets the image size).
    pub diameter_px: u32,
    /// Whether the top view draws the vanes (the axial view always does).
    pub vanes: bool,
    /// Samples per pixel along each direction (1 to 8): the drum is drawn this many times
    /// larger and averaged down, for smooth edges (lowered for large pictures, so that a
    /// picture takes at most 8 million samples).
    pub supersampling: u32,
    /// Whether a single rendering carries the time label and the colour bar or legend (a
    /// contact sheet labels its grid instead).
    pub annotations: bool,
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            view: View::Axial,
            colouring: Colouring::Speed,
            range: None,
            diameter_px: 800,
            vanes: true,
            supersampling: 3,
            annotations: true,
        }
    }
}

/// What to draw: one frame of a run, the bodies its header describes, the drum.
#[derive(Debug, Clone, Copy)]
pub struct Scene<'a> {
    /// The bodies (shapes, groups).
    pub header: &'a FramesHeader,
    /// The drum.
    pub drum: &'a DrumSpec,
    /// The state of every body and the drum's rotation angle.
    pub frame: &'a Frame,
    /// One value per body, for [`Colouring::Scalar`].
    pub values: Option<&'a [f64]>,
}

impl<'a> Scene<'a> {
    /// A scene of `frame` of the bodies in `header` in `drum`.
    pub fn new(header: &'a FramesHeader, drum: &'a DrumSpec, frame: &'a Frame) -> Self {
        Self {
            header,
            drum,
            frame,
            values: None,
        }
    }

    /// A scene of `frame` in the drum the header describes (an error for a run without one).
    pub fn of_run(header: &'a FramesHeader, frame: &'a Frame) -> Result<Self, PictureError> {
        let drum = header
            .drum
            .as_ref()
            .ok_or_else(|| PictureError::Invalid("the run has no drum to draw".into()))?;
        Ok(Self::new(header, drum, frame))
    }

    /// The same scene with one value per body for [`Colouring::Scalar`].
    pub fn with_values(self, values: &'a [f64]) -> Self {
        Self {
            values: Some(values),
            ..self
        }
    }

    fn check(&self) -> Result<(), PictureError> {
        let n = self.header.bodies();
        let f = self.frame;
        if f.position.len() != n || f.velocity.len() != n || f.orientation.len() != n {
            return Err(PictureError::Invalid(format!(
                "the frame at step {} holds {} bodies; the header describes {n}",
                f.step,
                f.position.len()
            )));
        }
        if !(self.drum.radius > 0.0 && self.drum.length > 0.0) {
            return Err(PictureError::Invalid(
                "the drum's radius and length must be positive".into(),
            ));
        }
        Ok(())
    }

    /// The value each body's colour shows (speeds, or the caller's values), or `None` when the
    /// colouring is by group.
    fn values(&self, colouring: &Colouring) -> Result<Option<Vec<f64>>, PictureError> {
        match colouring {
            Colouring::Speed => Ok(Some(
                self.frame.velocity.iter().map(|v| v.length()).collect(),
            )),
            Colouring::Group => Ok(None),
            Colouring::Scalar { name, .. } => {
                let values = self.values.ok_or_else(|| {
                    PictureError::Invalid(format!("colouring by {name} needs a value per body"))
                })?;
                if values.len() != self.header.bodies() {
                    return Err(PictureError::Invalid(format!(
                        "{} values of {name} for {} bodies",
                        values.len(),
                        self.header.bodies()
                    )));
                }
                Ok(Some(values.to_vec()))
            }
        }
    }
}

/// The colour scale's range from the values shown: the given range, else from zero (speeds) or
/// the smallest value (scalars) to the largest, widened when it is empty.
fn value_range(given: Option<(f64, f64)>, values: &[f64], from_zero: bool) -> (f64, f64) {
    if let Some(r) = given {
        return r;
    }
    let finite = values.iter().copied().filter(|v| v.is_finite());
    let hi = finite.clone().fold(f64::NEG_INFINITY, f64::max);
    let lo = if from_zero {
        0.0
    } else {
        finite.fold(f64::INFINITY, f64::min)
    };
    if !hi.is_finite() || !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi > lo {
        (lo, hi)
    } else {
        let pad = if lo != 0.0 { 0.05 * lo.abs() } else { 0.5 };
        if from_zero {
            (lo, lo + 2.0 * pad)
        } else {
            (lo - pad, hi + pad)
        }
    }
}

fn value_colour(v: f64, (lo, hi): (f64, f64)) -> [u8; 3] {
    if v.is_finite() {
        viridis((v - lo) / (hi - lo))
    } else {
        NO_VALUE
    }
}

/// The orthographic camera of a view: picture axes in the world, the world point at the
/// picture's centre, and the scale.
struct Camera {
    right: DVec3,
    up: DVec3,
    /// Into the picture: depth grows away from the viewer.
    depth: DVec3,
    centre: DVec3,
    /// Pixels per metre.
    scale: f64,
    /// The picture's centre, pixels.
    cx: f64,
    cy: f64,
}

impl Camera {
    fn new(drum: &DrumSpec, view: View, scale: f64, cx: f64, cy: f64) -> Self {
        let (axis, down) = (drum.axis(), drum.down());
        let origin = DVec3::from_array(drum.origin);
        let (right, up, depth, centre) = match view {
            View::Axial => (down.cross(axis), -down, axis, origin),
            View::Top => (
                axis,
                axis.cross(down),
                down,
                origin + 0.5 * drum.length * axis,
            ),
        };
        Self {
            right,
            up,
            depth,
            centre,
            scale,
            cx,
            cy,
        }
    }

    /// A world point as (x, y) in pixels and depth in metres.
    fn project(&self, p: DVec3) -> (f64, f64, f64) {
        let d = p - self.centre;
        (
            self.cx + self.scale * d.dot(self.right),
            self.cy - self.scale * d.dot(self.up),
            d.dot(self.depth),
        )
    }

    /// The picture point at the centre of pixel (`x`, `y`) as (right, up) in metres from the
    /// centre.
    fn unproject(&self, x: i64, y: i64) -> (f64, f64) {
        (
            (x as f64 + 0.5 - self.cx) / self.scale,
            -(y as f64 + 0.5 - self.cy) / self.scale,
        )
    }
}

/// An image with a depth per pixel (m, along the view; nearer is smaller).
struct Canvas {
    image: Image,
    depth: Vec<f64>,
}

impl Canvas {
    fn new(width: u32, height: u32) -> Self {
        Self {
            image: Image::new(width, height, WHITE),
            depth: vec![f64::INFINITY; width as usize * height as usize],
        }
    }

    fn index(&self, x: i64, y: i64) -> Option<usize> {
        let (w, h) = (self.image.width() as i64, self.image.height() as i64);
        (x >= 0 && y >= 0 && x < w && y < h).then(|| (y * w + x) as usize)
    }

    /// Paints (`x`, `y`) with `colour` if `z` is nearer than what is there; a partial `alpha`
    /// (an edge) mixes the colour in and takes the depth only when it covers most of the pixel.
    fn plot(&mut self, x: i64, y: i64, z: f64, colour: [u8; 3], alpha: f32) {
        if let Some(i) = self.index(x, y)
            && z < self.depth[i]
        {
            if alpha >= 1.0 {
                self.image.set_pixel(x, y, colour);
            } else {
                self.image.blend_pixel(x, y, colour, alpha);
            }
            if alpha >= 0.5 {
                self.depth[i] = z;
            }
        }
    }

    /// A Lambert-shaded sphere of `radius` (m) at `centre`.
    fn sphere(&mut self, camera: &Camera, centre: DVec3, radius: f64, colour: [u8; 3]) {
        let (sx, sy, sz) = camera.project(centre);
        let rp = radius * camera.scale;
        if rp <= 0.0 || !rp.is_finite() || !sx.is_finite() || !sy.is_finite() {
            return;
        }
        if rp < 0.75 {
            // Smaller than a pixel: one pixel, so that no body vanishes.
            self.plot(
                sx.floor() as i64,
                sy.floor() as i64,
                sz - radius,
                colour,
                1.0,
            );
            return;
        }
        let (x0, x1) = ((sx - rp).floor() as i64, (sx + rp).ceil() as i64);
        let (y0, y1) = ((sy - rp).floor() as i64, (sy + rp).ceil() as i64);
        for y in y0..=y1 {
            for x in x0..=x1 {
                let dx = (x as f64 + 0.5 - sx) / rp;
                let dy = (y as f64 + 0.5 - sy) / rp;
                let q = dx * dx + dy * dy;
                if q > 1.0 {
                    continue;
                }
                let nz = (1.0 - q).sqrt();
                let normal = DVec3::new(dx, -dy, nz);
                self.plot(x, y, sz - nz * radius, shade(colour, normal), 1.0);
            }
        }
    }
}

/// Line width of the shell and the end walls, pixels.
fn wall_width(diameter_px: u32) -> f64 {
    (diameter_px as f64 / 260.0).clamp(1.5, 5.0)
}

/// Empty border around the drum in a cell, pixels.
fn cell_margin(diameter_px: u32) -> u32 {
    (diameter_px as f64 * 0.03).ceil().max(4.0) as u32 + wall_width(diameter_px).ceil() as u32
}

/// The drum's radial direction at angle `theta` from `down` in the direction of rotation.
fn radial(drum: &DrumSpec, theta: f64) -> DVec3 {
    theta.cos() * drum.down() + theta.sin() * drum.forward()
}

/// The shell's circle (outside the inner radius, so that it hides no particle) and the vanes as
/// radial rectangles, seen along the axis. The vanes run the drum's whole length, so their front
/// faces (depth 0) hide what is behind them.
fn draw_axial_drum(canvas: &mut Canvas, camera: &Camera, drum: &DrumSpec, angle: f64, lw: f64) {
    let r_px = drum.radius * camera.scale;
    let reach = (r_px + lw).ceil() as i64 + 1;
    let (cx, cy) = (camera.cx.floor() as i64, camera.cy.floor() as i64);
    for y in cy - reach..=cy + reach {
        for x in cx - reach..=cx + reach {
            let (u, v) = camera.unproject(x, y);
            let d = (u * u + v * v).sqrt() * camera.scale;
            let coverage = ((d - r_px).min(r_px + lw - d) + 0.5).clamp(0.0, 1.0);
            if coverage > 0.0 {
                canvas.plot(x, y, f64::NEG_INFINITY, SHELL, coverage as f32);
            }
        }
    }
    let half = (0.5 * drum.vane_thickness).max(0.75 / camera.scale);
    let (inner, outer) = (
        drum.radius - drum.vane_height,
        drum.radius + lw / camera.scale,
    );
    for k in 0..drum.vane_angles.len() {
        let e = radial(drum, drum.vane_angle(k, angle));
        let (er, eu) = (e.dot(camera.right), e.dot(camera.up));
        // The rectangle's corners in pixels, for its bounding box.
        let corners =
            [(inner, -half), (inner, half), (outer, -half), (outer, half)].map(|(rho, tau)| {
                (
                    camera.cx + camera.scale * (rho * er - tau * eu),
                    camera.cy - camera.scale * (rho * eu + tau * er),
                )
            });
        let x0 = corners
            .iter()
            .map(|c| c.0)
            .fold(f64::INFINITY, f64::min)
            .floor() as i64
            - 1;
        let x1 = corners
            .iter()
            .map(|c| c.0)
            .fold(f64::NEG_INFINITY, f64::max)
            .ceil() as i64
            + 1;
        let y0 = corners
            .iter()
            .map(|c| c.1)
            .fold(f64::INFINITY, f64::min)
            .floor() as i64
            - 1;
        let y1 = corners
            .iter()
            .map(|c| c.1)
            .fold(f64::NEG_INFINITY, f64::max)
            .ceil() as i64
            + 1;
        for y in y0..=y1 {
            for x in x0..=x1 {
                let (u, v) = camera.unproject(x, y);
                let rho = u * er + v * eu;
                let tau = -u * eu + v * er;
                let inside = (rho - inner).min(outer - rho).min(half - tau.abs());
                let coverage = (inside * camera.scale + 0.5).clamp(0.0, 1.0);
                if coverage > 0.0 {
                    canvas.plot(x, y, 0.0, VANE, coverage as f32);
                }
            }
        }
    }
}

/// The drum seen from above: its outline (the shell's sides, the end walls) just outside the
/// inside, and optionally the vanes, each as a light band over the part of the diameter it
/// covers with a line along its tip, drawn behind the particles so that it hides none.
fn draw_top_drum(
    canvas: &mut Canvas,
    camera: &Camera,
    drum: &DrumSpec,
    angle: f64,
    lw: f64,
    vanes: bool,
) {
    let half_len = 0.5 * drum.length * camera.scale;
    let r_px = drum.radius * camera.scale;
    let (left, right) = (camera.cx - half_len, camera.cx + half_len);
    let (top, bottom) = (camera.cy - r_px, camera.cy + r_px);
    let (x0, x1) = (left.floor() as i64, right.ceil() as i64);
    if vanes {
        let half = 0.5 * drum.vane_thickness;
        let inner = drum.radius - drum.vane_height;
        for k in 0..drum.vane_angles.len() {
            let e = radial(drum, drum.vane_angle(k, angle));
            let t = drum.axis().cross(e);
            // The cross-section's lateral extent, and its tip's, in pixels down the picture.
            let lateral =
                |rho: f64, tau: f64| camera.cy - camera.scale * (rho * e + tau * t).dot(camera.up);
            let corners = [
                (inner, -half),
                (drum.radius, -half),
                (drum.radius, half),
                (inner, half),
            ]
            .map(|(rho, tau)| lateral(rho, tau));
            let lo = corners.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = corners.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            for y in lo.floor() as i64..hi.ceil() as i64 {
                let cover = ((y as f64 + 1.0).min(hi) - (y as f64).max(lo)).clamp(0.0, 1.0);
                for x in x0..x1 {
                    canvas.plot(x, y, f64::MAX, VANE_TOP, cover as f32);
                }
            }
            let tip = lateral(inner, 0.0);
            let tip_half = 0.5 * (0.5 * lw).max(1.0);
            for y in (tip - tip_half).floor() as i64..(tip + tip_half).ceil() as i64 {
                let cover = ((y as f64 + 1.0).min(tip + tip_half) - (y as f64).max(tip - tip_half))
                    .clamp(0.0, 1.0);
                for x in x0..x1 {
                    canvas.plot(x, y, f64::MAX * 0.5, VANE_TIP, cover as f32);
                }
            }
        }
    }
    let mut band = |x0: f64, y0: f64, x1: f64, y1: f64| {
        for y in y0.floor() as i64..y1.ceil() as i64 {
            for x in x0.floor() as i64..x1.ceil() as i64 {
                let cover_x = ((x as f64 + 1.0).min(x1) - (x as f64).max(x0)).clamp(0.0, 1.0);
                let cover_y = ((y as f64 + 1.0).min(y1) - (y as f64).max(y0)).clamp(0.0, 1.0);
                let coverage = (cover_x * cover_y) as f32;
                if coverage > 0.0 {
                    canvas.plot(x, y, f64::NEG_INFINITY, SHELL, coverage);
                }
            }
        }
    };
    band(left - lw, top - lw, right + lw, top);
    band(left - lw, bottom, right + lw, bottom + lw);
    band(left - lw, top - lw, left, bottom + lw);
    band(right, top - lw, right + lw, bottom + lw);
}

/// Size of a cell (the drum and its margin) of a view, pixels.
fn cell_size(drum: &DrumSpec, view: View, diameter_px: u32) -> (u32, u32) {
    let m = 2 * cell_margin(diameter_px);
    match view {
        View::Axial => (diameter_px + m, diameter_px + m),
        View::Top => {
            let length = (diameter_px as f64 * drum.length / (2.0 * drum.radius)).ceil() as u32;
            (length + m, diameter_px + m)
        }
    }
}

/// The body colours of a scene: from its values and the colour range, or from the palette
/// position of each group's name.
enum BodyColours<'a> {
    Values(&'a [f64], (f64, f64)),
    Groups(&'a [usize]),
}

/// Most samples a cell is drawn with (its supersampling is lowered for large pictures).
const MAX_SAMPLES: u64 = 8_000_000;

/// The drum and its bodies, without labels, in a picture of [`cell_size`], drawn at
/// `options.supersampling` times the size and averaged down (smooth edges, small spheres that
/// keep their shading).
fn draw_cell(scene: &Scene, options: &RenderOptions, colours: BodyColours) -> Image {
    let drum = scene.drum;
    let diameter = options.diameter_px.max(1);
    let (w, h) = cell_size(drum, options.view, diameter);
    // At most MAX_SAMPLES samples (depth and colour) at a time.
    let fit = ((MAX_SAMPLES as f64 / (w as f64 * h as f64)).sqrt() as u32).max(1);
    let s = options.supersampling.clamp(1, 8).min(fit);
    let scale = (s * diameter) as f64 / (2.0 * drum.radius);
    let (sw, sh) = (s * w, s * h);
    let camera = Camera::new(drum, options.view, scale, 0.5 * sw as f64, 0.5 * sh as f64);
    let mut canvas = Canvas::new(sw, sh);
    let lw = s as f64 * wall_width(diameter);
    match options.view {
        View::Axial => draw_axial_drum(&mut canvas, &camera, drum, scene.frame.drum_angle, lw),
        View::Top => draw_top_drum(
            &mut canvas,
            &camera,
            drum,
            scene.frame.drum_angle,
            lw,
            options.vanes,
        ),
    }
    let header = scene.header;
    let frame = scene.frame;
    for b in 0..header.bodies() {
        let colour = match &colours {
            BodyColours::Values(values, range) => value_colour(values[b], *range),
            BodyColours::Groups(slots) => group_colour(
                slots
                    .get(header.group[b] as usize)
                    .copied()
                    .unwrap_or(header.group[b] as usize),
            ),
        };
        if !frame.position[b].is_finite() {
            continue; // removed during the run
        }
        for (centre, radius) in header.spheres_of(b, frame.position[b], frame.orientation[b]) {
            canvas.sphere(&camera, centre, radius, colour);
        }
    }
    downsample(&canvas.image, s)
}

/// `image` reduced `s` times in each direction, each pixel the mean of its `s` x `s` block.
fn downsample(image: &Image, s: u32) -> Image {
    if s == 1 {
        return image.clone();
    }
    let (w, h) = (image.width() / s, image.height() / s);
    let mut data = Vec::with_capacity(3 * (w * h) as usize);
    let n = s * s;
    for y in 0..h {
        for x in 0..w {
            let mut sum = [0u32; 3];
            for dy in 0..s {
                for dx in 0..s {
                    let p = image.pixel(s * x + dx, s * y + dy);
                    for c in 0..3 {
                        sum[c] += p[c] as u32;
                    }
                }
            }
            data.extend(sum.map(|v| ((v + n / 2) / n) as u8));
        }
    }
    Image::from_rgb(w, h, data).expect("the size matches")
}

/// What a picture's side panel explains.
enum Legend {
    /// The colour map from `lo` (bottom) to `hi` (top) with its label.
    Bar { lo: f64, hi: f64, label: String },
    /// Group names and their colours.
    Groups(Vec<(String, [u8; 3])>),
}

/// Font size of a picture's labels, pixels per em.
fn label_size(diameter_px: u32, sheet: bool) -> f32 {
    if sheet {
        (diameter_px as f32 / 14.0).clamp(12.0, 26.0)
    } else {
        (diameter_px as f32 / 34.0).clamp(13.0, 30.0)
    }
}

fn axis_label(name: &str, unit: &str) -> String {
    if unit.is_empty() {
        name.to_string()
    } else {
        format!("{name} ({unit})")
    }
}

impl Legend {
    fn new(colouring: &Colouring, range: Option<(f64, f64)>, groups: &[String]) -> Self {
        match colouring {
            Colouring::Group => Legend::Groups(
                groups
                    .iter()
                    .enumerate()
                    .map(|(i, g)| (g.clone(), group_colour(i)))
                    .collect(),
            ),
            Colouring::Speed | Colouring::Scalar { .. } => {
                let (lo, hi) = range.unwrap_or((0.0, 1.0));
                let label = match colouring {
                    Colouring::Scalar { name, unit } => axis_label(name, unit),
                    _ => axis_label("speed", "m/s"),
                };
                Legend::Bar { lo, hi, label }
            }
        }
    }

    fn ticks(lo: f64, hi: f64) -> Vec<(f64, String)> {
        let (values, step) = ticks(lo, hi, 5);
        values
            .into_iter()
            .map(|v| (v, tick_label(v, step)))
            .collect()
    }

    /// Width of the panel, pixels.
    fn width(&self, fs: f32) -> u32 {
        let w = match self {
            Legend::Bar { lo, hi, label } => {
                let numbers = Self::ticks(*lo, *hi)
                    .iter()
                    .map(|(_, s)| text::text_size(s, fs).0)
                    .fold(0.0, f32::max);
                (text::text_size(label, fs).0 + fs).max(3.0 * fs + numbers)
            }
            Legend::Groups(groups) => {
                let names = groups
                    .iter()
                    .map(|(g, _)| text::text_size(g, fs).0)
                    .fold(text::text_size("group", fs).0, f32::max);
                2.2 * fs + names
            }
        };
        (w + fs).ceil() as u32
    }

    /// Draws the panel into `image` at (`x0`, `y0`), `height` pixels tall.
    fn draw(&self, image: &mut Image, x0: f32, y0: f32, height: f32, fs: f32) {
        let x = x0 + 0.5 * fs;
        match self {
            Legend::Bar { lo, hi, label } => {
                text::draw_text(
                    image,
                    label,
                    fs,
                    (x, y0 + 0.5 * fs),
                    Anchor::LEFT_TOP,
                    INK,
                    false,
                );
                let (bx0, bx1) = (x, x + 1.2 * fs);
                let (by0, by1) = (y0 + 2.5 * fs, y0 + height - 0.8 * fs);
                if by1 <= by0 + 2.0 {
                    return;
                }
                let (iy0, iy1) = (by0.round() as i64, by1.round() as i64);
                for y in iy0..iy1 {
                    let t = 1.0 - (y - iy0) as f64 / ((iy1 - iy0 - 1).max(1)) as f64;
                    image.fill_rect(bx0.round() as i64, y, bx1.round() as i64, y + 1, viridis(t));
                }
                let frame = [60, 60, 60];
                let (ix0, ix1) = (bx0.round() as i64, bx1.round() as i64);
                image.fill_rect(ix0 - 1, iy0 - 1, ix1 + 1, iy0, frame);
                image.fill_rect(ix0 - 1, iy1, ix1 + 1, iy1 + 1, frame);
                image.fill_rect(ix0 - 1, iy0 - 1, ix0, iy1 + 1, frame);
                image.fill_rect(ix1, iy0 - 1, ix1 + 1, iy1 + 1, frame);
                let tick = (0.35 * fs).round() as i64;
                for (v, s) in Self::ticks(*lo, *hi) {
                    let f = ((v - lo) / (hi - lo)) as f32;
                    let y = by1 - 1.0 - f * (by1 - by0 - 1.0);
                    let iy = y.round() as i64;
                    image.fill_rect(ix1, iy, ix1 + tick, iy + 1, frame);
                    text::draw_text(
                        image,
                        &s,
                        fs,
                        (bx1 + 0.6 * fs, y),
                        Anchor::LEFT_MIDDLE,
                        INK,
                        false,
                    );
                }
            }
            Legend::Groups(groups) => {
                text::draw_text(
                    image,
                    "group",
                    fs,
                    (x, y0 + 0.5 * fs),
                    Anchor::LEFT_TOP,
                    INK,
                    false,
                );
                for (i, (name, colour)) in groups.iter().enumerate() {
                    let y = y0 + 2.5 * fs + 1.5 * fs * i as f32;
                    if y + 0.5 * fs > y0 + height {
                        break;
                    }
                    // The swatch is a shaded ball, as the particles look.
                    let r = 0.45 * fs as f64;
                    let (cx, cy) = (x as f64 + r, y as f64);
                    for py in (cy - r).floor() as i64..=(cy + r).ceil() as i64 {
                        for px in (cx - r).floor() as i64..=(cx + r).ceil() as i64 {
                            let dx = (px as f64 + 0.5 - cx) / r;
                            let dy = (py as f64 + 0.5 - cy) / r;
                            let q = dx * dx + dy * dy;
                            if q <= 1.0 {
                                let n = DVec3::new(dx, -dy, (1.0 - q).sqrt());
                                image.set_pixel(px, py, shade(*colour, n));
                            }
                        }
                    }
                    text::draw_text(
                        image,
                        name,
                        fs,
                        (x + 1.6 * fs, y),
                        Anchor::LEFT_MIDDLE,
                        INK,
                        false,
                    );
                }
            }
        }
    }
}

/// Each scene's values (none when coloured by group) and the colour range over all of them.
type SharedValues = (Vec<Option<Vec<f64>>>, Option<(f64, f64)>);

/// The colour range and each scene's values for `options` over `scenes` (shared, so that one
/// colour bar serves them all).
fn shared_values(scenes: &[&Scene], options: &RenderOptions) -> Result<SharedValues, PictureError> {
    let mut all = Vec::new();
    let mut each = Vec::with_capacity(scenes.len());
    for s in scenes {
        s.check()?;
        let v = s.values(&options.colouring)?;
        if let Some(v) = &v {
            all.extend_from_slice(v);
        }
        each.push(v);
    }
    let range = match options.colouring {
        Colouring::Group => None,
        Colouring::Speed => Some(value_range(options.range, &all, true)),
        Colouring::Scalar { .. } => Some(value_range(options.range, &all, false)),
    };
    if let Some((lo, hi)) = range
        && !(hi > lo && lo.is_finite() && hi.is_finite())
    {
        return Err(PictureError::Invalid(format!(
            "the colour range [{lo}, {hi}] is empty"
        )));
    }
    Ok((each, range))
}

/// The group names of several runs in order of first appearance, and for each run the
/// palette position of each of its groups, so that a name has one colour everywhere.
fn shared_groups(headers: &[&FramesHeader]) -> (Vec<String>, Vec<Vec<usize>>) {
    let mut names: Vec<String> = Vec::new();
    let slots = headers
        .iter()
        .map(|h| {
            h.groups
                .iter()
                .map(|g| match names.iter().position(|n| n == g) {
                    Some(i) => i,
                    None => {
                        names.push(g.clone());
                        names.len() - 1
                    }
                })
                .collect()
        })
        .collect();
    (names, slots)
}

/// One rendering of `scene`. With `options.annotations` the picture has the time
/// ("t = 12.50 s") and the view's name above the drum, and a colour bar (numbers and unit) or a
/// legend of the groups at its right.
pub fn render(scene: &Scene, options: &RenderOptions) -> Result<Image, PictureError> {
    let (values, range) = shared_values(&[scene], options)?;
    let (groups, slots) = shared_groups(&[scene.header]);
    let colours = match (&values[0], range) {
        (Some(v), Some(r)) => BodyColours::Values(v, r),
        _ => BodyColours::Groups(&slots[0]),
    };
    let cell = draw_cell(scene, options, colours);
    if !options.annotations {
        return Ok(cell);
    }
    let fs = label_size(options.diameter_px, false);
    let legend = Legend::new(&options.colouring, range, &groups);
    let top = (2.2 * fs).ceil() as u32;
    let panel = legend.width(fs);
    let mut image = Image::new(cell.width() + panel, cell.height() + top, WHITE);
    image.blit(&cell, 0, top as i64);
    let margin = cell_margin(options.diameter_px) as f32;
    let time = format!("t = {:.2} s", scene.frame.time);
    text::draw_text(
        &mut image,
        &time,
        fs,
        (margin, 0.6 * top as f32),
        Anchor::LEFT_MIDDLE,
        INK,
        false,
    );
    let view = match options.view {
        View::Axial => "seen from the front end",
        View::Top => "seen from above, front end left",
    };
    text::draw_text(
        &mut image,
        view,
        0.8 * fs,
        (cell.width() as f32 - margin, 0.6 * top as f32),
        Anchor::RIGHT_MIDDLE,
        GREY_INK,
        false,
    );
    legend.draw(
        &mut image,
        cell.width() as f32,
        top as f32,
        cell.height() as f32,
        fs,
    );
    Ok(image)
}

/// A view from the side of a laboratory test (a heap on the floor, a filled cylinder),
/// orthographic: looking horizontally along `depth` with `up` up the picture, a region
/// `width` x `height` (m) centred on `centre`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SideView {
    /// Centre of the region shown, m.
    pub centre: DVec3,
    /// Unit vector up the picture.
    pub up: DVec3,
    /// Unit vector into the picture (normal to `up`).
    pub depth: DVec3,
    /// Width of the region shown, m.
    pub width: f64,
    /// Height of the region shown, m.
    pub height: f64,
    /// Width of the picture, pixels.
    pub width_px: u32,
    /// Height along `up` (as `x.dot(up)`, m) of a floor drawn in grey below the bodies.
    pub floor: Option<f64>,
}

/// A picture of a frame's bodies from the side ([`SideView`]): Lambert-shaded spheres by
/// depth, coloured by group, the floor in grey, `title` above (three samples per pixel along
/// each direction).
pub fn side_view(
    header: &FramesHeader,
    frame: &Frame,
    view: &SideView,
    title: &str,
) -> Result<Image, PictureError> {
    if !(view.width > 0.0 && view.height > 0.0 && view.width_px > 0) {
        return Err(PictureError::Invalid(format!(
            "a side view of {} x {} m at {} pixels",
            view.width, view.height, view.width_px
        )));
    }
    let s = 3u32;
    let w = view.width_px;
    let h = ((w as f64 * view.height / view.width).ceil() as u32).max(1);
    let scale = (s * w) as f64 / view.width;
    let (sw, sh) = (s * w, s * h);
    let up = view.up.normalize();
    let depth = view.depth.normalize();
    let camera = Camera {
        right: depth.cross(up),
        up,
        depth,
        centre: view.centre,
        scale,
        cx: 0.5 * sw as f64,
        cy: 0.5 * sh as f64,
    };
    let mut canvas = Canvas::new(sw, sh);
    if let Some(floor) = view.floor {
        let y = camera.cy - scale * (floor - view.centre.dot(up));
        canvas
            .image
            .fill_rect(0, y.round() as i64, sw as i64, sh as i64, [200, 200, 200]);
    }
    let (_, slots) = shared_groups(&[header]);
    for b in 0..header.bodies().min(frame.position.len()) {
        if !frame.position[b].is_finite() {
            continue; // removed during the run
        }
        let slot = slots[0]
            .get(header.group[b] as usize)
            .copied()
            .unwrap_or(header.group[b] as usize);
        for (centre, radius) in header.spheres_of(b, frame.position[b], frame.orientation[b]) {
            canvas.sphere(&camera, centre, radius, group_colour(slot));
        }
    }
    let cell = downsample(&canvas.image, s);
    let fs = (w as f32 / 34.0).clamp(13.0, 30.0);
    let top = (2.2 * fs).ceil() as u32;
    let mut image = Image::new(cell.width(), cell.height() + top, WHITE);
    image.blit(&cell, 0, top as i64);
    text::draw_text(
        &mut image,
        title,
        fs,
        (0.5 * fs, 0.6 * top as f32),
        Anchor::LEFT_MIDDLE,
        INK,
        false,
    );
    Ok(image)
}

/// A row of a contact sheet: its label (a shape model, a placement) and one scene per column.
#[derive(Debug, Clone)]
pub struct SheetRow<'a> {
    /// The row's label, at its left.
    pub label: String,
    /// The scenes, one per column.
    pub scenes: Vec<Scene<'a>>,
}

/// A grid of renderings as one picture, like the source paper's figures of models by rows and
/// times by columns: `rows` with their labels at the left, `column_labels` above (e.g. "t = 2 s"),
/// every cell drawn with `options` (its `diameter_px` is the cell's drum diameter) and one colour
/// scale shared by all cells, explained at the right.
pub fn contact_sheet(
    rows: &[SheetRow],
    column_labels: &[String],
    options: &RenderOptions,
) -> Result<Image, PictureError> {
    let columns = column_labels.len();
    if rows.is_empty() || columns == 0 {
        return Err(PictureError::Invalid(
            "a contact sheet needs at least one row and one column".into(),
        ));
    }
    if let Some(row) = rows.iter().find(|r| r.scenes.len() != columns) {
        return Err(PictureError::Invalid(format!(
            "row \"{}\" has {} scenes for {columns} columns",
            row.label,
            row.scenes.len()
        )));
    }
    let scenes: Vec<&Scene> = rows.iter().flat_map(|r| r.scenes.iter()).collect();
    let (values, range) = shared_values(&scenes, options)?;
    let headers: Vec<&FramesHeader> = scenes.iter().map(|s| s.header).collect();
    let (groups, slots) = shared_groups(&headers);
    let (cw, ch) = scenes
        .iter()
        .map(|s| cell_size(s.drum, options.view, options.diameter_px.max(1)))
        .fold((0, 0), |a, b| (a.0.max(b.0), a.1.max(b.1)));
    let fs = label_size(options.diameter_px, true);
    let gap = (0.5 * fs).ceil() as u32;
    let left = rows
        .iter()
        .map(|r| text::text_size(&r.label, fs).0)
        .fold(0.0, f32::max)
        .ceil() as u32
        + 2 * gap;
    let top = (2.0 * fs).ceil() as u32;
    let legend = Legend::new(&options.colouring, range, &groups);
    let panel = legend.width(fs);
    let n_rows = rows.len() as u32;
    let grid_w = columns as u32 * cw + (columns as u32 - 1) * gap;
    let grid_h = n_rows * ch + (n_rows - 1) * gap;
    let mut image = Image::new(left + grid_w + gap + panel, top + grid_h + gap, WHITE);
    let mut k = 0;
    for (i, row) in rows.iter().enumerate() {
        let y = top + i as u32 * (ch + gap);
        for (j, scene) in row.scenes.iter().enumerate() {
            let colours = match (&values[k], range) {
                (Some(v), Some(r)) => BodyColours::Values(v, r),
                _ => BodyColours::Groups(&slots[k]),
            };
            let cell = draw_cell(scene, options, colours);
            let x = left + j as u32 * (cw + gap);
            image.blit(
                &cell,
                (x + (cw - cell.width()) / 2) as i64,
                (y + (ch - cell.height()) / 2) as i64,
            );
            k += 1;
        }
        text::draw_text(
            &mut image,
            &row.label,
            fs,
            ((left - gap) as f32, y as f32 + 0.5 * ch as f32),
            Anchor::RIGHT_MIDDLE,
            INK,
            false,
        );
    }
    for (j, label) in column_labels.iter().enumerate() {
        let x = left + j as u32 * (cw + gap) + cw / 2;
        text::draw_text(
            &mut image,
            label,
            fs,
            (x as f32, top as f32 - 0.3 * fs),
            Anchor::CENTRE_BOTTOM,
            INK,
            false,
        );
    }
    legend.draw(
        &mut image,
        (left + grid_w + gap) as f32,
        top as f32,
        grid_h as f32,
        fs,
    );
    Ok(image)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::BodyShape;
    use dustsim_core::math::DQuat;
    use std::f64::consts::{FRAC_PI_2, TAU};

    fn drum(vanes: usize) -> DrumSpec {
        DrumSpec {
            origin: [0.0; 3],
            axis: [1.0, 0.0, 0.0],
            down: [0.0, 0.0, -1.0],
            radius: 0.15,
            length: 0.23,
            vane_angles: (0..vanes).map(|k| k as f64 * TAU / vanes as f64).collect(),
            vane_height: 0.025,
            vane_thickness: 0.002,
            sense: 1.0,
            speed: 4.0 * TAU / 60.0,
            start: 0.0,
            ramp: 0.0,
            shell_walls: vec![],
            vane_walls: vec![],
            end_walls: vec![],
        }
    }

    /// Spheres of the given diameters (one shape, group 0).
    fn header(sizes: &[f64]) -> FramesHeader {
        FramesHeader {
            shapes: vec![BodyShape {
                name: "ball".into(),
                members: vec![[0.0, 0.0, 0.0, 0.001]],
                sphere: true,
            }],
            shape: vec![0; sizes.len()],
            mass: vec![1e-4; sizes.len()],
            size: sizes.to_vec(),
            group: vec![0; sizes.len()],
            groups: vec!["fill 1".into()],
            body_ids: Vec::new(),
            impact_kinds: vec![],
            drum: None,
            slump: None,
            bulk: None,
            drop: None,
            tilt: None,
            angular_velocity: false,
            gravity: [0.0, 0.0, -9.81],
            walls: vec![],
            metrics: Default::default(),
        }
    }

    fn frame(positions: &[DVec3], velocities: &[DVec3], angle: f64) -> Frame {
        Frame {
            step: 0,
            time: 1.5,
            drum_angle: angle,
            impacts: vec![],
            position: positions.to_vec(),
            velocity: velocities.to_vec(),
            orientation: vec![DQuat::IDENTITY; positions.len()],
            angular_velocity: vec![DVec3::ZERO; positions.len()],
        }
    }

    /// Whether two colours differ by at most two steps per channel (rounding, the mean of a
    /// pixel's samples).
    fn close(a: [u8; 3], b: [u8; 3]) -> bool {
        (0..3).all(|c| a[c].abs_diff(b[c]) <= 2)
    }

    fn bare(view: View, colouring: Colouring) -> RenderOptions {
        RenderOptions {
            view,
            colouring,
            annotations: false,
            ..RenderOptions::default()
        }
    }

    #[test]
    fn one_sphere_is_a_disc_of_its_radius_at_its_place() {
        let d = drum(0);
        // 20 mm radius, 50 mm along +y (screen left seen from the front end: right = down x
        // axis = -y) and 40 mm up.
        let h = header(&[0.04]);
        let centre = DVec3::new(0.1, 0.05, 0.04);
        let f = frame(&[centre], &[DVec3::X], 0.0);
        let options = bare(View::Axial, Colouring::Speed);
        let image = render(&Scene::new(&h, &d, &f), &options).unwrap();
        let (w, hgt) = (image.width(), image.height());
        let scale = 800.0 / 0.3;
        let (cx, cy) = (
            w as f64 / 2.0 - 0.05 * scale,
            hgt as f64 / 2.0 - 0.04 * scale,
        );
        let r = 0.02 * scale;
        let (mut inside, mut inside_painted, mut outside_painted) = (0, 0, 0);
        for y in 0..hgt {
            for x in 0..w {
                let dist = ((x as f64 + 0.5 - cx).powi(2) + (y as f64 + 0.5 - cy).powi(2)).sqrt();
                let painted = image.pixel(x, y) != WHITE;
                if dist <= r - 1.0 {
                    inside += 1;
                    inside_painted += painted as usize;
                } else if dist >= r + 1.0 && dist < 2.0 * r {
                    outside_painted += painted as usize;
                }
            }
        }
        assert_eq!(inside_painted, inside, "the whole disc is painted");
        assert_eq!(outside_painted, 0, "nothing around it");
        // The same from above: right = axis, up = axis x down = +y.
        let options = bare(View::Top, Colouring::Speed);
        let image = render(&Scene::new(&h, &d, &f), &options).unwrap();
        let (w, hgt) = (image.width() as f64, image.height() as f64);
        let (cx, cy) = (w / 2.0 + (0.1 - 0.115) * scale, hgt / 2.0 - 0.05 * scale);
        assert_ne!(image.pixel(cx as u32, cy as u32), WHITE);
        assert_ne!(image.pixel((cx + 0.9 * r) as u32, cy as u32), WHITE);
        assert_eq!(image.pixel((cx + 1.1 * r) as u32, cy as u32), WHITE);
        assert_eq!(image.pixel(cx as u32, (cy - 1.1 * r) as u32), WHITE);
    }

    #[test]
    fn the_nearer_sphere_hides_the_farther() {
        let d = drum(0);
        let h = FramesHeader {
            group: vec![0, 1],
            groups: vec!["near".into(), "far".into()],
            body_ids: Vec::new(),
            ..header(&[0.03, 0.03])
        };
        // Seen from the front end the nearer sphere is the one at smaller x; overlapping
        // across the picture, 10 mm apart sideways. Drawn in both orders.
        for (near, far) in [(0, 1), (1, 0)] {
            let mut p = [DVec3::ZERO; 2];
            p[near] = DVec3::new(0.05, 0.0, 0.0);
            p[far] = DVec3::new(0.15, -0.01, 0.0);
            let h = FramesHeader {
                group: if near == 0 { vec![0, 1] } else { vec![1, 0] },
                ..h.clone()
            };
            let f = frame(&p, &[DVec3::ZERO; 2], 0.0);
            let image = render(
                &Scene::new(&h, &d, &f),
                &bare(View::Axial, Colouring::Group),
            )
            .unwrap();
            let (w, hgt) = (image.width(), image.height());
            // The overlap's middle: 5 mm right of the centre (right = -y).
            let scale = 800.0 / 0.3;
            let (x, y) = ((w as f64 / 2.0 + 0.005 * scale) as u32, hgt / 2);
            let c = image.pixel(x, y);
            let lit = |colour| {
                let (sx, sy) = (
                    x as f64 + 0.5 - w as f64 / 2.0,
                    y as f64 + 0.5 - hgt as f64 / 2.0,
                );
                let (dx, dy) = (sx / (0.015 * scale), sy / (0.015 * scale));
                shade(
                    colour,
                    DVec3::new(dx, -dy, (1.0 - dx * dx - dy * dy).sqrt()),
                )
            };
            let (near, far) = (lit(group_colour(0)), lit(group_colour(1)));
            assert!(
                close(c, near),
                "{c:?}: the near sphere's colour {near:?}, not {far:?}"
            );
        }
    }

    #[test]
    fn vanes_stand_at_their_angle() {
        for sense in [1.0, -1.0] {
            let d = DrumSpec { sense, ..drum(8) };
            let h = header(&[]);
            let angle = 0.3;
            let f = frame(&[], &[], angle);
            let image = render(
                &Scene::new(&h, &d, &f),
                &bare(View::Axial, Colouring::Speed),
            )
            .unwrap();
            let (w, hgt) = (image.width() as f64, image.height() as f64);
            let scale = 800.0 / 0.3;
            // Angle theta from down in the direction of rotation: seen from the front end, down
            // is down in the picture and forward (sense times axis x down = +y) is to the left
            // for a positive sense, to the right for a negative one.
            let at = |theta: f64, rho: f64| {
                (
                    (w / 2.0 - sense * rho * theta.sin() * scale) as u32,
                    (hgt / 2.0 + rho * theta.cos() * scale) as u32,
                )
            };
            for k in 0..8 {
                let theta = d.vane_angle(k, angle);
                for i in 1..10 {
                    let rho = d.radius - d.vane_height * i as f64 / 10.0;
                    let (x, y) = at(theta, rho);
                    assert_eq!(image.pixel(x, y), VANE, "vane {k} at {rho} m");
                }
                // Halfway between two vanes, nothing.
                let (x, y) = at(theta + TAU / 16.0, d.radius - 0.5 * d.vane_height);
                assert_eq!(image.pixel(x, y), WHITE);
            }
            // The bottom vane at angle 0.3 has moved forward from the bottom.
            let (x, y) = at(0.3, 0.14);
            assert_eq!((x < w as u32 / 2, y > hgt as u32 / 2), (sense > 0.0, true));
            assert_eq!(image.pixel(x, y), VANE);
            // The shell's circle at the top, just outside the radius; the inside white.
            let (x, y) = at(std::f64::consts::PI + 0.2, d.radius + 1.5 / scale);
            assert_eq!(image.pixel(x, y), SHELL);
            let (x, y) = at(FRAC_PI_2 + 0.2, 0.05);
            assert_eq!(image.pixel(x, y), WHITE);
        }
    }

    #[test]
    fn the_fastest_body_takes_the_top_of_the_colour_map() {
        let d = drum(0);
        let h = header(&[0.03, 0.03, 0.03]);
        // 75 mm is 200 pixels: the spheres' centres fall on pixel corners.
        let p = [
            DVec3::new(0.1, 0.075, 0.0),
            DVec3::new(0.1, 0.0, 0.0),
            DVec3::new(0.1, -0.075, 0.0),
        ];
        let v = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(0.3, 0.0, 0.4),
            DVec3::new(0.0, 0.25, 0.0),
        ];
        let f = frame(&p, &v, 0.0);
        let scale = 800.0 / 0.3;
        let rp = 0.015 * scale;
        // The colour of the pixel right of and below the centre of the sphere at `y`.
        let check = |image: &Image, y: f64, colour: [u8; 3], what: &str| {
            let (sx, sy) = (
                image.width() as f64 / 2.0 - y * scale,
                image.height() as f64 / 2.0,
            );
            let (x, yy) = (sx.round() as u32, sy.round() as u32);
            let (dx, dy) = ((x as f64 + 0.5 - sx) / rp, (yy as f64 + 0.5 - sy) / rp);
            let lit = shade(
                colour,
                DVec3::new(dx, -dy, (1.0 - dx * dx - dy * dy).sqrt()),
            );
            let got = image.pixel(x, yy);
            assert!(close(got, lit), "{what}: {got:?}, expected {lit:?}");
        };
        let options = bare(View::Axial, Colouring::Speed);
        let image = render(&Scene::new(&h, &d, &f), &options).unwrap();
        check(&image, 0.0, viridis(1.0), "0.5 m/s, the largest");
        check(&image, 0.075, viridis(0.0), "at rest");
        check(&image, -0.075, viridis(0.5), "0.25 m/s");
        assert_eq!(viridis(1.0), [253, 231, 37]);
        // A given range clamps: on a 0..0.25 scale 0.25 m/s is the top.
        let options = RenderOptions {
            range: Some((0.0, 0.25)),
            ..bare(View::Axial, Colouring::Speed)
        };
        let image = render(&Scene::new(&h, &d, &f), &options).unwrap();
        check(&image, -0.075, viridis(1.0), "0.25 m/s of 0.25");
        check(&image, 0.0, viridis(1.0), "0.5 m/s of 0.25");
        // Scalars need a value per body; their range is from the smallest to the largest.
        let scalar = Colouring::Scalar {
            name: "energy".into(),
            unit: "J".into(),
        };
        assert!(render(&Scene::new(&h, &d, &f), &bare(View::Axial, scalar.clone())).is_err());
        let values = [3.0, 1.0, 2.0];
        let image = render(
            &Scene::new(&h, &d, &f).with_values(&values),
            &bare(View::Axial, scalar),
        )
        .unwrap();
        check(&image, 0.075, viridis(1.0), "the largest value");
        check(&image, 0.0, viridis(0.0), "the smallest value");
    }

    #[test]
    fn annotations_add_a_panel_and_a_sheet_lays_out_its_grid() {
        let d = drum(8);
        let h = header(&[0.01]);
        let f = frame(&[DVec3::new(0.1, 0.0, -0.1)], &[DVec3::X], 0.0);
        let scene = Scene::new(&h, &d, &f);
        let options = RenderOptions {
            diameter_px: 200,
            ..RenderOptions::default()
        };
        let image = render(&scene, &options).unwrap();
        let (cw, ch) = cell_size(&d, View::Axial, 200);
        assert!(image.width() > cw && image.height() > ch);
        let rows = [
            SheetRow {
                label: "spheres".into(),
                scenes: vec![scene, scene],
            },
            SheetRow {
                label: "pellet-2s".into(),
                scenes: vec![scene, scene],
            },
        ];
        let labels = ["t = 0 s".to_string(), "t = 1 s".to_string()];
        let sheet = contact_sheet(&rows, &labels, &options).unwrap();
        assert!(sheet.width() > 2 * cw && sheet.height() > 2 * ch);
        assert!(contact_sheet(&rows, &labels[..1], &options).is_err());
    }
}
