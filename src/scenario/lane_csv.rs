//! The lane CSVs of `run`, `cue` and `live --record`, streamed: each logged row is formatted
//! and written (buffered) as the flight produces it, so memory does not grow with the
//! flight's length. The files are staged in an [`OutDir`] and appear with `run.json` on
//! commit.

use super::recorder::{COLUMNS, format_row, lane_file};
use crate::cueing::AlgorithmSpec;
use crate::error::{Error, Result};
use crate::outdir::OutDir;
use crate::pipeline::{Row, RowSink};
use std::fs::File;
use std::io::{BufWriter, Write};

/// Write buffer per lane (bytes).
const BUFFER_BYTES: usize = 1 << 16;

/// One open, staged CSV per lane.
pub struct LaneCsvFiles {
    files: Vec<(String, BufWriter<File>)>,
    line: String,
}

fn io_error(name: &str, e: std::io::Error) -> Error {
    Error::internal(format!("{name}: {e}"))
}

impl LaneCsvFiles {
    /// Stage `<label>.csv` for every lane in `out` and write the header line.
    pub fn stage(out: &mut OutDir, specs: &[AlgorithmSpec]) -> Result<Self> {
        let mut files = Vec::with_capacity(specs.len());
        for spec in specs {
            let name = lane_file(&spec.label);
            let path = out.stage(&name)?;
            let file = File::create(&path).map_err(|e| io_error(&name, e))?;
            let mut w = BufWriter::with_capacity(BUFFER_BYTES, file);
            writeln!(w, "{}", COLUMNS.join(",")).map_err(|e| io_error(&name, e))?;
            files.push((name, w));
        }
        Ok(LaneCsvFiles {
            files,
            line: String::with_capacity(700),
        })
    }

    /// Flush every file; an error names the file.
    pub fn finish(self) -> Result<()> {
        for (name, mut w) in self.files {
            w.flush().map_err(|e| io_error(&name, e))?;
        }
        Ok(())
    }
}

impl RowSink for LaneCsvFiles {
    fn push(&mut self, lane: usize, row: &Row) -> Result<()> {
        let Some((name, w)) = self.files.get_mut(lane) else {
            return Err(Error::internal(format!("no CSV for lane {lane}")));
        };
        format_row(row, &mut self.line);
        self.line.push('\n');
        w.write_all(self.line.as_bytes())
            .map_err(|e| io_error(name, e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pipeline::{Rates, RecordedSource, fly, fly_into};

    #[test]
    fn streamed_csvs_are_the_kept_rows_csvs() {
        let rig = crate::platform::Rig::load("default").unwrap();
        let specs = crate::cueing::parse_list("classical,optimal").unwrap();
        let samples: Vec<_> = (0..=300)
            .map(|i| {
                let t = i as f64 * 0.01;
                let mut m = crate::cueing::MotionSample::AT_REST;
                m.specific_force_mps2.x = if t > 0.5 { 2.0 } else { 0.0 };
                (t, m)
            })
            .collect();
        let rates = Rates::new(1000.0, 100.0).unwrap();
        let kept = fly(
            RecordedSource::new("s", samples.clone()),
            &rig,
            &specs,
            rates,
        )
        .unwrap();

        let dir = tempfile::tempdir().unwrap();
        let mut out = OutDir::prepare(dir.path(), "--out").unwrap();
        let mut csv = LaneCsvFiles::stage(&mut out, &specs).unwrap();
        let streamed = fly_into(
            RecordedSource::new("s", samples),
            &rig,
            &specs,
            rates,
            &mut csv,
        )
        .unwrap();
        csv.finish().unwrap();
        out.commit().unwrap();
        for (k, s) in kept.lanes.iter().zip(&streamed.lanes) {
            assert!(s.rows.is_empty());
            assert_eq!(s.logged_rows, k.rows.len() as u64);
            let text = std::fs::read_to_string(dir.path().join(lane_file(&k.spec.label))).unwrap();
            assert_eq!(text, super::super::recorder::csv_text(&k.rows));
        }
        assert_eq!(kept.termination, streamed.termination);
    }
}
