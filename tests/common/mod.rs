//! Helpers shared by the integration tests.
#![allow(dead_code)]

use washout::aircraft::AircraftModel;
use washout::cueing::parse_list;
use washout::platform::Rig;
use washout::scenario::{Rates, Row, RunResult, Scenario, run_scenario};

pub fn run(scenario: &str, cueing: &str, log_hz: f64) -> RunResult {
    let scenario = Scenario::load(scenario).unwrap();
    let model = AircraftModel::load("c172").unwrap();
    let rig = Rig::load("default").unwrap();
    let specs = parse_list(cueing).unwrap();
    run_scenario(
        &scenario,
        &model,
        &rig,
        &specs,
        Rates::new(1000.0, log_hz).unwrap(),
    )
    .unwrap()
}

/// Value of `f` at the row nearest `t_s`.
pub fn at(rows: &[Row], t_s: f64, f: impl Fn(&Row) -> f64) -> f64 {
    let r = rows
        .iter()
        .min_by(|a, b| (a.t_s - t_s).abs().total_cmp(&(b.t_s - t_s).abs()))
        .unwrap();
    f(r)
}

/// Rows with `t0 ≤ t < t1`.
pub fn window(rows: &[Row], t0: f64, t1: f64) -> impl Iterator<Item = &Row> {
    rows.iter().filter(move |r| r.t_s >= t0 && r.t_s < t1)
}

pub fn max_of(rows: &[Row], t0: f64, t1: f64, f: impl Fn(&Row) -> f64) -> f64 {
    window(rows, t0, t1)
        .map(f)
        .fold(f64::NEG_INFINITY, f64::max)
}

pub fn min_of(rows: &[Row], t0: f64, t1: f64, f: impl Fn(&Row) -> f64) -> f64 {
    window(rows, t0, t1).map(f).fold(f64::INFINITY, f64::min)
}
