//! Response surfaces: a polynomial in the parameters fitted by least squares to the values a
//! simulated test gave at the points run, standing in for the test between them.
//!
//! The parameters enter in *scaled* form, u = (value - min) / (max - min), so that every
//! parameter spans [0, 1] and the coefficients are comparable. A linear surface has 1 + p
//! terms, a quadratic one (1 + p)(2 + p) / 2: the constant, the p linear terms and every
//! product u_i u_j with i <= j. The fit is the least-squares solution by singular value
//! decomposition (Golub and Van Loan, Matrix Computations, section 5.5), so that a design
//! that does not determine every term gives the minimum-norm coefficients instead of failing.

use nalgebra::{DMatrix, DVector};

/// The polynomial degree of a response surface.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Degree {
    /// Constant and linear terms.
    Linear,
    /// Constant, linear, and every product of two parameters (squares included).
    Quadratic,
}

impl Degree {
    /// The number of terms of the surface over `dim` parameters.
    pub fn terms(self, dim: usize) -> usize {
        match self {
            Degree::Linear => 1 + dim,
            Degree::Quadratic => (1 + dim) * (2 + dim) / 2,
        }
    }

    /// The name in a calibration file (`"linear"`, `"quadratic"`).
    pub fn name(self) -> &'static str {
        match self {
            Degree::Linear => "linear",
            Degree::Quadratic => "quadratic",
        }
    }
}

/// The terms of the surface at the scaled point `u`, written into `out` (cleared first).
fn basis(degree: Degree, u: &[f64], out: &mut Vec<f64>) {
    out.clear();
    out.push(1.0);
    // Centred on the middle of the bounds: better conditioned products.
    out.extend(u.iter().map(|x| x - 0.5));
    if degree == Degree::Quadratic {
        for i in 0..u.len() {
            for j in i..u.len() {
                out.push((u[i] - 0.5) * (u[j] - 0.5));
            }
        }
    }
}

/// A fitted response surface of one quantity.
#[derive(Debug, Clone, PartialEq)]
pub struct Surface {
    /// The polynomial degree.
    pub degree: Degree,
    /// The number of parameters.
    pub dim: usize,
    /// The coefficients, in the order of the terms (constant, linear, products).
    pub coefficients: Vec<f64>,
    /// The standard deviation of the fit's residuals, sqrt(sum of squares / (n - terms)), in
    /// the quantity's unit: the simulation's scatter about the surface together with what the
    /// polynomial cannot follow. Zero when the points do not exceed the terms (not known).
    pub residual_sd: f64,
    /// The number of points fitted.
    pub points: usize,
}

impl Surface {
    /// The least-squares surface of `degree` through the values `y` at the scaled points `u`.
    /// An error when there are fewer points than terms or a point has the wrong dimension.
    pub fn fit(degree: Degree, u: &[Vec<f64>], y: &[f64]) -> Result<Surface, String> {
        let dim = u.first().map_or(0, Vec::len);
        let terms = degree.terms(dim);
        if u.len() != y.len() {
            return Err(format!("{} points but {} values", u.len(), y.len()));
        }
        if u.len() < terms {
            return Err(format!(
                "a {} surface over {dim} parameters has {terms} terms: it needs at least {terms} points, not {}",
                degree.name(),
                u.len()
            ));
        }
        if u.iter().any(|p| p.len() != dim) {
            return Err("points of different dimensions".into());
        }
        if y.iter().any(|v| !v.is_finite()) {
            return Err("a value that is not a finite number".into());
        }
        let mut row = Vec::with_capacity(terms);
        let mut a = DMatrix::<f64>::zeros(u.len(), terms);
        for (i, p) in u.iter().enumerate() {
            basis(degree, p, &mut row);
            for (j, v) in row.iter().enumerate() {
                a[(i, j)] = *v;
            }
        }
        let b = DVector::from_column_slice(y);
        let svd = a.clone().svd(true, true);
        let largest = svd.singular_values.max();
        let c = svd
            .solve(&b, largest * 1e-10)
            .map_err(|e| format!("least squares failed: {e}"))?;
        let residual = &a * &c - &b;
        let dof = u.len() - terms;
        let residual_sd = if dof > 0 {
            (residual.norm_squared() / dof as f64).sqrt()
        } else {
            0.0
        };
        Ok(Surface {
            degree,
            dim,
            coefficients: c.iter().copied().collect(),
            residual_sd,
            points: u.len(),
        })
    }

    /// The surface's value at the scaled point `u`.
    pub fn value(&self, u: &[f64]) -> f64 {
        let mut row = Vec::with_capacity(self.coefficients.len());
        basis(self.degree, u, &mut row);
        row.iter().zip(&self.coefficients).map(|(a, b)| a * b).sum()
    }

    /// The gradient with respect to the scaled parameters at `u` (quantity per unit of u,
    /// that is per the whole bounds of each parameter).
    pub fn gradient(&self, u: &[f64]) -> Vec<f64> {
        let p = self.dim;
        let c = &self.coefficients;
        let mut g: Vec<f64> = (0..p).map(|i| c[1 + i]).collect();
        if self.degree == Degree::Quadratic {
            let mut k = 1 + p;
            for i in 0..p {
                for j in i..p {
                    let (xi, xj) = (u[i] - 0.5, u[j] - 0.5);
                    if i == j {
                        g[i] += 2.0 * c[k] * xi;
                    } else {
                        g[i] += c[k] * xj;
                        g[j] += c[k] * xi;
                    }
                    k += 1;
                }
            }
        }
        g
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: usize) -> Vec<Vec<f64>> {
        let mut u = Vec::new();
        for i in 0..n {
            for j in 0..n {
                u.push(vec![i as f64 / (n - 1) as f64, j as f64 / (n - 1) as f64]);
            }
        }
        u
    }

    #[test]
    fn a_quadratic_is_recovered_exactly_with_its_gradient() {
        let f = |u: &[f64]| 1.0 + 2.0 * u[0] - 3.0 * u[1] + 0.5 * u[0] * u[0] + 4.0 * u[0] * u[1];
        let u = grid(4);
        let y: Vec<f64> = u.iter().map(|p| f(p)).collect();
        let s = Surface::fit(Degree::Quadratic, &u, &y).unwrap();
        assert!(s.residual_sd < 1e-12, "{}", s.residual_sd);
        let p = [0.3, 0.8];
        assert!((s.value(&p) - f(&p)).abs() < 1e-12);
        let g = s.gradient(&p);
        assert!(
            (g[0] - (2.0 + 1.0 * 0.3 + 4.0 * 0.8)).abs() < 1e-10,
            "{g:?}"
        );
        assert!((g[1] - (-3.0 + 4.0 * 0.3)).abs() < 1e-10, "{g:?}");
    }

    #[test]
    fn a_linear_surface_through_a_curve_reports_its_misfit() {
        let u: Vec<Vec<f64>> = (0..5).map(|i| vec![i as f64 / 4.0]).collect();
        let y: Vec<f64> = u.iter().map(|p| p[0] * p[0]).collect();
        let s = Surface::fit(Degree::Linear, &u, &y).unwrap();
        // Slope of the least-squares line through x^2 at 0, 1/4, ..., 1: 1.
        assert!((s.gradient(&[0.2])[0] - 1.0).abs() < 1e-12);
        assert!(s.residual_sd > 0.05, "{}", s.residual_sd);
    }

    #[test]
    fn too_few_points_are_refused_with_the_count_needed() {
        let u = vec![vec![0.0, 0.0], vec![1.0, 0.0], vec![0.0, 1.0]];
        let e = Surface::fit(Degree::Quadratic, &u, &[1.0, 2.0, 3.0]).unwrap_err();
        assert!(e.contains("at least 6 points"), "{e}");
    }
}
