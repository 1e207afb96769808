//! Pacing the rig's frames on the wall clock. The rig's safety layer advances one output step
//! per frame (its speed, acceleration, soft-start and park limits are per frame), so frames
//! sent back to back after a stall would be motion compressed in time: a slot missed is
//! skipped instead (the rig then moves later, never faster).

use std::time::{Duration, Instant};

/// The slot to send now, given the next slot `next` and the slot `current` the clock is in:
/// `None` while `current < next` (not due yet); otherwise `(current, skipped)`, the slots
/// before `current` that were missed being skipped.
pub fn slot_due(next: u64, current: u64) -> Option<(u64, u64)> {
    (current >= next).then(|| (current, current - next))
}

/// The slot of interval `dt_s` that `elapsed_s` falls in (a hair of rounding allowed, so a
/// wait that ended on a slot's start counts as in it).
pub fn slot_at(elapsed_s: f64, dt_s: f64) -> u64 {
    (elapsed_s / dt_s + 1e-9).floor().max(0.0) as u64
}

/// Frame slots of interval `dt_s` from `start`: a frame goes out in a slot that has begun,
/// at least half a slot after the last one, and the slots a late caller missed are skipped.
#[derive(Debug, Clone, Copy)]
pub struct FramePacer {
    start: Instant,
    dt_s: f64,
    next: u64,
    /// When the last slot was handed out (s after `start`).
    last_s: Option<f64>,
    /// Slots skipped so far.
    pub skipped: u64,
}

impl FramePacer {
    /// Slots of `dt_s` from `start`, the first one to send `first`.
    pub fn new(start: Instant, dt_s: f64, first: u64) -> Self {
        FramePacer {
            start,
            dt_s,
            next: first,
            last_s: None,
            skipped: 0,
        }
    }

    /// The slot to send a frame in at `now_s` (s after `start`), if one is due; `None`
    /// otherwise (the next slot has not begun, or the last frame went out less than half a
    /// slot ago).
    pub fn due(&mut self, now_s: f64) -> Option<u64> {
        if self.last_s.is_some_and(|t| now_s - t < 0.5 * self.dt_s) {
            return None;
        }
        let (slot, skipped) = slot_due(self.next, slot_at(now_s, self.dt_s))?;
        self.skipped += skipped;
        self.next = slot + 1;
        self.last_s = Some(now_s);
        Some(slot)
    }

    /// Wait for the next slot due ([`FramePacer::due`]) and return its index.
    pub fn wait(&mut self) -> u64 {
        loop {
            let now_s = self.start.elapsed().as_secs_f64();
            if let Some(slot) = self.due(now_s) {
                return slot;
            }
            let slot_start_s = self.next as f64 * self.dt_s;
            let spaced_s = self.last_s.map_or(0.0, |t| t + 0.5 * self.dt_s);
            let wake_s = slot_start_s.max(spaced_s);
            std::thread::sleep(Duration::from_secs_f64((wake_s - now_s).clamp(0.0, 1.0)));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn missed_slots_are_skipped_not_sent() {
        assert_eq!(slot_due(5, 4), None);
        assert_eq!(slot_due(5, 5), Some((5, 0)));
        // A stall of four slots: the fifth is sent, four are skipped.
        assert_eq!(slot_due(5, 9), Some((9, 4)));
        assert_eq!(slot_at(0.03, 0.01), 3);
        assert_eq!(slot_at(0.0299, 0.01), 2);
        // Never within half a slot of the last frame, even late in a slot.
        let mut pacer = FramePacer::new(Instant::now(), 0.01, 0);
        assert_eq!(pacer.due(0.008), Some(0));
        assert_eq!(pacer.due(0.0101), None);
        assert_eq!(pacer.due(0.0131), Some(1));
        assert_eq!(pacer.due(0.0135), None);
        // A stall: slots 2…4 skipped, 5 sent.
        assert_eq!(pacer.due(0.0501), Some(5));
        assert_eq!(pacer.skipped, 3);
    }

    #[test]
    fn a_pacer_sends_each_slot_once_in_order() {
        let mut pacer = FramePacer::new(Instant::now(), 0.002, 1);
        let mut last = 0;
        for _ in 0..20 {
            let slot = pacer.wait();
            assert!(slot > last, "{slot} after {last}");
            last = slot;
        }
        assert_eq!(last, 20 + pacer.skipped);
        // After a stall of 10 slots the next frame goes to the current slot.
        std::thread::sleep(Duration::from_millis(20));
        let before = pacer.skipped;
        let slot = pacer.wait();
        assert!(
            pacer.skipped >= before + 9,
            "{} skipped",
            pacer.skipped - before
        );
        assert_eq!(slot, last + 1 + pacer.skipped - before);
    }
}
