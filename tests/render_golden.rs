//! Offscreen renders of the rig at fixed poses match stored golden images within a
//! tolerance, and the frames of a throttle-step run change over time (the platform visibly
//! pitches nose-up after the step).
#![cfg(feature = "gui")]

mod common;
use washout::frames::Pose;
use washout::platform::{Rig, kinematics};
use washout::render::frames::{rig_state, row_at};
use washout::render::{OrbitCamera, RigState, scene};

const W: u32 = 320;
const H: u32 = 180;

fn state(rig: &Rig, pose: Pose, limited: bool) -> RigState {
    RigState {
        pose,
        legs_m: kinematics::inverse(rig, &pose),
        limited,
        aircraft_attitude_rad: Some((pose.roll_rad, pose.pitch_rad)),
    }
}

#[test]
fn rig_at_fixed_poses_matches_golden_images() {
    let Some(mut offscreen) = common::offscreen(W, H) else {
        return;
    };
    let rig = Rig::load("default").unwrap();
    let camera = OrbitCamera::default();
    let poses = [
        ("rig_neutral", Pose::NEUTRAL, false),
        (
            "rig_pitch_up",
            Pose {
                pitch_rad: 0.15,
                x_m: 0.05,
                ..Pose::NEUTRAL
            },
            false,
        ),
        (
            "rig_roll_heave",
            Pose {
                roll_rad: -0.12,
                z_m: -0.08,
                y_m: 0.06,
                yaw_rad: 0.1,
                ..Pose::NEUTRAL
            },
            false,
        ),
        (
            "rig_limited",
            Pose {
                x_m: 0.15,
                pitch_rad: -0.1,
                ..Pose::NEUTRAL
            },
            true,
        ),
    ];
    for (name, pose, limited) in poses {
        let frame = offscreen
            .render(&scene::build(&rig, &state(&rig, pose, limited)), &camera)
            .unwrap();
        assert_eq!(frame.dimensions(), (W, H));
        common::assert_matches_golden(name, &frame);
    }
}

/// Mean absolute channel difference of two frames.
fn mean_diff(a: &image::RgbaImage, b: &image::RgbaImage) -> f64 {
    let sum: u64 = a
        .pixels()
        .zip(b.pixels())
        .map(|(p, q)| (0..3).map(|k| p.0[k].abs_diff(q.0[k]) as u64).sum::<u64>())
        .sum();
    sum as f64 / (3.0 * (a.width() * a.height()) as f64)
}

#[test]
fn throttle_step_frames_change_and_match_golden() {
    let Some(mut offscreen) = common::offscreen(W, H) else {
        return;
    };
    let rig = Rig::load("default").unwrap();
    let camera = OrbitCamera::default();
    let result = common::run("throttle-step", "classical", 100.0);
    let rows = &result.lanes[0].rows;
    let before = offscreen
        .render(&scene::build(&rig, &rig_state(row_at(rows, 9.9))), &camera)
        .unwrap();
    let after = offscreen
        .render(&scene::build(&rig, &rig_state(row_at(rows, 14.0))), &camera)
        .unwrap();
    let d = mean_diff(&before, &after);
    assert!(
        d > 0.3,
        "frames before and after the throttle step barely differ ({d})"
    );
    assert!(row_at(rows, 14.0).pose.pitch_rad > row_at(rows, 9.9).pose.pitch_rad);
    common::assert_matches_golden("throttle_step_classical_t14", &after);
}

#[test]
fn run_render_writes_frames_for_each_algorithm_and_strips() {
    // Only where an adapter exists (the same rule as the other GPU tests).
    if common::offscreen(16, 16).is_none() {
        return;
    }
    let dir_tmp = tempfile::tempdir().unwrap();
    let dir = dir_tmp.path().join("out");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_washout"))
        .args([
            "run",
            "throttle-step",
            "--cueing",
            "classical,optimal",
            "--render",
            "--fps",
            "0.5",
            "--size",
            "160x90",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let frames = dir.join("frames");
    for label in ["classical", "optimal"] {
        let first = image::open(frames.join(label).join("frame_00000.png"))
            .unwrap()
            .to_rgba8();
        assert_eq!(first.dimensions(), (160, 90));
        assert!(
            frames.join(label).join("frame_00020.png").exists(),
            "40 s at 0.5 fps gives 21 frames"
        );
    }
    let strip = image::open(frames.join("side_by_side_00007.png"))
        .unwrap()
        .to_rgba8();
    assert_eq!(
        strip.dimensions(),
        (320, 90 + washout::render::frames::LABEL_BAR_PX)
    );
    let index = std::fs::read_to_string(frames.join("frames.csv")).unwrap();
    assert!(index.starts_with("frame,t_s\n0,0\n1,2\n"), "{index}");
    assert!(!dir.join("frames.partial").exists());
}
