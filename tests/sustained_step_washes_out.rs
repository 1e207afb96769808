//! After a sustained specific-force step the `classical-3rd`, `deadzone`, `optimal` and `mpc`
//! platforms return to within 1 cm of neutral (the 2nd-order classical keeps its residual
//! displacement a/ωₙ², reference sheet §7.1, and `mpc` a heave offset under a sustained
//! vertical load), and the dead-zone return never exceeds its threshold. Also: the tilt
//! settles at asin(k·f/g) (§7.3).

use nalgebra::Vector3;
use washout::cueing::{MotionSample, parse_list};
use washout::frames::STANDARD_GRAVITY_MPS2;
use washout::pipeline::{Rates, RecordedSource, fly};
use washout::platform::Rig;

fn step_input(
    axis: usize,
    f_step: f64,
    t_step: f64,
    duration: f64,
    dt: f64,
) -> Vec<(f64, MotionSample)> {
    (0..=(duration / dt) as usize)
        .map(|k| {
            let t = k as f64 * dt;
            let mut f = Vector3::new(0.0, 0.0, -STANDARD_GRAVITY_MPS2);
            if t >= t_step {
                f[axis] += f_step;
            }
            (
                t,
                MotionSample {
                    specific_force_mps2: f,
                    rates_radps: Vector3::zeros(),
                },
            )
        })
        .collect()
}

#[test]
fn third_order_deadzone_and_optimal_return_to_neutral() {
    let rig = Rig::load("default").unwrap();
    let rates = Rates::new(1000.0, 1000.0).unwrap();
    for (axis, f_step) in [(0, 1.0), (1, -1.0), (2, 1.5)] {
        let input = step_input(axis, f_step, 1.0, 60.0, 0.001);
        let result = fly(
            RecordedSource::new("step", input),
            &rig,
            &parse_list("all").unwrap(),
            rates,
        )
        .unwrap();
        for lane in &result.lanes {
            let last = lane.rows.last().unwrap();
            let displacement = [last.pose.x_m, last.pose.y_m, last.pose.z_m];
            let name = lane.spec.label.as_str();
            match name {
                "classical" => {
                    // 2nd order: a residual displacement remains (0.5·f/ωₙ² before any tilt).
                    if axis == 2 {
                        let expected = 0.5 * f_step / 16.0;
                        assert!(
                            (displacement[2] - expected).abs() < 1e-3,
                            "{displacement:?}"
                        );
                    }
                }
                "mpc" => {
                    // The causal MPC predicts the present cue to fade (`reference_decay_radps`),
                    // so under a cue that never fades it keeps planning a push it will brake
                    // later, and the pose rests where that plan meets a bound at the
                    // horizon's end, like the classical residual (measured at 60 s with the
                    // default decay 0.3 rad/s and r_jerk 1e-3: surge 7.3 mm, heave 3.2 cm
                    // up). It settles there, on the cue's side, and the tilt delivers part of
                    // a sustained surge or sway cue with its sign (37 % of a 1 m/s² step).
                    let earlier = lane.rows[lane.rows.len() - 5000].pose;
                    let settled = [earlier.x_m, earlier.y_m, earlier.z_m];
                    eprintln!(
                        "mpc axis {axis}: rests at {displacement:?} m, pose {:?}",
                        last.pose
                    );
                    for (i, d) in displacement.iter().enumerate() {
                        assert!(d.abs() < 0.1, "mpc axis {axis}: {displacement:?}");
                        assert!(
                            (d - settled[i]).abs() < 1e-3,
                            "{settled:?} → {displacement:?}"
                        );
                        if i != axis {
                            assert!(d.abs() < 0.01, "mpc axis {axis}: {displacement:?}");
                        }
                    }
                    // The felt specific force's departure from rest on the stepped axis.
                    let rest = [0.0, 0.0, -STANDARD_GRAVITY_MPS2];
                    let felt = last.felt.specific_force_mps2[axis] - rest[axis];
                    eprintln!("mpc axis {axis}: felt departure {felt:.3} m/s² for {f_step}");
                    if axis != 2 {
                        assert!(felt * f_step > 0.0, "axis {axis}: felt {felt} m/s²");
                    }
                }
                _ => {
                    for d in displacement {
                        assert!(
                            d.abs() < 0.01,
                            "{name} axis {axis}: ended {displacement:?} m from neutral"
                        );
                    }
                }
            }
            assert_eq!(lane.limited_steps, 0, "{name} axis {axis}");
        }
        // Dead-zone: once the onset is over, the platform's acceleration stays under the
        // threshold (second differences of the logged displacement at the 1 kHz step).
        let dz = result
            .lanes
            .iter()
            .find(|l| l.spec.label == "deadzone")
            .unwrap();
        let x: Vec<f64> = dz
            .rows
            .iter()
            .map(|r| [r.pose.x_m, r.pose.y_m, r.pose.z_m][axis])
            .collect();
        let mut returning_peak = 0.0f64;
        for k in 2..x.len() {
            let returning =
                dz.rows[k].channels.hp_accel_mps2[axis].abs() <= 0.28 && dz.rows[k].t_s > 1.0;
            if returning {
                let a = (x[k] - 2.0 * x[k - 1] + x[k - 2]) / 1e-6;
                returning_peak = returning_peak.max(a.abs());
            }
        }
        assert!(
            returning_peak <= 0.28 + 1e-6,
            "dead-zone return accel {returning_peak}"
        );
    }
}

#[test]
fn tilt_coordination_settles_at_asin_of_scaled_force() {
    let rig = Rig::load("default").unwrap();
    let input = step_input(0, 1.0, 1.0, 30.0, 0.001);
    let result = fly(
        RecordedSource::new("step", input),
        &rig,
        &parse_list("classical-3rd").unwrap(),
        Rates::new(1000.0, 100.0).unwrap(),
    )
    .unwrap();
    let last = result.lanes[0].rows.last().unwrap();
    let expected = (0.5f64 / STANDARD_GRAVITY_MPS2).asin();
    assert!(
        (last.pose.pitch_rad - expected).abs() < 1e-4,
        "{} vs {expected}",
        last.pose.pitch_rad
    );
    // The felt specific force on the tilted platform reproduces the scaled input.
    assert!(
        (last.felt.specific_force_mps2.x - 0.5).abs() < 1e-3,
        "{}",
        last.felt.specific_force_mps2
    );
    // Rate limit: 2.92 deg reached no faster than 3 deg/s allows (0.97 s).
    let rows = &result.lanes[0].rows;
    let t_reach = rows
        .iter()
        .find(|r| r.pose.pitch_rad >= 0.99 * expected)
        .unwrap()
        .t_s
        - 1.0;
    assert!(t_reach >= 0.95, "{t_reach}");
}

#[test]
fn second_order_high_pass_step_response_matches_analytic() {
    // Reference sheet §7.1, ω = 4, ζ = 1 (heave): p(t) = (1 − e^(−ωt)(1 + ωt))/ω² per unit
    // acceleration, scaled by 0.5. Heave has no tilt channel, so the displacement is the
    // filter's alone. Tustin's half-sample offset is inside the tolerance.
    let rig = Rig::load("default").unwrap();
    let input = step_input(2, 1.0, 1.0, 4.0, 0.001);
    let result = fly(
        RecordedSource::new("step", input),
        &rig,
        &parse_list("classical").unwrap(),
        Rates::new(1000.0, 1000.0).unwrap(),
    )
    .unwrap();
    let rows = &result.lanes[0].rows;
    let w = 4.0f64;
    for t in [0.25, 0.5, 1.0, 2.0] {
        let row = rows
            .iter()
            .min_by(|a, b| (a.t_s - 1.0 - t).abs().total_cmp(&(b.t_s - 1.0 - t).abs()))
            .unwrap();
        let expected = 0.5 * (1.0 - (-w * t).exp() * (1.0 + w * t)) / (w * w);
        assert!(
            (row.pose.z_m - expected).abs() < 2e-4,
            "t {t}: {} vs {expected}",
            row.pose.z_m
        );
        let accel_expected = 0.5 * (1.0 - w * t) * (-w * t).exp();
        assert!(
            (row.channels.hp_accel_mps2[2] - accel_expected).abs() < 5e-3,
            "accel at {t}"
        );
    }
}

#[test]
fn third_order_peak_displacement_matches_reference() {
    // §7.2, ωₙ 4, ζ 1, ω_b 1 (our y/z default): peak displacement 0.0346 m per m/s².
    let rig = Rig::load("default").unwrap();
    let input = step_input(2, 1.0, 1.0, 10.0, 0.001);
    let result = fly(
        RecordedSource::new("step", input),
        &rig,
        &parse_list("classical-3rd").unwrap(),
        Rates::new(1000.0, 1000.0).unwrap(),
    )
    .unwrap();
    let peak = result.lanes[0]
        .rows
        .iter()
        .map(|r| r.pose.z_m)
        .fold(0.0, f64::max);
    assert!((peak - 0.5 * 0.0346).abs() < 2e-4, "{peak}");
}
