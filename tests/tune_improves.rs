//! `washout tune --cueing classical` (and `optimal`, `mpc`) improves the perceived-motion
//! error over the default parameters on the tuning scenarios and on the held-out one, with
//! zero limiter actions, its preset brings the platform home after the return probe, and it
//! works as `--cueing preset.toml`. Seeded runs are reproducible.

use std::process::Command;
use washout::cueing::parse_list;
use washout::pipeline::Rates;
use washout::platform::Rig;
use washout::tune;

fn tune(out: &std::path::Path) -> String {
    tune_with(out, &["--cueing", "classical", "--iterations", "60"])
}

fn tune_with(out: &std::path::Path, args: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_washout"))
        .args([
            "tune",
            "--platform",
            "platforms/default.toml",
            "--seed",
            "7",
        ])
        .args(args)
        .arg("--out")
        .arg(out)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout).unwrap()
}

/// The before/after table's rows: scenario, role, before, after, limited before, after, margin.
fn table(report: &str) -> Vec<Vec<String>> {
    report
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| scenario"))
        .map(|l| {
            l.trim_matches('|')
                .split('|')
                .map(|c| c.trim().to_string())
                .collect()
        })
        .collect()
}

fn assert_better_everywhere(report: &str, expected_rows: usize) {
    assert_comes_home(report);
    let rows = table(report);
    assert_eq!(rows.len(), expected_rows, "{report}");
    assert!(rows.iter().any(|r| r[1] == "held out"));
    for r in &rows {
        let (before, after): (f64, f64) = (r[2].parse().unwrap(), r[3].parse().unwrap());
        assert!(after < before, "{}: {after} is not below {before}", r[0]);
        assert_eq!(r[5], "0.00", "{}: limiter acted", r[0]);
    }
}

#[test]
fn tuned_preset_beats_defaults_everywhere_without_limiting() {
    let dir_tmp = tempfile::tempdir().unwrap();
    let dir = dir_tmp.path().to_path_buf();
    let preset = dir.join("preset.toml");
    let report = tune(&preset);
    assert_better_everywhere(&report, 4);
    // The preset is a parameter file like any other.
    run_preset(&preset, "pull-up", &dir.join("run"));
    assert!(dir.join("run/preset.csv").exists());
    // Same seed, same preset.
    let again = dir.join("again.toml");
    tune(&again);
    let strip = |p: &std::path::Path| {
        std::fs::read_to_string(p)
            .unwrap()
            .replace("label = \"again\"", "label = \"preset\"")
    };
    assert_eq!(strip(&preset), strip(&again));
}

#[test]
fn optimal_is_tuned_by_its_weights() {
    let dir_tmp = tempfile::tempdir().unwrap();
    let dir = dir_tmp.path().to_path_buf();
    let preset = dir.join("optimal-tuned.toml");
    let report = tune_with(&preset, &["--cueing", "optimal", "--iterations", "40"]);
    eprintln!("{report}");
    assert_better_everywhere(&report, 4);
    let text = std::fs::read_to_string(&preset).unwrap();
    assert!(
        text.contains("algorithm = \"optimal\"") && text.contains("[optimal.surge]"),
        "{text}"
    );
    run_preset(&preset, "roll-turn", &dir.join("run"));
}

/// `mpc` is tuned by its cost weights (its scales stay as given): a short search from the
/// defaults (one start, 8 iterations, about 20 evaluations) improves every tuning flight and
/// the held-out one without limiting, and the preset comes home after the return probe.
#[test]
fn mpc_is_tuned_by_its_weights() {
    let dir_tmp = tempfile::tempdir().unwrap();
    let dir = dir_tmp.path().to_path_buf();
    let preset = dir.join("mpc-tuned.toml");
    let report = tune_with(
        &preset,
        &["--cueing", "mpc", "--starts", "1", "--iterations", "8"],
    );
    eprintln!("{report}");
    assert_better_everywhere(&report, 4);
    let text = std::fs::read_to_string(&preset).unwrap();
    assert!(text.contains("algorithm = \"mpc\""), "{text}");
    for scale in ["scale = 1.0", "rotational_scale = 1.0"] {
        assert!(text.lines().any(|l| l == scale), "{scale}: {text}");
    }
    assert!(!text.contains("q_rate = 30000.0\n"), "{text}");
}

/// `washout run SCENARIO --cueing PRESET --out OUT` succeeds.
fn run_preset(preset: &std::path::Path, scenario: &str, out: &std::path::Path) {
    let o = Command::new(env!("CARGO_BIN_EXE_washout"))
        .args(["run", scenario, "--cueing"])
        .arg(preset)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// The report's return-probe line says the tuned pose ends within the tolerance.
fn assert_comes_home(report: &str) {
    let line = report
        .lines()
        .find(|l| l.starts_with("return probe"))
        .unwrap_or_else(|| panic!("no return-probe line: {report}"));
    let after = line.split("before, ").nth(1).expect("an `after` part");
    let numbers: Vec<f64> = after
        .split_whitespace()
        .filter_map(|w| w.parse().ok())
        .collect();
    assert!(numbers.len() >= 2, "{line}");
    assert!(
        numbers[0] <= tune::RETURN_TOLERANCE_M && numbers[1] <= tune::RETURN_TOLERANCE_RAD,
        "{line}"
    );
}

/// The return probe passes the defaults and fails a parameter set that stays out: `mpc` with
/// a perceived-rate weight 3.5× the default's takes minutes to come home.
#[test]
fn return_probe_tells_a_platform_that_does_not_come_home() {
    let rig = Rig::load("default").unwrap();
    let rates = Rates::new(1000.0, 100.0).unwrap();
    let probe = [tune::return_probe(rates)];
    for (name, home) in [
        ("classical", true),
        ("mpc", true),
        ("mpc:q_rate=105049.8", false),
    ] {
        let spec = &parse_list(name).unwrap()[0];
        let s = &tune::score(spec, &probe, &rig, rates).unwrap()[0];
        let penalty = tune::return_penalty(s);
        eprintln!(
            "{name}: {:.4} m, {:.4} rad from neutral, penalty {penalty:.2}",
            s.end_offset_m, s.end_offset_rad
        );
        assert_eq!(penalty == 0.0, home, "{name}: {s:?}");
    }
}
