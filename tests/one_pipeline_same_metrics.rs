//! One flight, three callers: `run`'s CSV, `compare`'s metrics and `tune`'s scoring of the
//! same scenario all come from the same pipeline and agree exactly.

mod common;
use std::process::Command;
use washout::aircraft::AircraftModel;
use washout::cueing::parse_list;
use washout::evaluate::{Thresholds, evaluate};
use washout::pipeline::Rates;
use washout::platform::Rig;
use washout::scenario::recorder::csv_text;
use washout::tune;

#[test]
fn run_compare_and_tune_score_one_scenario_identically() {
    let flown = common::run("roll-turn", "classical", 100.0);
    let rig = Rig::load("default").unwrap();
    let rows = &flown.lanes[0].rows;
    let metrics = evaluate(rows, &rig, &Thresholds::default());

    // `run`: the CSV on disk is the library flight's CSV, byte for byte.
    let dir_tmp = tempfile::tempdir().unwrap();
    let dir = dir_tmp.path().to_path_buf();
    let run_out = dir.join("run");
    let status = Command::new(env!("CARGO_BIN_EXE_washout"))
        .args(["run", "roll-turn", "--cueing", "classical", "--out"])
        .arg(&run_out)
        .status()
        .unwrap();
    assert!(status.success());
    let csv = std::fs::read_to_string(run_out.join("classical.csv")).unwrap();
    assert!(
        csv == csv_text(rows),
        "run's CSV differs from the library flight"
    );

    // `compare`: metrics.csv holds the same numbers (printed in full precision).
    let compare_out = dir.join("compare");
    let o = Command::new(env!("CARGO_BIN_EXE_washout"))
        .args(["compare", "roll-turn", "--cueing", "classical", "--out"])
        .arg(&compare_out)
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = std::fs::read_to_string(compare_out.join("metrics.csv")).unwrap();
    let mut lines = table.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let values: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| -> f64 {
        values[header.iter().position(|h| *h == name).unwrap()]
            .parse()
            .unwrap()
    };
    assert_eq!(
        col("perceived_error_score"),
        metrics.perceived_error_score()
    );
    assert_eq!(col("min_margin_m"), metrics.workspace.min_margin_m);
    assert_eq!(col("limited_s"), metrics.workspace.limited_s);
    assert_eq!(
        col("f_x_perceived_rms_error_mps2"),
        metrics.specific_force[0].rms_error
    );
    assert_eq!(col("p_lag_s"), metrics.rate[0].lag_s);

    // `tune`: its captured motion replayed through the lane scores the same, bit for bit.
    let model = AircraftModel::load("c172").unwrap();
    let rates = Rates::new(1000.0, 100.0).unwrap();
    let motions = tune::capture(&["roll-turn".to_string()], &model, &rig, rates).unwrap();
    let spec = &parse_list("classical").unwrap()[0];
    let scores = tune::score(spec, &motions, &rig, rates).unwrap();
    assert_eq!(
        scores[0].perceived_error_score.to_bits(),
        metrics.perceived_error_score().to_bits()
    );
    assert_eq!(
        scores[0].limited_s.to_bits(),
        metrics.workspace.limited_s.to_bits()
    );
    assert_eq!(
        scores[0].min_margin_m.to_bits(),
        metrics.workspace.min_margin_m.to_bits()
    );
}
