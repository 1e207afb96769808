//! Recorded motion for `washout cue`: a CSV with columns
//! `t_s,f_x_mps2,f_y_mps2,f_z_mps2,p_radps,q_radps,r_radps` (any order, extra columns
//! ignored), any sample rate, possibly uneven; [`crate::pipeline::RecordedSource`] replays it.

use crate::cueing::MotionSample;
use crate::error::InputError;
use nalgebra::Vector3;

/// The columns a recorded-motion CSV must have: time (s), specific force at the head, body
/// axes (m/s²), body rates (rad/s).
pub const REQUIRED: [&str; 7] = [
    "t_s", "f_x_mps2", "f_y_mps2", "f_z_mps2", "p_radps", "q_radps", "r_radps",
];

/// Read and parse a recording file; errors name the file, line and column.
pub fn load(path: &std::path::Path) -> Result<Vec<(f64, MotionSample)>, InputError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| InputError::new(&name, format!("cannot read: {e}")))?;
    parse(&name, &text)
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
        index[k] = headers.iter().position(|h| h == *col).ok_or_else(|| {
            InputError::new(name, "missing column")
                .at_line(Some(1))
                .field(*col)
        })?;
    }
    let mut out: Vec<(f64, MotionSample)> = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e.position().map(|p| p.line() as usize);
            InputError::new(name, format!("malformed row: {e}")).at_line(line)
        })?;
        let line = record.position().map(|p| p.line() as usize);
        let mut v = [0.0; 7];
        for k in 0..7 {
            let cell = record.get(index[k]).unwrap_or("");
            let x: f64 = cell.parse().map_err(|_| {
                InputError::new(name, format!("`{cell}` is not a number"))
                    .at_line(line)
                    .field(REQUIRED[k])
            })?;
            if !x.is_finite() {
                return Err(InputError::new(name, format!("value {x} is not finite"))
                    .at_line(line)
                    .field(REQUIRED[k]));
            }
            v[k] = x;
        }
        if let Some((t_prev, _)) = out.last()
            && v[0] <= *t_prev
        {
            return Err(InputError::new(
                name,
                format!("time {} does not increase (previous {t_prev})", v[0]),
            )
            .at_line(line)
            .field("t_s"));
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
        return Err(InputError::new(name, "need at least two data rows"));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
