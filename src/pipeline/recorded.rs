//! Recorded motion as a source: samples at any, possibly uneven, rate, linearly interpolated
//! onto the flight's step (exact at the recorded instants). The flight's time 0 is the first
//! sample's time; the input ends at the last sample.

use super::source::{MotionSource, SourceEnd, SourceSample};
use crate::cueing::MotionSample;
use std::sync::Arc;

/// Recorded motion, replayed.
pub struct RecordedSource {
    name: String,
    samples: Arc<[(f64, MotionSample)]>,
    /// Index of the interval that holds the last requested time.
    cursor: usize,
}

impl RecordedSource {
    /// `samples` sorted by strictly increasing time, at least two (as
    /// [`crate::scenario::replay::parse`] returns them); `name` names the recording.
    pub fn new(name: impl Into<String>, samples: impl Into<Arc<[(f64, MotionSample)]>>) -> Self {
        RecordedSource {
            name: name.into(),
            samples: samples.into(),
            cursor: 0,
        }
    }

    /// Number of recorded samples.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// Interpolated motion at `t` (recording time), or `None` past the last sample.
    fn at(&mut self, t: f64) -> Option<MotionSample> {
        let last = self.samples.len().checked_sub(1)?;
        if last == 0 {
            return (t == self.samples[0].0).then_some(self.samples[0].1);
        }
        if t > self.samples[last].0 {
            return None;
        }
        while self.cursor + 1 < last && self.samples[self.cursor + 1].0 < t {
            self.cursor += 1;
        }
        let (ta, a) = self.samples[self.cursor];
        let (tb, b) = self.samples[self.cursor + 1];
        if t <= ta {
            return Some(a);
        }
        if t >= tb {
            return Some(b);
        }
        let s = (t - ta) / (tb - ta);
        Some(MotionSample {
            specific_force_mps2: a.specific_force_mps2
                + (b.specific_force_mps2 - a.specific_force_mps2) * s,
            rates_radps: a.rates_radps + (b.rates_radps - a.rates_radps) * s,
        })
    }
}

impl MotionSource for RecordedSource {
    fn next(&mut self, t_s: f64, _dt_s: f64) -> Result<SourceSample, SourceEnd> {
        let t0 = self.samples.first().map_or(0.0, |s| s.0);
        let t_end = self.samples.last().map_or(0.0, |s| s.0);
        let mut t = t0 + t_s;
        // A tolerance of 1e-9 s lets the last step land on the last sample despite rounding.
        if t > t_end && t <= t_end + 1e-9 {
            t = t_end;
        }
        let motion = self.at(t).ok_or(SourceEnd::EndOfInput)?;
        Ok(SourceSample {
            motion,
            aircraft: None,
        })
    }

    fn describe(&self) -> serde_json::Value {
        serde_json::json!({"kind": "recording", "input": self.name, "samples": self.samples.len()})
    }

    fn future_is_known(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn sample(fx: f64, q: f64) -> MotionSample {
        MotionSample {
            specific_force_mps2: Vector3::new(fx, 0.0, -9.8),
            rates_radps: Vector3::new(0.0, q, 0.0),
        }
    }

    #[test]
    fn uneven_samples_are_interpolated_and_exact_at_knots() {
        let mut s = RecordedSource::new(
            "m.csv",
            vec![
                (0.0, sample(0.0, 0.0)),
                (0.3, sample(3.0, 0.3)),
                (1.0, sample(3.0, 0.0)),
            ],
        );
        let at = |s: &mut RecordedSource, t: f64| s.next(t, 0.1).unwrap().motion;
        assert_eq!(at(&mut s, 0.0), sample(0.0, 0.0));
        assert!((at(&mut s, 0.1).specific_force_mps2.x - 1.0).abs() < 1e-12);
        assert_eq!(at(&mut s, 0.3), sample(3.0, 0.3));
        assert!((at(&mut s, 0.5).rates_radps.y - 0.3 * 5.0 / 7.0).abs() < 1e-12);
        assert_eq!(at(&mut s, 1.0), sample(3.0, 0.0));
        assert_eq!(s.next(1.1, 0.1), Err(SourceEnd::EndOfInput));
    }

    #[test]
    fn time_starts_at_the_first_sample() {
        let mut s = RecordedSource::new(
            "m.csv",
            vec![(5.0, sample(1.0, 0.0)), (6.0, sample(2.0, 0.0))],
        );
        assert_eq!(s.next(0.0, 0.5).unwrap().motion, sample(1.0, 0.0));
        assert!((s.next(0.5, 0.5).unwrap().motion.specific_force_mps2.x - 1.5).abs() < 1e-12);
        assert_eq!(s.next(1.0, 0.5).unwrap().motion, sample(2.0, 0.0));
    }
}
