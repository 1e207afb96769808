//! Every leg stays inside its limits, and nothing non-finite reaches the platform, in every
//! built-in scenario with every algorithm.

mod common;
use common::*;
use washout::platform::Rig;

#[test]
fn no_leg_leaves_its_limits_in_any_scenario_or_algorithm() {
    let rig = Rig::load("default").unwrap();
    for scenario in ["throttle-step", "descent", "roll-turn", "pull-up"] {
        let result = run(scenario, "all", 1000.0);
        assert!(
            result.termination.is_complete(),
            "{scenario}: {}",
            result.termination
        );
        for lane in &result.lanes {
            assert!(lane.rows.len() > 30_000);
            for r in &lane.rows {
                assert!(r.pose.is_finite());
                for l in r.legs_m {
                    assert!(
                        l.is_finite() && l >= rig.leg_min_m && l <= rig.leg_max_m,
                        "{scenario}/{}: leg {l} at {}",
                        lane.spec.label,
                        r.t_s
                    );
                }
                let s = r.felt.specific_force_mps2;
                assert!(s.iter().all(|v| v.is_finite()));
            }
        }
    }
}
