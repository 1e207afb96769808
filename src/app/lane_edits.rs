//! Adding and switching lanes so that labels stay unique: a label names the lane's CSV file,
//! so a second lane of the same algorithm becomes `classical-2`, a third `classical-3`. Any
//! algorithm may run in any number of lanes.

use super::session::LiveSession;
use crate::cueing::params::{MAX_LABEL_BYTES, defaults};
use crate::cueing::{Algorithm, AlgorithmSpec};
use crate::error::Result;

/// `wanted`, or `wanted-N` with the smallest N ≥ 2 that no label in `taken` has (shortened to
/// stay within [`MAX_LABEL_BYTES`]).
pub fn unique_label<'a>(wanted: &str, taken: impl IntoIterator<Item = &'a str> + Clone) -> String {
    let free = |label: &str| taken.clone().into_iter().all(|t| t != label);
    if free(wanted) {
        return wanted.to_string();
    }
    (2..)
        .map(|n| {
            let suffix = format!("-{n}");
            let mut cut = wanted.len().min(MAX_LABEL_BYTES - suffix.len());
            while !wanted.is_char_boundary(cut) {
                cut -= 1;
            }
            format!("{}{suffix}", &wanted[..cut])
        })
        .find(|label| free(label))
        .expect("finitely many labels are taken")
}

/// Give each spec a label unique among the specs before it.
pub fn with_unique_labels(specs: Vec<AlgorithmSpec>) -> Vec<AlgorithmSpec> {
    let mut out: Vec<AlgorithmSpec> = Vec::with_capacity(specs.len());
    for mut spec in specs {
        spec.label = unique_label(&spec.label, out.iter().map(|s| s.label.as_str()));
        out.push(spec);
    }
    out
}

/// The defaults of `algorithm` to switch a lane running `current` to, labelled after the
/// algorithm; `None` when the lane already runs exactly those (picking a lane's own
/// algorithm again resets its parameters).
pub fn defaults_instead(current: &AlgorithmSpec, algorithm: Algorithm) -> Option<AlgorithmSpec> {
    let mut new = defaults(algorithm);
    new.label = current.label.clone();
    (new != *current).then(|| AlgorithmSpec {
        label: algorithm.name().to_string(),
        ..new
    })
}

/// Add a lane running `spec`, relabelled if another lane has its label.
pub fn add(session: &mut LiveSession, mut spec: AlgorithmSpec) -> Result<()> {
    let taken: Vec<String> = session.lanes().map(|(s, _)| s.label.clone()).collect();
    spec.label = unique_label(&spec.label, taken.iter().map(String::as_str));
    session.add_lane(spec)
}

/// Switch lane `index` to `spec`, relabelled if another lane has its label.
pub fn switch(session: &mut LiveSession, index: usize, mut spec: AlgorithmSpec) -> Result<()> {
    let others: Vec<String> = session
        .lanes()
        .enumerate()
        .filter(|(i, _)| *i != index)
        .map(|(_, (s, _))| s.label.clone())
        .collect();
    spec.label = unique_label(&spec.label, others.iter().map(String::as_str));
    session.switch_algorithm(index, spec)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aircraft::AircraftModel;
    use crate::cueing::parse_list;
    use crate::platform::Rig;

    fn labels(session: &LiveSession) -> Vec<String> {
        session.lanes().map(|(s, _)| s.label.clone()).collect()
    }

    #[test]
    fn labels_get_the_first_free_suffix() {
        assert_eq!(unique_label("classical", ["optimal"]), "classical");
        assert_eq!(unique_label("classical", ["classical"]), "classical-2");
        assert_eq!(
            unique_label("classical", ["classical", "classical-2"]),
            "classical-3"
        );
        let long = "x".repeat(MAX_LABEL_BYTES);
        let relabelled = unique_label(&long, [long.as_str()]);
        assert_eq!(relabelled.len(), MAX_LABEL_BYTES);
        assert!(relabelled.ends_with("-2"));
    }

    #[test]
    fn picking_an_algorithm_gives_its_defaults_unless_already_running() {
        let mut second = defaults(Algorithm::Classical);
        second.label = "classical-2".into();
        assert_eq!(defaults_instead(&second, Algorithm::Classical), None);
        let soft = parse_list("classical:scale=0.4").unwrap().remove(0);
        let reset = defaults_instead(&soft, Algorithm::Classical).unwrap();
        assert_eq!(reset, defaults(Algorithm::Classical));
        let other = defaults_instead(&second, Algorithm::Optimal).unwrap();
        assert_eq!(other.label, "optimal");
    }

    #[test]
    fn two_lanes_of_one_algorithm_keep_distinct_labels() {
        let mut s = LiveSession::new(
            AircraftModel::load("c172").unwrap(),
            Rig::load("default").unwrap(),
            &parse_list("classical,optimal").unwrap(),
            50.0,
            1000.0,
            1000.0,
        )
        .unwrap();
        add(&mut s, defaults(Algorithm::Classical)).unwrap();
        assert_eq!(labels(&s), ["classical", "optimal", "classical-2"]);
        switch(&mut s, 1, defaults(Algorithm::Classical)).unwrap();
        assert_eq!(labels(&s), ["classical", "classical-3", "classical-2"]);
        switch(&mut s, 0, defaults(Algorithm::Classical)).unwrap();
        assert_eq!(labels(&s)[0], "classical", "a lane keeps its own label");
        let specs = with_unique_labels(vec![defaults(Algorithm::Optimal); 2]);
        assert_eq!(specs[1].label, "optimal-2");
    }
}
