//! A trimmed aircraft with fixed controls holds altitude and airspeed (DESIGN.md: physical
//! invariants as integration tests).

use washout::aircraft::{Aircraft, AircraftModel, trim};

/// Largest altitude (m), airspeed (m/s) and roll-angle (rad) errors over `seconds`.
fn fly(name: &str, airspeed_mps: f64, altitude_m: f64, seconds: f64) -> (f64, f64, f64) {
    let model = AircraftModel::load(name).unwrap();
    let t = trim(&model, airspeed_mps, altitude_m).unwrap();
    let mut ac = Aircraft::new(model, t.state);
    let dt = 0.001;
    let (mut max_dh, mut max_dv, mut max_roll) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..(seconds / dt) as usize {
        let out = ac.step(&t.controls, dt);
        max_dh = max_dh.max((out.altitude_m - altitude_m).abs());
        max_dv = max_dv.max((out.airspeed_mps - airspeed_mps).abs());
        max_roll = max_roll.max(out.roll_rad.abs());
    }
    (max_dh, max_dv, max_roll)
}

#[test]
fn c172_trimmed_at_50_mps_holds_altitude_and_speed_for_60_s() {
    let (dh, dv, roll) = fly("c172", 50.0, 1000.0, 60.0);
    eprintln!(
        "c172: max altitude error {dh:.2e} m, airspeed error {dv:.2e} m/s, roll {roll:.2e} rad"
    );
    assert!(dh < 2.0, "altitude drifted {dh} m");
    assert!(dv < 0.5, "airspeed drifted {dv} m/s");
    // Wings level: the propeller torque is trimmed out by aileron and rudder.
    assert!(roll < 0.2f64.to_radians(), "rolled {roll} rad");
}

#[test]
fn c172_trim_holds_the_propeller_torque_with_aileron_and_rudder() {
    let model = AircraftModel::load("c172").unwrap();
    for v in [40.0, 50.0, 60.0] {
        let t = trim(&model, v, 1000.0).unwrap();
        let ac = Aircraft::new(model.clone(), t.state);
        let out = ac.outputs(&t.controls);
        eprintln!("{v} m/s: {:?}, beta {:.2e} rad", t.controls, out.beta_rad);
        // A clockwise propeller rolls the aircraft left: the trim holds right aileron.
        assert!(t.controls.aileron > 0.005 && t.controls.aileron < 0.1);
        assert!(t.controls.rudder.abs() < 0.1 && t.controls.rudder != 0.0);
        assert!(out.rates_body_radps.norm() == 0.0 && out.roll_rad == 0.0);
        // Without the torque (rotation_sense = 0) nothing lateral is needed.
        let text = include_str!("../aircraft/c172.toml")
            .replace("rotation_sense = 1.0", "rotation_sense = 0.0");
        let no_torque = AircraftModel::from_toml(&washout::config::Source::new("x", &text));
        let t0 = trim(&no_torque.unwrap(), v, 1000.0).unwrap();
        assert!(t0.controls.aileron.abs() < 1e-6, "{:?}", t0.controls);
    }
}

#[test]
fn navion_trimmed_holds_altitude_and_speed_for_60_s() {
    let (dh, dv, roll) = fly("navion", 53.6, 500.0, 60.0);
    assert!(roll < 0.2f64.to_radians(), "rolled {roll} rad");
    assert!(dh < 2.0, "altitude drifted {dh} m");
    assert!(dv < 0.5, "airspeed drifted {dv} m/s");
}

#[test]
fn trim_values_are_plausible_for_a_c172() {
    let model = AircraftModel::load("c172").unwrap();
    let t = trim(&model, 50.0, 1000.0).unwrap();
    let ac = Aircraft::new(model, t.state);
    let out = ac.outputs(&t.controls);
    eprintln!("trim: {:?} alpha {:.4} rad", t.controls, out.alpha_rad);
    assert!(out.alpha_rad > 0.0 && out.alpha_rad < 0.1);
    assert!(t.controls.throttle > 0.2 && t.controls.throttle < 0.9);
    // Level, unaccelerated: the pilot feels about 1 g up through the seat.
    let f = out.specific_force_pilot_mps2;
    assert!((f.norm() - 9.80665).abs() < 1e-6, "{f}");
    assert!(f.z < -9.7);
}

#[test]
fn trim_below_stall_speed_is_refused() {
    let model = AircraftModel::load("c172").unwrap();
    assert!(trim(&model, 15.0, 1000.0).is_err());
}
