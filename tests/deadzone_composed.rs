//! The dead-zone washout block composed with other algorithms (`NAME+deadzone`): every pose
//! inside the rig's workspace in every built-in scenario, the block acting only on the
//! translation, `deadzone` unchanged, bit-identical reruns.

mod common;
use common::*;
use washout::cueing::params::{AlgorithmParams, built_in};
use washout::cueing::{Algorithm, parse_list};
use washout::platform::Rig;
use washout::platform::limits::check;

const COMPOSED: &str = "classical-3rd+deadzone,optimal+deadzone,mpc+deadzone";

#[test]
fn composed_algorithms_keep_every_pose_inside_the_workspace_in_every_scenario() {
    let rig = Rig::load("default").unwrap();
    for scenario in ["throttle-step", "descent", "roll-turn", "pull-up"] {
        let result = run(scenario, COMPOSED, 100.0);
        assert!(
            result.termination.is_complete(),
            "{scenario}: {}",
            result.termination
        );
        for lane in &result.lanes {
            assert!(lane.rows.len() > 3_000, "{scenario}/{}", lane.spec.label);
            for r in &lane.rows {
                if let Err(v) = check(&rig, &r.pose) {
                    panic!("{scenario}/{} at {} s: {v}", lane.spec.label, r.t_s);
                }
                assert!(r.felt.specific_force_mps2.iter().all(|v| v.is_finite()));
            }
            // Back at neutral translation at the end (the return profile, or the inner
            // algorithm's washout through the block).
            let last = lane.rows.last().unwrap().pose;
            let end = (last.x_m.powi(2) + last.y_m.powi(2) + last.z_m.powi(2)).sqrt();
            assert!(
                end < 0.02,
                "{scenario}/{}: {end} m from neutral",
                lane.spec.label
            );
        }
    }
}

/// A hard manoeuvre (full pull and full right aileron held 2.5 s, as the keyboard gives them)
/// where the composed algorithms command accelerations above the threshold, so the block
/// passes commands as well as returning: still every pose inside the workspace.
#[test]
fn composed_algorithms_stay_inside_the_workspace_when_the_block_passes_commands() {
    use washout::aircraft::AircraftModel;
    use washout::config::Source;
    use washout::pipeline::{AircraftSource, Rates, fly};
    use washout::scenario::Scenario;
    let text = "name = \"hard\"\ndescription = \"full pull and right aileron 2.5 s\"\nduration_s = 15.0\n\
        [trim]\nairspeed_mps = 50.0\naltitude_m = 1000.0\n\
        [[event]]\nt_s = 2.0\ncontrol = \"elevator\"\ndelta = -1.0\nramp_s = 0.5\n\
        [[event]]\nt_s = 2.0\ncontrol = \"aileron\"\ndelta = 1.0\nramp_s = 0.5\n\
        [[event]]\nt_s = 4.5\ncontrol = \"elevator\"\ndelta = 0.0\nramp_s = 0.5\n\
        [[event]]\nt_s = 4.5\ncontrol = \"aileron\"\ndelta = 0.0\nramp_s = 0.5\n";
    let scenario = Scenario::from_toml(&Source::new("hard.toml", text)).unwrap();
    let model = AircraftModel::load("c172").unwrap();
    let rig = Rig::load("default").unwrap();
    let specs = parse_list(&format!("classical+deadzone,{COMPOSED}")).unwrap();
    let source = AircraftSource::scripted(&model, &scenario, 0.001).unwrap();
    let result = fly(source, &rig, &specs, Rates::new(1000.0, 100.0).unwrap()).unwrap();
    let mut passed = 0usize;
    for lane in &result.lanes {
        for r in &lane.rows {
            if let Err(v) = check(&rig, &r.pose) {
                panic!("{} at {} s: {v}", lane.spec.label, r.t_s);
            }
            assert!(r.felt.specific_force_mps2.iter().all(|v| v.is_finite()));
            passed += r
                .channels
                .hp_accel_mps2
                .iter()
                .filter(|a| a.abs() > 0.28)
                .count();
        }
    }
    assert!(passed > 100, "the block passed only {passed} commands");
}

#[test]
fn the_block_changes_the_translation_only() {
    // throttle-step: a surge onset well above 0.28 m/s², then sub-threshold washout.
    let result = run(
        "throttle-step",
        "optimal,optimal+deadzone,mpc,mpc+deadzone",
        100.0,
    );
    for pair in result.lanes.chunks(2) {
        let (plain, composed) = (&pair[0], &pair[1]);
        assert_eq!(
            composed.spec.algorithm.without_dead_zone(),
            plain.spec.algorithm
        );
        let mut translation_differs = false;
        for (a, b) in plain.rows.iter().zip(&composed.rows) {
            if a.limited || b.limited {
                continue;
            }
            assert_eq!(
                [a.pose.roll_rad, a.pose.pitch_rad, a.pose.yaw_rad],
                [b.pose.roll_rad, b.pose.pitch_rad, b.pose.yaw_rad],
                "{} at {} s",
                composed.spec.label,
                a.t_s
            );
            translation_differs |= (a.pose.x_m - b.pose.x_m).abs() > 1e-4;
            // The block's output: the command when above the threshold, else at most the
            // return acceleration.
            for v in b.channels.hp_accel_mps2 {
                assert!(v.abs() > 0.28 || v.abs() <= 0.25 + 1e-12, "{v}");
            }
        }
        assert!(translation_differs, "{}", composed.spec.label);
        // run.json's parameters name the block beside the inner algorithm's.
        assert_eq!(composed.parameters["deadzone"]["threshold_mps2"], 0.28);
        assert!(plain.parameters.get("deadzone").is_none());
    }
}

#[test]
fn deadzone_is_classical_with_the_block_as_before() {
    // The spec `deadzone` always had: classical, 2nd order, the default block.
    let spec = built_in("deadzone").unwrap();
    assert_eq!(spec.algorithm, Algorithm::DeadZone);
    assert_eq!((spec.label.as_str(), spec.deadzone), ("deadzone", None));
    let AlgorithmParams::Classical(p) = spec.params else {
        panic!()
    };
    let AlgorithmParams::Classical(classical) = built_in("classical").unwrap().params else {
        panic!()
    };
    assert_eq!(
        p,
        washout::cueing::classical::ClassicalParams {
            deadzone: Some(Default::default()),
            ..classical
        }
    );
    // `classical+deadzone` is the same motion, row for row.
    let result = run("roll-turn", "deadzone,classical+deadzone", 100.0);
    let (a, b) = (&result.lanes[0], &result.lanes[1]);
    assert_eq!(b.spec.label, "classical+deadzone");
    assert_eq!(a.rows.len(), b.rows.len());
    for (x, y) in a.rows.iter().zip(&b.rows) {
        assert_eq!(x.pose, y.pose);
        assert_eq!(x.felt, y.felt);
    }
    assert_eq!(a.parameters, b.parameters);
}

#[test]
fn composed_runs_are_bit_identical() {
    let a = run("roll-turn", "optimal+deadzone,mpc+deadzone", 100.0);
    let b = run("roll-turn", "optimal+deadzone,mpc+deadzone", 100.0);
    for (la, lb) in a.lanes.iter().zip(&b.lanes) {
        assert_eq!(la.rows.len(), lb.rows.len());
        for (x, y) in la.rows.iter().zip(&lb.rows) {
            assert_eq!(x.pose, y.pose);
            assert_eq!(x.channels, y.channels);
        }
    }
}

#[test]
fn composed_names_parse_with_their_parameters() {
    let specs = parse_list(
        "classical+deadzone,classical-3rd+deadzone,optimal+deadzone:deadzone.threshold_mps2=0.4,mpc+deadzone",
    )
    .unwrap();
    assert_eq!(specs.len(), 4);
    assert!(specs.iter().all(|s| s.algorithm.has_dead_zone()));
    assert_eq!(specs[2].deadzone.unwrap().threshold_mps2, 0.4);
    assert_eq!(
        specs[2].label,
        "optimal+deadzone_deadzone.threshold_mps2_0.4"
    );
    for s in &specs {
        assert!(washout::cueing::params::check_label(&s.label).is_ok());
        // What was chosen runs again as it was.
        assert_eq!(parse_list(&s.choice).unwrap()[0], *s);
    }
    // Every composed name is a `--cueing` name, labelled with itself.
    for a in Algorithm::WITH_DEAD_ZONE {
        assert_eq!(a.name().parse::<Algorithm>(), Ok(a));
        assert_eq!(built_in(a.name()).unwrap().label, a.name());
    }
}
