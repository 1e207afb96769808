//! Every bad-input class gives exit code 2 and a message naming the place; nothing is
//! written under the final output names. A good run writes every file.

use std::path::{Path, PathBuf};
use std::process::Command;

fn washout(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_washout"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("washout-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

const SCENARIO_OK: &str =
    "name = \"s\"\nduration_s = 2.0\n[trim]\nairspeed_mps = 50.0\naltitude_m = 1000.0\n";

/// Runs `args`, expects exit 2 with every `needles` in stderr, and no CSV in `out`.
fn expect_input_error(args: &[&str], needles: &[&str], out: &Path) {
    let (code, _, err) = washout(args);
    assert_eq!(code, 2, "{args:?}: exit {code}, stderr {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: stderr lacks `{n}`: {err}");
    }
    assert!(!err.contains("panicked"), "{err}");
    if out.exists() {
        let leftovers: Vec<_> = std::fs::read_dir(out)
            .unwrap()
            .flatten()
            .filter(|e| {
                e.path()
                    .extension()
                    .is_some_and(|x| x == "csv" || x == "json")
            })
            .collect();
        assert!(leftovers.is_empty(), "{args:?} left {leftovers:?}");
    }
}

#[test]
fn bad_files_and_arguments_exit_2_naming_the_place() {
    let dir = temp_dir("bad");
    let out = dir.join("out");
    let out_s = out.display().to_string();

    // Missing field.
    let f = write(
        &dir,
        "missing.toml",
        "name = \"s\"\n[trim]\nairspeed_mps = 50.0\naltitude_m = 1000.0\n",
    );
    expect_input_error(
        &["run", &f, "--out", &out_s],
        &["missing.toml", "duration_s"],
        &out,
    );
    // Unknown field.
    let f = write(
        &dir,
        "unknown.toml",
        &format!("{SCENARIO_OK}speed_kts = 3\n"),
    );
    expect_input_error(
        &["run", &f, "--out", &out_s],
        &["unknown.toml:", "speed_kts"],
        &out,
    );
    // Wrong type.
    let f = write(
        &dir,
        "type.toml",
        "name = \"s\"\nduration_s = \"long\"\n[trim]\nairspeed_mps = 50.0\naltitude_m = 1000.0\n",
    );
    expect_input_error(&["run", &f, "--out", &out_s], &["type.toml:2"], &out);
    // Non-finite value (TOML has nan and inf).
    let f = write(
        &dir,
        "nan.toml",
        "algorithm = \"classical\"\n[classical]\nscale = nan\n",
    );
    expect_input_error(
        &["run", "throttle-step", "--cueing", &f, "--out", &out_s],
        &["nan.toml:3", "classical.scale", "not a finite"],
        &out,
    );
    // Out-of-range value.
    let f = write(
        &dir,
        "range.toml",
        &format!("{SCENARIO_OK}[[event]]\nt_s = 1.0\ncontrol = \"throttle\"\nvalue = 1.5\n"),
    );
    expect_input_error(
        &["run", &f, "--out", &out_s],
        &["range.toml:9", "event[0].value"],
        &out,
    );
    // Out-of-range platform value.
    let rig = include_str!("../platforms/default.toml")
        .replace("leg_min_m = 0.70986", "leg_min_m = -1.0");
    let f = write(&dir, "rig.toml", &rig);
    expect_input_error(
        &["run", "throttle-step", "--platform", &f, "--out", &out_s],
        &["rig.toml:", "leg_min_m"],
        &out,
    );
    // Aircraft unknown field.
    let ac = include_str!("../aircraft/c172.toml").replace("wing_span_m", "wing_span_ft");
    let f = write(&dir, "ac.toml", &ac);
    expect_input_error(
        &["run", "throttle-step", "--aircraft", &f, "--out", &out_s],
        &["ac.toml:", "wing_span_ft"],
        &out,
    );
    // Malformed CSV rows.
    let header = "t_s,f_x_mps2,f_y_mps2,f_z_mps2,p_radps,q_radps,r_radps\n";
    let f = write(
        &dir,
        "short.csv",
        &format!("{header}0,0,0,-9.8,0,0,0\n0.01,0,0\n"),
    );
    expect_input_error(
        &["cue", "--input", &f, "--out", &out_s],
        &["short.csv:3"],
        &out,
    );
    let f = write(
        &dir,
        "text.csv",
        &format!("{header}0,0,0,-9.8,0,0,0\n0.01,0,x,-9.8,0,0,0\n"),
    );
    expect_input_error(
        &["cue", "--input", &f, "--out", &out_s],
        &["text.csv:3", "f_y_mps2"],
        &out,
    );
    let f = write(
        &dir,
        "inf.csv",
        &format!("{header}0,0,0,-9.8,0,0,0\n0.01,0,0,-9.8,inf,0,0\n"),
    );
    expect_input_error(
        &["cue", "--input", &f, "--out", &out_s],
        &["inf.csv:3", "p_radps"],
        &out,
    );
    let f = write(
        &dir,
        "time.csv",
        &format!("{header}0,0,0,-9.8,0,0,0\n0,0,0,-9.8,0,0,0\n"),
    );
    expect_input_error(
        &["cue", "--input", &f, "--out", &out_s],
        &["time.csv:3", "t_s"],
        &out,
    );
    // Bad arguments.
    expect_input_error(
        &["run", "no-such-scenario", "--out", &out_s],
        &["no-such-scenario"],
        &out,
    );
    expect_input_error(
        &["run", "throttle-step", "--rate=-5", "--out", &out_s],
        &["--rate"],
        &out,
    );
    expect_input_error(
        &["run", "throttle-step", "--log-rate", "300", "--out", &out_s],
        &["--log-rate"],
        &out,
    );
    expect_input_error(
        &["run", "throttle-step", "--cueing", "fancy", "--out", &out_s],
        &["--cueing", "fancy"],
        &out,
    );
    expect_input_error(
        &["run", "throttle-step", "--rate", "abc", "--out", &out_s],
        &["--rate"],
        &out,
    );
    // A trim that cannot exist (below the stall speed).
    let f = write(
        &dir,
        "slow.toml",
        "name = \"s\"\nduration_s = 2.0\n[trim]\nairspeed_mps = 10.0\naltitude_m = 1000.0\n",
    );
    expect_input_error(&["run", &f, "--out", &out_s], &["trim"], &out);
}

#[test]
fn run_writes_every_file_and_run_json_describes_the_platform() {
    let dir = temp_dir("ok");
    let out = dir.join("out");
    let (code, _, err) = washout(&[
        "run",
        "throttle-step",
        "--cueing",
        "all",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    for name in ["classical", "classical-3rd", "deadzone", "optimal"] {
        let text = std::fs::read_to_string(out.join(format!("{name}.csv"))).unwrap();
        let mut lines = text.lines();
        let header = lines.next().unwrap();
        assert!(header.starts_with("t_s,throttle,elevator,aileron,rudder,airspeed_mps"));
        assert!(header.contains("leg6_m,limited"));
        assert_eq!(lines.count(), 4001, "40 s at 100 Hz, both ends");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    let p = &json["platform"];
    assert_eq!(p["base_joints_m"].as_array().unwrap().len(), 6);
    assert!(p["neutral_z_m"].as_f64().unwrap() < 0.0);
    assert_eq!(json["algorithms"].as_array().unwrap().len(), 4);
    assert_eq!(json["algorithms"][1]["parameters"]["hp_order"], 3);
    assert_eq!(json["termination"]["status"], "completed");
    // The leg formula of run.json reproduces the CSV's legs.
    let csv = std::fs::read_to_string(out.join("classical.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let row: Vec<f64> = csv
        .lines()
        .nth(1500)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let col = |n: &str| row[header.iter().position(|h| *h == n).unwrap()];
    let pose = washout::frames::Pose {
        x_m: col("plat_x_m"),
        y_m: col("plat_y_m"),
        z_m: col("plat_z_m"),
        roll_rad: col("plat_roll_rad"),
        pitch_rad: col("plat_pitch_rad"),
        yaw_rad: col("plat_yaw_rad"),
    };
    let r = pose.rotation();
    for i in 0..6 {
        let b: Vec<f64> = p["base_joints_m"][i]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let t: Vec<f64> = p["top_joints_m"][i]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let top = r * nalgebra::Vector3::new(t[0], t[1], t[2]);
        let l = nalgebra::Vector3::new(
            pose.x_m + top.x - b[0],
            pose.y_m + top.y - b[1],
            p["neutral_z_m"].as_f64().unwrap() + pose.z_m + top.z - b[2],
        );
        assert!((l.norm() - col(&format!("leg{}_m", i + 1))).abs() < 1e-12);
    }
}

#[test]
fn cue_replays_uneven_recorded_motion() {
    let dir = temp_dir("cue");
    let mut text = String::from("t_s,f_x_mps2,f_y_mps2,f_z_mps2,p_radps,q_radps,r_radps\n");
    let mut t = 0.0f64;
    while t < 10.0 {
        let fx = if t > 2.0 { 1.0 } else { 0.0 };
        text += &format!("{t},{fx},0,-9.80665,0,0,0\n");
        t += if (t * 10.0) as i64 % 2 == 0 {
            0.013
        } else {
            0.021
        };
    }
    let input = write(&dir, "motion.csv", &text);
    let out = dir.join("out");
    let (code, _, err) = washout(&[
        "cue",
        "--input",
        &input,
        "--cueing",
        "classical-3rd,optimal",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let csv = std::fs::read_to_string(out.join("optimal.csv")).unwrap();
    assert!(csv.lines().count() > 900);
    // Aircraft-only columns are empty in cue mode.
    assert!(csv.lines().nth(1).unwrap().starts_with("0.0,,,,,,,,,,,,,"));
}

#[test]
fn design_optimal_json_has_every_channel() {
    let (code, stdout, err) = washout(&["design", "optimal", "--json"]);
    assert_eq!(code, 0, "{err}");
    let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let channels = json["channels"].as_array().unwrap();
    assert_eq!(channels.len(), 4);
    for c in channels {
        for key in ["A", "B", "Q", "R", "P", "K", "closed_loop_eigenvalues"] {
            assert!(c[key].is_array(), "{key}");
        }
        assert!(c["N"].is_null());
        assert!(c["riccati_relative_residual"].as_f64().unwrap() < 1e-9);
        assert!(c["filter"]["A"].is_array() && c["filter"]["D"].is_array());
        for e in c["closed_loop_eigenvalues"].as_array().unwrap() {
            assert!(e[0].as_f64().unwrap() < 0.0);
        }
    }
    let (code, _, _) = washout(&["design", "classical"]);
    assert_eq!(code, 2);
}
