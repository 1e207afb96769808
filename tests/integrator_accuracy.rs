//! The aircraft's integrators against a reference: the same flights (control steps in every
//! axis, smooth controls, sampled sticks) flown with Adams–Bashforth 2 and RK4 at the
//! simulation rate, and with RK4 at a ten times shorter step as the reference. What the pilot feels (specific force at the head,
//! body rates) and where the aircraft goes (airspeed, altitude, attitude) are compared at
//! every step of the coarse flights.

use washout::aircraft::{Aircraft, AircraftModel, AircraftOutputs, Controls, Integrator, trim};

/// The controls at `t_s` (s): a throttle step at 1 s, an elevator step at 3 s, an aileron
/// doublet from 8 s, a rudder step at 14 s, all but the throttle released at 20 s.
fn stepped(trimmed: &Controls, t_s: f64) -> Controls {
    let mut c = *trimmed;
    if t_s >= 1.0 {
        c.throttle = (trimmed.throttle + 0.3).min(1.0);
    }
    if (3.0..20.0).contains(&t_s) {
        c.elevator = trimmed.elevator - 0.1;
    }
    if (8.0..9.0).contains(&t_s) {
        c.aileron = trimmed.aileron + 0.2;
    } else if (9.0..10.0).contains(&t_s) {
        c.aileron = trimmed.aileron - 0.2;
    }
    if (14.0..20.0).contains(&t_s) {
        c.rudder = trimmed.rudder + 0.15;
    }
    c
}

/// Smooth controls at `t_s` (s): the same surfaces moved by slow sine waves.
fn smooth(trimmed: &Controls, t_s: f64) -> Controls {
    let mut c = *trimmed;
    c.throttle = (trimmed.throttle + 0.2 * (0.7 * t_s).sin()).clamp(0.0, 1.0);
    c.elevator = trimmed.elevator - 0.08 * (1.3 * t_s).sin();
    c.aileron = trimmed.aileron + 0.15 * (2.1 * t_s).sin();
    c.rudder = trimmed.rudder + 0.1 * (0.9 * t_s).sin();
    c
}

/// [`smooth`] read as a stick sampled every 20 ms: steps of up to 0.0063 (aileron), all but
/// a few of them with some control above [`washout::aircraft::dynamics::CONTROL_JUMP`], so
/// RK4 steps there.
fn staircase(trimmed: &Controls, t_s: f64) -> Controls {
    smooth(trimmed, (t_s / 0.02).floor() * 0.02)
}

/// [`smooth`] read every 2 ms: steps of at most 0.00063 (aileron), every one below
/// [`washout::aircraft::dynamics::CONTROL_JUMP`], so the two-step method runs through them.
fn fine_staircase(trimmed: &Controls, t_s: f64) -> Controls {
    smooth(trimmed, (t_s / 0.002).floor() * 0.002)
}

/// The flight's controls as a function of the trimmed controls and time (s).
type Schedule = fn(&Controls, f64) -> Controls;

/// Outputs at every step of `seconds` at `rate_hz` flown with `integrator`, each step split
/// into `substeps` steps; the controls are read at each substep's start.
fn fly(
    model: &AircraftModel,
    integrator: Integrator,
    schedule: Schedule,
    rate_hz: u32,
    substeps: u32,
    seconds: f64,
) -> Vec<AircraftOutputs> {
    let t = trim(model, 50.0, 1000.0).unwrap();
    let mut ac = Aircraft::new(model.clone(), t.state).with_integrator(integrator);
    let fine_hz = f64::from(rate_hz * substeps);
    let steps = (seconds * f64::from(rate_hz)).round() as u32;
    let mut outputs = Vec::with_capacity(steps as usize);
    for k in 0..steps {
        for j in 0..substeps {
            // An integer over the rate: a schedule's step at a whole second is met exactly.
            let c = schedule(&t.controls, f64::from(k * substeps + j) / fine_hz);
            let out = ac.step(&c, 1.0 / fine_hz);
            if j == 0 {
                outputs.push(out);
            }
        }
    }
    outputs
}

/// Largest differences between two flights: specific force at the pilot (m/s²), body rates
/// (rad/s), airspeed (m/s), altitude (m), Euler angles (rad).
fn largest_differences(a: &[AircraftOutputs], b: &[AircraftOutputs]) -> [f64; 5] {
    let mut d = [0.0f64; 5];
    for (a, b) in a.iter().zip(b) {
        let angles = [
            a.roll_rad - b.roll_rad,
            a.pitch_rad - b.pitch_rad,
            a.yaw_rad - b.yaw_rad,
        ];
        let now = [
            (a.specific_force_pilot_mps2 - b.specific_force_pilot_mps2).norm(),
            (a.rates_body_radps - b.rates_body_radps).norm(),
            (a.airspeed_mps - b.airspeed_mps).abs(),
            (a.altitude_m - b.altitude_m).abs(),
            angles.iter().fold(0.0f64, |m, x| m.max(x.abs())),
        ];
        for (d, now) in d.iter_mut().zip(now) {
            *d = d.max(now);
        }
    }
    d
}

/// Both methods at 1 kHz against RK4 at 10 kHz, on control steps and a stick sampled every
/// 20 ms (where AB2 takes RK4 steps at the changes), on smooth controls and a stick sampled
/// every 2 ms (changes below the jump bound, which AB2 runs through). Both stay below a tenth
/// of what a pilot can feel (the otolith threshold is about 0.05 m/s², the semicircular
/// canals' about 0.002–0.004 rad/s: the reference sheet's vestibular section). Where AB2 takes
/// RK4 steps at the changes, and on smooth controls, it is no further from the reference than
/// RK4 (both are set mostly by the α̇ the aerodynamics holds from the last step, a lag of one
/// step: see [`the_two_step_method_is_second_order`]). On the 2 ms staircase it is: it
/// applies each small step half a step early, as it would a smooth motion (printed).
#[test]
fn both_integrators_at_1_khz_match_a_ten_times_finer_rk4_flight() {
    let (rk4, ab2) = (Integrator::RungeKutta4, Integrator::AdamsBashforth2);
    let seconds = 30.0;
    // Each schedule, and whether AB2 is checked to be no further from the reference than RK4.
    let schedules: [(&str, Schedule, bool); 4] = [
        ("steps", stepped, true),
        ("staircase", staircase, true),
        ("smooth", smooth, true),
        ("fine staircase", fine_staircase, false),
    ];
    // Specific force (m/s²), body rates (rad/s), airspeed (m/s), altitude (m), angles (rad).
    let bounds = [5e-3, 3e-4, 2e-3, 1e-2, 1e-3];
    for name in ["c172", "navion"] {
        let model = AircraftModel::load(name).unwrap();
        for (label, schedule, against_rk4) in schedules {
            let reference = fly(&model, rk4, schedule, 1000, 10, seconds);
            let e_rk4 =
                largest_differences(&fly(&model, rk4, schedule, 1000, 1, seconds), &reference);
            let e_ab2 =
                largest_differences(&fly(&model, ab2, schedule, 1000, 1, seconds), &reference);
            for (i, what) in QUANTITIES.iter().enumerate() {
                eprintln!(
                    "{name}, {label}, {what}: RK4 {:.2e} | AB2 {:.2e}",
                    e_rk4[i], e_ab2[i]
                );
                assert!(
                    e_ab2[i] < bounds[i] && e_rk4[i] < bounds[i],
                    "{name}, {label}: {what} off by {} (RK4), {} (AB2)",
                    e_rk4[i],
                    e_ab2[i]
                );
                assert!(
                    !against_rk4 || e_ab2[i] <= 1.25 * e_rk4[i],
                    "{name}, {label}: AB2's {what} off by {} against RK4's {}",
                    e_ab2[i],
                    e_rk4[i]
                );
            }
        }
    }
}

/// What [`largest_differences`] compares, in its order.
const QUANTITIES: [&str; 5] = [
    "specific force",
    "body rates",
    "airspeed",
    "altitude",
    "angles",
];

/// The c172 with its α̇ derivatives set to zero: the aerodynamics then holds nothing from the
/// last step, so what is left of a flight's dependence on the step is the integrator's.
fn c172_without_alpha_dot(dir: &std::path::Path) -> AircraftModel {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/aircraft/c172.toml"))
        .unwrap();
    let mut changed = 0;
    let text: String = text
        .lines()
        .map(|line| {
            if line.starts_with("lift_alpha_dot_per_rad")
                || line.starts_with("pitch_alpha_dot_per_rad")
            {
                changed += 1;
                format!("{} = 0.0\n", line.split('=').next().unwrap().trim())
            } else {
                format!("{line}\n")
            }
        })
        .collect();
    assert_eq!(changed, 2, "the c172's α̇ derivatives not found");
    let path = dir.join("c172-no-alpha-dot.toml");
    std::fs::write(&path, text).unwrap();
    AircraftModel::load(path.to_str().unwrap()).unwrap()
}

/// Halving the step divides AB2's error by about four (second order) once the model's own
/// one-step lag (α̇) is out, with control steps in the flight; with it in, RK4's and AB2's
/// errors both halve with the step (first order: the lag), printed.
#[test]
fn the_two_step_method_is_second_order() {
    let dir = tempfile::tempdir().unwrap();
    let seconds = 10.0;
    let with_lag = AircraftModel::load("c172").unwrap();
    let without_lag = c172_without_alpha_dot(dir.path());
    for (label, model) in [("α̇ held", &with_lag), ("no α̇", &without_lag)] {
        let reference = fly(model, Integrator::RungeKutta4, stepped, 250, 40, seconds);
        for integrator in [Integrator::RungeKutta4, Integrator::AdamsBashforth2] {
            let at = |substeps| {
                largest_differences(
                    &fly(model, integrator, stepped, 250, substeps, seconds),
                    &reference,
                )
            };
            let (coarse, fine) = (at(1), at(2));
            for (i, what) in QUANTITIES.iter().enumerate() {
                let ratio = coarse[i] / fine[i];
                eprintln!(
                    "{label}, {integrator:?}, {what}: {:.3e} at 4 ms, {:.3e} at 2 ms, \
                     ratio {ratio:.2}",
                    coarse[i], fine[i]
                );
                if label == "no α̇" && integrator == Integrator::AdamsBashforth2 {
                    assert!(
                        (3.3..6.0).contains(&ratio),
                        "{what}: AB2's error ratio {ratio} on halving the step"
                    );
                }
            }
        }
    }
}

/// A state set from outside restarts the two-step method: the next step is the one a fresh
/// aircraft takes from that state, bit for bit.
#[test]
fn a_state_set_from_outside_restarts_the_two_step_method() {
    let model = AircraftModel::load("c172").unwrap();
    let t = trim(&model, 50.0, 1000.0).unwrap();
    let mut flown = Aircraft::new(model.clone(), t.state);
    let mut c = t.controls;
    c.elevator -= 0.05;
    for _ in 0..500 {
        flown.step(&c, 0.001);
    }
    let mut set = t.state;
    set.rates_body_radps.x += 0.1;
    flown.state = set;
    let mut fresh = Aircraft::new(model, set);
    for k in 0..200 {
        let (a, b) = (flown.step(&c, 0.001), fresh.step(&c, 0.001));
        assert_eq!(a, b, "step {k} after the state was set");
        assert_eq!(
            flown.state, fresh.state,
            "state {k} after the state was set"
        );
    }
}

/// One step of `aircraft` changed by `change`, and of its clone switched to RK4: whether the
/// two end in the same state bit for bit (the outputs, from before the step, always agree).
fn steps_as_rk4(
    aircraft: &Aircraft,
    change: impl Fn(&mut Aircraft),
    controls: &Controls,
    dt_s: f64,
) -> bool {
    let mut two_step = aircraft.clone();
    change(&mut two_step);
    let mut rk4 = two_step.clone();
    rk4.integrator = Integrator::RungeKutta4;
    let (a, b) = (two_step.step(controls, dt_s), rk4.step(controls, dt_s));
    assert_eq!(a, b, "the outputs come before the step");
    two_step.state == rk4.state
}

/// Which steps are two-step ones: an aircraft and its clone switched to RK4 take the same
/// step where the method must restart (a control jump, a step of another length, the
/// attitude set to the same rotation as `−q`) and different ones where it runs (steady
/// controls, a change below the jump bound).
#[test]
fn the_two_step_method_runs_only_where_its_last_step_serves() {
    let model = AircraftModel::load("c172").unwrap();
    let t = trim(&model, 50.0, 1000.0).unwrap();
    let mut flown = Aircraft::new(model, t.state);
    let mut c = t.controls;
    c.elevator -= 0.05;
    for _ in 0..300 {
        flown.step(&c, 0.001);
    }
    let unchanged = |_: &mut Aircraft| {};
    let jump = washout::aircraft::dynamics::CONTROL_JUMP;
    let with = |f: fn(&mut Controls, f64)| {
        let mut changed = c;
        f(&mut changed, jump);
        changed
    };
    let small = with(|c, j| c.elevator += 0.5 * j);
    let elevator = with(|c, j| c.elevator += 2.0 * j);
    let throttle = with(|c, j| c.throttle += 2.0 * j);
    let rudder = with(|c, j| c.rudder -= 2.0 * j);
    assert!(
        !steps_as_rk4(&flown, unchanged, &c, 0.001),
        "steady controls"
    );
    assert!(
        !steps_as_rk4(&flown, unchanged, &small, 0.001),
        "a change below the bound"
    );
    assert!(
        steps_as_rk4(&flown, unchanged, &elevator, 0.001),
        "an elevator jump"
    );
    assert!(
        steps_as_rk4(&flown, unchanged, &throttle, 0.001),
        "a throttle jump"
    );
    assert!(
        steps_as_rk4(&flown, unchanged, &rudder, 0.001),
        "a rudder jump"
    );
    assert!(
        steps_as_rk4(&flown, unchanged, &c, 0.002),
        "a step of another length"
    );
    let negated = |a: &mut Aircraft| {
        let q = a.state.attitude.into_inner();
        a.state.attitude = nalgebra::UnitQuaternion::new_unchecked(-q);
    };
    assert!(
        steps_as_rk4(&flown, negated, &c, 0.001),
        "the attitude set as −q"
    );
}
