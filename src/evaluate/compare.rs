//! The `compare` workflow: score every lane of one flight and stage its files — lane CSVs,
//! plots, `metrics.csv`, `report.md` and `run.json` — in an output folder.

use super::report::{self, Entry};
use super::{Thresholds, evaluate, plots};
use crate::error::{Error, Result};
use crate::outdir::OutDir;
use crate::pipeline::RunResult;
use crate::platform::Rig;
use crate::scenario::Scenario;
use crate::scenario::recorder::{self, RunInfo};

/// Scores of every lane.
pub fn entries(result: &RunResult, rig: &Rig) -> Vec<Entry> {
    let thresholds = Thresholds::default();
    result
        .lanes
        .iter()
        .map(|l| Entry {
            label: l.spec.label.clone(),
            algorithm: l.spec.algorithm.to_string(),
            parameters: l.parameters.clone(),
            rows: l.rows.len(),
            metrics: evaluate(&l.rows, rig, &thresholds),
        })
        .collect()
}

/// Key instants of a scenario: just before its first event, and 3 s after each event.
pub fn key_times(scenario: &Scenario) -> Vec<f64> {
    let mut times: Vec<f64> = scenario
        .event
        .iter()
        .map(|e| e.t_s + 3.0)
        .filter(|t| *t <= scenario.duration_s)
        .collect();
    if let Some(first) = scenario.event.iter().map(|e| e.t_s).reduce(f64::min) {
        times.insert(0, (first - 0.5).max(0.0));
    }
    times
}

/// What the report says the comparison was.
pub struct Described<'a> {
    /// Title (the scenario's name or the recording's file).
    pub title: &'a str,
    /// One line on the motion.
    pub source: &'a str,
}

/// Stage the lane CSVs, plots, `metrics.csv` and `report.md` (with `images` already
/// staged, e.g. rig strips, and `notes`) in `out`; `run.json` is staged last by the caller.
pub fn stage(
    out: &mut OutDir,
    described: &Described,
    info: &RunInfo,
    result: &RunResult,
    mut images: Vec<(String, String)>,
    notes: &[String],
) -> Result<()> {
    recorder::stage_lanes(out, result)?;
    let entries = entries(result, info.rig);
    let mut plotted = plots::write_all(out, &result.lanes, info.rig).map_err(Error::internal)?;
    plotted.append(&mut images);
    let ended_early = (!result.termination.is_complete()).then(|| result.termination.to_string());
    out.write("metrics.csv", report::metrics_csv(&entries).as_bytes())?;
    let md = report::report_md(
        described.title,
        described.source,
        &info.rig.name,
        &entries,
        &plotted,
        notes,
        ended_early.as_deref(),
    );
    out.write("report.md", md.as_bytes())
}
