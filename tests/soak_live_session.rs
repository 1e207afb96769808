//! Soak: one simulated hour of the window's live session core (no window) at 1 kHz, flown by
//! a seeded random pilot (mean-reverting stick noise on top of a wings-leveller and a
//! climb-holder, so that the aircraft stays airborne), with two algorithms side by side.
//! Checks: the flight never ends, nothing non-finite reaches a platform pose or leg, every
//! leg stays within its limits, the pose's ten-minute means do not drift from neutral, the
//! plot histories and the live-metrics window stay bounded, and resident memory is flat.
#![cfg(feature = "gui")]

use rand::{Rng, SeedableRng};
use washout::aircraft::{AircraftModel, Controls};
use washout::app::session::LiveSession;
use washout::cueing::parse_list;
use washout::platform::Rig;

/// Resident memory of this process (kB), from /proc (Linux); `None` elsewhere.
fn resident_kb() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

const FPS: f64 = 60.0;
const HOUR_S: f64 = 3600.0;
const WINDOW_S: f64 = 600.0;

#[test]
fn an_hour_of_random_piloting_neither_drifts_nor_grows() {
    let rig = Rig::load("default").unwrap();
    let mut s = LiveSession::new(
        AircraftModel::load("c172").unwrap(),
        rig.clone(),
        &parse_list("classical,optimal").unwrap(),
        50.0,
        1000.0,
        1000.0,
    )
    .unwrap();
    let trim = s.trim().controls;
    let mut rng = rand::rngs::StdRng::seed_from_u64(0x50a4);
    // Ornstein–Uhlenbeck stick noise, time constant 1 s.
    let (tau_s, dt) = (1.0, 1.0 / FPS);
    let mut noise = [0.0f64; 3];
    let frames = (HOUR_S * FPS) as usize;
    let per_window = (WINDOW_S * FPS) as usize;
    let mut means: Vec<[f64; 6]> = Vec::new();
    let mut sum = [0.0f64; 6];
    let mut memory_kb: Vec<u64> = Vec::new();
    for frame in 0..frames {
        for n in &mut noise {
            *n += -*n * dt / tau_s + 0.08 * (2.0 * dt / tau_s).sqrt() * rng.random_range(-1.0..1.0);
        }
        let last = s.last().expect("the built-in aircraft");
        let o = last.outputs;
        let pilot = Controls {
            throttle: trim.throttle,
            elevator: trim.elevator + 0.02 * o.climb_mps + noise[0],
            aileron: -0.5 * o.roll_rad + noise[1],
            rudder: 0.5 * noise[2],
        };
        s.advance(dt, pilot);
        assert!(
            s.ended().is_none(),
            "the flight ended at {} s: {:?}",
            s.t_s(),
            s.ended()
        );
        for (spec, lane) in s.lanes() {
            let row = lane.last.expect("a row every frame");
            let pose = row.pose.to_array();
            assert!(
                pose.iter().chain(&row.legs_m).all(|v| v.is_finite()),
                "{}: non-finite at {} s",
                spec.label,
                row.t_s
            );
            assert!(
                row.legs_m
                    .iter()
                    .all(|l| (rig.leg_min_m..=rig.leg_max_m).contains(l)),
                "{}: a leg outside its limits at {} s: {:?}",
                spec.label,
                row.t_s,
                row.legs_m
            );
            if spec.label == "classical" {
                for (a, p) in sum.iter_mut().zip(pose) {
                    *a += p;
                }
            }
        }
        if (frame + 1) % per_window == 0 {
            means.push(sum.map(|v| v / per_window as f64));
            sum = [0.0; 6];
            memory_kb.extend(resident_kb());
            for (_, lane) in s.lanes() {
                assert!(
                    lane.history.legs[0].points().len() <= 2 * 600,
                    "plot history bounded"
                );
                assert!(lane.recent.len() <= 6000, "live-metrics window bounded");
            }
        }
    }
    assert!((s.t_s() - HOUR_S).abs() < 0.01, "flew {} s", s.t_s());
    eprintln!("ten-minute mean poses of classical: {means:?}");
    eprintln!("resident memory every ten minutes (kB): {memory_kb:?}");
    for m in &means {
        assert!(
            m[..3].iter().all(|v| v.abs() < 0.02) && m[3..].iter().all(|v| v.abs() < 0.02),
            "the mean pose drifts from neutral: {m:?}"
        );
    }
    // A sustained trim cue (pitch tilt for the trim's f_x) is no drift; a change of the mean
    // over the hour is.
    let (first, last) = (means[0], means[means.len() - 1]);
    assert!(
        first.iter().zip(last).all(|(a, b)| (a - b).abs() < 0.005),
        "the mean pose drifts over the hour: {first:?} → {last:?}"
    );
    if let (Some(first), Some(last)) = (memory_kb.first(), memory_kb.last()) {
        assert!(
            *last <= first + 8 * 1024,
            "resident memory grows: {first} kB after 10 min, {last} kB after an hour"
        );
    }
}
