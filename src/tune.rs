//! `washout tune`: search an algorithm's parameters to minimise the perceived-motion error over
//! scenarios, subject to the rig's limits (no limiter action, a stroke margin kept).
//!
//! The aircraft is flown once per scenario; each candidate replays that motion through the
//! cueing, limiter and kinematics and is scored with [`crate::evaluate`]. The optimiser is
//! Nelder–Mead (argmin) on the logarithms of the parameters, clamped to physical ranges,
//! from several starts run in parallel (rayon): the first at the current parameters, the
//! others perturbed with a seeded RNG, so a run is reproducible for a given seed.
//!
//! Cost = Σ perceived-error score + 100·(limited time, s) + 100·(margin shortfall, m)/0.01,
//! plus 10·Σ max(0, score − score₀) per scenario (no tuning scenario may get worse than with
//! the starting parameters), plus 0.02·Σ (ln p − ln p₀)², a mild pull toward the starting
//! parameters so that parameters the scenarios do not excite stay where they were, plus
//! 100·(the excess over 1 of the pose's distance from neutral at the end of the
//! [`return_probe`], over 1 cm and over 0.01 rad): the platform must come home.

use crate::aircraft::AircraftModel;
use crate::cueing::MotionSample;
use crate::cueing::classical::ClassicalParams;
use crate::cueing::mpc::MpcParams;
use crate::cueing::optimal::OptimalParams;
use crate::cueing::param_table::{self, Param};
use crate::cueing::params::{AlgorithmParams, AlgorithmSpec};
use crate::error::{Error, InputError, Result};
use crate::evaluate::{self, Thresholds};
use crate::frames::STANDARD_GRAVITY_MPS2;
use crate::pipeline::{AircraftSource, Flight, Rates, RecordedSource, fly};
use crate::platform::Rig;
use crate::scenario::Scenario;
use argmin::core::{CostFunction, Executor, State};
use argmin::solver::neldermead::NelderMead;
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rayon::prelude::*;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Recorded motion of one scenario, at the simulation step.
pub struct Motion {
    /// The scenario's name or file.
    pub name: String,
    /// `(t_s, motion)` at every step.
    pub samples: Arc<[(f64, MotionSample)]>,
}

/// Fly each scenario once (trimmed start, scripted controls; no lanes) and keep the motion.
/// A flight that ends before its scenario does (ground, divergence) is bad input naming the
/// scenario: tuning on a truncated flight would score the wrong thing.
pub fn capture(
    names: &[String],
    model: &AircraftModel,
    rig: &Rig,
    rates: Rates,
) -> Result<Vec<Motion>> {
    names
        .iter()
        .map(|name| {
            let scenario = Scenario::load(name)?;
            let source = AircraftSource::scripted(model, &scenario, rates.dt_s())?;
            let mut flight = Flight::new(source, rig.clone(), &[], rates.dt_s())?;
            let mut samples = Vec::new();
            let end = loop {
                match flight.step() {
                    Ok(step) => samples.push((step.t_s, step.sample.motion)),
                    Err(end) => break end,
                }
            };
            if !end.is_complete() {
                return Err(InputError::new(
                    name.as_str(),
                    format!("cannot tune on this scenario: {end}"),
                )
                .into());
            }
            Ok(Motion {
                name: name.clone(),
                samples: samples.into(),
            })
        })
        .collect()
}

/// Score of one parameter set on one scenario.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ScenarioScore {
    /// Scenario (motion) name.
    pub scenario: String,
    /// Sum of the RMS perceived errors (see [`crate::evaluate::Metrics::perceived_error_score`]).
    pub perceived_error_score: f64,
    /// Time the workspace limiter acted (s).
    pub limited_s: f64,
    /// Smallest distance of any leg to a length limit (m).
    pub min_margin_m: f64,
    /// The pose's largest translation from neutral at the end of the flight (m).
    pub end_offset_m: f64,
    /// The pose's largest angle from neutral at the end of the flight (rad).
    pub end_offset_rad: f64,
}

/// The required stroke margin (m).
pub const MARGIN_M: f64 = 0.01;

/// Scores of `spec` on every motion.
pub fn score(
    spec: &AlgorithmSpec,
    motions: &[Motion],
    rig: &Rig,
    rates: Rates,
) -> Result<Vec<ScenarioScore>> {
    let thresholds = Thresholds::default();
    motions
        .iter()
        .map(|m| {
            let source = RecordedSource::new(m.name.as_str(), Arc::clone(&m.samples));
            let result = fly(source, rig, std::slice::from_ref(spec), rates)?;
            let rows = &result.lanes[0].rows;
            let metrics = evaluate::evaluate(rows, rig, &thresholds);
            let end = rows.last().map_or([0.0; 6], |row| row.pose.to_array());
            let largest = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            Ok(ScenarioScore {
                scenario: m.name.clone(),
                perceived_error_score: metrics.perceived_error_score(),
                limited_s: metrics.workspace.limited_s,
                min_margin_m: metrics.workspace.min_margin_m,
                end_offset_m: largest(&end[..3]),
                end_offset_rad: largest(&end[3..]),
            })
        })
        .collect()
}

/// The optimiser's cost of a set of scores.
pub fn cost(scores: &[ScenarioScore]) -> f64 {
    scores
        .iter()
        .map(|s| {
            s.perceived_error_score
                + 100.0 * s.limited_s
                + 100.0 * (MARGIN_M - s.min_margin_m).max(0.0) / MARGIN_M
        })
        .sum()
}

/// How far from neutral the pose may be at the end of the [`return_probe`] (m).
pub const RETURN_TOLERANCE_M: f64 = 0.01;
/// How far from neutral the pose's angles may be at the end of the [`return_probe`] (rad).
pub const RETURN_TOLERANCE_RAD: f64 = 0.01;
/// Rest after the [`return_probe`]'s manoeuvre (s).
pub const RETURN_QUIET_S: f64 = 60.0;
/// Length of the [`return_probe`]'s manoeuvre (s).
const PROBE_MANOEUVRE_S: f64 = 11.0;
/// Weight of the return penalty (per tolerance exceeded).
pub const RETURN_WEIGHT: f64 = 100.0;

/// The return probe: a doublet on every axis at once, then [`RETURN_QUIET_S`] at rest, at
/// the simulation step. From 1 s to 6 s: specific force (+5, −5, −g − 3) m/s², rates (+0.5,
/// −0.5, +0.5) rad/s; from 6 s to 11 s the opposite departures from rest. The scenarios end
/// while the aircraft still moves, so they cannot show whether a parameter set brings the
/// platform home; this can (a heavy perceived-rate weight makes `mpc` return over minutes:
/// it reproduces the vestibular after-effects, and each return is a felt rate).
pub fn return_probe(rates: Rates) -> Motion {
    let dt_s = rates.dt_s();
    let steps = ((PROBE_MANOEUVRE_S + RETURN_QUIET_S) / dt_s).round() as usize;
    Motion {
        name: "return-probe".to_string(),
        samples: (0..=steps)
            .map(|k| {
                let t_s = k as f64 * dt_s;
                (t_s, probe_sample(t_s))
            })
            .collect(),
    }
}

/// The [`return_probe`]'s motion at `t_s` (s).
fn probe_sample(t_s: f64) -> MotionSample {
    let sign = if (1.0..6.0).contains(&t_s) {
        1.0
    } else if (6.0..PROBE_MANOEUVRE_S).contains(&t_s) {
        -1.0
    } else {
        0.0
    };
    MotionSample {
        specific_force_mps2: Vector3::new(5.0, -5.0, -3.0) * sign
            - Vector3::new(0.0, 0.0, STANDARD_GRAVITY_MPS2),
        rates_radps: Vector3::new(0.5, -0.5, 0.5) * sign,
    }
}

/// The penalty of a [`return_probe`] score: [`RETURN_WEIGHT`] per tolerance by which the
/// pose ends beyond [`RETURN_TOLERANCE_M`] and [`RETURN_TOLERANCE_RAD`] (0 within both).
pub fn return_penalty(probe: &ScenarioScore) -> f64 {
    RETURN_WEIGHT
        * ((probe.end_offset_m / RETURN_TOLERANCE_M - 1.0).max(0.0)
            + (probe.end_offset_rad / RETURN_TOLERANCE_RAD - 1.0).max(0.0))
}

/// One searched parameter of any family: its search range (SI units) and where its value
/// lives in [`AlgorithmParams`].
#[derive(Clone, Copy)]
enum Field {
    Classical(Param<ClassicalParams>, f64, f64),
    Optimal(Param<OptimalParams>, f64, f64),
    Mpc(Param<MpcParams>, f64, f64),
}

impl Field {
    fn range(&self) -> (f64, f64) {
        match self {
            Field::Classical(_, lo, hi) | Field::Optimal(_, lo, hi) | Field::Mpc(_, lo, hi) => {
                (*lo, *hi)
            }
        }
    }

    fn get(&self, params: &AlgorithmParams) -> f64 {
        match (self, params) {
            (Field::Classical(row, ..), AlgorithmParams::Classical(p)) => row.get(p),
            (Field::Optimal(row, ..), AlgorithmParams::Optimal(p)) => row.get(p),
            (Field::Mpc(row, ..), AlgorithmParams::Mpc(p)) => row.get(p),
            _ => f64::NAN,
        }
    }

    fn set(&self, params: &mut AlgorithmParams, v: f64) {
        match (self, params) {
            (Field::Classical(row, ..), AlgorithmParams::Classical(p)) => row.set(p, v),
            (Field::Optimal(row, ..), AlgorithmParams::Optimal(p)) => row.set(p, v),
            (Field::Mpc(row, ..), AlgorithmParams::Mpc(p)) => row.set(p, v),
            _ => {}
        }
    }
}

fn searched_rows<P: Copy>(table: Vec<Param<P>>, p: &P) -> Vec<(Param<P>, f64, f64)> {
    table
        .into_iter()
        .filter(|row| (row.applies)(p))
        .filter_map(|row| row.tune.map(|(lo, hi)| (row, lo, hi)))
        .collect()
}

/// The searched parameters: the rows of the family's table ([`param_table`]) with a tuning
/// range that apply to the parameter set. Classical family: scales, high-pass frequencies
/// and damping, tilt low-pass frequencies, the tilt-rate limit, rotational breaks, the
/// 3rd-order breaks and the dead-zone settings where the algorithm has them. Optimal: the
/// scales, the input model's bandwidth and the surge and sway weights. MPC: the scales and
/// the cost weights.
fn fields(params: &AlgorithmParams) -> Vec<Field> {
    match params {
        AlgorithmParams::Classical(p) => searched_rows(param_table::classical(), p)
            .into_iter()
            .map(|(r, lo, hi)| Field::Classical(r, lo, hi))
            .collect(),
        AlgorithmParams::Optimal(p) => searched_rows(param_table::optimal(), p)
            .into_iter()
            .map(|(r, lo, hi)| Field::Optimal(r, lo, hi))
            .collect(),
        AlgorithmParams::Mpc(p) => searched_rows(param_table::mpc(), p)
            .into_iter()
            .map(|(r, lo, hi)| Field::Mpc(r, lo, hi))
            .collect(),
    }
}

fn get(p: &AlgorithmParams, fields: &[Field]) -> Vec<f64> {
    fields.iter().map(|f| f.get(p)).collect()
}

fn set(p: &mut AlgorithmParams, fields: &[Field], v: &[f64]) {
    for (f, x) in fields.iter().zip(v) {
        let (lo, hi) = f.range();
        f.set(p, x.exp().clamp(lo, hi));
    }
    if let AlgorithmParams::Classical(c) = p
        && let Some(dz) = &mut c.deadzone
    {
        dz.return_accel_mps2 = dz.return_accel_mps2.min(dz.threshold_mps2);
    }
}

/// Weight of the pull toward the starting parameters (per ln-unit²).
const REGULARISATION: f64 = 0.02;
/// Weight of a tuning scenario's score getting worse than with the starting parameters.
const REGRESSION_WEIGHT: f64 = 10.0;

struct Problem<'a> {
    base: &'a AlgorithmSpec,
    fields: Vec<Field>,
    x0: Vec<f64>,
    scores0: &'a [ScenarioScore],
    motions: &'a [Motion],
    probe: &'a [Motion],
    rig: &'a Rig,
    rates: Rates,
    evaluations: &'a AtomicUsize,
    progress: &'a (dyn Fn(usize) + Sync),
}

impl Problem<'_> {
    fn spec_for(&self, x: &[f64]) -> AlgorithmSpec {
        let mut spec = self.base.clone();
        set(&mut spec.params, &self.fields, x);
        spec
    }
}

impl CostFunction for Problem<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Vec<f64>) -> std::result::Result<f64, argmin::core::Error> {
        let n = self.evaluations.fetch_add(1, Ordering::SeqCst) + 1;
        (self.progress)(n);
        let spec = self.spec_for(x);
        let scores = score(&spec, self.motions, self.rig, self.rates)
            .map_err(|e| argmin::core::Error::msg(e.to_string()))?;
        let prior: f64 = x.iter().zip(&self.x0).map(|(a, b)| (a - b).powi(2)).sum();
        let regression: f64 = scores
            .iter()
            .zip(self.scores0.iter())
            .map(|(s, s0)| (s.perceived_error_score - s0.perceived_error_score).max(0.0))
            .sum();
        let probe = score(&spec, self.probe, self.rig, self.rates)
            .map_err(|e| argmin::core::Error::msg(e.to_string()))?;
        Ok(cost(&scores)
            + probe.iter().map(return_penalty).sum::<f64>()
            + REGRESSION_WEIGHT * regression
            + REGULARISATION * prior)
    }
}

/// Outcome of a tuning run.
pub struct Tuned {
    /// The tuned parameters; the starting ones when no start improved on them.
    pub spec: AlgorithmSpec,
    /// [`cost`] of the starting parameters.
    pub cost_before: f64,
    /// The optimiser's best objective ([`cost`] plus the regression and regularisation
    /// penalties), at most `cost_before`.
    pub cost_after: f64,
    /// Number of cost evaluations (flights of every motion) over all starts.
    pub evaluations: usize,
}

/// How hard to search: `starts` Nelder–Mead runs (in parallel) of at most `iterations`
/// iterations each; `seed` perturbs the starts after the first.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Search {
    /// Seed of the random perturbation of the starts.
    pub seed: u64,
    /// Number of Nelder–Mead starts (at least 1 is run).
    pub starts: usize,
    /// Iteration limit of each start.
    pub iterations: u64,
}

/// Tuning is available for every family that has searched parameters (all built-in ones).
pub fn check_tunable(base: &AlgorithmSpec) -> std::result::Result<(), InputError> {
    if fields(&base.params).is_empty() {
        return Err(InputError::new(
            "--cueing",
            format!("`{}` has no parameters to tune", base.label),
        ));
    }
    Ok(())
}

/// Tune `base` on `motions`; `progress` is told the evaluation count.
pub fn tune(
    base: &AlgorithmSpec,
    motions: &[Motion],
    rig: &Rig,
    rates: Rates,
    search: Search,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<Tuned> {
    let Search {
        seed,
        starts,
        iterations,
    } = search;
    check_tunable(base)?;
    let searched = fields(&base.params);
    let x0: Vec<f64> = get(&base.params, &searched)
        .iter()
        .map(|v| v.max(1e-12).ln())
        .collect();
    let evaluations = AtomicUsize::new(0);
    let scores0 = score(base, motions, rig, rates)?;
    let probe = [return_probe(rates)];
    let cost_before = cost(&scores0)
        + score(base, &probe, rig, rates)?
            .iter()
            .map(return_penalty)
            .sum::<f64>();
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let starting_points: Vec<Vec<f64>> = (0..starts.max(1))
        .map(|k| {
            if k == 0 {
                x0.clone()
            } else {
                x0.iter().map(|v| v + rng.random_range(-0.4..0.4)).collect()
            }
        })
        .collect();
    let results: Vec<std::result::Result<(f64, Vec<f64>), String>> = starting_points
        .par_iter()
        .map(|start| {
            let problem = Problem {
                base,
                fields: searched.clone(),
                x0: x0.clone(),
                scores0: &scores0,
                motions,
                probe: &probe,
                rig,
                rates,
                evaluations: &evaluations,
                progress,
            };
            let mut simplex = vec![start.clone()];
            for i in 0..start.len() {
                let mut v = start.clone();
                v[i] += 0.3;
                simplex.push(v);
            }
            let solver = NelderMead::new(simplex)
                .with_sd_tolerance(1e-4)
                .map_err(|e| e.to_string())?;
            let res = Executor::new(problem, solver)
                .configure(|s| s.max_iters(iterations))
                .run()
                .map_err(|e| e.to_string())?;
            let best = res
                .state()
                .get_best_param()
                .cloned()
                .unwrap_or_else(|| start.clone());
            Ok((res.state().get_best_cost(), best))
        })
        .collect();
    let mut best: Option<(f64, Vec<f64>)> = None;
    for r in results {
        let (c, x) = r.map_err(|e| Error::internal(format!("optimiser failed: {e}")))?;
        if best.as_ref().is_none_or(|b| c < b.0) {
            best = Some((c, x));
        }
    }
    let (cost_after, x) = best.ok_or_else(|| Error::internal("no optimiser result"))?;
    let mut spec = base.clone();
    set(&mut spec.params, &searched, &x);
    if cost_after >= cost_before {
        spec = base.clone();
    }
    Ok(Tuned {
        spec,
        cost_before,
        cost_after: cost_after.min(cost_before),
        evaluations: evaluations.load(Ordering::SeqCst),
    })
}

/// The preset file for `--cueing preset.toml`: the algorithm, the label and the family's
/// parameter table.
pub fn preset_toml(spec: &AlgorithmSpec, label: &str) -> Result<String> {
    #[derive(serde::Serialize)]
    struct Preset<'a> {
        algorithm: &'a str,
        label: &'a str,
        #[serde(skip_serializing_if = "Option::is_none")]
        classical: Option<&'a ClassicalParams>,
        #[serde(skip_serializing_if = "Option::is_none")]
        optimal: Option<&'a OptimalParams>,
        #[serde(skip_serializing_if = "Option::is_none")]
        mpc: Option<&'a MpcParams>,
        /// The dead-zone block after `optimal` or `mpc` (`optimal+deadzone`, …).
        #[serde(skip_serializing_if = "Option::is_none")]
        deadzone: Option<&'a crate::cueing::deadzone::DeadZoneParams>,
    }
    let mut preset = Preset {
        algorithm: spec.algorithm.name(),
        label,
        classical: None,
        optimal: None,
        mpc: None,
        deadzone: spec.deadzone.as_ref(),
    };
    match &spec.params {
        AlgorithmParams::Classical(p) => preset.classical = Some(p),
        AlgorithmParams::Optimal(p) => preset.optimal = Some(p),
        AlgorithmParams::Mpc(p) => preset.mpc = Some(p),
    }
    let body = toml::to_string(&preset).map_err(|e| Error::internal(e.to_string()))?;
    Ok(format!(
        "# Written by `washout tune`; use with --cueing THIS_FILE.\n{body}"
    ))
}
