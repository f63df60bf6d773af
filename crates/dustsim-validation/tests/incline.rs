//! Sphere on an incline: rolls without slip while tan(t) <= 3.5 mu_s with acceleration
//! (5/7) g sin(t); slides above with g (sin t - mu_s cos t). Tolerance 1 %.

use dustsim_validation::incline::sphere_on_incline;

#[test]
fn sphere_rolls_below_and_slides_above_the_critical_angle() {
    let report = sphere_on_incline();
    assert!(report.passes(), "{:#?}", report.failures());
}
