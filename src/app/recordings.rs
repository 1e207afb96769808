//! Saving recordings: each one into its own folder `recordings/<unix time>/`, one
//! `<label>.csv` per lane in the `run` CSV format.

use super::session::Recording;
use super::status::Status;
use std::path::{Path, PathBuf};

/// Where recordings go, relative to the working directory.
pub const RECORDINGS_DIR: &str = "recordings";

/// Save `recording` under [`RECORDINGS_DIR`] and report the outcome in `status`.
pub fn save(recording: &Recording, status: &mut Status) {
    let stamp = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    match save_in(Path::new(RECORDINGS_DIR), &stamp.to_string(), recording) {
        Ok(dir) => status.info(format!(
            "recorded {} lane(s) into {}",
            recording.len(),
            dir.display()
        )),
        Err(e) => status.warn(e),
    }
}

/// Save `recording` into a new folder `root/<name>` (`root/<name>-2`, … when that exists,
/// so that two recordings finished in the same second both stay); returns the folder.
pub fn save_in(root: &Path, name: &str, recording: &Recording) -> Result<PathBuf, String> {
    std::fs::create_dir_all(root)
        .map_err(|e| format!("cannot record into {}: {e}", root.display()))?;
    let mut n = 1;
    let dir = loop {
        let dir = match n {
            1 => root.join(name),
            _ => root.join(format!("{name}-{n}")),
        };
        match std::fs::create_dir(&dir) {
            Ok(()) => break dir,
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => n += 1,
            Err(e) => return Err(format!("cannot record into {}: {e}", dir.display())),
        }
    };
    for (label, rows) in recording {
        let path = dir.join(format!("{label}.csv"));
        std::fs::write(&path, crate::scenario::recorder::csv_text(rows))
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    Ok(dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recordings_of_the_same_second_get_their_own_folders() {
        let root = tempfile::tempdir().unwrap();
        let rec: Recording = vec![("classical".into(), Vec::new())];
        let a = save_in(root.path(), "100", &rec).unwrap();
        let b = save_in(root.path(), "100", &rec).unwrap();
        assert_eq!(a, root.path().join("100"));
        assert_eq!(b, root.path().join("100-2"));
        assert!(b.join("classical.csv").is_file());
    }

    #[test]
    fn a_reset_or_scenario_start_finishes_the_recording_for_saving() {
        use crate::aircraft::AircraftModel;
        use crate::platform::Rig;
        use crate::scenario::Scenario;
        let mut s = super::super::session::LiveSession::new(
            AircraftModel::load("c172").unwrap(),
            Rig::load("default").unwrap(),
            &crate::cueing::parse_list("classical,optimal").unwrap(),
            50.0,
            1000.0,
            1000.0,
        )
        .unwrap();
        s.start_recording();
        s.advance(0.1, s.trim().controls);
        s.reset_to_trim().unwrap();
        s.advance(0.1, s.trim().controls);
        s.play_scenario(Scenario::load("throttle-step").unwrap())
            .unwrap();
        let finished = s.take_finished_recordings();
        assert_eq!(finished.len(), 2, "one by the reset, one by the scenario");
        let root = tempfile::tempdir().unwrap();
        for (k, rec) in finished.iter().enumerate() {
            assert_eq!(rec.len(), 2, "both lanes");
            let dir = save_in(root.path(), "1", rec).unwrap();
            let csv = std::fs::read_to_string(dir.join("optimal.csv")).unwrap();
            assert!(csv.lines().count() > 5, "recording {k}: {csv}");
        }
        assert!(s.is_recording(), "recording goes on in the new flight");
    }
}
