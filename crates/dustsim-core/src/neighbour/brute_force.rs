//! Brute-force O(N^2) pair search: the oracle the Verlet list is tested against.

use crate::math::DVec3;

/// All pairs (i, j), i < j, whose surfaces are closer than `skin` (m), in ascending order.
pub fn pairs_within(positions: &[DVec3], radii: &[f64], skin: f64) -> Vec<[u32; 2]> {
    let mut out = Vec::new();
    for i in 0..positions.len() {
        for j in i + 1..positions.len() {
            let reach = radii[i] + radii[j] + skin;
            if positions[i].distance_squared(positions[j]) < reach * reach {
                out.push([i as u32, j as u32]);
            }
        }
    }
    out
}
