//! A trimmed aircraft with fixed controls holds altitude and airspeed (DESIGN.md: physical
//! invariants as integration tests).

use washout::aircraft::{Aircraft, AircraftModel, trim};

fn fly(name: &str, airspeed_mps: f64, altitude_m: f64, seconds: f64) -> (f64, f64) {
    let model = AircraftModel::load(name).unwrap();
    let t = trim(&model, airspeed_mps, altitude_m).unwrap();
    let mut ac = Aircraft::new(model, t.state);
    let dt = 0.001;
    let (mut max_dh, mut max_dv) = (0.0f64, 0.0f64);
    for _ in 0..(seconds / dt) as usize {
        let out = ac.step(&t.controls, dt);
        max_dh = max_dh.max((out.altitude_m - altitude_m).abs());
        max_dv = max_dv.max((out.airspeed_mps - airspeed_mps).abs());
    }
    (max_dh, max_dv)
}

#[test]
fn c172_trimmed_at_50_mps_holds_altitude_and_speed_for_60_s() {
    let (dh, dv) = fly("c172", 50.0, 1000.0, 60.0);
    eprintln!("c172: max altitude error {dh:.2e} m, airspeed error {dv:.2e} m/s");
    assert!(dh < 2.0, "altitude drifted {dh} m");
    assert!(dv < 0.5, "airspeed drifted {dv} m/s");
}

#[test]
fn navion_trimmed_holds_altitude_and_speed_for_60_s() {
    let (dh, dv) = fly("navion", 53.6, 500.0, 60.0);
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
