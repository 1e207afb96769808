//! `washout tune --cueing classical` (and `optimal`, `mpc`) improves the perceived-motion
//! error over the default parameters on the tuning scenarios and on the held-out one, with
//! zero limiter actions, and its preset works as `--cueing preset.toml`. Seeded runs are
//! reproducible.

use std::process::Command;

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
    let dir = std::env::temp_dir().join(format!("washout-tune-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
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
    let dir = std::env::temp_dir().join(format!("washout-tune-opt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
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
