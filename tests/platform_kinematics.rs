//! Inverse kinematics against the reference sheet §5.3 table, and IK ⇄ FK round trips.
//!
//! The sheet's table is written in a z-up frame (platform 0.660493 m above the base). Our
//! base frame is x forward, y right, z down: the same rig seen after a 180° turn about x, so
//! a table pose (x, y, z, φ, θ, ψ) is (x, −y, −z, φ, −θ, −ψ) here, and z is relative to
//! neutral (the table's 0.660493 is our neutral).

use washout::frames::Pose;
use washout::platform::{Rig, WorkspaceLimiter, kinematics, limits};

const NEUTRAL_HEIGHT_M: f64 = 0.660493;

fn table_pose(x: f64, y: f64, z_up: f64, roll: f64, pitch: f64, yaw: f64) -> Pose {
    Pose {
        x_m: x,
        y_m: -y,
        z_m: -(z_up - NEUTRAL_HEIGHT_M),
        roll_rad: roll,
        pitch_rad: -pitch,
        yaw_rad: -yaw,
    }
}

#[test]
fn inverse_kinematics_matches_reference_table() {
    let rig = Rig::load("default").unwrap();
    let table: [([f64; 6], [f64; 6]); 6] = [
        ([0.0, 0.0, 0.660493, 0.0, 0.0, 0.0], [0.85163; 6]),
        (
            [0.1, 0.0, 0.660493, 0.0, 0.0, 0.0],
            [0.835316, 0.896536, 0.816560, 0.879087, 0.917222, 0.793253],
        ),
        (
            [0.0, 0.0, 0.660493, 0.174533, 0.0, 0.0],
            [0.817951, 0.811391, 0.811391, 0.817951, 0.928308, 0.928308],
        ),
        (
            [0.0, 0.0, 0.660493, 0.0, 0.174533, 0.0],
            [0.786823, 0.788281, 0.912385, 0.923622, 0.858847, 0.845393],
        ),
        (
            [0.0, 0.0, 0.660493, 0.0, 0.0, 0.174533],
            [0.793409, 0.915877, 0.793409, 0.915877, 0.793409, 0.915877],
        ),
        (
            [0.05, -0.03, 0.680493, 0.087266, -0.069813, 0.139626],
            [0.840798, 0.928280, 0.740374, 0.910259, 0.882225, 0.925080],
        ),
    ];
    for (q, expected) in table {
        let pose = table_pose(q[0], q[1], q[2], q[3], q[4], q[5]);
        let lengths = kinematics::inverse(&rig, &pose);
        for i in 0..6 {
            // The table is printed to 6 decimals: ±5e-7 rounding plus 1e-5 tolerance.
            assert!(
                (lengths[i] - expected[i]).abs() < 1e-5,
                "pose {q:?} leg {i}: {} vs {}",
                lengths[i],
                expected[i]
            );
        }
    }
}

#[test]
fn forward_kinematics_round_trips() {
    let rig = Rig::load("default").unwrap();
    let poses = [
        Pose::NEUTRAL,
        table_pose(0.05, -0.03, 0.680493, 0.087266, -0.069813, 0.139626),
        Pose {
            x_m: -0.1,
            y_m: 0.08,
            z_m: 0.05,
            roll_rad: -0.1,
            pitch_rad: 0.12,
            yaw_rad: -0.2,
        },
        Pose {
            x_m: 0.15,
            y_m: 0.0,
            z_m: -0.1,
            roll_rad: 0.0,
            pitch_rad: -0.2,
            yaw_rad: 0.0,
        },
    ];
    for pose in poses {
        let lengths = kinematics::inverse(&rig, &pose);
        let back = kinematics::forward(&rig, &lengths, &Pose::NEUTRAL).unwrap();
        for (a, b) in back.to_array().iter().zip(pose.to_array()) {
            assert!((a - b).abs() < 1e-9, "{pose:?} → {back:?}");
        }
    }
}

#[test]
fn neutral_joint_angles_match_reference() {
    // §5.2: at neutral every base joint is 39.1° from vertical.
    let rig = Rig::load("default").unwrap();
    for l in kinematics::leg_vectors(&rig, &Pose::NEUTRAL) {
        let deg = (-l.z / l.norm()).acos().to_degrees();
        assert!((deg - 39.14).abs() < 0.01, "{deg}");
    }
}

#[test]
fn limiter_scales_unreachable_poses_toward_neutral_keeping_direction() {
    let rig = Rig::load("default").unwrap();
    let mut limiter = WorkspaceLimiter::new(&rig, &Pose::NEUTRAL, 1.0);
    let command = Pose {
        x_m: 0.5,
        y_m: 0.0,
        z_m: 0.0,
        roll_rad: 0.0,
        pitch_rad: 0.3,
        yaw_rad: 0.0,
    };
    let out = limiter.apply(&rig, &command);
    assert!(out.limited);
    assert!(limits::check(&rig, &out.pose).is_ok());
    let ratio = out.pose.x_m / command.x_m;
    assert!(ratio > 0.1 && ratio < 1.0);
    assert!(
        (out.pose.pitch_rad / command.pitch_rad - ratio).abs() < 1e-12,
        "direction kept"
    );
    for l in out.lengths_m {
        assert!(l >= rig.leg_min_m && l <= rig.leg_max_m);
    }
    // Non-finite commands hold the last pose.
    let held = limiter.apply(
        &rig,
        &Pose {
            x_m: f64::NAN,
            ..Pose::NEUTRAL
        },
    );
    assert!(held.limited);
    assert_eq!(held.pose, out.pose);
    assert_eq!(limiter.limited_steps, 2);
}

#[test]
fn limiter_respects_leg_speed() {
    let rig = Rig::load("default").unwrap();
    let dt = 0.001;
    let mut limiter = WorkspaceLimiter::new(&rig, &Pose::NEUTRAL, dt);
    let out = limiter.apply(
        &rig,
        &Pose {
            z_m: 0.05,
            ..Pose::NEUTRAL
        },
    );
    assert!(out.limited);
    let v_max = rig.leg_max_speed_mps.unwrap();
    for l in out.lengths_m {
        assert!((l - 0.85163).abs() <= v_max * dt + 1e-6);
    }
}
