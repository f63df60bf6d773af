//! Rolling friction: a sphere launched rolling at v0 on a plane with rolling friction mu_r stops
//! after 7 v0^2 / (10 mu_r g), for the constant directional torque model (seed eq. 2) and for the
//! elastic-plastic spring model. Tolerance 2 %.

use dustsim_core::validation::rolling::rolling_friction_stop;

#[test]
fn rolling_sphere_stops_at_the_analytic_distance() {
    let report = rolling_friction_stop();
    assert!(report.passes(), "{:#?}", report.failures());
}
