//! `washout figures` regenerates the seeds' figure gallery: every picture is written, the
//! page links each one, and every caption says what ours shows (a smoke test: no pixel
//! comparison; the pictures change with the physics).

use std::process::Command;

#[test]
fn the_gallery_is_regenerated_with_every_picture_linked() {
    let dir_tmp = tempfile::tempdir().unwrap();
    let dir = dir_tmp.path().join("out");
    let out = Command::new(env!("CARGO_BIN_EXE_washout"))
        .args(["figures", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let page = std::fs::read_to_string(dir.join("seed-figures.md")).unwrap();
    let pictures: Vec<String> = std::fs::read_dir(dir.join("seed-figures"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(pictures.len(), 13, "{pictures:?}");
    for p in &pictures {
        assert!(p.ends_with(".png"));
        assert!(
            page.contains(&format!("(seed-figures/{p})")),
            "{p} not linked"
        );
        let bytes = std::fs::read(dir.join("seed-figures").join(p)).unwrap();
        assert!(bytes.starts_with(b"\x89PNG") && bytes.len() > 10_000, "{p}");
    }
    for fig in [
        "Fig. 7", "Fig. 8", "Fig. 12", "Fig. 13", "Fig. 14", "Fig. 15",
    ] {
        assert!(
            page.contains(&format!("Seed 001, {fig} ")),
            "seed 001 {fig}"
        );
    }
    for k in 3..=9 {
        assert!(
            page.contains(&format!("Seed 002, Fig. {k} ")),
            "seed 002 Fig. {k}"
        );
    }
    assert_eq!(page.matches("* **Ours:** ").count(), 13);
    assert!(!page.contains("NaN"), "a measured number is missing");
}
