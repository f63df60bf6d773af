//! Clump templates: rigid particles made of overlapping spheres, and their mass properties.
//!
//! A [`ClumpTemplate`] is a list of member spheres (centre c_i, radius r_i, m) given in some
//! input frame. The solid is the union U of the balls, overlaps counted once, of uniform
//! density rho. Computed once, per unit density:
//!
//! - volume V = int_U dV (m^3); mass m = rho V (kg);
//! - centre of mass c = (1/V) int_U x dV (m);
//! - inertia about c, J = int_U (|y|^2 1 - y y^T) dV with y = x - c (m^5); I = rho J (kg m^2);
//! - J = R diag(J1, J2, J3) R^T with J1 <= J2 <= J3 (Jacobi rotations), R a proper rotation
//!   whose columns are the principal axes; [`ClumpTemplate::principal_axes`] is R as a
//!   quaternion (principal frame -> input frame), and the members are stored again in the
//!   principal frame about c, p_i = R^T (c_i - c), so that the body frame of the rigid-body
//!   integrator ([`crate::integrate::rigid`]) has diagonal inertia.
//!
//! The integrals are split over the connected components of the overlap graph (balls i, j
//! overlap when |c_i - c_j| < r_i + r_j); components are disjoint, so their integrals add.
//!
//! - Exact, for a component whose centres lie on one line (one sphere, any two spheres, a
//!   collinear chain such as the pellet models): the union is a solid of revolution about the
//!   line, with cross-section radius rho(t)^2 = max_i (r_i^2 - (t - t_i)^2) at axial
//!   coordinate t. Any two of these parabolas differ by a linear function of t, so between
//!   consecutive break points (ends t_i +- r_i and pairwise crossings) one sphere dominates;
//!   on each piece V = int pi rho^2 dt, int t dV = int pi t rho^2 dt,
//!   int t^2 dV = int pi t^2 rho^2 dt and int x_perp^2 dV = int pi rho^4 / 4 dt are integrals of
//!   polynomials of degree <= 4, done exactly by 3-point Gauss-Legendre quadrature. For two
//!   overlapping spheres this is the sum of two truncated balls, i.e. V = V1 + V2 - V_lens
//!   with the lens of spherical caps.
//! - Numerical, for any other component: a regular n x n midpoint grid over the component's
//!   bounding box in the input (x, y) plane; along each grid line parallel to z the union of
//!   the chords through the balls is found exactly (sorted, merged intervals) and int dz,
//!   int z dz, int z^2 dz are taken exactly on it. The default n = 512 ([`DEFAULT_GRID`]) gives
//!   relative errors of about 1e-5 in volume and principal moments (measured against the
//!   exact path by `tests/clump_templates.rs`), well inside the 0.2 % required.
//!
//! The source paper's pellet models are built from these in `dustsim_testers::pellets`.

use crate::error::DemError;
use crate::math::{DQuat, DVec3};
use std::f64::consts::PI;
use std::fmt;

/// Grid lines per side of the numerical integration ([`Integration::Numerical`]).
pub const DEFAULT_GRID: usize = 512;

/// One member sphere of a clump.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClumpSphere {
    /// Centre, m (in the input frame or, for [`ClumpTemplate::members`], the principal frame).
    pub centre: DVec3,
    /// Radius, m.
    pub radius: f64,
}

impl ClumpSphere {
    /// A sphere of `radius` (m) centred at `centre` (m).
    pub fn new(centre: DVec3, radius: f64) -> Self {
        Self { centre, radius }
    }
}

/// How the volume integrals of a template are computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Integration {
    /// Exact for every collinear overlap component, numerical with [`DEFAULT_GRID`] otherwise.
    Auto,
    /// Numerical for every component, with this many grid lines per side (at least 2).
    Numerical(usize),
}

/// How the mass of a clump follows from its material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DensityConvention {
    /// Mass = material density (kg/m^3) x volume of the union of the spheres.
    Material,
    /// The density is chosen so that the clump has this mass, kg (e.g. [`PELLET_MASS`]).
    ParticleMass(f64),
}

impl DensityConvention {
    /// The density the clump is given, kg/m^3, for a material of `material_density` (kg/m^3;
    /// used, and checked, only by [`DensityConvention::Material`]).
    pub fn density(
        &self,
        template: &ClumpTemplate,
        material_density: f64,
    ) -> Result<f64, DemError> {
        match *self {
            Self::Material => positive("material density", material_density),
            Self::ParticleMass(mass) => Ok(positive("particle mass", mass)? / template.volume),
        }
    }

    /// Mass (kg) and principal moments of inertia (kg m^2, ascending) of `template` for a
    /// material of `material_density` (kg/m^3).
    pub fn mass_properties(
        &self,
        template: &ClumpTemplate,
        material_density: f64,
    ) -> Result<(f64, DVec3), DemError> {
        let rho = self.density(template, material_density)?;
        Ok((template.mass(rho), template.principal_moments(rho)))
    }
}

/// A rigid clump of spheres with its mass properties per unit density.
#[derive(Debug, Clone, PartialEq)]
pub struct ClumpTemplate {
    spheres: Vec<ClumpSphere>,
    members: Vec<ClumpSphere>,
    volume: f64,
    centre_of_mass: DVec3,
    inertia: [[f64; 3]; 3],
    principal_moments: DVec3,
    principal_axes: DQuat,
    exact: bool,
}

impl ClumpTemplate {
    /// A template from member spheres in any frame ([`Integration::Auto`]). Refuses an empty
    /// list, and a radius or centre coordinate that is not finite, or a radius <= 0.
    pub fn new(spheres: Vec<ClumpSphere>) -> Result<Self, DemError> {
        Self::with_integration(spheres, Integration::Auto)
    }

    /// A template whose volume integrals are computed as `integration` says.
    pub fn with_integration(
        spheres: Vec<ClumpSphere>,
        integration: Integration,
    ) -> Result<Self, DemError> {
        validate(&spheres, integration)?;
        // Work relative to the mean of the centres so that far-away clumps lose no digits.
        let origin = spheres.iter().map(|s| s.centre).sum::<DVec3>() / spheres.len() as f64;
        let local: Vec<ClumpSphere> = spheres
            .iter()
            .map(|s| ClumpSphere::new(s.centre - origin, s.radius))
            .collect();
        let mut total = Moments::default();
        let mut exact = true;
        for component in overlap_components(&local) {
            let balls: Vec<ClumpSphere> = component.iter().map(|&i| local[i]).collect();
            let axis = collinear_axis(&balls);
            let part = match (integration, axis) {
                (Integration::Auto, Some(axis)) => axial_moments(&balls, axis),
                (Integration::Auto, None) => grid_moments(&balls, DEFAULT_GRID),
                (Integration::Numerical(n), _) => grid_moments(&balls, n),
            };
            exact &= integration == Integration::Auto && axis.is_some();
            total.add(&part);
        }
        let volume = total.volume;
        let c = total.first / volume;
        let cv = c.to_array();
        // Second moments about c, then J = tr(S) 1 - S.
        let mut s = total.second;
        for (i, row) in s.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v -= volume * cv[i] * cv[j];
            }
        }
        let trace = s[0][0] + s[1][1] + s[2][2];
        let mut inertia = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                inertia[i][j] = if i == j { trace - s[i][i] } else { -s[i][j] };
            }
        }
        let (moments, axes) = jacobi_eigen(inertia);
        let moments = equal_to_round_off(moments);
        let principal_axes = DQuat::from_mat3(&glam::DMat3::from_cols(axes[0], axes[1], axes[2]));
        let to_principal = principal_axes.inverse();
        let members = local
            .iter()
            .map(|s| ClumpSphere::new(to_principal * (s.centre - c), s.radius))
            .collect();
        Ok(Self {
            spheres,
            members,
            volume,
            centre_of_mass: origin + c,
            inertia,
            principal_moments: moments,
            principal_axes,
            exact,
        })
    }

    /// `n` equal spheres of radius `radius` (m) with centres `spacing` (m) apart on the x axis,
    /// symmetric about the origin (a collinear chain, as the source paper's pellet models are).
    pub fn collinear(n: usize, spacing: f64, radius: f64) -> Result<Self, DemError> {
        Self::new(collinear_chain(n, spacing, radius))
    }

    /// `n` equal spheres of radius `diameter`/2 (m) on the axis (x) of a cylinder of
    /// `diameter` and `length` (m), equally spaced and centred on the origin, so that the
    /// overall length of the cluster, (n - 1) s + diameter, equals `length`; this needs
    /// `length >= diameter` when n >= 2. For n = 1 the single sphere keeps the cylinder's
    /// diameter (radius `diameter`/2, as the paper's 1-sphere pellet model does), so its
    /// length is `diameter` whatever `length` is (which is still checked to be > 0).
    pub fn fit_cylinder(diameter: f64, length: f64, n: usize) -> Result<Self, DemError> {
        let d = positive("cylinder diameter", diameter)?;
        let l = positive("cylinder length", length)?;
        if n == 0 {
            return Err(invalid("number of spheres", 0.0, "at least 1"));
        }
        if n > 1 && l < d {
            return Err(invalid(
                "cylinder length",
                l,
                "at least the diameter when fitted with 2 or more spheres",
            ));
        }
        let spacing = if n > 1 { (l - d) / (n - 1) as f64 } else { 0.0 };
        Self::new(collinear_chain(n, spacing, 0.5 * d))
    }

    /// Reads a sphere list: one sphere per line as `x y z r` (m, whitespace separated), `#`
    /// starts a comment, blank lines are skipped. Errors name the line (1-based).
    pub fn from_sphere_list(text: &str) -> Result<Self, SphereListError> {
        const FIELDS: [&str; 4] = ["x", "y", "z", "r"];
        let mut spheres = Vec::new();
        for (index, raw) in text.lines().enumerate() {
            let line = index + 1;
            let fail = |message: String| SphereListError {
                line: Some(line),
                message,
            };
            let content = raw.split('#').next().unwrap_or("");
            let tokens: Vec<&str> = content.split_whitespace().collect();
            if tokens.is_empty() {
                continue;
            }
            if tokens.len() > 4 {
                return Err(fail(format!(
                    "{} fields, expected 4 (x y z r)",
                    tokens.len()
                )));
            }
            let mut v = [0.0; 4];
            for (k, name) in FIELDS.iter().enumerate() {
                let token = tokens
                    .get(k)
                    .ok_or_else(|| fail(format!("missing field {name} (expected x y z r)")))?;
                v[k] = token
                    .parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| {
                        fail(format!("field {name}: '{token}' is not a finite number"))
                    })?;
            }
            if v[3] <= 0.0 {
                return Err(fail(format!("radius {} must be > 0", v[3])));
            }
            spheres.push(ClumpSphere::new(DVec3::new(v[0], v[1], v[2]), v[3]));
        }
        if spheres.is_empty() {
            return Err(SphereListError {
                line: None,
                message: "no spheres in the list".into(),
            });
        }
        Self::new(spheres).map_err(|e| SphereListError {
            line: None,
            message: e.to_string(),
        })
    }

    /// The member spheres as given (input frame), m.
    pub fn spheres(&self) -> &[ClumpSphere] {
        &self.spheres
    }

    /// The member spheres in the principal frame, centres relative to the centre of mass, m.
    pub fn members(&self) -> &[ClumpSphere] {
        &self.members
    }

    /// Volume of the union of the spheres, m^3.
    pub fn volume(&self) -> f64 {
        self.volume
    }

    /// Mass for a uniform `density` (kg/m^3), kg.
    pub fn mass(&self, density: f64) -> f64 {
        density * self.volume
    }

    /// Centre of mass in the input frame, m.
    pub fn centre_of_mass(&self) -> DVec3 {
        self.centre_of_mass
    }

    /// Inertia tensor about the centre of mass, input frame axes, per unit density, m^5
    /// (multiply by the density in kg/m^3 for kg m^2).
    pub fn inertia_per_density(&self) -> [[f64; 3]; 3] {
        self.inertia
    }

    /// Principal moments about the centre of mass per unit density, ascending, m^5.
    pub fn principal_moments_per_density(&self) -> DVec3 {
        self.principal_moments
    }

    /// Principal moments of inertia for a uniform `density` (kg/m^3), ascending, kg m^2.
    pub fn principal_moments(&self, density: f64) -> DVec3 {
        density * self.principal_moments
    }

    /// The rotation from the principal frame to the input frame: a point p of the principal
    /// frame is at `principal_axes() * p + centre_of_mass()` in the input frame. Its columns
    /// (images of x, y, z) are the principal axes of the ascending moments.
    pub fn principal_axes(&self) -> DQuat {
        self.principal_axes
    }

    /// Radius of the smallest sphere about the centre of mass that holds the clump, m.
    pub fn bounding_radius(&self) -> f64 {
        self.members
            .iter()
            .map(|s| s.centre.length() + s.radius)
            .fold(0.0, f64::max)
    }

    /// True when the mass properties were computed by exact formulas only.
    pub fn is_exact(&self) -> bool {
        self.exact
    }
}

/// A problem in a sphere list ([`ClumpTemplate::from_sphere_list`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SphereListError {
    /// The line (1-based), or `None` for a problem of the whole list.
    pub line: Option<usize>,
    /// What is wrong, in words.
    pub message: String,
}

impl fmt::Display for SphereListError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "line {line}: {}", self.message),
            None => f.write_str(&self.message),
        }
    }
}

impl std::error::Error for SphereListError {}

fn invalid(name: &str, value: f64, allowed: &str) -> DemError {
    DemError::InvalidParameter {
        name: name.into(),
        value,
        allowed: allowed.into(),
    }
}

fn positive(name: &str, value: f64) -> Result<f64, DemError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(invalid(name, value, "finite and > 0"))
    }
}

fn validate(spheres: &[ClumpSphere], integration: Integration) -> Result<(), DemError> {
    if spheres.is_empty() {
        return Err(invalid("clump spheres (count)", 0.0, "at least one sphere"));
    }
    if let Integration::Numerical(n) = integration
        && n < 2
    {
        return Err(invalid(
            "integration grid",
            n as f64,
            "at least 2 lines per side",
        ));
    }
    for (i, s) in spheres.iter().enumerate() {
        positive(&format!("clump spheres[{i}].radius"), s.radius)?;
        for (axis, v) in ["x", "y", "z"].iter().zip(s.centre.to_array()) {
            if !v.is_finite() {
                return Err(invalid(
                    &format!("clump spheres[{i}].centre.{axis}"),
                    v,
                    "finite",
                ));
            }
        }
    }
    Ok(())
}

/// `n` spheres of radius `r` on the x axis, `spacing` apart, centred on the origin.
fn collinear_chain(n: usize, spacing: f64, r: f64) -> Vec<ClumpSphere> {
    let first = -0.5 * spacing * (n as f64 - 1.0);
    (0..n)
        .map(|i| ClumpSphere::new(DVec3::new(first + spacing * i as f64, 0.0, 0.0), r))
        .collect()
}

/// Volume, first moments (m^4) and second moments int x x^T dV (m^5) of a solid.
#[derive(Debug, Default, Clone)]
struct Moments {
    volume: f64,
    first: DVec3,
    second: [[f64; 3]; 3],
}

impl Moments {
    fn add(&mut self, other: &Moments) {
        self.volume += other.volume;
        self.first += other.first;
        for i in 0..3 {
            for j in 0..3 {
                self.second[i][j] += other.second[i][j];
            }
        }
    }
}

/// The connected components of the overlap graph, each as ascending sphere indices.
fn overlap_components(spheres: &[ClumpSphere]) -> Vec<Vec<usize>> {
    let n = spheres.len();
    let mut label: Vec<usize> = (0..n).collect();
    fn root(label: &mut [usize], mut i: usize) -> usize {
        while label[i] != i {
            label[i] = label[label[i]];
            i = label[i];
        }
        i
    }
    for i in 0..n {
        for j in i + 1..n {
            let d = spheres[i].centre.distance(spheres[j].centre);
            if d < spheres[i].radius + spheres[j].radius {
                let (a, b) = (root(&mut label, i), root(&mut label, j));
                label[a.max(b)] = a.min(b);
            }
        }
    }
    let mut components: Vec<Vec<usize>> = Vec::new();
    let mut slot = vec![usize::MAX; n];
    for i in 0..n {
        let r = root(&mut label, i);
        if slot[r] == usize::MAX {
            slot[r] = components.len();
            components.push(Vec::new());
        }
        components[slot[r]].push(i);
    }
    components
}

/// The line through the centres as (point, unit direction), or `None` when they are not
/// collinear (to 1e-9 of the largest radius). Concentric spheres get the x axis.
fn collinear_axis(spheres: &[ClumpSphere]) -> Option<(DVec3, DVec3)> {
    let r_max = spheres.iter().map(|s| s.radius).fold(0.0, f64::max);
    let (mut a, mut b, mut far) = (0, 0, 0.0);
    for i in 0..spheres.len() {
        for j in i + 1..spheres.len() {
            let d = spheres[i].centre.distance(spheres[j].centre);
            if d > far {
                (a, b, far) = (i, j, d);
            }
        }
    }
    let p = spheres[a].centre;
    if far <= 1e-12 * r_max {
        return Some((p, DVec3::X));
    }
    let e = (spheres[b].centre - p) / far;
    let on_line = spheres.iter().all(|s| {
        let v = s.centre - p;
        (v - v.dot(e) * e).length() <= 1e-9 * r_max
    });
    on_line.then_some((p, e))
}

/// Exact moments of a union of balls centred on the line (p, e): a solid of revolution.
fn axial_moments(spheres: &[ClumpSphere], (p, e): (DVec3, DVec3)) -> Moments {
    let t: Vec<f64> = spheres.iter().map(|s| (s.centre - p).dot(e)).collect();
    let r2: Vec<f64> = spheres.iter().map(|s| s.radius * s.radius).collect();
    let mut breaks: Vec<f64> = Vec::new();
    for (s, &ti) in spheres.iter().zip(&t) {
        breaks.push(ti - s.radius);
        breaks.push(ti + s.radius);
    }
    let (lo, hi) = (
        breaks.iter().copied().fold(f64::INFINITY, f64::min),
        breaks.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    for i in 0..t.len() {
        for j in i + 1..t.len() {
            // r_i^2 - (x - t_i)^2 = r_j^2 - (x - t_j)^2 is linear in x.
            if t[i] != t[j] {
                let x = (r2[j] - t[j] * t[j] - r2[i] + t[i] * t[i]) / (2.0 * (t[i] - t[j]));
                if x > lo && x < hi {
                    breaks.push(x);
                }
            }
        }
    }
    breaks.sort_by(f64::total_cmp);
    breaks.dedup();
    // 3-point Gauss-Legendre on [-1, 1]: exact for polynomials of degree <= 5.
    let nodes = [
        (-(0.6f64.sqrt()), 5.0 / 9.0),
        (0.0, 8.0 / 9.0),
        (0.6f64.sqrt(), 5.0 / 9.0),
    ];
    let profile = |k: usize, x: f64| r2[k] - (x - t[k]) * (x - t[k]);
    let (mut v, mut m1, mut szz, mut sperp) = (0.0, 0.0, 0.0, 0.0);
    for w in breaks.windows(2) {
        let (mid, half) = (0.5 * (w[0] + w[1]), 0.5 * (w[1] - w[0]));
        let dominant = (0..t.len()).max_by(|&i, &j| profile(i, mid).total_cmp(&profile(j, mid)));
        let Some(k) = dominant.filter(|&k| profile(k, mid) > 0.0) else {
            continue;
        };
        for (xi, weight) in nodes {
            let x = mid + half * xi;
            let area = PI * profile(k, x); // disc of radius^2 = profile
            let wt = weight * half;
            v += wt * area;
            m1 += wt * area * x;
            szz += wt * area * x * x;
            sperp += wt * area * profile(k, x) / 4.0; // int x_perp^2 dA = pi rho^4 / 4
        }
    }
    // x = p + t e + u, u perpendicular to e: S = V p p^T + m1 (p e^T + e p^T) + szz e e^T
    // + sperp (1 - e e^T).
    let (pa, ea) = (p.to_array(), e.to_array());
    let mut second = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            let delta = if i == j { 1.0 } else { 0.0 };
            second[i][j] = v * pa[i] * pa[j]
                + m1 * (pa[i] * ea[j] + ea[i] * pa[j])
                + szz * ea[i] * ea[j]
                + sperp * (delta - ea[i] * ea[j]);
        }
    }
    Moments {
        volume: v,
        first: v * p + m1 * e,
        second,
    }
}

/// Moments of a union of balls by an n x n midpoint grid in (x, y) over the bounding box,
/// with the union of the chords along z integrated exactly on each grid line.
fn grid_moments(spheres: &[ClumpSphere], n: usize) -> Moments {
    let lo = spheres
        .iter()
        .map(|s| s.centre - DVec3::splat(s.radius))
        .fold(DVec3::splat(f64::INFINITY), DVec3::min);
    let hi = spheres
        .iter()
        .map(|s| s.centre + DVec3::splat(s.radius))
        .fold(DVec3::splat(f64::NEG_INFINITY), DVec3::max);
    let o = 0.5 * (lo + hi); // integrate about the box centre, shift at the end
    let (hx, hy) = ((hi.x - lo.x) / n as f64, (hi.y - lo.y) / n as f64);
    let area = hx * hy;
    let mut chords: Vec<(f64, f64)> = Vec::with_capacity(spheres.len());
    // Accumulators: V, int x, int y, int z, xx, yy, zz, xy, xz, yz (about o).
    let mut acc = [0.0f64; 10];
    for i in 0..n {
        let x = lo.x + (i as f64 + 0.5) * hx - o.x;
        for j in 0..n {
            let y = lo.y + (j as f64 + 0.5) * hy - o.y;
            chords.clear();
            for s in spheres {
                let c = s.centre - o;
                let h2 = s.radius * s.radius - (x - c.x) * (x - c.x) - (y - c.y) * (y - c.y);
                if h2 > 0.0 {
                    let h = h2.sqrt();
                    chords.push((c.z - h, c.z + h));
                }
            }
            if chords.is_empty() {
                continue;
            }
            chords.sort_by(|a, b| a.0.total_cmp(&b.0));
            let (mut l0, mut l1, mut l2) = (0.0, 0.0, 0.0);
            let (mut a, mut b) = chords[0];
            for &(c0, c1) in chords[1..]
                .iter()
                .chain(std::iter::once(&(f64::INFINITY, 0.0)))
            {
                if c0 <= b {
                    b = b.max(c1);
                } else {
                    l0 += b - a;
                    l1 += 0.5 * (b * b - a * a);
                    l2 += (b * b * b - a * a * a) / 3.0;
                    (a, b) = (c0, c1);
                }
            }
            let terms = [
                l0,
                x * l0,
                y * l0,
                l1,
                x * x * l0,
                y * y * l0,
                l2,
                x * y * l0,
                x * l1,
                y * l1,
            ];
            for (s, t) in acc.iter_mut().zip(terms) {
                *s += area * t;
            }
        }
    }
    let v = acc[0];
    let f = DVec3::new(acc[1], acc[2], acc[3]);
    let so = [
        [acc[4], acc[7], acc[8]],
        [acc[7], acc[5], acc[9]],
        [acc[8], acc[9], acc[6]],
    ];
    // Shift to the common origin: int (o + y)(o + y)^T = V o o^T + o f^T + f o^T + S_o.
    let (oa, fa) = (o.to_array(), f.to_array());
    let mut second = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            second[i][j] = v * oa[i] * oa[j] + oa[i] * fa[j] + fa[i] * oa[j] + so[i][j];
        }
    }
    Moments {
        volume: v,
        first: v * o + f,
        second,
    }
}

/// Relative difference below which two principal moments are taken as equal.
const EQUAL_MOMENTS: f64 = 1e-12;

/// The ascending principal `moments` with those that agree to [`EQUAL_MOMENTS`] (relative to
/// the largest) made equal (two: their mean; all three: the middle one): a body symmetric about an axis whatever its input frame (a
/// collinear chain given along a tilted line, whose two equal moments the Jacobi rotations
/// leave a few ulps apart) is then an exact symmetric top, which the integrator turns by its
/// exact flow ([`crate::integrate::rigid::free_rotation_with_rates`]).
fn equal_to_round_off(moments: DVec3) -> DVec3 {
    let close = |a: f64, b: f64| (b - a) <= EQUAL_MOMENTS * moments.z;
    let [a, b, c] = moments.to_array();
    match (close(a, b), close(b, c)) {
        (true, true) => DVec3::splat(b),
        (true, false) => DVec3::new(0.5 * (a + b), 0.5 * (a + b), c),
        (false, true) => DVec3::new(a, 0.5 * (b + c), 0.5 * (b + c)),
        (false, false) => moments,
    }
}

/// Eigenvalues (ascending) and unit eigenvectors (a proper rotation's columns) of a symmetric
/// 3x3 matrix, by cyclic Jacobi rotations.
fn jacobi_eigen(matrix: [[f64; 3]; 3]) -> (DVec3, [DVec3; 3]) {
    let mut a = matrix;
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let scale: f64 = a.iter().flatten().map(|x| x * x).sum();
    for _sweep in 0..50 {
        let off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
        if off <= 1e-32 * scale {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            // Rotation in the (p, q) plane that zeroes a[p][q] (Numerical Recipes, sec. 11.1).
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            let r = 3 - p - q;
            let (app, aqq, apq) = (a[p][p], a[q][q], a[p][q]);
            let (arp, arq) = (a[r][p], a[r][q]);
            a[p][p] = app - t * apq;
            a[q][q] = aqq + t * apq;
            a[p][q] = 0.0;
            a[q][p] = 0.0;
            a[r][p] = c * arp - s * arq;
            a[p][r] = a[r][p];
            a[r][q] = s * arp + c * arq;
            a[q][r] = a[r][q];
            for row in v.iter_mut() {
                let (vp, vq) = (row[p], row[q]);
                row[p] = c * vp - s * vq;
                row[q] = s * vp + c * vq;
            }
        }
    }
    let mut order = [0, 1, 2];
    order.sort_by(|&i, &j| a[i][i].total_cmp(&a[j][j])); // stable: ties keep axis order
    let column = |k: usize| DVec3::new(v[0][k], v[1][k], v[2][k]);
    let mut axes = order.map(column);
    if axes[0].cross(axes[1]).dot(axes[2]) < 0.0 {
        axes[2] = -axes[2];
    }
    (DVec3::from_array(order.map(|k| a[k][k])), axes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobi_reconstructs_a_symmetric_matrix() {
        let m = [[2.0, -0.7, 0.3], [-0.7, 1.5, 0.9], [0.3, 0.9, 3.2]];
        let (values, axes) = jacobi_eigen(m);
        assert!(values.x <= values.y && values.y <= values.z);
        for i in 0..3 {
            for j in 0..3 {
                let r: f64 = (0..3).map(|k| values[k] * axes[k][i] * axes[k][j]).sum();
                assert!((r - m[i][j]).abs() < 1e-14, "({i},{j}): {r} vs {}", m[i][j]);
            }
        }
        assert!((axes[0].cross(axes[1]).dot(axes[2]) - 1.0).abs() < 1e-14);
    }
}
