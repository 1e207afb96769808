//! Mutation test of the file loaders: a seeded mutator derives at least 2,000 files per file
//! type (aircraft, platform, scenario, cueing parameters, controls) from the shipped ones —
//! byte flips, deleted, duplicated and swapped lines, numbers changed to nan/inf/1e300/0/
//! negative/huge/tiny, wrong types, truncated and extended arrays, renamed keys, truncated
//! files — and loads each in-process: no panic, and every error names the file and a line.
//! A small sample also goes through the real binary, whose exit code must be 0, 2 or 3.

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::panic::{AssertUnwindSafe, catch_unwind};
use washout::aircraft::AircraftModel;
use washout::config::Source;
use washout::error::InputError;
use washout::platform::Rig;
use washout::scenario::Scenario;

/// Mutants per file type.
const PER_TYPE: usize = 3_000;
/// Mutants per file type also run through the binary.
const THROUGH_BINARY: usize = 15;

const CUEING_FILES: &[&str] = &[
    "algorithm = \"classical-3rd\"\nlabel = \"soft\"\n[classical]\nscale = 0.4\nrotational_scale = 0.8\nspecific_force_limit_mps2 = 8.0\n[classical.x]\nhp_wn_radps = 2.0\nhp_zeta = 1.0\nhp_wb_radps = 0.5\nlp_wn_radps = 5.0\n[classical.y]\nhp_wn_radps = 2.5\n[classical.roll]\nhp_wn_radps = 1.0\n",
    "algorithm = \"deadzone\"\n[classical]\nscale = 0.6\n[classical.deadzone]\nthreshold_mps2 = 0.3\nreturn_accel_mps2 = 0.2\n",
    "algorithm = \"optimal\"\nlabel = \"opt\"\n[optimal]\nscale = 0.5\ninput_bandwidth_radps = 1.0\n[optimal.surge]\nq_force = 1.0\nr_accel = 0.1\nrd_position = 10.0\n[optimal.heave]\nq_force = 2.0\n[optimal.otolith]\ngain = 0.4\n",
];

/// The platform in its `[joints]` form (from the built-in radial geometry), so both layouts
/// are mutated.
fn platform_joints_text() -> String {
    let rig = Rig::load("default").unwrap();
    let row = |v: &nalgebra::Vector3<f64>| format!("[{}, {}, {}]", v.x, v.y, v.z);
    let base: Vec<String> = rig.base_joints_m.iter().map(row).collect();
    let top: Vec<String> = rig.top_joints_m.iter().map(row).collect();
    format!(
        "name = \"joints\"\nleg_min_m = {}\nleg_max_m = {}\nleg_margin_m = {}\nleg_max_speed_mps = 0.5\nbase_joint_max_angle_deg = 60.0\ntop_joint_max_angle_deg = 25.0\nneutral_height_m = {}\npilot_head_m = [0.0, 0.0, -0.9]\n[joints]\nbase_joints_m = [\n  {},\n]\ntop_joints_m = [\n  {},\n]\n",
        rig.leg_min_m,
        rig.leg_max_m,
        rig.leg_margin_m,
        -rig.neutral_z_m,
        base.join(",\n  "),
        top.join(",\n  ")
    )
}

const NUMBERS: &[&str] = &[
    "nan", "inf", "-inf", "+inf", "1e300", "-1e300", "1e308", "0", "0.0", "-1", "-0.5", "1e-300",
    "5e-324", "1e9", "1000000", "2", "0.019", "1.0", "100", "-100", "0x10", "1_000", "\"3.0\"",
    "true",
];
const VALUES: &[&str] = &[
    "\"text\"",
    "true",
    "[1.0, 2.0]",
    "[]",
    "{ a = 1 }",
    "1979-05-27T07:32:00Z",
    "'x'",
    "[[1.0]]",
    "\"\"",
    "[1, \"a\"]",
];

/// One random change to `text`.
fn mutate_once(rng: &mut StdRng, text: &str) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let pick_line = |rng: &mut StdRng| rng.random_range(0..lines.len().max(1));
    match rng.random_range(0..12) {
        // Byte flip (kept valid UTF-8: the loaders read text).
        0 => {
            let mut bytes = text.as_bytes().to_vec();
            if !bytes.is_empty() {
                let i = rng.random_range(0..bytes.len());
                const BYTES: &[u8] = b"=[]{},.\"#\n x0-9e+'";
                bytes[i] = BYTES[rng.random_range(0..BYTES.len())];
            }
            String::from_utf8_lossy(&bytes).into_owned()
        }
        // Delete a line.
        1 => {
            let k = pick_line(rng);
            join(
                lines
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| *i != k)
                    .map(|(_, l)| *l),
            )
        }
        // Duplicate a line.
        2 => {
            let k = pick_line(rng);
            let mut out: Vec<&str> = lines.clone();
            if k < out.len() {
                out.insert(k, lines[k]);
            }
            join(out.into_iter())
        }
        // Swap two lines.
        3 => {
            let (a, b) = (pick_line(rng), pick_line(rng));
            let mut out = lines.clone();
            if a < out.len() && b < out.len() {
                out.swap(a, b);
            }
            join(out.into_iter())
        }
        // Change a number.
        4..=6 => replace_number(rng, text),
        // Wrong type for a value.
        7 => {
            let candidates: Vec<usize> = (0..lines.len())
                .filter(|&i| lines[i].contains('='))
                .collect();
            if candidates.is_empty() {
                return text.to_string();
            }
            let k = candidates[rng.random_range(0..candidates.len())];
            let key = lines[k].split('=').next().unwrap();
            let new = format!("{key}= {}", VALUES[rng.random_range(0..VALUES.len())]);
            join(
                lines
                    .iter()
                    .enumerate()
                    .map(|(i, l)| if i == k { new.as_str() } else { l }),
            )
        }
        // Truncate an array (drop its last element).
        8 => edit_array(rng, text, false),
        // Extend an array (one element more).
        9 => edit_array(rng, text, true),
        // Rename a key.
        10 => {
            let candidates: Vec<usize> = (0..lines.len())
                .filter(|&i| lines[i].contains(" = "))
                .collect();
            if candidates.is_empty() {
                return text.to_string();
            }
            let k = candidates[rng.random_range(0..candidates.len())];
            let new = lines[k].replacen(" = ", "x = ", 1);
            join(
                lines
                    .iter()
                    .enumerate()
                    .map(|(i, l)| if i == k { new.as_str() } else { l }),
            )
        }
        // Truncate the file.
        _ => {
            let mut cut = rng.random_range(0..=text.len());
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            text[..cut].to_string()
        }
    }
}

fn join<'a>(lines: impl Iterator<Item = &'a str>) -> String {
    let mut s: String = lines.collect::<Vec<_>>().join("\n");
    s.push('\n');
    s
}

/// Byte ranges of the numbers in `text` outside comments.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    let mut in_comment = false;
    let mut in_string = false;
    while i < b.len() {
        let c = b[i];
        if c == b'\n' {
            in_comment = false;
            in_string = false;
        } else if c == b'#' && !in_string {
            in_comment = true;
        } else if c == b'"' && !in_comment {
            in_string = !in_string;
        }
        let starts = !in_comment
            && !in_string
            && (c.is_ascii_digit() || (c == b'-' && b.get(i + 1).is_some_and(u8::is_ascii_digit)))
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'));
        if starts {
            let start = i;
            i += 1;
            while i < b.len() && (b[i].is_ascii_digit() || b".eE-+_".contains(&b[i])) {
                i += 1;
            }
            out.push((start, i));
            continue;
        }
        i += 1;
    }
    out
}

fn replace_number(rng: &mut StdRng, text: &str) -> String {
    let nums = numbers(text);
    if nums.is_empty() {
        return text.to_string();
    }
    let (a, b) = nums[rng.random_range(0..nums.len())];
    let old = &text[a..b];
    let new = match rng.random_range(0..4) {
        0 => match old.parse::<f64>() {
            Ok(v) => format!("{:?}", -v),
            Err(_) => "-1".to_string(),
        },
        1 => match old.parse::<f64>() {
            Ok(v) => format!("{:?}", v * 1000.0),
            Err(_) => "1e300".to_string(),
        },
        _ => NUMBERS[rng.random_range(0..NUMBERS.len())].to_string(),
    };
    format!("{}{new}{}", &text[..a], &text[b..])
}

/// Drop the last element of, or add one to, a random `[...]` array of numbers.
fn edit_array(rng: &mut StdRng, text: &str, extend: bool) -> String {
    let closes: Vec<usize> = text
        .match_indices(']')
        .map(|(i, _)| i)
        .filter(|&i| {
            let before = text[..i].trim_end();
            before.ends_with(|c: char| c.is_ascii_digit() || c == ']' || c == ',')
        })
        .collect();
    if closes.is_empty() {
        return text.to_string();
    }
    let close = closes[rng.random_range(0..closes.len())];
    if extend {
        let body = text[..close].trim_end();
        let sep = if body.ends_with(',') || body.ends_with('[') {
            ""
        } else {
            ","
        };
        let extra = if text[..close].trim_end().ends_with(']') {
            " [0.5, 0.5]"
        } else {
            " 0.5"
        };
        return format!("{}{sep}{extra}{}", &text[..close], &text[close..]);
    }
    let open = text[..close].rfind('[').unwrap_or(0);
    let inner = &text[open + 1..close];
    match inner.trim_end().trim_end_matches(',').rfind(',') {
        Some(comma) => format!("{}{}", &text[..open + 1 + comma], &text[close..]),
        None => format!("{}{}", &text[..open + 1], &text[close..]),
    }
}

fn mutant(rng: &mut StdRng, seeds: &[String]) -> String {
    let mut text = seeds[rng.random_range(0..seeds.len())].clone();
    for _ in 0..rng.random_range(1..=3) {
        text = mutate_once(rng, &text);
    }
    text
}

/// What one loader answered: accepted, or an error checked to name the file and a line.
fn check(
    kind: &str,
    i: usize,
    name: &str,
    text: &str,
    result: std::thread::Result<Result<(), InputError>>,
) -> bool {
    match result {
        Err(_) => panic!("{kind} mutant {i} panicked the loader:\n{text}"),
        Ok(Ok(())) => true,
        Ok(Err(e)) => {
            let shown = e.to_string();
            assert_eq!(e.source_name, name, "{kind} mutant {i}: {shown}\n{text}");
            let line = e
                .line
                .unwrap_or_else(|| panic!("{kind} mutant {i}: no line in `{shown}`\n{text}"));
            assert!(
                shown.starts_with(&format!("{name}:{line}")),
                "{kind} mutant {i}: `{shown}`"
            );
            assert!(
                !shown.contains("field `=`") && shown.len() < 2000,
                "{kind} mutant {i}: `{shown}`\n{text}"
            );
            false
        }
    }
}

/// Mutate `seeds` [`PER_TYPE`] times and load each with `load`; returns (accepted, rejected)
/// and a few mutants kept for the binary.
fn run_type(
    kind: &str,
    seed: u64,
    seeds: &[String],
    load: impl Fn(&Source) -> Result<(), InputError>,
) -> (usize, usize, Vec<String>) {
    let mut rng = StdRng::seed_from_u64(seed);
    let (mut ok, mut bad) = (0, 0);
    let mut sample = Vec::new();
    let name = format!("{kind}-mutant.toml");
    for i in 0..PER_TYPE {
        let text = mutant(&mut rng, seeds);
        let source = Source::new(&name, &text);
        let result = catch_unwind(AssertUnwindSafe(|| load(&source)));
        if check(kind, i, &name, &text, result) {
            ok += 1;
        } else {
            bad += 1;
        }
        if i % (PER_TYPE / THROUGH_BINARY) == 0 {
            sample.push(text);
        }
    }
    eprintln!("{kind}: {PER_TYPE} mutants, {ok} accepted, {bad} rejected with file and line");
    assert!(
        bad > PER_TYPE / 4,
        "{kind}: the mutator barely breaks anything"
    );
    (ok, bad, sample)
}

fn built_ins(list: &[(&str, &str)]) -> Vec<String> {
    list.iter().map(|(_, t)| t.to_string()).collect()
}

fn washout(args: &[&str]) -> (i32, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_washout"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

const SHORT_SCENARIO: &str =
    "name = \"short\"\nduration_s = 1.0\n[trim]\nairspeed_mps = 50.0\naltitude_m = 1000.0\n";

#[test]
fn mutated_files_never_panic_and_errors_name_file_and_line() {
    let started = std::time::Instant::now();
    let aircraft = run_type(
        "aircraft",
        1,
        &built_ins(washout::aircraft::model::BUILT_IN),
        |s| AircraftModel::from_toml(s).map(|_| ()),
    );
    let platform = run_type(
        "platform",
        2,
        &[
            built_ins(washout::platform::file::BUILT_IN)[0].clone(),
            platform_joints_text(),
        ],
        |s| Rig::from_toml(s).map(|_| ()),
    );
    let scenario = run_type(
        "scenario",
        3,
        &built_ins(washout::scenario::script::BUILT_IN),
        |s| Scenario::from_toml(s).map(|_| ()),
    );
    let cueing = run_type(
        "cueing",
        4,
        &CUEING_FILES
            .iter()
            .map(|s| s.to_string())
            .collect::<Vec<_>>(),
        |s| {
            let spec = washout::cueing::params::from_toml(s, "mutant")?;
            // An accepted file must also design (exit 2 naming the lane otherwise, not a panic).
            let _ = spec.build(0.001);
            Ok(())
        },
    );
    #[cfg(feature = "gui")]
    run_type(
        "controls",
        5,
        &[washout::app::input::DEFAULT_CONTROLS.to_string()],
        |s| washout::app::input::ControlsConfig::from_toml(s).map(|_| ()),
    );
    eprintln!("in-process: {:.1} s", started.elapsed().as_secs_f64());

    // A sample through the real binary: exit 0, 2 or 3, never a panic.
    let dir = tempfile::tempdir().unwrap();
    let short = dir.path().join("short.toml");
    std::fs::write(&short, SHORT_SCENARIO).unwrap();
    let short = short.to_str().unwrap();
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    let mut runs = 0;
    for (kind, texts) in [
        ("aircraft", &aircraft.2),
        ("platform", &platform.2),
        ("scenario", &scenario.2),
        ("cueing", &cueing.2),
    ] {
        for (i, text) in texts.iter().enumerate() {
            let file = dir.path().join(format!("{kind}-{i}.toml"));
            std::fs::write(&file, text).unwrap();
            let f = file.to_str().unwrap();
            let args: Vec<&str> = match kind {
                "aircraft" => vec!["run", short, "--aircraft", f],
                "platform" => vec!["run", short, "--platform", f],
                "cueing" => vec!["run", short, "--cueing", f],
                _ => {
                    // Keep the binary sample quick: a mutated duration may be a day long.
                    match Scenario::from_toml(&Source::new(f, text)) {
                        Ok(s) if s.duration_s > 60.0 => continue,
                        _ => vec!["run", f, "--rate", "100", "--log-rate", "10"],
                    }
                }
            };
            let mut args = args;
            args.extend(["--out", out]);
            let (code, err) = washout(&args);
            assert!(
                [0, 2, 3].contains(&code) && !err.contains("panicked"),
                "{kind} mutant {i}: exit {code}: {err}\n{text}"
            );
            if code == 2 {
                assert!(
                    err.contains(f) || err.contains("error"),
                    "{kind} mutant {i}: {err}"
                );
            }
            runs += 1;
        }
    }
    eprintln!(
        "mutation test: {} s in all, {runs} binary runs",
        started.elapsed().as_secs_f64()
    );
}
