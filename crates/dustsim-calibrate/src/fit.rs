//! The fit on the response surfaces: the misfit chi^2 = sum over the target components of
//! ((surface - measured) / uncertainty)^2, minimised within the parameters' bounds by the
//! Nelder-Mead simplex method (argmin), and the linearised analysis of the minimum: each
//! target's sensitivity to each parameter, the parameters' standard errors from the inverse
//! of the information matrix J^T W J, and its eigen-directions, of which those that the
//! targets leave loose (a parameter not pinned down, or two trading off along a valley) are
//! named.
//!
//! The uncertainty of a component is the measurement's, combined in quadrature with the
//! scatter of the simulated values about their surface (its residual standard deviation), so
//! that a noisy test does not claim a sharper fit than its runs support.

use argmin::core::{CostFunction, Error, Executor, State};
use argmin::solver::neldermead::NelderMead;
use nalgebra::DMatrix;

use crate::surface::Surface;

/// One measured value the fit should match, with its surface.
#[derive(Debug, Clone)]
pub struct Component<'a> {
    /// The measured value, in the quantity's unit.
    pub measured: f64,
    /// The measurement's standard uncertainty, in the quantity's unit.
    pub uncertainty: f64,
    /// The simulated test's response surface of the quantity.
    pub surface: &'a Surface,
}

impl Component<'_> {
    /// The uncertainty the fit weighs this component with: the measurement's and the
    /// surface's residual scatter combined, sqrt(u^2 + sd^2).
    pub fn weight_sd(&self) -> f64 {
        self.uncertainty.hypot(self.surface.residual_sd)
    }
}

/// chi^2 at the scaled point `u`: the sum of squared normalised residuals.
pub fn chi2(components: &[Component], u: &[f64]) -> f64 {
    components
        .iter()
        .map(|c| ((c.surface.value(u) - c.measured) / c.weight_sd()).powi(2))
        .sum()
}

/// The cost argmin minimises: chi^2 at the point clamped into the bounds, plus a penalty that
/// grows with the distance outside them (so that the simplex comes back inside).
struct Misfit<'a, 'b> {
    components: &'b [Component<'a>],
}

fn clamped(u: &[f64]) -> Vec<f64> {
    u.iter().map(|x| x.clamp(0.0, 1.0)).collect()
}

impl CostFunction for Misfit<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, u: &Self::Param) -> Result<f64, Error> {
        let inside = clamped(u);
        let outside: f64 = u.iter().zip(&inside).map(|(a, b)| (a - b).powi(2)).sum();
        Ok(chi2(self.components, &inside) * (1.0 + 1e3 * outside) + 1e3 * outside)
    }
}

/// The scaled point within [0, 1]^p of least chi^2, the best of a Nelder-Mead search from
/// each of `starts` (a simplex of side 0.1 about each). Deterministic.
pub fn minimise(components: &[Component], starts: &[Vec<f64>]) -> Vec<f64> {
    let mut best: Option<(f64, Vec<f64>)> = None;
    for start in starts {
        let dim = start.len();
        let mut simplex = vec![start.clone()];
        for k in 0..dim {
            let mut v = start.clone();
            v[k] += if v[k] > 0.5 { -0.1 } else { 0.1 };
            simplex.push(v);
        }
        let found = NelderMead::new(simplex)
            .with_sd_tolerance(1e-12)
            .ok()
            .and_then(|solver| {
                Executor::new(Misfit { components }, solver)
                    .configure(|state| state.max_iters(2000))
                    .run()
                    .ok()
            })
            .and_then(|res| res.state().get_best_param().cloned());
        let u = clamped(&found.unwrap_or_else(|| start.clone()));
        let c = chi2(components, &u);
        if best.as_ref().is_none_or(|(b, _)| c < *b) {
            best = Some((c, u));
        }
    }
    best.map_or_else(Vec::new, |(_, u)| u)
}

/// A direction in parameter space and how far the targets let the fit move along it.
#[derive(Debug, Clone)]
pub struct Direction {
    /// Unit vector in scaled parameters (each parameter's share of the direction).
    pub vector: Vec<f64>,
    /// One standard deviation along it, in fractions of the bounds (infinite when the
    /// targets do not depend on it at all).
    pub extent: f64,
}

/// The linearised analysis at the fitted point.
#[derive(Debug, Clone)]
pub struct Linearised {
    /// d(component) / d(parameter) in the components' and parameters' units, component by
    /// component (rows) and parameter by parameter (columns).
    pub sensitivity: Vec<Vec<f64>>,
    /// Each parameter's standard error, in its unit (infinite where not determined).
    pub standard_error: Vec<f64>,
    /// Correlations of the parameters' errors (NaN where a parameter is not determined).
    pub correlation: Vec<Vec<f64>>,
    /// The information matrix's eigen-directions, loosest first.
    pub directions: Vec<Direction>,
}

/// A direction is loose when one standard deviation along it spans more than this share of
/// the bounds: the targets then leave a quarter or more of the allowed range open.
pub const LOOSE_EXTENT: f64 = 0.25;

/// The linearised analysis of `components` at the scaled point `u`; `ranges` are the
/// parameters' bounds widths (max - min), to turn scaled slopes into physical ones.
pub fn linearise(components: &[Component], u: &[f64], ranges: &[f64]) -> Linearised {
    let p = u.len();
    let n = components.len();
    // Jacobian over scaled parameters, rows weighted by 1 / sd.
    let mut j = DMatrix::<f64>::zeros(n, p);
    let mut sensitivity = Vec::with_capacity(n);
    for (i, c) in components.iter().enumerate() {
        let g = c.surface.gradient(u);
        let w = 1.0 / c.weight_sd();
        for k in 0..p {
            j[(i, k)] = g[k] * w;
        }
        sensitivity.push(g.iter().zip(ranges).map(|(g, r)| g / r).collect());
    }
    let info = j.transpose() * &j;
    let eigen = info.clone().symmetric_eigen();
    let largest = eigen.eigenvalues.iter().fold(0.0f64, |a, b| a.max(*b));
    let floor = largest * 1e-12;
    let mut directions: Vec<Direction> = (0..p)
        .map(|k| {
            let lambda = eigen.eigenvalues[k];
            let mut vector: Vec<f64> = eigen.eigenvectors.column(k).iter().copied().collect();
            // Sign convention: the largest component positive.
            let big = vector
                .iter()
                .copied()
                .fold(0.0f64, |a, b| if b.abs() > a.abs() { b } else { a });
            if big < 0.0 {
                vector.iter_mut().for_each(|v| *v = -*v);
            }
            let extent = if lambda > floor && lambda > 0.0 {
                1.0 / lambda.sqrt()
            } else {
                f64::INFINITY
            };
            Direction { vector, extent }
        })
        .collect();
    directions.sort_by(|a, b| b.extent.total_cmp(&a.extent));
    // Covariance of the scaled parameters: the pseudo-inverse of the information matrix;
    // a direction it does not determine makes every parameter in it undetermined.
    let mut cov = DMatrix::<f64>::zeros(p, p);
    let mut undetermined = vec![false; p];
    for d in &directions {
        if d.extent.is_finite() {
            for a in 0..p {
                for b in 0..p {
                    cov[(a, b)] += d.extent * d.extent * d.vector[a] * d.vector[b];
                }
            }
        } else {
            // A parameter with a share above 0.1 (1 % of the direction) in it.
            for (a, v) in d.vector.iter().enumerate() {
                if v.abs() > 0.1 {
                    undetermined[a] = true;
                }
            }
        }
    }
    let standard_error: Vec<f64> = (0..p)
        .map(|a| {
            if undetermined[a] {
                f64::INFINITY
            } else {
                cov[(a, a)].sqrt() * ranges[a]
            }
        })
        .collect();
    let correlation = (0..p)
        .map(|a| {
            (0..p)
                .map(|b| {
                    if undetermined[a] || undetermined[b] {
                        f64::NAN
                    } else {
                        cov[(a, b)] / (cov[(a, a)] * cov[(b, b)]).sqrt()
                    }
                })
                .collect()
        })
        .collect();
    Linearised {
        sensitivity,
        standard_error,
        correlation,
        directions,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::surface::Degree;

    fn surface(f: impl Fn(&[f64]) -> f64) -> Surface {
        let mut u = Vec::new();
        for i in 0..5 {
            for j in 0..5 {
                u.push(vec![i as f64 / 4.0, j as f64 / 4.0]);
            }
        }
        let y: Vec<f64> = u.iter().map(|p| f(p)).collect();
        Surface::fit(Degree::Quadratic, &u, &y).unwrap()
    }

    #[test]
    fn two_independent_targets_pin_both_parameters() {
        // y1 = u0, y2 = u1 + u0^2; measured at u = (0.3, 0.6).
        let a = surface(|u| u[0]);
        let b = surface(|u| u[1] + u[0] * u[0]);
        let comps = [
            Component {
                measured: 0.3,
                uncertainty: 0.01,
                surface: &a,
            },
            Component {
                measured: 0.6 + 0.09,
                uncertainty: 0.01,
                surface: &b,
            },
        ];
        let u = minimise(&comps, &[vec![0.5, 0.5]]);
        assert!(
            (u[0] - 0.3).abs() < 1e-5 && (u[1] - 0.6).abs() < 1e-5,
            "{u:?}"
        );
        // Parameters with ranges 2 and 0.5: y1 = (x0 - min)/2, so dy1/dx0 = 0.5.
        let lin = linearise(&comps, &u, &[2.0, 0.5]);
        assert!(
            (lin.sensitivity[0][0] - 0.5).abs() < 1e-9,
            "{:?}",
            lin.sensitivity
        );
        assert!(lin.sensitivity[0][1].abs() < 1e-9);
        // u0 is known to 0.01 (y1 alone), x0 = 2 u0: 0.02.
        assert!(
            (lin.standard_error[0] - 0.02).abs() < 1e-6,
            "{:?}",
            lin.standard_error
        );
        assert!(lin.directions.iter().all(|d| d.extent < LOOSE_EXTENT));
    }

    #[test]
    fn a_parameter_no_target_depends_on_is_undetermined() {
        let a = surface(|u| 2.0 * u[0]);
        let comps = [Component {
            measured: 1.0,
            uncertainty: 0.01,
            surface: &a,
        }];
        let u = minimise(&comps, &[vec![0.1, 0.1]]);
        assert!((u[0] - 0.5).abs() < 1e-5, "{u:?}");
        let lin = linearise(&comps, &u, &[1.0, 1.0]);
        assert!(lin.standard_error[0].is_finite());
        assert!(
            lin.standard_error[1].is_infinite(),
            "{:?}",
            lin.standard_error
        );
        let loose = &lin.directions[0];
        assert!(loose.extent.is_infinite());
        assert!((loose.vector[1] - 1.0).abs() < 1e-9, "{:?}", loose.vector);
    }

    #[test]
    fn two_parameters_trading_off_make_a_valley() {
        // One target of u0 + u1: the valley runs along (1, -1) / sqrt 2.
        let a = surface(|u| u[0] + u[1]);
        let comps = [Component {
            measured: 1.0,
            uncertainty: 0.01,
            surface: &a,
        }];
        let u = minimise(&comps, &[vec![0.2, 0.2]]);
        assert!((u[0] + u[1] - 1.0).abs() < 1e-6, "{u:?}");
        let lin = linearise(&comps, &u, &[1.0, 1.0]);
        let loose = &lin.directions[0];
        assert!(loose.extent.is_infinite());
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert!(
            (loose.vector[0].abs() - h).abs() < 1e-9
                && (loose.vector[0] + loose.vector[1]).abs() < 1e-9,
            "{:?}",
            loose.vector
        );
        // The stiff direction: sd 0.01 / |(1, 1)| = 0.00707.
        assert!((lin.directions[1].extent - 0.01 * h).abs() < 1e-9);
    }

    #[test]
    fn the_bounds_hold_the_fit_when_the_target_lies_beyond_them() {
        let a = surface(|u| u[0]);
        let comps = [Component {
            measured: 1.4,
            uncertainty: 0.01,
            surface: &a,
        }];
        let u = minimise(&comps, &[vec![0.5, 0.5]]);
        assert!((u[0] - 1.0).abs() < 1e-9, "{u:?}");
    }
}
