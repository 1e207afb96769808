//! Seed 001 Figs. 9–12: the descent's pitch rate lowers the platform's nose, which returns
//! as q returns to zero.

mod common;
use common::*;

#[test]
fn descent_pitches_nose_down_then_recovers_for_every_algorithm() {
    let result = run("descent", "all", 100.0);
    for lane in &result.lanes {
        let rows = &lane.rows;
        let name = &lane.spec.label;
        let pitch = |r: &washout::pipeline::Row| r.pose.pitch_rad;
        let q_min = min_of(rows, 10.0, 12.0, |r| r.motion.rates_radps.y);
        assert!(
            q_min < -0.03,
            "{name}: the push should give a nose-down pitch rate"
        );
        let before = at(rows, 9.9, pitch);
        let dip = min_of(rows, 10.0, 16.0, pitch);
        let dip_depth = before - dip;
        assert!(
            dip_depth > 0.1f64.to_radians(),
            "{name}: no nose-down ({before} → {dip})"
        );
        let t_dip = rows
            .iter()
            .filter(|r| r.t_s >= 10.0 && r.t_s < 16.0)
            .min_by(|a, b| a.pose.pitch_rad.total_cmp(&b.pose.pitch_rad))
            .unwrap()
            .t_s;
        let recovered = max_of(rows, t_dip, t_dip + 8.0, pitch);
        assert!(
            recovered > dip + 0.5 * dip_depth,
            "{name}: pitch did not recover ({dip} → {recovered})"
        );
    }
}
