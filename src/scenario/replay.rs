//! Recorded motion for `washout cue`: a CSV with columns
//! `t_s,f_x_mps2,f_y_mps2,f_z_mps2,p_radps,q_radps,r_radps` (any order, extra columns
//! ignored), any sample rate, possibly uneven; [`crate::pipeline::RecordedSource`] replays it.

use crate::cueing::MotionSample;
use crate::error::{InputError, Num};
use nalgebra::Vector3;

/// The columns a recorded-motion CSV must have: time (s), specific force at the head, body
/// axes (m/s²), body rates (rad/s).
pub const REQUIRED: [&str; 7] = [
    "t_s", "f_x_mps2", "f_y_mps2", "f_z_mps2", "p_radps", "q_radps", "r_radps",
];

/// Longest span of a recording, first to last sample (s): 24 h.
pub const MAX_RECORDING_S: f64 = 24.0 * 3600.0;
/// Largest magnitude of a recorded time (s): absolute clocks such as Unix time (≈ 1.7e9 s)
/// fit, with sub-microsecond resolution left.
pub const MAX_ABS_TIME_S: f64 = 1e10;

/// Largest recording file read (bytes, 1 GiB: about 16 million rows, 4.6 h at 1 kHz or 46 h
/// at 100 Hz); it is read whole, so an endless path (`/dev/zero`) must not be.
pub const MAX_RECORDING_BYTES: u64 = 1 << 30;

/// Read and parse a recording file; errors name the file, line and column.
pub fn load(path: &std::path::Path) -> Result<Vec<(f64, MotionSample)>, InputError> {
    let name = path.display().to_string();
    let text = crate::config::read_text_at_most(path, MAX_RECORDING_BYTES)
        .map_err(|e| InputError::new(&name, format!("cannot read: {e}")))?;
    parse(&name, &text)
}

/// How many samples the linear interpolation onto the steps `t₀ + k·dt_s` passes over: a
/// sample enters the steps' values only where a step lies between its neighbours, so in a
/// recording faster than the steps the samples between two steps are never seen.
pub fn samples_within_a_step(samples: &[(f64, MotionSample)], dt_s: f64) -> usize {
    let Some(&(t0, _)) = samples.first() else {
        return 0;
    };
    samples
        .windows(3)
        .filter(|w| {
            // Steps in units of dt, snapped by 10⁻⁹ of a step so that round-off does not
            // move a sample that sits on a step off it.
            let (before, after) = ((w[0].0 - t0) / dt_s, (w[2].0 - t0) / dt_s);
            (before + 1e-9).floor() + 1.0 >= after - 1e-9
        })
        .count()
}

/// Parse the CSV text; errors name the file, line and column.
pub fn parse(name: &str, text: &str) -> Result<Vec<(f64, MotionSample)>, InputError> {
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let headers = reader
        .headers()
        .map_err(|e| {
            InputError::new(name, format!("cannot read the header row: {e}")).at_line(Some(1))
        })?
        .clone();
    let mut index = [0usize; 7];
    for (k, col) in REQUIRED.iter().enumerate() {
        if headers.iter().filter(|h| h == col).count() > 1 {
            return Err(InputError::new(
                name,
                "column named twice: which one holds the data is unclear",
            )
            .at_line(Some(1))
            .field(*col));
        }
        index[k] = headers.iter().position(|h| h == *col).ok_or_else(|| {
            InputError::new(name, "missing column")
                .at_line(Some(1))
                .field(*col)
        })?;
    }
    let mut out: Vec<(f64, MotionSample)> = Vec::new();
    for record in reader.records() {
        // Lines from the byte offset, past any line end it starts on: with CRLF line ends the
        // reader starts a row at the previous line's `\n`, and its own line count is one
        // short.
        let line_at = |p: &csv::Position| {
            let bytes = text.as_bytes();
            let mut at = p.byte() as usize;
            while matches!(bytes.get(at), Some(b'\r' | b'\n')) {
                at += 1;
            }
            crate::config::line_of_offset(text, at)
        };
        let record = record.map_err(|e| {
            let line = e.position().map(line_at);
            InputError::new(name, format!("malformed row: {e}")).at_line(line)
        })?;
        // Computed only for an error (it counts the lines before the row).
        let position = record.position().cloned();
        let line = || position.as_ref().map(line_at);
        let mut v = [0.0; 7];
        for k in 0..7 {
            let cell = record.get(index[k]).unwrap_or("");
            let x: f64 = cell.parse().map_err(|_| {
                InputError::new(name, format!("`{cell}` is not a number"))
                    .at_line(line())
                    .field(REQUIRED[k])
            })?;
            if !x.is_finite() {
                return Err(
                    InputError::new(name, format!("value {} is not finite", Num(x)))
                        .at_line(line())
                        .field(REQUIRED[k]),
                );
            }
            // The live sources' bounds on a packet (10 g, 20 rad/s): beyond them a value is
            // not motion (a unit or a column mix-up), and near f64's range it overflows the
            // scores and plots.
            let bound = match k {
                0 => f64::INFINITY,
                1..=3 => crate::sources::MAX_SPECIFIC_FORCE_MPS2,
                _ => crate::sources::MAX_RATE_RADPS,
            };
            if x.abs() > bound {
                let unit = if k <= 3 { "m/s²" } else { "rad/s" };
                return Err(InputError::new(
                    name,
                    format!(
                        "value {} {unit} is beyond the ±{} {unit} a recording may carry",
                        Num(x),
                        Num(bound)
                    ),
                )
                .at_line(line())
                .field(REQUIRED[k]));
            }
            v[k] = x;
        }
        let t = v[0];
        if t.abs() > MAX_ABS_TIME_S {
            return Err(InputError::new(
                name,
                format!(
                    "time {} s is beyond ±{} s; t_s is in seconds (is this column in \
                     milliseconds or microseconds?)",
                    Num(t),
                    Num(MAX_ABS_TIME_S)
                ),
            )
            .at_line(line())
            .field("t_s"));
        }
        if let Some((t_prev, _)) = out.last() {
            if t <= *t_prev {
                return Err(InputError::new(
                    name,
                    format!(
                        "time {} does not increase (previous {})",
                        Num(t),
                        Num(*t_prev)
                    ),
                )
                .at_line(line())
                .field("t_s"));
            }
            let span = t - out[0].0;
            if span > MAX_RECORDING_S {
                let unit_hint = if span / 1000.0 <= MAX_RECORDING_S {
                    " (is this column in milliseconds? t_s is in seconds: divide by 1000)"
                } else {
                    " (t_s is in seconds: is this column in microseconds or another unit?)"
                };
                return Err(InputError::new(
                    name,
                    format!(
                        "time {} s is {} s after the first sample; a recording may span at \
                         most {} s (24 h){unit_hint}",
                        Num(t),
                        Num(span),
                        Num(MAX_RECORDING_S)
                    ),
                )
                .at_line(line())
                .field("t_s"));
            }
        }
        out.push((
            v[0],
            MotionSample {
                specific_force_mps2: Vector3::new(v[1], v[2], v[3]),
                rates_radps: Vector3::new(v[4], v[5], v[6]),
            },
        ));
    }
    if out.len() < 2 {
        return Err(InputError::new(
            name,
            format!("need at least two data rows, found {}", out.len()),
        )
        .at_line(Some(out.len() + 2)));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn absurd_time_spans_name_the_line_and_the_unit() {
        let head = "t_s,f_x_mps2,f_y_mps2,f_z_mps2,p_radps,q_radps,r_radps\n";
        let e = parse(
            "ms.csv",
            &format!("{head}0,0,0,-9.8,0,0,0\n100000,0,0,-9.8,0,0,0\n"),
        )
        .unwrap_err();
        assert_eq!(e.line, Some(3));
        assert_eq!(e.field.as_deref(), Some("t_s"));
        assert!(e.message.contains("milliseconds"), "{e}");
        let e = parse(
            "big.csv",
            &format!("{head}0,0,0,-9.8,0,0,0\n1e300,0,0,-9.8,0,0,0\n"),
        )
        .unwrap_err();
        assert_eq!(e.line, Some(3));
        assert!(e.message.contains("1e300") && e.message.len() < 200, "{e}");
        let e = parse(
            "gap.csv",
            &format!("{head}0,0,0,-9.8,0,0,0\n1,0,0,-9.8,0,0,0\n90000,0,0,-9.8,0,0,0\n"),
        )
        .unwrap_err();
        assert_eq!(e.line, Some(4));
        // 24 h exactly is fine; Unix-time stamps are fine.
        let ok = format!("{head}0,0,0,-9.8,0,0,0\n86400,0,0,-9.8,0,0,0\n");
        assert_eq!(parse("day.csv", &ok).unwrap().len(), 2);
        let ok = format!("{head}1700000000,0,0,-9.8,0,0,0\n1700000000.01,0,0,-9.8,0,0,0\n");
        assert_eq!(parse("unix.csv", &ok).unwrap().len(), 2);
        let e = parse("one.csv", &format!("{head}0,0,0,-9.8,0,0,0\n")).unwrap_err();
        assert!(e.line.is_some());
    }

    #[test]
    fn bad_rows_name_line_and_column() {
        let text = "t_s,f_x_mps2,f_y_mps2,f_z_mps2,p_radps,q_radps,r_radps\n0,0,0,-9.8,0,0,0\n0.1,abc,0,-9.8,0,0,0\n";
        let e = parse("m.csv", text).unwrap_err();
        assert_eq!(e.line, Some(3));
        assert_eq!(e.field.as_deref(), Some("f_x_mps2"));
        let text =
            "t_s,f_x_mps2,f_y_mps2,f_z_mps2,p_radps,q_radps,r_radps\n0,0,0,-9.8,0,0,0\n0.1,0,0\n";
        assert_eq!(parse("m.csv", text).unwrap_err().line, Some(3));
        let text = "t_s,f_x_mps2\n0,0\n";
        assert_eq!(
            parse("m.csv", text).unwrap_err().field.as_deref(),
            Some("f_y_mps2")
        );
    }

    /// Values far beyond any aircraft's motion (a finite 1e308 overflowed the scores to inf
    /// and hung `compare`'s plots) and a column named twice are errors naming the place.
    #[test]
    fn absurd_values_and_doubled_columns_are_refused() {
        let head = "t_s,f_x_mps2,f_y_mps2,f_z_mps2,p_radps,q_radps,r_radps\n";
        let e = parse(
            "huge.csv",
            &format!("{head}0,0,0,-9.8,0,0,0\n0.5,-1e308,0,-9.8,0,0,0\n1,0,0,-9.8,0,0,0\n"),
        )
        .unwrap_err();
        assert_eq!(
            (e.line, e.field.as_deref()),
            (Some(3), Some("f_x_mps2")),
            "{e}"
        );
        let e = parse(
            "spin.csv",
            &format!("{head}0,0,0,-9.8,0,0,0\n0.5,0,0,-9.8,0,0,25\n"),
        )
        .unwrap_err();
        assert_eq!(
            (e.line, e.field.as_deref()),
            (Some(3), Some("r_radps")),
            "{e}"
        );
        // 10 g and 20 rad/s themselves pass.
        let ok = format!("{head}0,0,0,-9.8,0,0,0\n0.5,100,-100,-9.8,20,-20,0\n");
        assert_eq!(parse("edge.csv", &ok).unwrap().len(), 2);
        let doubled = "t_s,f_x_mps2,f_x_mps2,f_y_mps2,f_z_mps2,p_radps,q_radps,r_radps\n\
                       0,0,5,0,-9.8,0,0,0\n1,0,5,0,-9.8,0,0,0\n";
        let e = parse("twice.csv", doubled).unwrap_err();
        assert_eq!(
            (e.line, e.field.as_deref()),
            (Some(1), Some("f_x_mps2")),
            "{e}"
        );
    }

    /// In a recording twice as fast as the steps every other sample is passed over; at the
    /// steps' own rate, or slower, none is.
    #[test]
    fn samples_between_steps_are_counted() {
        let at = |t: f64| {
            (
                t,
                MotionSample {
                    specific_force_mps2: Vector3::new(0.0, 0.0, -9.8),
                    rates_radps: Vector3::zeros(),
                },
            )
        };
        let fast: Vec<_> = (0..2001).map(|i| at(f64::from(i) / 2000.0)).collect();
        assert_eq!(samples_within_a_step(&fast, 1e-3), 1000);
        assert_eq!(samples_within_a_step(&fast, 0.5e-3), 0);
        let slow: Vec<_> = (0..101).map(|i| at(f64::from(i) / 100.0)).collect();
        assert_eq!(samples_within_a_step(&slow, 1e-3), 0);
    }

    /// Line numbers are the same with CRLF line ends as with LF (they were one short).
    #[test]
    fn crlf_files_name_the_right_line() {
        let rows = ["0,0,0,-9.8,0,0,0", "1,0,0,-9.8,0,0,0", "2,x,0,-9.8,0,0,0"];
        for end in ["\n", "\r\n"] {
            let text = format!(
                "t_s,f_x_mps2,f_y_mps2,f_z_mps2,p_radps,q_radps,r_radps{end}{}{end}",
                rows.join(end)
            );
            assert_eq!(parse("m.csv", &text).unwrap_err().line, Some(4), "{end:?}");
        }
    }
}
