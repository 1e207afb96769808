//! Every bad-input class gives exit code 2 and a message naming the place; nothing is
//! written under the final output names. A good run writes every file.

use std::path::Path;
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
    let dir_tmp = temp_dir("bad");
    let dir = dir_tmp.path().to_path_buf();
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
    let dir_tmp = temp_dir("ok");
    let dir = dir_tmp.path().to_path_buf();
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
    for name in ["classical", "classical-3rd", "deadzone", "optimal", "mpc"] {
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
    assert_eq!(json["algorithms"].as_array().unwrap().len(), 5);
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
    let dir_tmp = temp_dir("cue");
    let dir = dir_tmp.path().to_path_buf();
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

/// `args` exit 2 and stderr holds every needle and no parser token or value taken for a
/// field.
fn expect_named(args: &[&str], needles: &[&str]) -> String {
    let (code, _, err) = washout(args);
    assert_eq!(code, 2, "{args:?}: exit {code}, stderr {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: stderr lacks `{n}`: {err}");
    }
    assert!(!err.contains("panicked"), "{err}");
    assert!(!err.contains("field `=`"), "{err}");
    assert!(err.len() < 1500, "message too long: {err}");
    err
}

/// `text` with the line `key = …` replaced by `key = value` (the first such line).
fn set_key(text: &str, key: &str, value: &str) -> String {
    let mut done = false;
    let out: Vec<String> = text
        .lines()
        .map(|l| {
            if !done && l.trim_start().starts_with(&format!("{key} =")) {
                done = true;
                format!("{key} = {value}")
            } else {
                l.to_string()
            }
        })
        .collect();
    assert!(done, "no `{key} =` line");
    out.join("\n") + "\n"
}

fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.contains(needle)).unwrap() + 1
}

#[test]
fn arrays_of_the_wrong_length_name_file_line_and_field() {
    let dir_tmp = temp_dir("arrays");
    let dir = dir_tmp.path().to_path_buf();
    let out = dir.join("out").display().to_string();
    let rig = include_str!("../platforms/default.toml");
    // Too long and too short.
    for (name, head) in [
        ("head4.toml", "pilot_head_m = [0.0, 0.0, -0.9, 1.0]"),
        ("head2.toml", "pilot_head_m = [0.0, -0.9]"),
    ] {
        let text = rig.replace("pilot_head_m = [0.0, 0.0, -0.9]", head);
        let f = write(&dir, name, &text);
        let at = format!("{name}:{}", line_of(&text, "pilot_head_m"));
        expect_named(
            &["run", "throttle-step", "--platform", &f, "--out", &out],
            &[&at, "field `pilot_head_m`", "exactly 3"],
        );
    }
    // Joints: a fourth coordinate, and a seventh joint.
    let joints = "name = \"j\"\nleg_min_m = 0.70986\nleg_max_m = 0.99336\nleg_max_speed_mps = 0.5\nbase_joint_max_angle_deg = 60.0\ntop_joint_max_angle_deg = 25.0\nneutral_height_m = 0.660493\npilot_head_m = [0.0, 0.0, -0.9]\n[joints]\nbase_joints_m = [\n  [0.6, -0.4, 0.0],\n  [0.6, 0.4, 0.0],\n  [0.0, 0.75, 0.0, 9.0],\n  [-0.6, 0.4, 0.0],\n  [-0.6, -0.4, 0.0],\n  [0.0, -0.75, 0.0],\n]\ntop_joints_m = [[0.5, -0.1, 0.0], [0.5, 0.1, 0.0], [-0.1, 0.5, 0.0], [-0.4, 0.4, 0.0], [-0.4, -0.4, 0.0], [-0.1, -0.5, 0.0], [0.0, 0.0, 0.0]]\n";
    let f = write(&dir, "joints.toml", joints);
    expect_named(
        &["run", "throttle-step", "--platform", &f, "--out", &out],
        &[
            "joints.toml:13",
            // The third row is the one with four numbers.
            "field `joints.base_joints_m[2]`",
            "exactly 3",
        ],
    );
    let fixed = joints.replace("0.75, 0.0, 9.0]", "0.75, 0.0]");
    let f = write(&dir, "joints7.toml", &fixed);
    expect_named(
        &["run", "throttle-step", "--platform", &f, "--out", &out],
        &[
            "joints7.toml:18",
            "field `joints.top_joints_m`",
            "exactly 6 rows",
        ],
    );
    // A CL table row with a third number; a pilot position with a fourth.
    let ac = include_str!("../aircraft/c172.toml");
    let text = ac.replace("[0.14, 1.02],", "[0.14, 1.02, 0.5],");
    let f = write(&dir, "cl.toml", &text);
    expect_named(
        &["run", "throttle-step", "--aircraft", &f, "--out", &out],
        &[
            &format!("cl.toml:{}", line_of(&text, "[0.14, 1.02, 0.5]")),
            // [0.14, 1.02] is the table's ninth row.
            "field `aero.lift_alpha_table[8]`",
        ],
    );
    let text = ac.replace(
        "pilot_position_m = [0.10, 0.0, -0.29]",
        "pilot_position_m = [0.10, 0.0, -0.29, 0.0]",
    );
    let f = write(&dir, "pilot.toml", &text);
    expect_named(
        &["run", "throttle-step", "--aircraft", &f, "--out", &out],
        &[
            &format!("pilot.toml:{}", line_of(&text, "pilot_position_m")),
            "geometry.pilot_position_m",
        ],
    );
}

#[test]
fn diverging_aircraft_values_are_refused_with_a_physical_range() {
    let dir_tmp = temp_dir("physical");
    let dir = dir_tmp.path().to_path_buf();
    let out = dir.join("out").display().to_string();
    let ac = include_str!("../aircraft/c172.toml");
    for (name, key, value, field, hint) in [
        (
            "iyy.toml",
            "iyy_kgm2",
            "0.019",
            "mass.iyy_kgm2",
            "radius of gyration",
        ),
        (
            "mass.toml",
            "mass_kg",
            "1.0",
            "mass.mass_kg",
            "wing loading",
        ),
        (
            "clp.toml",
            "roll_p_per_rad",
            "100",
            "aero.roll_p_per_rad",
            "allowed -2 to 0",
        ),
        (
            "prop.toml",
            "inertia_kgm2",
            "1e-9",
            "propeller.inertia_kgm2",
            "allowed 0.1 to 500",
        ),
    ] {
        let text = set_key(ac, key, value);
        let to = format!("{key} = {value}");
        let f = write(&dir, name, &text);
        let at = format!("{name}:{}", line_of(&text, &to));
        expect_named(
            &["run", "throttle-step", "--aircraft", &f, "--out", &out],
            &[&at, &format!("field `{field}`"), hint],
        );
    }
}

#[test]
fn toml_errors_name_the_real_key_and_table() {
    let dir_tmp = temp_dir("keys");
    let dir = dir_tmp.path().to_path_buf();
    let out = dir.join("out").display().to_string();
    // Syntax error in a value: the key on that line, in its table.
    let f = write(
        &dir,
        "syntax.toml",
        "name = \"s\"\nduration_s = 2.0\n[trim]\nairspeed_mps = = 50.0\naltitude_m = 1000.0\n",
    );
    expect_named(
        &["run", &f, "--out", &out],
        &["syntax.toml:4", "field `trim.airspeed_mps`"],
    );
    // Wrong type: the key, not the value.
    let f = write(
        &dir,
        "type.toml",
        "algorithm = \"classical\"\n[classical.x]\nhp_wn_radps = \"fast\"\n",
    );
    let err = expect_named(
        &["run", "throttle-step", "--cueing", &f, "--out", &out],
        &["type.toml:3", "field `classical.x.hp_wn_radps`"],
    );
    assert!(!err.contains("field `fast`"), "{err}");
    let rig = include_str!("../platforms/default.toml")
        .replace("leg_min_m = 0.70986", "leg_min_m = [2.0]");
    let f = write(&dir, "rigtype.toml", &rig);
    let err = expect_named(
        &["run", "throttle-step", "--platform", &f, "--out", &out],
        &[
            &format!("rigtype.toml:{}", line_of(&rig, "leg_min_m")),
            "field `leg_min_m`",
        ],
    );
    assert!(!err.contains("field `2.0`"), "{err}");
    // Unknown field inside a table: table and key.
    let f = write(&dir, "unk.toml", &format!("{SCENARIO_OK}knots = 3\n"));
    expect_named(
        &["run", &f, "--out", &out],
        &["unk.toml:6", "field `trim.knots`"],
    );
    // Numbers are printed short.
    let f = write(
        &dir,
        "big.toml",
        "name = \"s\"\nduration_s = 2.0\n[trim]\nairspeed_mps = 50.0\naltitude_m = 1e300\n",
    );
    let err = expect_named(
        &["run", &f, "--out", &out],
        &["big.toml:5", "1e300", "trim.altitude_m"],
    );
    assert!(!err.contains("000000000000"), "{err}");
    // A neutral pose outside the workspace names the field and line that decide it.
    let rig = include_str!("../platforms/default.toml")
        .replace("neutral_height_m = 0.660493", "neutral_height_m = 0.35");
    let f = write(&dir, "neutral.toml", &rig);
    expect_named(
        &["run", "throttle-step", "--platform", &f, "--out", &out],
        &[
            &format!("neutral.toml:{}", line_of(&rig, "neutral_height_m")),
            "field `neutral_height_m`",
            "neutral pose",
        ],
    );
}

#[test]
fn trim_failures_name_the_scenario_line_and_the_cause() {
    let dir_tmp = temp_dir("trim");
    let dir = dir_tmp.path().to_path_buf();
    let out = dir.join("out").display().to_string();
    let scenario = |v: f64| {
        format!(
            "name = \"s\"\nduration_s = 2.0\n[trim]\nairspeed_mps = {v:?}\naltitude_m = 1000.0\n"
        )
    };
    let f = write(&dir, "slow.toml", &scenario(15.0));
    let err = expect_named(
        &["run", &f, "--out", &out],
        &["slow.toml:4", "trim.airspeed_mps", "below the stall speed"],
    );
    assert!(!err.contains("Jacobian"), "{err}");
    let f = write(&dir, "fast.toml", &scenario(90.0));
    let err = expect_named(
        &["run", &f, "--out", &out],
        &[
            "fast.toml:4",
            "above the maximum level speed",
            "engine cannot hold it",
            "about",
        ],
    );
    assert!(
        !err.contains("Jacobian") && !err.contains("needs throttle"),
        "{err}"
    );
    // Above the ceiling: the altitude, not the aircraft, is at fault.
    let high = scenario(100.0).replace("altitude_m = 1000.0", "altitude_m = 19000.0");
    let f = write(&dir, "high.toml", &high);
    let err = expect_named(
        &["run", &f, "--out", &out],
        &["high.toml:4", "ceiling", "trim.altitude_m"],
    );
    assert!(!err.contains("c172"), "{err}");
    // The elevator at its limit names the aircraft file's [controls] field.
    let ac = include_str!("../aircraft/c172.toml")
        .replace("elevator_max_up_deg = 28.0", "elevator_max_up_deg = 0.2");
    let af = write(&dir, "stiff.toml", &ac);
    let f = write(&dir, "ok.toml", &scenario(30.0));
    expect_named(
        &["run", &f, "--aircraft", &af, "--out", &out],
        &[
            "ok.toml:4",
            "elevator",
            "at its limit",
            &format!("stiff.toml:{}", line_of(&ac, "elevator_max_up_deg")),
            "controls.elevator_max_up_deg",
        ],
    );
    // A failed trim leaves no empty output folder behind.
    assert!(!Path::new(&out).exists(), "{out} was left behind");
}

#[test]
fn recordings_with_absurd_times_and_tiny_log_rates_are_refused() {
    let dir_tmp = temp_dir("times");
    let dir = dir_tmp.path().to_path_buf();
    let out = dir.join("out").display().to_string();
    let header = "t_s,f_x_mps2,f_y_mps2,f_z_mps2,p_radps,q_radps,r_radps\n";
    let f = write(
        &dir,
        "ms.csv",
        &format!("{header}0,0,0,-9.8,0,0,0\n100000,0,0,-9.8,0,0,0\n"),
    );
    expect_named(
        &["cue", "--input", &f, "--out", &out],
        &["ms.csv:3", "t_s", "milliseconds"],
    );
    let f = write(
        &dir,
        "huge.csv",
        &format!("{header}0,0,0,-9.8,0,0,0\n1e300,0,0,-9.8,0,0,0\n"),
    );
    expect_named(
        &["cue", "--input", &f, "--out", &out],
        &["huge.csv:3", "t_s", "1e300"],
    );
    for rate in ["1e-300", "1e-9"] {
        expect_named(
            &["run", "throttle-step", "--log-rate", rate, "--out", &out],
            &["--log-rate", rate],
        );
    }
    // Cueing limits have physical upper bounds.
    expect_named(
        &[
            "run",
            "throttle-step",
            "--cueing",
            "classical:specific_force_limit_mps2=1e308",
            "--out",
            &out,
        ],
        &["specific_force_limit_mps2", "1e308"],
    );
}

#[test]
fn times_are_printed_at_the_log_step() {
    let dir_tmp = temp_dir("clean");
    let dir = dir_tmp.path().to_path_buf();
    let out = dir.join("out");
    let (code, _, err) = washout(&["run", "throttle-step", "--out", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let csv = std::fs::read_to_string(out.join("classical.csv")).unwrap();
    for (k, line) in csv.lines().skip(1).enumerate() {
        let t = line.split(',').next().unwrap();
        let expected = format!("{:?}", k as f64 / 100.0);
        assert_eq!(t, expected, "row {k}");
    }
    let json = std::fs::read_to_string(out.join("run.json")).unwrap();
    assert!(json.contains("\"t_s\": 40.001"), "{json}");
}

/// A successful `--render` run prints no `error:` line: Mesa's device-select Vulkan layer
/// used to make libwayland print `error: XDG_RUNTIME_DIR is invalid or not set` on every
/// instance. Without an adapter the run fails (exit 1): skipped loudly, a failure under
/// `CI=true`.
#[cfg(feature = "gui")]
#[test]
fn a_render_run_without_a_session_prints_no_error_lines() {
    let dir_tmp = temp_dir("xdg");
    let dir = dir_tmp.path().to_path_buf();
    let out = dir.join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_washout"))
        .args([
            "run",
            "throttle-step",
            "--render",
            "--fps",
            "1",
            "--size",
            "160x90",
            "--msaa",
            "1",
        ])
        .arg("--out")
        .arg(&out)
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("NODEVICE_SELECT")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    if o.status.code() == Some(1) && std::env::var("CI").is_err() {
        eprintln!("SKIPPED: no graphics adapter here ({err})");
        return;
    }
    assert_eq!(o.status.code(), Some(0), "{err}");
    let bad: Vec<&str> = err
        .lines()
        .filter(|l| l.to_ascii_lowercase().contains("error"))
        .collect();
    assert!(bad.is_empty(), "error lines in a successful run: {bad:?}");
}

/// `tune`'s lists and output are checked before any flight: an empty entry, a scenario named
/// twice or both tuned on and held out, a `--out` that is not a regular file (renaming the
/// preset over `/dev/null` replaced the device) and a rate tune cannot score at.
#[test]
fn tune_refuses_bad_lists_outputs_and_rates_up_front() {
    let dir_tmp = temp_dir("tune-args");
    let dir = dir_tmp.path().to_path_buf();
    let preset = dir.join("p.toml").display().to_string();
    let out = dir.join("none");
    for (args, needles) in [
        (
            vec!["--scenarios", "throttle-step,,descent", "--out", &preset],
            vec!["--scenarios", "entry 2", "empty"],
        ),
        (
            vec!["--scenarios", "descent,descent", "--out", &preset],
            vec!["--scenarios", "named twice"],
        ),
        (
            vec![
                "--scenarios",
                "descent",
                "--holdout",
                "descent",
                "--out",
                &preset,
            ],
            vec!["--holdout", "also a tuning scenario"],
        ),
        (
            vec!["--scenarios", "descent", "--out", "/dev/null"],
            vec!["/dev/null", "not a regular file"],
        ),
        (
            vec!["--scenarios", "descent", "--rate", "50", "--out", &preset],
            vec!["--rate", "multiple of 100 Hz"],
        ),
    ] {
        let mut all = vec!["tune", "--iterations", "1", "--starts", "1"];
        all.extend(args);
        expect_input_error(&all, &needles, &out);
    }
    assert!(!dir.join("p.toml").exists());
}

/// The MPC's horizon must hold a whole number of grid steps, 2 … 200: a finer grid was capped
/// at 200 steps and a fractional count rounded without a word (run.json reported the grid
/// and horizon asked for), a coarser one named no rule.
#[test]
fn an_mpc_grid_the_qp_cannot_hold_is_refused_naming_it() {
    let dir_tmp = temp_dir("mpc-grid");
    let out = dir_tmp.path().join("out").display().to_string();
    for cueing in [
        "mpc:horizon_s=10:grid_s=0.005",
        "mpc:horizon_s=0.2:grid_s=1.0",
        "mpc:horizon_s=1.0:grid_s=0.3",
    ] {
        expect_named(
            &["run", "throttle-step", "--cueing", cueing, "--out", &out],
            &["mpc.grid_s", "whole number of steps, 2 … 200"],
        );
    }
}

/// (Unix only: `:` cannot be in a Windows file name.)
#[cfg(unix)]
#[test]
fn a_cueing_file_named_like_an_inline_variant_is_read_as_a_file() {
    let dir_tmp = temp_dir("variant-file");
    let dir = dir_tmp.path().to_path_buf();
    write(
        &dir,
        "classical:soft.toml",
        "algorithm = \"classical\"\n[classical]\nscale = 0.3\n",
    );
    let scenario = write(&dir, "s.toml", SCENARIO_OK);
    let run = |cueing: &str| {
        Command::new(env!("CARGO_BIN_EXE_washout"))
            .current_dir(&dir)
            .args(["run", &scenario, "--cueing", cueing, "--out", "out"])
            .output()
            .unwrap()
    };
    let out = run("classical:soft.toml");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    let json = std::fs::read_to_string(dir.join("out/run.json")).unwrap();
    assert!(json.contains("\"scale\": 0.3"), "{json}");
    assert!(dir.join("out/classical_soft.csv").exists());
    // Without the file the same text is an inline variant, and not key=value.
    std::fs::remove_file(dir.join("classical:soft.toml")).unwrap();
    let out = run("classical:soft.toml");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("is not key=value"), "{err}");
}

/// `run --render` stages `frames/` before the flight: a folder there holding a file washout
/// did not write is refused before any work (the trim below would fail after it).
#[cfg(feature = "gui")]
#[test]
fn a_foreign_frames_folder_is_refused_before_the_flight() {
    let dir_tmp = temp_dir("frames-first");
    let dir = dir_tmp.path().to_path_buf();
    let out = dir.join("out");
    std::fs::create_dir_all(out.join("frames")).unwrap();
    std::fs::write(out.join("frames/notes.txt"), "mine").unwrap();
    let fast = SCENARIO_OK.replace("airspeed_mps = 50.0", "airspeed_mps = 90.0");
    let f = write(&dir, "fast.toml", &fast);
    expect_input_error(
        &["run", &f, "--render", "--out", out.to_str().unwrap()],
        &["frames/", "notes.txt", "did not write"],
        &out,
    );
    assert!(out.join("frames/notes.txt").exists());
}
