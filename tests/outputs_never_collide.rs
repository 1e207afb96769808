//! Output folders: a label that would name one of washout's own files is refused, `--out`
//! that cannot be a writable folder is refused before any work, a rerun into the same folder
//! leaves no file of the earlier run that the new `run.json` does not list, and a flight that
//! ends early says so (exit 3, `run.json`, the report's first lines).

use std::path::Path;
use std::process::Command;
use std::time::Instant;

fn washout(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_washout"))
        .args(args)
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn temp_dir(name: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("washout-{name}-"))
        .tempdir()
        .unwrap()
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

fn expect_exit_2(args: &[&str], needles: &[&str]) {
    let (code, _, err) = washout(args);
    assert_eq!(code, 2, "{args:?}: exit {code}: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: stderr lacks `{n}`: {err}");
    }
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn labels_that_name_washout_files_are_refused() {
    let dir_tmp = temp_dir("labels");
    let dir = dir_tmp.path().to_path_buf();
    let out = dir.join("out");
    let out_s = out.to_str().unwrap();
    for label in [
        "run",
        "metrics",
        "report",
        "frames",
        "..",
        "a/b",
        &"x".repeat(101),
    ] {
        let f = write(
            &dir,
            "p.toml",
            &format!("algorithm = \"classical\"\nlabel = \"{label}\"\n"),
        );
        for command in ["run", "compare"] {
            expect_exit_2(
                &[command, "throttle-step", "--cueing", &f, "--out", out_s],
                &["p.toml:2", "field `label`"],
            );
        }
        assert!(
            !out.exists() || files_in(&out).is_empty(),
            "{label}: wrote files"
        );
    }
    // A parameter file's stem is its default label.
    let f = write(&dir, "metrics.toml", "algorithm = \"deadzone\"\n");
    expect_exit_2(
        &["compare", "throttle-step", "--cueing", &f, "--out", out_s],
        &["metrics.toml", "label `metrics`"],
    );
}

#[test]
fn out_that_cannot_be_a_writable_folder_is_refused_before_any_work() {
    let dir_tmp = temp_dir("outarg");
    let dir = dir_tmp.path().to_path_buf();
    let file = write(&dir, "a-file", "x");
    let recording = write(
        &dir,
        "m.csv",
        "t_s,f_x_mps2,f_y_mps2,f_z_mps2,p_radps,q_radps,r_radps\n0,0,0,-9.8,0,0,0\n1,0,0,-9.8,0,0,0\n",
    );
    let under_file = format!("{file}/sub");
    for out in [file.as_str(), under_file.as_str()] {
        expect_exit_2(
            &["run", "throttle-step", "--out", out],
            &["--out", "a-file"],
        );
        expect_exit_2(&["cue", "--input", &recording, "--out", out], &["--out"]);
        expect_exit_2(&["compare", "throttle-step", "--out", out], &["--out"]);
    }
    // tune: a folder, or a file in a folder that does not exist, fails at once, not after
    // the whole search.
    let started = Instant::now();
    expect_exit_2(
        &["tune", "--out", dir.to_str().unwrap()],
        &["--out", "is a folder"],
    );
    expect_exit_2(
        &["tune", "--out", &format!("{under_file}/preset.toml")],
        &["--out", "cannot write there"],
    );
    // The preset's label is its file stem: one that washout would refuse is refused now.
    expect_exit_2(
        &["tune", "--out", dir.join("metrics.toml").to_str().unwrap()],
        &["--out", "label `metrics`"],
    );
    assert!(
        started.elapsed().as_secs() < 20,
        "tune searched before refusing --out"
    );
}

#[test]
fn a_rerun_leaves_no_file_of_the_earlier_run_unlisted() {
    let dir_tmp = temp_dir("rerun");
    let dir = dir_tmp.path().to_path_buf();
    let out = dir.join("out");
    let out_s = out.to_str().unwrap();
    let (code, _, err) = washout(&[
        "compare",
        "throttle-step",
        "--cueing",
        "all",
        "--out",
        out_s,
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.join("deadzone.csv").exists() && out.join("legs_deadzone.png").exists());
    let (code, _, err) = washout(&["run", "descent", "--cueing", "classical", "--out", out_s]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(files_in(&out), ["classical.csv", "run.json"]);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(
        json["files"],
        serde_json::json!(["classical.csv", "run.json"])
    );
    // No temporary is left behind either.
    let (code, _, err) = washout(&["run", "descent", "--cueing", "optimal", "--out", out_s]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(files_in(&out), ["optimal.csv", "run.json"]);
}

/// A scenario that pushes the nose down at idle until the aircraft reaches the ground.
const TO_THE_GROUND: &str = "name = \"dive\"\nduration_s = 60.0\n[trim]\nairspeed_mps = 50.0\naltitude_m = 120.0\n[[event]]\nt_s = 1.0\ncontrol = \"elevator\"\ndelta = 0.15\n[[event]]\nt_s = 1.0\ncontrol = \"throttle\"\nvalue = 0.0\n";

#[test]
fn a_flight_that_ends_early_says_so_everywhere() {
    let dir_tmp = temp_dir("early");
    let dir = dir_tmp.path().to_path_buf();
    let scenario = write(&dir, "dive.toml", TO_THE_GROUND);
    let out = dir.join("run");
    let (code, _, err) = washout(&["run", &scenario, "--out", out.to_str().unwrap()]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("reached altitude 0 m"), "{err}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(json["termination"]["status"], "reached_ground");
    let t_end = json["termination"]["t_s"].as_f64().unwrap();
    assert!(t_end > 1.0 && t_end < 60.0, "{t_end}");
    let rows = std::fs::read_to_string(out.join("classical.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
    assert_eq!(json["algorithms"][0]["rows"], rows);

    let out = dir.join("compare");
    let (code, _, err) = washout(&["compare", &scenario, "--out", out.to_str().unwrap()]);
    assert_eq!(code, 3, "{err}");
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    let top: String = report.lines().take(4).collect::<Vec<_>>().join("\n");
    assert!(top.contains("The flight ended early"), "{top}");
    assert!(top.contains("reached altitude 0 m"), "{top}");
}

#[test]
fn an_aircraft_that_diverges_in_trimmed_flight_is_bad_input() {
    let dir_tmp = temp_dir("diverge");
    let dir = dir_tmp.path().to_path_buf();
    let text = include_str!("../aircraft/c172.toml");
    // Every value within its physical range (the loader refuses e.g. roll_p_per_rad = +100),
    // but the pitch mode is too stiff for a 100 Hz step: only the pre-flight check sees it.
    let set = |text: &str, key: &str, value: &str| -> String {
        text.lines()
            .map(|l| {
                if l.starts_with(&format!("{key} =")) {
                    format!("{key} = {value}")
                } else {
                    l.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n")
    };
    let bad = set(text, "iyy_kgm2", "170.0");
    let bad = set(&bad, "pitch_alpha_per_rad", "-10.0");
    let bad = set(&bad, "pitch_q_per_rad", "-100.0");
    assert_ne!(bad, text);
    let f = write(&dir, "unstable.toml", &bad);
    let out = dir.join("out");
    let (code, _, err) = washout(&[
        "run",
        "roll-turn",
        "--aircraft",
        &f,
        "--rate",
        "100",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("unstable.toml") && err.contains("diverges"),
        "{err}"
    );
    assert!(!out.exists() || files_in(&out).is_empty());
}

/// Without a graphics adapter `run --render` fails (exit 1) but keeps the CSVs and run.json,
/// with no frames folder and no temporary left behind.
#[cfg(feature = "gui")]
#[test]
fn a_failed_render_keeps_the_flight() {
    let dir_tmp = temp_dir("norender");
    let dir = dir_tmp.path().to_path_buf();
    let out = dir.join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_washout"))
        .args([
            "run",
            "throttle-step",
            "--render",
            "--out",
            out.to_str().unwrap(),
        ])
        .env("WGPU_BACKEND", "dx12")
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("rendering failed"), "{err}");
    assert_eq!(files_in(&out), ["classical.csv", "run.json"]);
}
