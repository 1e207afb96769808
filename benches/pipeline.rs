//! Criterion benchmarks of each stage and of the whole pipeline (one simulation step each).

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use washout::aircraft::{Aircraft, AircraftModel, trim};
use washout::cueing::{MotionSample, parse_list};
use washout::frames::Pose;
use washout::platform::{FeltMotionTracker, Rig, WorkspaceLimiter, kinematics};

fn stages(c: &mut Criterion) {
    let dt = 0.001;
    let model = AircraftModel::load("c172").unwrap();
    let rig = Rig::load("default").unwrap();
    let t0 = trim(&model, 50.0, 1000.0).unwrap();
    let mut aircraft = Aircraft::new(model.clone(), t0.state);
    c.bench_function("aircraft step (RK4, 1 ms)", |b| {
        b.iter(|| black_box(aircraft.step(&t0.controls, dt)))
    });
    let sample = MotionSample {
        specific_force_mps2: nalgebra::Vector3::new(0.5, 0.2, -9.5),
        rates_radps: nalgebra::Vector3::new(0.05, 0.02, 0.01),
    };
    for spec in parse_list("all").unwrap() {
        let mut algo = spec.build(dt).unwrap();
        algo.reset(&MotionSample::AT_REST);
        c.bench_function(&format!("cueing step {}", spec.label), |b| {
            b.iter(|| black_box(algo.step(black_box(&sample))))
        });
    }
    let pose = Pose {
        x_m: 0.05,
        y_m: -0.03,
        z_m: 0.02,
        roll_rad: 0.05,
        pitch_rad: -0.04,
        yaw_rad: 0.1,
    };
    c.bench_function("inverse kinematics", |b| {
        b.iter(|| black_box(kinematics::inverse(&rig, black_box(&pose))))
    });
    let mut limiter = WorkspaceLimiter::new(&rig, &Pose::NEUTRAL, dt);
    c.bench_function("workspace limiter (feasible pose)", |b| {
        b.iter(|| black_box(limiter.apply(&rig, black_box(&pose))))
    });
    for label in ["classical", "optimal"] {
        let spec = parse_list(label).unwrap().remove(0);
        let mut aircraft = Aircraft::new(model.clone(), t0.state);
        let mut algo = spec.build(dt).unwrap();
        let o = aircraft.outputs(&t0.controls);
        algo.reset(&MotionSample {
            specific_force_mps2: o.specific_force_pilot_mps2,
            rates_radps: o.rates_body_radps,
        });
        let mut limiter = WorkspaceLimiter::new(&rig, &Pose::NEUTRAL, dt);
        let mut felt = FeltMotionTracker::new(&rig, &Pose::NEUTRAL, dt);
        c.bench_function(&format!("pipeline step {label}"), |b| {
            b.iter(|| {
                let o = aircraft.step(&t0.controls, dt);
                let cue = algo.step(&MotionSample {
                    specific_force_mps2: o.specific_force_pilot_mps2,
                    rates_radps: o.rates_body_radps,
                });
                let lim = limiter.apply(&rig, &cue.pose);
                black_box(felt.step(&rig, &lim.pose))
            })
        });
    }
}

criterion_group!(benches, stages);
criterion_main!(benches);
