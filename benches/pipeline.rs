//! Criterion benchmarks of each stage and of the whole pipeline (one simulation step each).

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use washout::aircraft::{Aircraft, AircraftModel, Integrator, trim};
use washout::cueing::{MotionSample, parse_list};
use washout::frames::Pose;
use washout::pipeline::{AircraftSource, Flight};
use washout::platform::{Rig, WorkspaceLimiter, kinematics};

fn stages(c: &mut Criterion) {
    let dt = 0.001;
    let model = AircraftModel::load("c172").unwrap();
    let rig = Rig::load("default").unwrap();
    let t0 = trim(&model, 50.0, 1000.0).unwrap();
    let mut aircraft = Aircraft::new(model.clone(), t0.state);
    c.bench_function("aircraft step (two-step Adams–Bashforth, 1 ms)", |b| {
        b.iter(|| black_box(aircraft.step(&t0.controls, dt)))
    });
    let mut aircraft_rk4 =
        Aircraft::new(model.clone(), t0.state).with_integrator(Integrator::RungeKutta4);
    c.bench_function("aircraft step (RK4, 1 ms)", |b| {
        b.iter(|| black_box(aircraft_rk4.step(&t0.controls, dt)))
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
        let specs = parse_list(label).unwrap();
        let fresh = || {
            let source = AircraftSource::trimmed(&model, 50.0, 1000.0, dt).unwrap();
            Flight::new(source, rig.clone(), &specs, dt).unwrap()
        };
        let mut flight = fresh();
        c.bench_function(&format!("pipeline step {label}"), |b| {
            b.iter(|| {
                if black_box(flight.step()).is_err() {
                    flight = fresh();
                }
            })
        });
    }
}

criterion_group!(benches, stages);
criterion_main!(benches);
