//! `washout compare` on throttle-step and descent writes every file, and the report names a
//! best algorithm per metric; parameter variants (seed 001's numerator-gain study) work.

use std::process::Command;

fn compare(args: &[&str], out: &std::path::Path) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_washout"))
        .arg("compare")
        .args(args)
        .arg("--out")
        .arg(out)
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::read_to_string(out.join("report.md")).unwrap()
}

#[test]
fn compare_writes_metrics_report_and_plots() {
    for scenario in ["throttle-step", "descent"] {
        let out_tmp = tempfile::tempdir().unwrap();
        let out = out_tmp.path().join("out");
        let report = compare(&[scenario, "--cueing", "all"], &out);
        let metrics = std::fs::read_to_string(out.join("metrics.csv")).unwrap();
        let mut lines = metrics.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        assert!(
            header.contains(&"f_x_perceived_rms_error_mps2")
                && header.contains(&"q_lag_s")
                && header.contains(&"limited_s")
        );
        let rows: Vec<&str> = lines.collect();
        assert_eq!(rows.len(), 5);
        for row in &rows {
            assert_eq!(row.split(',').count(), header.len());
        }
        for name in ["classical", "classical-3rd", "deadzone", "optimal", "mpc"] {
            assert!(out.join(format!("{name}.csv")).exists());
            assert!(out.join(format!("legs_{name}.png")).exists());
        }
        for axis in ["f_x", "f_y", "f_z", "p", "q", "r"] {
            let png = image::open(out.join(format!("felt_{axis}.png"))).unwrap();
            assert_eq!((png.width(), png.height()), (1000, 420));
            assert!(out.join(format!("perceived_{axis}.png")).exists());
        }
        assert!(report.contains("## Ranking") && report.contains("## Best algorithm per metric"));
        for metric in [
            "lowest perceived-motion error",
            "fewest false cues",
            "smallest peak stroke use",
            "least limiter action",
        ] {
            let line = report
                .lines()
                .find(|l| l.contains(metric))
                .unwrap_or_else(|| panic!("{metric} missing"));
            assert!(
                ["classical", "classical-3rd", "deadzone", "optimal", "mpc"]
                    .iter()
                    .any(|n| line.contains(&format!("**{n}**"))),
                "{line}"
            );
        }
        assert!(report.contains("![f_x: aircraft vs felt on each platform](felt_f_x.png)"));
    }
}

#[test]
fn numerator_gain_study_as_inline_variants() {
    let out_tmp = tempfile::tempdir().unwrap();
    let out = out_tmp.path().join("out");
    let report = compare(
        &[
            "throttle-step",
            "--cueing",
            "classical:scale=0.5,classical:scale=1.0,classical:scale=2.0",
        ],
        &out,
    );
    for label in [
        "classical_scale_0.5",
        "classical_scale_1.0",
        "classical_scale_2.0",
    ] {
        assert!(report.contains(label), "{label} missing from the report");
    }
    // A larger numerator gain reproduces more of the aircraft's surge cue.
    let metrics = std::fs::read_to_string(out.join("metrics.csv")).unwrap();
    let header: Vec<&str> = metrics.lines().next().unwrap().split(',').collect();
    let col = header
        .iter()
        .position(|h| *h == "f_x_perceived_rms_error_mps2")
        .unwrap();
    let err: Vec<f64> = metrics
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(col).unwrap().parse().unwrap())
        .collect();
    assert!(
        err[0] > err[1],
        "gain 1 should beat gain 0.5 on surge: {err:?}"
    );
}
