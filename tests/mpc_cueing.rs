//! The MPC algorithm (issue 11): every applied pose inside the leg limits over the built-in
//! scenarios and adversarial input, the fallback path, bit-identical reruns, preview.

mod common;
use common::*;
use nalgebra::Vector3;
use washout::cueing::mpc::{Mpc, MpcParams};
use washout::cueing::{CueingAlgorithm, MotionSample};
use washout::frames::Pose;
use washout::platform::Rig;
use washout::platform::limits::check;

const SCENARIOS: [&str; 4] = ["throttle-step", "descent", "roll-turn", "pull-up"];

#[test]
fn every_applied_pose_is_inside_the_legs_limits_and_never_limited() {
    let rig = Rig::load("default").unwrap();
    for scenario in SCENARIOS {
        let result = run(scenario, "mpc", 1000.0);
        let lane = &result.lanes[0];
        let mut worst_stroke: f64 = 0.0;
        for r in &lane.rows {
            assert!(
                check(&rig, &r.pose).is_ok(),
                "{scenario}: {:?} at {}",
                r.pose,
                r.t_s
            );
            assert!(!r.limited, "{scenario}: limiter acted at {} s", r.t_s);
            let mid = 0.5 * (rig.leg_min_m + rig.leg_max_m);
            let half = 0.5 * (rig.leg_max_m - rig.leg_min_m);
            for l in r.legs_m {
                worst_stroke = worst_stroke.max(((l - mid) / half).abs());
            }
        }
        eprintln!("{scenario}: peak stroke use {:.1} %", 100.0 * worst_stroke);
    }
}

fn sample(f: [f64; 3], w: [f64; 3]) -> MotionSample {
    MotionSample {
        specific_force_mps2: Vector3::from(f),
        rates_radps: Vector3::from(w),
    }
}

fn adversarial(k: usize) -> MotionSample {
    let g = -9.80665;
    match (k / 700) % 8 {
        0 => sample([8.0, -8.0, g + 8.0], [1.0, -1.0, 1.0]),
        1 => sample([-8.0, 8.0, g - 8.0], [-1.0, 1.0, -1.0]),
        2 => sample([1e30, -1e30, 1e30], [1e30, -1e30, 1e30]),
        3 => sample([f64::NAN, 0.0, f64::NAN], [f64::NAN, f64::NAN, 0.0]),
        4 => sample(
            [f64::INFINITY, f64::NEG_INFINITY, g],
            [f64::INFINITY, 0.0, 0.0],
        ),
        5 => {
            let s = if k.is_multiple_of(2) { 1.0 } else { -1.0 };
            sample(
                [5.0 * s, -5.0 * s, g + 5.0 * s],
                [0.8 * s, -0.8 * s, 0.8 * s],
            )
        }
        6 => sample([0.0, 0.0, g], [0.0, 0.0, 0.0]),
        _ => sample([3.0, 2.0, g - 4.0], [0.3, 0.2, -0.5]),
    }
}

#[test]
fn adversarial_input_never_reaches_the_platform() {
    let rig = Rig::load("default").unwrap();
    let mut mpc = Mpc::new(MpcParams::default(), &rig, 0.001).unwrap();
    mpc.reset(&MotionSample::AT_REST);
    let mut predicted = 0;
    for k in 0..12_000 {
        let out = mpc.step(&adversarial(k));
        assert!(out.pose.is_finite(), "step {k}: {:?}", out.pose);
        assert!(check(&rig, &out.pose).is_ok(), "step {k}: {:?}", out.pose);
        assert!(mpc.workspace().contains(&out.pose));
        if k % 10 == 0 {
            predicted += every_predicted_pose_is_inside(&rig, &mpc, k);
        }
    }
    assert!(predicted > 10_000, "{predicted}");
}

/// Every pose the last plan predicts passes the rig check (IK, leg and joint limits);
/// the number checked.
fn every_predicted_pose_is_inside(rig: &Rig, mpc: &Mpc, k: usize) -> usize {
    for (i, q) in mpc.predicted_poses().iter().enumerate() {
        let pose = Pose::from_array(*q);
        assert!(
            check(rig, &pose).is_ok(),
            "step {k}, grid step {}: predicted {q:?}",
            i + 1
        );
    }
    mpc.predicted_poses().len()
}

#[test]
fn every_predicted_pose_of_every_scenario_is_inside_the_legs_limits() {
    use washout::aircraft::AircraftModel;
    use washout::pipeline::{AircraftSource, MotionSource};
    use washout::scenario::Scenario;
    let rig = Rig::load("default").unwrap();
    let model = AircraftModel::load("c172").unwrap();
    for name in SCENARIOS.iter().copied().chain([
        "scenarios/keyboard-dive-turn.toml",
        "scenarios/keyboard-push-left.toml",
    ]) {
        let scenario = Scenario::load(name).unwrap();
        let mut source = AircraftSource::scripted(&model, &scenario, 0.001).unwrap();
        let mut mpc = Mpc::new(MpcParams::default(), &rig, 0.001).unwrap();
        let (mut k, mut checked) = (0, 0);
        while let Ok(s) = source.next(k as f64 * 0.001, 0.001) {
            if k == 0 {
                mpc.reset(&s.motion);
            } else {
                mpc.step(&s.motion);
            }
            if k % 10 == 1 {
                checked += every_predicted_pose_is_inside(&rig, &mpc, k);
            }
            k += 1;
        }
        assert!(checked > 25_000, "{name}: {checked}");
    }
}

fn drive(mpc: &mut Mpc, n: usize) -> Vec<Pose> {
    mpc.reset(&MotionSample::AT_REST);
    (0..n)
        .map(|k| mpc.step(&adversarial(k + 700 * 7)).pose)
        .collect()
}

#[test]
fn a_failing_solver_falls_back_to_the_previous_plan_then_to_neutral() {
    let rig = Rig::load("default").unwrap();
    // At most one active-set change per solve: most solves on the adversarial input fail.
    let params = MpcParams {
        solver_max_iter: 1.0,
        ..MpcParams::default()
    };
    let mut mpc = Mpc::new(params, &rig, 0.001).unwrap();
    let poses = drive(&mut mpc, 5000);
    let c = mpc.counters();
    assert_eq!(c.control_steps, 500);
    assert!(c.failed_solves > 500 / 2, "{c:?}");
    assert!(c.fallback_control_steps > 250, "{c:?}");
    for p in &poses {
        assert!(p.is_finite() && check(&rig, p).is_ok(), "{p:?}");
    }

    // A working solver moves the platform; then every solve fails.
    let moved = || {
        let mut mpc = Mpc::new(MpcParams::default(), &rig, 0.001).unwrap();
        mpc.reset(&MotionSample::AT_REST);
        for k in 0..3000 {
            mpc.step(&sample(
                [3.0, 2.0, -9.80665 - 3.0],
                [0.0, 0.0, 0.2 * ((k / 500) % 2) as f64],
            ));
        }
        mpc
    };
    let (mut good, mut twin) = (moved(), moved());
    assert_eq!(good.counters().failed_solves, 0);
    good.fail_every_solve(true);
    let before = good.counters();
    let hold = sample([3.0, 2.0, -9.80665 - 3.0], [0.0, 0.0, 0.0]);
    // The first 0.1 s: the previous plan is continued (it was made for a world that goes
    // on the same way), so the pose moves as the working twin's does at first.
    let (mut a, mut b) = (Pose::NEUTRAL, Pose::NEUTRAL);
    for _ in 0..10 {
        a = good.step(&hold).pose;
        b = twin.step(&hold).pose;
    }
    assert!(a.to_array().iter().any(|v| v.abs() > 1e-3), "{a:?}");
    let gap = a
        .to_array()
        .iter()
        .zip(b.to_array())
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(gap < 5e-3, "previous plan not continued: {a:?} vs {b:?}");
    // Then, once the plan is used up (2 s), the washout brings it to neutral.
    let mut last = a;
    for _ in 0..20_000 {
        last = good.step(&hold).pose;
        assert!(last.is_finite() && check(&rig, &last).is_ok(), "{last:?}");
    }
    let c = good.counters();
    let solves = c.control_steps - before.control_steps;
    assert_eq!(c.failed_solves - before.failed_solves, solves, "{c:?}");
    assert_eq!(
        c.fallback_control_steps - before.fallback_control_steps,
        solves
    );
    assert!(
        last.to_array().iter().all(|v| v.abs() < 1e-4),
        "not back at neutral: {last:?}"
    );
}

#[test]
fn the_solver_reports_non_finite_data_and_infeasibility() {
    use nalgebra::{DMatrix, DVector};
    use washout::cueing::mpc::solver::{QpSolver, SolveFailure};
    let p = DMatrix::<f64>::identity(2, 2);
    let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 1.0]);
    let mut s = QpSolver::new(&p, &a, 50);
    let x = s
        .solve(
            &DVector::from_vec(vec![-3.0, 1.0]),
            &DVector::from_vec(vec![1.0, 1.0]),
        )
        .unwrap();
    assert!(
        (x[0] - 1.0).abs() < 1e-5 && (x[1] + 1.0).abs() < 1e-5,
        "{x:?}"
    );
    let bad = s.solve(
        &DVector::from_vec(vec![f64::NAN, 1.0]),
        &DVector::from_vec(vec![1.0, 1.0]),
    );
    assert_eq!(bad, Err(SolveFailure::NotFinite));
    // x ≤ −1 and −x ≤ −1 together: infeasible.
    let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, -1.0, 0.0]);
    let mut s = QpSolver::new(&p, &a, 50);
    let r = s.solve(
        &DVector::from_vec(vec![0.0, 0.0]),
        &DVector::from_vec(vec![-1.0, -1.0]),
    );
    assert_eq!(r, Err(SolveFailure::NotSolved));
}

#[test]
fn reruns_are_bit_identical() {
    let a = run("roll-turn", "mpc", 100.0);
    let b = run("roll-turn", "mpc", 100.0);
    let (ra, rb) = (&a.lanes[0].rows, &b.lanes[0].rows);
    assert_eq!(ra.len(), rb.len());
    for (x, y) in ra.iter().zip(rb) {
        let (px, py) = (x.pose.to_array(), y.pose.to_array());
        for i in 0..6 {
            assert_eq!(px[i].to_bits(), py[i].to_bits());
            assert_eq!(x.legs_m[i].to_bits(), y.legs_m[i].to_bits());
        }
    }
}

#[test]
fn descent_pitches_the_nose_down_and_recovers() {
    let result = run("descent", "mpc", 100.0);
    let rows = &result.lanes[0].rows;
    let pitch = |r: &washout::pipeline::Row| r.pose.pitch_rad;
    let before = at(rows, 9.9, pitch);
    let dip = min_of(rows, 10.0, 16.0, pitch);
    eprintln!(
        "descent pitch: {:.3}° before, dip {:.3}°",
        before.to_degrees(),
        dip.to_degrees()
    );
    assert!(before - dip > 0.1f64.to_radians(), "{before} → {dip}");
    let t_dip = rows
        .iter()
        .filter(|r| r.t_s >= 10.0 && r.t_s < 16.0)
        .min_by(|a, b| a.pose.pitch_rad.total_cmp(&b.pose.pitch_rad))
        .unwrap()
        .t_s;
    let recovered = max_of(rows, t_dip, t_dip + 8.0, pitch);
    assert!(
        recovered > dip + 0.5 * (before - dip),
        "{dip} → {recovered}"
    );
}

#[test]
fn preview_sees_a_step_coming_and_moves_before_it() {
    let rig = Rig::load("default").unwrap();
    let dt = 0.01;
    let step_at = 200;
    let input = |k: usize| {
        if k >= step_at {
            sample([2.0, 0.0, -9.80665], [0.0, 0.0, 0.0])
        } else {
            MotionSample::AT_REST
        }
    };
    let run = |preview: bool| {
        let params = MpcParams {
            preview,
            ..MpcParams::default()
        };
        let mut mpc = Mpc::new(params, &rig, dt).unwrap();
        mpc.reset(&MotionSample::AT_REST);
        let mut xs = Vec::new();
        for k in 0..400 {
            let future: Vec<MotionSample> = (1..=200).map(|i| input(k + i)).collect();
            mpc.set_preview(&future, dt);
            xs.push(mpc.step(&input(k)).pose);
        }
        xs
    };
    let causal = run(false);
    let preview = run(true);
    let moved = |p: &Pose| p.x_m.abs() + p.pitch_rad.abs();
    assert!(
        moved(&causal[step_at - 1]) < 1e-9,
        "causal moves before the step"
    );
    assert!(
        moved(&preview[step_at - 1]) > 1e-4,
        "preview does not anticipate"
    );
}

/// The keyboard manoeuvre (Down + Right held 2.5 s at 50 m/s, `keyboard-dive-turn`): the
/// plans stay inside the workspace with room to spare, so neither the limiter nor the
/// MPC's own pose guard ever acts, no solve fails, and the felt jerk stays below the
/// aircraft's own.
#[test]
fn the_keyboard_manoeuvre_is_flown_without_limiting_or_fallback() {
    let rig = Rig::load("default").unwrap();
    let result = run("scenarios/keyboard-dive-turn.toml", "mpc", 100.0);
    let lane = &result.lanes[0];
    assert_eq!(lane.limited_steps, 0);
    let d = lane.diagnostics.as_ref().unwrap();
    assert_eq!(d["failed_solves"], 0, "{d}");
    assert_eq!(d["pose_guard_steps"], 0, "{d}");
    let m = washout::evaluate::evaluate(&lane.rows, &rig, &Default::default());
    eprintln!(
        "peak felt jerk {:.1} m/s³, aircraft's {:.1} m/s³",
        m.limiter.peak_felt_jerk_mps3, m.limiter.aircraft_peak_jerk_mps3
    );
    assert!(m.limiter.peak_felt_jerk_mps3 < m.limiter.aircraft_peak_jerk_mps3);
    assert_eq!(m.limiter.limiter_false_cue_s, 0.0);
}

/// A yaw share wider than the default (0.5) still brings yaw home: its pull back is held at
/// the value of a narrower share's range (`YAW_PULL_SHARE`). After `tune`'s return probe (a
/// doublet on every axis, then 60 s at rest) yaw ends within the probe's tolerance at shares
/// 0.7 and 1.0; with the pull scaled to the share (and the defaults before 2026-12-24) it
/// ended 0.021 and 0.104 rad out at 0.5 and 1.0.
#[test]
fn a_wide_yaw_share_comes_home_after_the_return_probe() {
    let rig = Rig::load("default").unwrap();
    let rates = washout::pipeline::Rates::new(1000.0, 100.0).unwrap();
    let probe = washout::tune::return_probe(rates);
    for share in [0.7, 1.0] {
        let mut p = MpcParams::default();
        p.workspace_share.yaw = share;
        let mut mpc = Mpc::new(p, &rig, rates.dt_s()).unwrap();
        mpc.reset(&probe.samples[0].1);
        let mut pose = Pose::NEUTRAL;
        for (_, s) in probe.samples.iter() {
            pose = mpc.step(s).pose;
        }
        assert!(
            pose.yaw_rad.abs() < washout::tune::RETURN_TOLERANCE_RAD,
            "share {share}: yaw {} rad from neutral",
            pose.yaw_rad
        );
    }
}
