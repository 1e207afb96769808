//! Switching algorithm mid-run hands the platform over without a jump.

use washout::aircraft::AircraftModel;
use washout::cueing::parse_list;
use washout::pipeline::{AircraftSource, Flight};
use washout::platform::Rig;
use washout::scenario::Scenario;

#[test]
fn switching_mid_manoeuvre_keeps_pose_and_rate_continuous() {
    let scenario = Scenario::load("throttle-step").unwrap();
    let model = AircraftModel::load("c172").unwrap();
    let rig = Rig::load("default").unwrap();
    let dt = 0.001;
    let specs = parse_list("classical,optimal,deadzone").unwrap();
    let source = AircraftSource::scripted(&model, &scenario, dt).unwrap();
    let mut flight = Flight::new(source, rig, &specs[..1], dt).unwrap();
    let switches = [(12_000usize, 1usize), (20_000, 2)];
    let mut poses = Vec::new();
    for k in 0..30_000 {
        if let Some((_, idx)) = switches.iter().find(|(at, _)| *at == k) {
            flight.switch_lane(0, specs[*idx].clone()).unwrap();
        }
        poses.push(flight.step().unwrap().rows[0].pose.to_array());
    }
    for (at, _) in switches {
        // Largest per-step change in the 0.5 s before the switch vs. in the 20 ms after it.
        let step_change = |k: usize| {
            (0..6)
                .map(|i| (poses[k][i] - poses[k - 1][i]).abs())
                .fold(0.0, f64::max)
        };
        let before = (at - 500..at).map(step_change).fold(0.0, f64::max);
        let after = (at..at + 20).map(step_change).fold(0.0, f64::max);
        assert!(
            after <= 2.0 * before + 1e-6,
            "switch at {at}: step change {after} vs {before} before"
        );
        // Second differences (accelerations) stay bounded too.
        let accel = |k: usize| {
            (0..6)
                .map(|i| (poses[k][i] - 2.0 * poses[k - 1][i] + poses[k - 2][i]).abs() / (dt * dt))
                .fold(0.0, f64::max)
        };
        let a_after = (at..at + 20).map(accel).fold(0.0, f64::max);
        assert!(a_after < 1.0, "switch at {at}: acceleration {a_after}");
    }
}
