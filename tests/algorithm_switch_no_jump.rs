//! Switching algorithm mid-run hands the platform over without a jump.

use washout::aircraft::{Aircraft, AircraftModel, trim};
use washout::cueing::{MotionSample, parse_list};
use washout::platform::Rig;
use washout::scenario::{Lane, Scenario};

#[test]
fn switching_mid_manoeuvre_keeps_pose_and_rate_continuous() {
    let scenario = Scenario::load("throttle-step").unwrap();
    let model = AircraftModel::load("c172").unwrap();
    let rig = Rig::load("default").unwrap();
    let dt = 0.001;
    let t0 = trim(&model, 50.0, 1000.0).unwrap();
    let mut aircraft = Aircraft::new(model, t0.state);
    let specs = parse_list("classical,optimal,deadzone").unwrap();
    let mut lane = Lane::new(specs[0].clone(), &rig, dt).unwrap();
    let switches = [(12_000usize, 1usize), (20_000, 2)];
    let mut poses = Vec::new();
    for k in 0..30_000 {
        let t = k as f64 * dt;
        let out = aircraft.step(&scenario.controls_at(t, &t0.controls), dt);
        let sample = MotionSample {
            specific_force_mps2: out.specific_force_pilot_mps2,
            rates_radps: out.rates_body_radps,
        };
        if let Some((_, idx)) = switches.iter().find(|(at, _)| *at == k) {
            lane.cueing.switch_to(specs[*idx].build(dt).unwrap());
        }
        lane.advance(&rig, t, &sample, None, k == 0, true);
        poses.push(lane.rows.last().unwrap().pose.to_array());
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
