//! Parametric meshes. Every mesh is checked by `TriangleMesh::new`; its normals point to the side
//! the particles are on (into a drum, a tube, a container or a hopper; up from a plate).

use dustsim_core::math::portable::{cos, sin, tan};
use std::f64::consts::{PI, TAU};

use dustsim_core::math::DVec3;
use dustsim_core::wall::mesh::{MeshError, TriangleMesh};

/// Vertices and triangles being assembled.
#[derive(Debug, Default)]
struct Builder {
    vertices: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
}

impl Builder {
    fn vertex(&mut self, p: DVec3) -> u32 {
        self.vertices.push(p);
        (self.vertices.len() - 1) as u32
    }

    /// Adds a quad a-b-c-d (counter-clockwise seen from the side its normal points to).
    fn quad(&mut self, a: DVec3, b: DVec3, c: DVec3, d: DVec3) {
        let [ia, ib, ic, id] = [a, b, c, d].map(|p| self.vertex(p));
        self.triangles.push([ia, ib, ic]);
        self.triangles.push([ia, ic, id]);
    }

    fn build(self) -> Result<TriangleMesh, MeshError> {
        TriangleMesh::new(self.vertices, self.triangles).map(|(mesh, _)| mesh)
    }
}

/// A flat rectangle from `origin` spanned by `edge_u` and `edge_v`, split into `nu` x `nv` cells
/// of two triangles; normal along edge_u x edge_v.
pub fn plate(
    origin: DVec3,
    edge_u: DVec3,
    edge_v: DVec3,
    nu: usize,
    nv: usize,
) -> Result<TriangleMesh, MeshError> {
    let (nu, nv) = (nu.max(1), nv.max(1));
    let mut b = Builder::default();
    let at = |i: usize, j: usize| {
        origin + edge_u * (i as f64 / nu as f64) + edge_v * (j as f64 / nv as f64)
    };
    for j in 0..nv {
        for i in 0..nu {
            b.quad(at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
        }
    }
    b.build()
}

/// Ends of a drum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DrumEnds {
    /// Flat end discs.
    Flat,
    /// Conical ends narrowing to an axial opening.
    Cone {
        /// Half-angle of the cone measured from the axis, rad.
        half_angle: f64,
        /// Diameter of the opening at the tip, m.
        opening_diameter: f64,
    },
}

/// A drum with longitudinal lifters (vanes), its axis along +x from x = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drum {
    /// Inner diameter of the cylindrical part, m.
    pub inner_diameter: f64,
    /// Length of the cylindrical part, m.
    pub length: f64,
    /// Number of lifters, equally spaced, the first at the bottom (-z).
    pub lifters: usize,
    /// Radial height of a lifter, m.
    pub lifter_height: f64,
    /// Thickness of a lifter, m.
    pub lifter_thickness: f64,
    /// Length of a lifter along the axis, m (centred in the drum).
    pub lifter_length: f64,
    /// The ends.
    pub ends: DrumEnds,
    /// Segments around the circumference.
    pub segments: usize,
}

impl Drum {
    /// The EN 15051 rotating drum (testers.md section 1): 300 mm inner diameter, 230 mm
    /// cylindrical length, eight 25 mm by 230 mm vanes, 2 mm thick (a default, the standard's
    /// thickness is not stated in our sources), flat ends (the standard's conical ends are of
    /// unknown size), 96 segments around.
    pub fn en15051() -> Self {
        Self {
            inner_diameter: 0.3,
            length: 0.23,
            lifters: 8,
            lifter_height: 0.025,
            lifter_thickness: 0.002,
            lifter_length: 0.23,
            ends: DrumEnds::Flat,
            segments: 96,
        }
    }

    /// The drum's meshes: the shell with its ends (one closed mesh, normals inward), then one
    /// mesh per lifter (an open box standing on the shell: two sides, the top and the two ends,
    /// normals outward).
    pub fn meshes(&self) -> Result<Vec<TriangleMesh>, MeshError> {
        let mut out = vec![self.shell()?];
        for k in 0..self.lifters {
            out.push(self.lifter(k)?);
        }
        Ok(out)
    }

    /// The drum as one mesh: the shell with its ends and the lifters as separate components (they
    /// share no edges), so that one load (the drive torque) covers all of it.
    pub fn mesh(&self) -> Result<TriangleMesh, MeshError> {
        combine(&self.meshes()?)
    }

    /// The shell with its ends, without lifters.
    pub fn shell_mesh(&self) -> Result<TriangleMesh, MeshError> {
        self.shell()
    }

    /// The cylindrical shell alone (an open tube, normals inward), so that contacts with it are
    /// told apart from those with the end walls.
    pub fn cylinder_mesh(&self) -> Result<TriangleMesh, MeshError> {
        self.surfaces(true, false).build()
    }

    /// The two end walls alone (flat discs or cones, normals inward).
    pub fn ends_mesh(&self) -> Result<TriangleMesh, MeshError> {
        self.surfaces(false, true).build()
    }

    /// All lifters as one mesh (None without lifters), so that the load on the vanes is reported
    /// apart from the shell's.
    pub fn lifters_mesh(&self) -> Result<Option<TriangleMesh>, MeshError> {
        if self.lifters == 0 {
            return Ok(None);
        }
        let lifters: Vec<TriangleMesh> = (0..self.lifters)
            .map(|k| self.lifter(k))
            .collect::<Result<_, _>>()?;
        combine(&lifters).map(Some)
    }

    /// Angular position of lifter k, rad, measured about +x from -z.
    pub fn lifter_angle(&self, k: usize) -> f64 {
        TAU * k as f64 / self.lifters.max(1) as f64
    }

    /// The point at angle `a` (about +x, from -z) and radius `r` at axial position `x`.
    fn around(x: f64, r: f64, a: f64) -> DVec3 {
        DVec3::new(x, r * sin(a), -r * cos(a))
    }

    fn shell(&self) -> Result<TriangleMesh, MeshError> {
        self.surfaces(true, true).build()
    }

    /// The cylinder and/or the ends, assembled.
    fn surfaces(&self, cylinder: bool, ends: bool) -> Builder {
        let r = 0.5 * self.inner_diameter;
        let n = self.segments.max(8);
        let angle = |i: usize| TAU * i as f64 / n as f64;
        let mut b = Builder::default();
        for i in (0..n).filter(|_| cylinder) {
            let (a0, a1) = (angle(i), angle(i + 1));
            // Inward normals: counter-clockwise seen from the axis.
            b.quad(
                Self::around(0.0, r, a0),
                Self::around(self.length, r, a0),
                Self::around(self.length, r, a1),
                Self::around(0.0, r, a1),
            );
        }
        for (x, outward) in [(0.0, -1.0), (self.length, 1.0)]
            .into_iter()
            .filter(|_| ends)
        {
            match self.ends {
                DrumEnds::Flat => {
                    // Rings of cells about as wide as they are long, so that no sliver triangle
                    // spans the disc (a sliver's bounding box fills many cells of the contact
                    // grid).
                    let width = TAU * r / n as f64;
                    let rings = ((r / width).round() as usize).max(1);
                    let ring = |k: usize| r * k as f64 / rings as f64;
                    for i in 0..n {
                        let (a0, a1) = (angle(i), angle(i + 1));
                        let c = DVec3::new(x, 0.0, 0.0);
                        let (p0, p1) = (Self::around(x, ring(1), a0), Self::around(x, ring(1), a1));
                        let (ic, i0, i1) = (b.vertex(c), b.vertex(p0), b.vertex(p1));
                        b.triangles.push(if outward > 0.0 {
                            [ic, i1, i0]
                        } else {
                            [ic, i0, i1]
                        });
                        for k in 1..rings {
                            let q = [
                                Self::around(x, ring(k), a0),
                                Self::around(x, ring(k + 1), a0),
                                Self::around(x, ring(k + 1), a1),
                                Self::around(x, ring(k), a1),
                            ];
                            if outward > 0.0 {
                                b.quad(q[3], q[2], q[1], q[0]);
                            } else {
                                b.quad(q[0], q[1], q[2], q[3]);
                            }
                        }
                    }
                }
                DrumEnds::Cone {
                    half_angle,
                    opening_diameter,
                } => {
                    let ro = 0.5 * opening_diameter;
                    let depth = (r - ro) / tan(half_angle);
                    let xo = x + outward * depth;
                    for i in 0..n {
                        let (a0, a1) = (angle(i), angle(i + 1));
                        let quad = [
                            Self::around(x, r, a0),
                            Self::around(xo, ro, a0),
                            Self::around(xo, ro, a1),
                            Self::around(x, r, a1),
                        ];
                        if outward > 0.0 {
                            b.quad(quad[0], quad[1], quad[2], quad[3]);
                        } else {
                            b.quad(quad[3], quad[2], quad[1], quad[0]);
                        }
                    }
                }
            }
        }
        b
    }

    fn lifter(&self, k: usize) -> Result<TriangleMesh, MeshError> {
        let r = 0.5 * self.inner_diameter;
        let a = self.lifter_angle(k);
        let radial = Self::around(0.0, 1.0, a);
        let tangent = DVec3::new(0.0, cos(a), sin(a));
        let half = 0.5 * self.lifter_thickness;
        // The base sinks slightly below the shell so that no gap opens at the root.
        let root = (r * r - half * half).sqrt() - 1e-3 * self.lifter_height;
        let tip = r - self.lifter_height;
        let x0 = 0.5 * (self.length - self.lifter_length);
        let x1 = x0 + self.lifter_length;
        let p = |x: f64, depth: f64, side: f64| {
            DVec3::new(x, 0.0, 0.0) + radial * depth + tangent * (side * half)
        };
        let mut b = Builder::default();
        // Sides (normals along -tangent and +tangent), top (towards the axis), ends (along -x, +x).
        b.quad(
            p(x0, root, -1.0),
            p(x0, tip, -1.0),
            p(x1, tip, -1.0),
            p(x1, root, -1.0),
        );
        b.quad(
            p(x1, root, 1.0),
            p(x1, tip, 1.0),
            p(x0, tip, 1.0),
            p(x0, root, 1.0),
        );
        b.quad(
            p(x0, tip, -1.0),
            p(x0, tip, 1.0),
            p(x1, tip, 1.0),
            p(x1, tip, -1.0),
        );
        b.quad(
            p(x0, root, 1.0),
            p(x0, tip, 1.0),
            p(x0, tip, -1.0),
            p(x0, root, -1.0),
        );
        b.quad(
            p(x1, root, -1.0),
            p(x1, tip, -1.0),
            p(x1, tip, 1.0),
            p(x1, root, 1.0),
        );
        b.build()
    }
}

/// Meshes joined into one (as separate components).
fn combine(parts: &[TriangleMesh]) -> Result<TriangleMesh, MeshError> {
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for part in parts {
        let offset = vertices.len() as u32;
        vertices.extend_from_slice(&part.vertices);
        triangles.extend(part.triangles.iter().map(|t| t.map(|i| i + offset)));
    }
    TriangleMesh::new(vertices, triangles).map(|(mesh, _)| mesh)
}

/// Adds the inner wall of a cone frustum around the z axis, radius `r_bottom` at z = 0 and
/// `r_top` at z = `height`, `n` segments around, normals towards the axis.
fn frustum_wall(b: &mut Builder, n: usize, r_bottom: f64, r_top: f64, height: f64) {
    let at = |i: usize, r: f64, z: f64| {
        let a = TAU * i as f64 / n as f64;
        DVec3::new(r * cos(a), r * sin(a), z)
    };
    for i in 0..n {
        b.quad(
            at(i, r_bottom, 0.0),
            at(i, r_top, height),
            at(i + 1, r_top, height),
            at(i + 1, r_bottom, 0.0),
        );
    }
}

/// An open tube (both ends open) of `inner_diameter` and `height`, standing on z = 0 around the
/// z axis, normals inward, `segments` around.
pub fn tube(inner_diameter: f64, height: f64, segments: usize) -> Result<TriangleMesh, MeshError> {
    let mut b = Builder::default();
    frustum_wall(
        &mut b,
        segments.max(8),
        0.5 * inner_diameter,
        0.5 * inner_diameter,
        height,
    );
    b.build()
}

/// A cylindrical container with a floor (open at the top), standing on z = 0 around the z axis,
/// normals inward (the floor a fan of `segments` triangles, normal up).
pub fn container(
    inner_diameter: f64,
    height: f64,
    segments: usize,
) -> Result<TriangleMesh, MeshError> {
    let r = 0.5 * inner_diameter;
    let n = segments.max(8);
    let mut b = Builder::default();
    frustum_wall(&mut b, n, r, r, height);
    for i in 0..n {
        let (a0, a1) = (TAU * i as f64 / n as f64, TAU * (i + 1) as f64 / n as f64);
        let (c, p0, p1) = (
            b.vertex(DVec3::ZERO),
            b.vertex(DVec3::new(r * cos(a0), r * sin(a0), 0.0)),
            b.vertex(DVec3::new(r * cos(a1), r * sin(a1), 0.0)),
        );
        b.triangles.push([c, p0, p1]);
    }
    b.build()
}

/// A conical hopper around the z axis: `top_diameter` at z = `height`, narrowing to an outlet of
/// `outlet_diameter` at z = 0, normals inward.
pub fn hopper(
    top_diameter: f64,
    outlet_diameter: f64,
    height: f64,
    segments: usize,
) -> Result<TriangleMesh, MeshError> {
    let mut b = Builder::default();
    frustum_wall(
        &mut b,
        segments.max(8),
        0.5 * outlet_diameter,
        0.5 * top_diameter,
        height,
    );
    b.build()
}

/// A generated vessel of the laboratory tests, standing on z = 0 around the z axis (moved
/// into place by the caller), normals inward.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Vessel {
    /// An open tube ([`tube`]).
    Tube {
        /// Inner diameter, m.
        diameter: f64,
        /// Height, m.
        height: f64,
    },
    /// A cylindrical container with a floor, open at the top ([`container`]).
    Container {
        /// Inner diameter, m.
        diameter: f64,
        /// Height, m.
        height: f64,
    },
    /// A conical hopper, its outlet at the bottom ([`hopper`]).
    Hopper {
        /// Diameter at the top, m.
        top_diameter: f64,
        /// Diameter of the outlet, m.
        outlet_diameter: f64,
        /// Height, m.
        height: f64,
    },
}

impl Vessel {
    /// The scenario's name of the kind.
    pub fn kind(&self) -> &'static str {
        match self {
            Vessel::Tube { .. } => "tube",
            Vessel::Container { .. } => "container",
            Vessel::Hopper { .. } => "hopper",
        }
    }

    /// The mesh, `segments` around.
    pub fn mesh(&self, segments: usize) -> Result<TriangleMesh, MeshError> {
        match *self {
            Vessel::Tube { diameter, height } => tube(diameter, height, segments),
            Vessel::Container { diameter, height } => container(diameter, height, segments),
            Vessel::Hopper {
                top_diameter,
                outlet_diameter,
                height,
            } => hopper(top_diameter, outlet_diameter, height, segments),
        }
    }

    /// The inside volume, m^3 (of the polygonal mesh with `segments` sides: the area of a
    /// regular polygon of circumradius r is (n/2) r^2 sin(2 pi / n)).
    pub fn volume(&self, segments: usize) -> f64 {
        let n = segments.max(8) as f64;
        let area = |d: f64| 0.5 * n * (0.5 * d).powi(2) * sin(TAU / n);
        match *self {
            Vessel::Tube { diameter, height } | Vessel::Container { diameter, height } => {
                area(diameter) * height
            }
            Vessel::Hopper {
                top_diameter,
                outlet_diameter,
                height,
            } => {
                let (a, b) = (area(top_diameter), area(outlet_diameter));
                height / 3.0 * (a + b + (a * b).sqrt())
            }
        }
    }
}

/// Half-angle of a cone from the axis, rad, for ends given as `degrees`.
pub fn degrees(deg: f64) -> f64 {
    deg * PI / 180.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn en15051_drum_meshes_are_valid_and_sized() {
        let drum = Drum::en15051();
        let meshes = drum.meshes().unwrap();
        assert_eq!(meshes.len(), 9);
        let shell_area = meshes[0].area();
        let expected = PI * 0.3 * 0.23 + 2.0 * PI * 0.15 * 0.15;
        assert!(
            (shell_area / expected - 1.0).abs() < 0.002,
            "{shell_area} vs {expected}"
        );
        let (lo, hi) = meshes[1].bounds();
        assert!((hi.x - lo.x - 0.23).abs() < 1e-12);
        assert!(lo.z < -0.15 + 0.0251 && hi.z > -0.1251 - 1e-9, "{lo} {hi}");
        let cone = Drum {
            ends: DrumEnds::Cone {
                half_angle: degrees(45.0),
                opening_diameter: 0.05,
            },
            ..drum
        };
        assert!(cone.meshes().is_ok());
    }

    #[test]
    fn shell_normals_point_to_the_axis_and_plate_normal_is_up() {
        let shell = &Drum::en15051().meshes().unwrap()[0];
        for t in 0..96 {
            let [a, b, c] = shell.corners(t);
            let centre = (a + b + c) / 3.0;
            let towards_axis = DVec3::new(0.0, -centre.y, -centre.z);
            assert!(shell.normals[t].dot(towards_axis) > 0.0);
        }
        let p = plate(DVec3::ZERO, DVec3::X, DVec3::Y, 3, 2).unwrap();
        assert_eq!(p.triangles.len(), 12);
        assert!(p.normals.iter().all(|n| (*n - DVec3::Z).length() < 1e-12));
        for mesh in [
            tube(0.06, 0.2, 64).unwrap(),
            container(0.1, 0.13, 64).unwrap(),
            hopper(0.2, 0.03, 0.15, 64).unwrap(),
        ] {
            for t in 0..mesh.triangles.len() {
                let [a, b, c] = mesh.corners(t);
                let centre = (a + b + c) / 3.0;
                let n = mesh.normals[t];
                if n.z.abs() > 0.99 {
                    assert!(n.z > 0.0, "the floor faces up: triangle {t}");
                } else {
                    assert!(
                        n.dot(DVec3::new(-centre.x, -centre.y, 0.0)) > 0.0,
                        "triangle {t}"
                    );
                }
            }
        }
    }
}
