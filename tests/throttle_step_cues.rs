//! Seed 001 Figs. 6–8: a throttle step pushes the pilot into the seat (f_x rises) and the
//! platform pitches nose-up; idle does the opposite.

mod common;
use common::*;

#[test]
fn throttle_step_pitches_nose_up_then_nose_down_for_every_algorithm() {
    let result = run("throttle-step", "all", 100.0);
    let deg = 1f64.to_radians();
    for lane in &result.lanes {
        let rows = &lane.rows;
        let name = &lane.spec.label;
        let fx = |r: &washout::pipeline::Row| r.motion.specific_force_mps2.x;
        let pitch = |r: &washout::pipeline::Row| r.pose.pitch_rad;
        let fx_before = at(rows, 9.9, fx);
        assert!(
            max_of(rows, 10.0, 18.0, fx) > fx_before + 0.5,
            "{name}: f_x did not rise"
        );
        let pitch_before = at(rows, 9.9, pitch);
        let pitch_up = max_of(rows, 10.0, 18.0, pitch);
        assert!(
            pitch_up > pitch_before + 0.5 * deg,
            "{name}: no nose-up ({pitch_before} → {pitch_up})"
        );
        let fx_full = at(rows, 17.9, fx);
        assert!(
            min_of(rows, 18.0, 26.0, fx) < fx_full - 0.5,
            "{name}: f_x did not fall"
        );
        let pitch_full = at(rows, 17.9, pitch);
        let pitch_down = min_of(rows, 18.0, 26.0, pitch);
        assert!(
            pitch_down < pitch_full - 0.5 * deg,
            "{name}: no nose-down ({pitch_full} → {pitch_down})"
        );
        assert!(
            pitch_down < pitch_before,
            "{name}: idle should pitch below the trimmed attitude"
        );
    }
}
