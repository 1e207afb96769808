//! The same scenario twice gives bit-identical CSV.

mod common;
use washout::scenario::recorder::csv_text;

#[test]
fn two_runs_give_bit_identical_csv() {
    let a = common::run("roll-turn", "all", 100.0);
    let b = common::run("roll-turn", "all", 100.0);
    for (la, lb) in a.lanes.iter().zip(&b.lanes) {
        let (ta, tb) = (csv_text(&la.rows), csv_text(&lb.rows));
        assert!(ta.len() > 100_000);
        assert!(ta == tb, "{} differs between runs", la.spec.label);
        for (ra, rb) in la.rows.iter().zip(&lb.rows) {
            for (x, y) in ra.pose.to_array().iter().zip(rb.pose.to_array()) {
                assert_eq!(x.to_bits(), y.to_bits());
            }
        }
    }
}
