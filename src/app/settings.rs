//! Settings kept between sessions in eframe's storage: the camera, the plot page and each
//! lane's algorithm as the user chose it. [`Settings::capture`] is the one place they are
//! taken from the window's state; [`restore_lanes`] gives them back lane by lane.

use super::lane_edits::with_unique_labels;
use super::plots::PlotPage;
use super::session::{LiveSession, MAX_LANES};
use crate::cueing::{AlgorithmSpec, parse_list};
use crate::render::OrbitCamera;
use serde::{Deserialize, Serialize};

/// The storage key.
pub const SETTINGS_KEY: &str = "washout-settings";

/// What is kept between sessions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Settings {
    /// The rig views' camera.
    pub camera: OrbitCamera,
    /// Each lane's [`AlgorithmSpec::choice`]: a built-in name, an inline variant or a
    /// parameter file's absolute path, as `--cueing` takes it.
    pub algorithms: Vec<String>,
    /// The plot page shown.
    pub plot_page: PlotPage,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            camera: OrbitCamera::default(),
            algorithms: vec!["classical".into()],
            plot_page: PlotPage::SpecificForce,
        }
    }
}

impl Settings {
    /// The settings of this session, camera and plot page.
    pub fn capture(session: &LiveSession, camera: OrbitCamera, plot_page: PlotPage) -> Self {
        Settings {
            camera,
            algorithms: session.lanes().map(|(s, _)| s.choice.clone()).collect(),
            plot_page,
        }
    }
}

/// Parse stored algorithms one entry at a time: an entry that no longer parses (a parameter
/// file moved or broken) is left out with a warning, the others stay; at most [`MAX_LANES`];
/// labels made unique.
pub fn parse_stored(stored: &[String]) -> (Vec<AlgorithmSpec>, Vec<String>) {
    let mut specs = Vec::new();
    let mut warnings = Vec::new();
    for choice in stored {
        match parse_list(choice) {
            Ok(parsed) => specs.extend(parsed),
            Err(e) => warnings.push(format!("stored algorithm `{choice}` left out: {e}")),
        }
    }
    if specs.len() > MAX_LANES {
        warnings.push(format!(
            "{} stored algorithm(s) left out: at most {MAX_LANES} side by side",
            specs.len() - MAX_LANES
        ));
        specs.truncate(MAX_LANES);
    }
    (with_unique_labels(specs), warnings)
}

/// Replace the session's lanes by the stored ones; returns a warning for each one left
/// out. When none is left the session keeps its lanes.
pub fn restore_lanes(session: &mut LiveSession, stored: &[String]) -> Vec<String> {
    let (specs, mut warnings) = parse_stored(stored);
    if specs.is_empty() {
        return warnings;
    }
    let before: Vec<AlgorithmSpec> = session.lanes().map(|(s, _)| s.clone()).collect();
    let errors = session.set_lanes(&specs);
    let built: Vec<String> = session.lanes().map(|(s, _)| s.label.clone()).collect();
    // `set_lanes` returns the errors of the specs it skipped, in order.
    let skipped = specs.iter().filter(|s| !built.contains(&s.label));
    for (spec, e) in skipped.zip(errors) {
        warnings.push(format!("stored algorithm `{}` left out: {e}", spec.choice));
    }
    if session.lane_count() == 0 {
        session.set_lanes(&before);
    }
    warnings
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aircraft::AircraftModel;
    use crate::platform::Rig;

    fn session() -> LiveSession {
        LiveSession::new(
            AircraftModel::load("c172").unwrap(),
            Rig::load("default").unwrap(),
            &parse_list("classical").unwrap(),
            50.0,
            1000.0,
            1000.0,
        )
        .unwrap()
    }

    fn labels(session: &LiveSession) -> Vec<String> {
        session.lanes().map(|(s, _)| s.label.clone()).collect()
    }

    #[test]
    fn lanes_are_stored_as_chosen_and_restored() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("params.toml");
        std::fs::write(
            &file,
            "algorithm = \"classical\"\nlabel = \"soft\"\n[classical]\nscale = 0.4\n",
        )
        .unwrap();
        let list = format!("{},classical:scale=0.7,optimal", file.display());
        let mut s = session();
        s.set_lanes(&parse_list(&list).unwrap());
        let stored = Settings::capture(&s, OrbitCamera::default(), PlotPage::Legs);
        let path = std::fs::canonicalize(&file).unwrap().display().to_string();
        assert_eq!(
            stored.algorithms,
            [path.as_str(), "classical:scale=0.7", "optimal"]
        );
        let mut restored = session();
        assert!(restore_lanes(&mut restored, &stored.algorithms).is_empty());
        assert_eq!(labels(&restored), labels(&s));
        let specs: Vec<AlgorithmSpec> = restored.lanes().map(|(s, _)| s.clone()).collect();
        let before: Vec<AlgorithmSpec> = s.lanes().map(|(s, _)| s.clone()).collect();
        assert_eq!(specs, before, "the same parameters, the file's included");
    }

    #[test]
    fn a_missing_file_drops_only_its_lane() {
        let mut s = session();
        let stored = vec![
            "optimal".to_string(),
            "/no/such/params.toml".to_string(),
            "deadzone".to_string(),
        ];
        let warnings = restore_lanes(&mut s, &stored);
        assert_eq!(labels(&s), ["optimal", "deadzone"]);
        assert_eq!(warnings.len(), 1);
        assert!(warnings[0].contains("/no/such/params.toml"), "{warnings:?}");
    }

    #[test]
    fn duplicates_are_relabelled_and_nothing_usable_keeps_the_lanes() {
        let mut s = session();
        let stored = vec!["classical".to_string(); MAX_LANES + 1];
        let warnings = restore_lanes(&mut s, &stored);
        let expected: Vec<String> = std::iter::once("classical".to_string())
            .chain((2..=MAX_LANES).map(|n| format!("classical-{n}")))
            .collect();
        assert_eq!(labels(&s), expected);
        assert_eq!(warnings.len(), 1, "one left out past the lane limit");
        let warnings = restore_lanes(&mut s, &["soft".to_string()]);
        assert_eq!(labels(&s).len(), MAX_LANES, "unchanged");
        assert!(warnings[0].contains("`soft`"));
    }
}
