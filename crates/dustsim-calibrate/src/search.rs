//! The search: response surfaces fitted to the points run so far, their misfit minimised, and
//! the points the next round runs.
//!
//! The method is a sequential response-surface design (Myers, Montgomery and Anderson-Cook,
//! Response Surface Methodology, 4th ed., 2016, chapters 5-7): an initial Latin hypercube over
//! the bounds; then each round fits every target component's surface to the points nearest
//! the best run so far (as many as the initial design: the first round's surface is global,
//! later ones close in on the minimum), minimises chi^2 on the surfaces, and runs the
//! minimum together with points a step away along each parameter in turn (the step halving
//! each round), which keep the local surface determined and its slopes measured where the
//! fit lands. Every choice is deterministic, so a stopped calibration proposes the same
//! points again and finds them already run.

use crate::evaluation::{ComponentSpec, Evaluation, PointResult};
use crate::fit::{Component, minimise};
use crate::plan::Plan;
use crate::surface::Surface;

/// chi^2 of a run's actual values against the measurements (measurement uncertainty only);
/// None when a component is missing.
pub fn measured_chi2(specs: &[ComponentSpec], result: &PointResult) -> Option<f64> {
    specs
        .iter()
        .zip(&result.components)
        .map(|(s, y)| y.map(|y| ((y - s.measured) / s.uncertainty).powi(2)))
        .sum()
}

/// The fit of the surfaces to the points run so far.
#[derive(Debug, Clone)]
pub struct SurfaceFit {
    /// The evaluation with the least actual chi^2 (index into the evaluations).
    pub best: usize,
    /// The evaluations the surfaces were fitted to.
    pub local: Vec<usize>,
    /// One surface per target component.
    pub surfaces: Vec<Surface>,
    /// The scaled point of least chi^2 on the surfaces.
    pub u: Vec<f64>,
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// The `n` evaluations nearest `centre` (scaled distance; ties by order), as indices.
pub fn nearest(evals: &[Evaluation], centre: &[f64], n: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..evals.len()).collect();
    order.sort_by(|&a, &b| {
        distance(&evals[a].u, centre)
            .total_cmp(&distance(&evals[b].u, centre))
            .then(a.cmp(&b))
    });
    order.truncate(n);
    order.sort_unstable();
    order
}

/// Fits the surface of `values(e)` over the evaluations `local` (those where it is known).
pub fn surface_of(
    plan: &Plan,
    evals: &[Evaluation],
    local: &[usize],
    value: impl Fn(&Evaluation) -> Option<f64>,
) -> Result<Surface, String> {
    let (u, y): (Vec<Vec<f64>>, Vec<f64>) = local
        .iter()
        .filter_map(|&k| value(&evals[k]).map(|y| (evals[k].u.clone(), y)))
        .unzip();
    Surface::fit(plan.degree, &u, &y)
}

impl SurfaceFit {
    /// The components the fit weighs, with their surfaces.
    pub fn components<'a>(&'a self, specs: &[ComponentSpec]) -> Vec<Component<'a>> {
        specs
            .iter()
            .zip(&self.surfaces)
            .map(|(s, surface)| Component {
                measured: s.measured,
                uncertainty: s.uncertainty,
                surface,
            })
            .collect()
    }
}

/// Fits the surfaces to the evaluations and finds their minimum.
pub fn fit_surfaces(
    plan: &Plan,
    specs: &[ComponentSpec],
    evals: &[Evaluation],
) -> Result<SurfaceFit, String> {
    let best = (0..evals.len())
        .filter_map(|k| measured_chi2(specs, &evals[k].result).map(|c| (k, c)))
        .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
        .map(|(k, _)| k)
        .ok_or("no point has a value for every target")?;
    let terms = plan.degree.terms(plan.parameters.len());
    let local = nearest(evals, &evals[best].u, plan.initial.max(2 * terms));
    let mut surfaces = Vec::with_capacity(specs.len());
    for (c, spec) in specs.iter().enumerate() {
        let s = surface_of(plan, evals, &local, |e| e.result.components[c])
            .map_err(|e| format!("target {}: {e}", spec.label))?;
        surfaces.push(s);
    }
    let mut fit = SurfaceFit {
        best,
        local,
        surfaces,
        u: Vec::new(),
    };
    let centre = vec![0.5; plan.parameters.len()];
    let starts = [evals[best].u.clone(), centre];
    fit.u = minimise(&fit.components(specs), &starts);
    Ok(fit)
}

/// The points round `round` (from 1) runs: the fit's minimum, then `per_round - 1` points a
/// step of 0.15 / 2^(round - 1) of the bounds away from it, along each parameter in turn
/// (alternating sides, reflected at the bounds). A point within 0.1 % of the bounds of one
/// already run, or of one before it in the round, is left out.
pub fn propose(plan: &Plan, fit: &SurfaceFit, evals: &[Evaluation], round: usize) -> Vec<Vec<f64>> {
    let p = plan.parameters.len();
    let step = 0.15 * 0.5f64.powi(round.saturating_sub(1) as i32);
    let mut out: Vec<Vec<f64>> = Vec::new();
    let mut candidates = vec![fit.u.clone()];
    for i in 1..plan.per_round {
        let n = (round - 1) * (plan.per_round - 1) + i - 1;
        let k = n % p;
        let sign = if (n / p).is_multiple_of(2) { 1.0 } else { -1.0 };
        let mut v = fit.u.clone();
        v[k] += sign * step;
        if !(0.0..=1.0).contains(&v[k]) {
            v[k] = fit.u[k] - sign * step;
        }
        v[k] = v[k].clamp(0.0, 1.0);
        candidates.push(v);
    }
    for c in candidates {
        // The point as its scenario will hold it (six significant digits).
        let values = plan.values(&c);
        let u: Vec<f64> = plan
            .parameters
            .iter()
            .zip(&values)
            .map(|(p, v)| p.scaled(*v))
            .collect();
        let close = |a: &[f64]| a.iter().zip(&u).all(|(x, y)| (x - y).abs() < 1e-3);
        if evals.iter().any(|e| close(&e.u)) || out.iter().any(|o| close(o)) {
            continue;
        }
        out.push(u);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::read_plan;

    #[test]
    fn proposals_step_along_each_parameter_and_skip_points_already_run() {
        let dir = std::env::temp_dir().join(format!("dustsim-propose-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("t.toml"),
            "[[interactions]]\npair = [\"a\", \"a\"]\nfriction = 0.3\nrestitution = 0.5\n[calibration]\ntest = \"drop\"\n",
        )
        .unwrap();
        let plan = read_plan(
            r#"
per_round = 3
[[test]]
name = "t"
base = "t.toml"
[[parameter]]
name = "mu"
key = "interactions[0].friction"
min = 0.0
max = 1.0
[[parameter]]
name = "e"
key = "interactions[0].restitution"
min = 0.2
max = 0.8
[[target]]
test = "t"
quantity = "restitution_mean"
measured = 1.0
uncertainty = 0.1
"#,
            &dir,
        )
        .unwrap();
        assert_eq!(plan.initial, 12);
        let fit = SurfaceFit {
            best: 0,
            local: vec![],
            surfaces: vec![],
            u: vec![0.5, 0.95],
        };
        let pts = propose(&plan, &fit, &[], 1);
        assert_eq!(pts.len(), 3);
        assert!(
            (pts[1][0] - 0.65).abs() < 1e-9 && (pts[1][1] - 0.95).abs() < 1e-9,
            "{pts:?}"
        );
        // 0.95 + 0.15 leaves the bounds: reflected to 0.80.
        assert!((pts[2][1] - 0.80).abs() < 1e-9, "{pts:?}");
        let run = Evaluation {
            name: "p-001".into(),
            round: 0,
            u: vec![0.5, 0.95],
            values: plan.values(&[0.5, 0.95]),
            result: PointResult {
                components: vec![Some(1.0)],
                quantities: Default::default(),
                units: Default::default(),
            },
        };
        let pts = propose(&plan, &fit, &[run], 2);
        // Round 2: the minimum was run already; steps of 0.075, negative side for mu.
        assert_eq!(pts.len(), 2, "{pts:?}");
        assert!((pts[0][0] - 0.425).abs() < 1e-9, "{pts:?}");
    }
}
