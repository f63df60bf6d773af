//! Closest point of a triangle to a point, with the feature it lies on (the face, one of the
//! three edges, or one of the three vertices): the Voronoi-region classification by barycentric
//! coordinates (as in Ericson 2005, Real-Time Collision Detection, section 5.1.5).

use crate::math::DVec3;

/// The part of a triangle a closest point lies on. Edge k joins vertices k and (k + 1) % 3.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Feature {
    /// The interior of the face.
    Face,
    /// Edge k (0, 1, 2).
    Edge(u8),
    /// Vertex k (0, 1, 2).
    Vertex(u8),
}

/// The point of triangle (a, b, c) closest to `p`, and its feature.
#[inline]
pub fn closest_point_on_triangle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> (DVec3, Feature) {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, Feature::Vertex(0));
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return (b, Feature::Vertex(1));
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let t = d1 / (d1 - d3);
        return (a + t * ab, Feature::Edge(0));
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return (c, Feature::Vertex(2));
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let t = d2 / (d2 - d6);
        return (a + t * ac, Feature::Edge(2));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (b + t * (c - b), Feature::Edge(1));
    }
    let denominator = 1.0 / (va + vb + vc);
    let v = vb * denominator;
    let w = vc * denominator;
    (a + ab * v + ac * w, Feature::Face)
}

#[cfg(test)]
mod tests {
    use super::*;

    const A: DVec3 = DVec3::ZERO;
    const B: DVec3 = DVec3::X;
    const C: DVec3 = DVec3::Y;

    #[test]
    fn regions_of_a_right_triangle() {
        let cases = [
            (
                DVec3::new(0.2, 0.2, 1.0),
                DVec3::new(0.2, 0.2, 0.0),
                Feature::Face,
            ),
            (DVec3::new(-1.0, -1.0, 0.5), A, Feature::Vertex(0)),
            (DVec3::new(2.0, -0.1, 0.0), B, Feature::Vertex(1)),
            (DVec3::new(-0.1, 3.0, 0.0), C, Feature::Vertex(2)),
            (
                DVec3::new(0.5, -1.0, 0.0),
                DVec3::new(0.5, 0.0, 0.0),
                Feature::Edge(0),
            ),
            (
                DVec3::new(1.0, 1.0, 0.3),
                DVec3::new(0.5, 0.5, 0.0),
                Feature::Edge(1),
            ),
            (
                DVec3::new(-2.0, 0.5, 0.0),
                DVec3::new(0.0, 0.5, 0.0),
                Feature::Edge(2),
            ),
        ];
        for (p, expected_point, expected_feature) in cases {
            let (q, f) = closest_point_on_triangle(p, A, B, C);
            assert!((q - expected_point).length() < 1e-12, "{p}: {q}");
            assert_eq!(f, expected_feature, "{p}");
        }
    }
}
