//! Frame timing: wall time between frames, the time washout's own `ui()` takes, and one
//! simulation-rate sample per second, for the top bar and the report on exit.

use std::collections::VecDeque;
use std::time::Instant;

/// Frames kept for the medians.
const FRAMES_KEPT: usize = 120;
/// Seconds at start-up left out of the exit report's rates.
const START_UP_S: usize = 3;

/// Frame and rate statistics since the window opened.
pub struct FrameStats {
    started: Instant,
    last_frame: Option<Instant>,
    frame_ms: VecDeque<f64>,
    ui_ms: VecDeque<f64>,
    rate_samples: Vec<f64>,
}

fn push_kept(v: &mut VecDeque<f64>, x: f64) {
    v.push_back(x);
    if v.len() > FRAMES_KEPT {
        v.pop_front();
    }
}

/// The median (0 for none).
pub fn median(v: &VecDeque<f64>) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let mut s: Vec<f64> = v.iter().copied().collect();
    s.sort_by(f64::total_cmp);
    s[s.len() / 2]
}

impl Default for FrameStats {
    fn default() -> Self {
        Self::new()
    }
}

impl FrameStats {
    /// Statistics starting now.
    pub fn new() -> Self {
        FrameStats {
            started: Instant::now(),
            last_frame: None,
            frame_ms: VecDeque::new(),
            ui_ms: VecDeque::new(),
            rate_samples: Vec::new(),
        }
    }

    /// A frame starts at `now`; returns the wall time since the last one (s), 0 at first.
    pub fn begin_frame(&mut self, now: Instant) -> f64 {
        let wall_dt = self
            .last_frame
            .map(|t| (now - t).as_secs_f64())
            .unwrap_or(0.0);
        self.last_frame = Some(now);
        if wall_dt > 0.0 {
            push_kept(&mut self.frame_ms, wall_dt * 1e3);
        }
        wall_dt
    }

    /// The frame that began at `began` is done; `sim_rate_hz` is the session's rate now.
    pub fn end_frame(&mut self, began: Instant, sim_rate_hz: f64) {
        if self.uptime_s() >= self.rate_samples.len() as f64 + 1.0 {
            self.rate_samples.push(sim_rate_hz);
        }
        push_kept(&mut self.ui_ms, began.elapsed().as_secs_f64() * 1e3);
    }

    /// Seconds since the window opened.
    pub fn uptime_s(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// Median wall time between recent frames (ms).
    pub fn median_frame_ms(&self) -> f64 {
        median(&self.frame_ms)
    }

    /// The exit report: frame medians and the simulation rate after start-up.
    pub fn report(&self, target_hz: f64) -> String {
        let rates: Vec<f64> = self.rate_samples.iter().skip(START_UP_S).copied().collect();
        let (min, max) = rates.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), r| {
            (lo.min(*r), hi.max(*r))
        });
        format!(
            "frame median {:.1} ms (washout's ui() {:.1} ms); sim rate over {} s: min {:.1} Hz, max {:.1} Hz, target {:.0} Hz",
            median(&self.frame_ms),
            median(&self.ui_ms),
            rates.len(),
            min,
            max,
            target_hz
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_recent_frames() {
        assert_eq!(median(&VecDeque::new()), 0.0);
        assert_eq!(median(&VecDeque::from([3.0, 1.0, 2.0])), 2.0);
        let mut v = VecDeque::new();
        for k in 0..1000 {
            push_kept(&mut v, k as f64);
        }
        assert_eq!(v.len(), FRAMES_KEPT);
        assert_eq!(v[0], (1000 - FRAMES_KEPT) as f64);
    }
}
