//! The interactive window under Xvfb: `washout fly --exit-after 5 --screenshot s.png` saves
//! a screenshot that shows the rig and the live plots, flying the built-in aircraft and a
//! recording replayed as a live source. Needs `xvfb-run` (`make deps`); skips loudly without
//! it, and fails under `CI=true`.
#![cfg(feature = "gui")]

use std::process::Command;

fn have(cmd: &str) -> bool {
    Command::new("sh")
        .arg("-c")
        .arg(format!("command -v {cmd}"))
        .output()
        .is_ok_and(|o| o.status.success())
}

/// Pixels in a region that differ from the region's most common colour by more than 40.
fn drawn_pixels(img: &image::RgbaImage, x0: u32, y0: u32, x1: u32, y1: u32) -> (usize, usize) {
    let mut counts = std::collections::HashMap::new();
    for y in y0..y1 {
        for x in x0..x1 {
            *counts.entry(img.get_pixel(x, y).0).or_insert(0usize) += 1;
        }
    }
    let background = counts.iter().max_by_key(|e| e.1).map(|e| *e.0).unwrap();
    let total = ((x1 - x0) * (y1 - y0)) as usize;
    let drawn = (y0..y1)
        .flat_map(|y| (x0..x1).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            let p = img.get_pixel(x, y).0;
            (0..3)
                .map(|k| p[k].abs_diff(background[k]) as u32)
                .sum::<u32>()
                > 40
        })
        .count();
    (drawn, total)
}

/// `washout fly ARGS --exit-after 5 --fresh --screenshot …` under Xvfb; `None` (skipped)
/// without xvfb-run outside CI.
fn fly_screenshot(tag: &str, args: &[&str]) -> Option<image::RgbaImage> {
    if !have("xvfb-run") {
        assert!(
            std::env::var("CI").map(|v| v != "true").unwrap_or(true),
            "CI=true and xvfb-run is missing"
        );
        eprintln!("SKIPPED: xvfb-run not installed (make deps)");
        return None;
    }
    let dir_tmp = tempfile::Builder::new()
        .prefix(&format!("washout-window-{tag}-"))
        .tempdir()
        .unwrap();
    let dir = dir_tmp.path().to_path_buf();
    let shot = dir.join("s.png");
    let output = Command::new("timeout")
        .args(["180", "xvfb-run", "-a", "-s", "-screen 0 1280x800x24"])
        .arg(env!("CARGO_BIN_EXE_washout"))
        .arg("fly")
        .args(args)
        .args(["--exit-after", "5", "--fresh", "--screenshot"])
        .arg(&shot)
        .env("XDG_RUNTIME_DIR", &dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "fly failed: {stderr}");
    eprintln!(
        "{}",
        stderr
            .lines()
            .filter(|l| l.contains("frame median") || l.contains("screenshot"))
            .collect::<Vec<_>>()
            .join("\n")
    );
    let img = image::open(&shot)
        .unwrap_or_else(|e| panic!("no screenshot: {e}; {stderr}"))
        .to_rgba8();
    Some(img)
}

/// The screenshot shows the rig views, the plots and lane-coloured traces.
fn assert_rig_and_plots(img: &image::RgbaImage) {
    let (w, h) = img.dimensions();
    assert!(w >= 1000 && h >= 600, "screenshot is {w}x{h}");
    // Not blank.
    let (drawn_all, total_all) = drawn_pixels(img, 0, 0, w, h);
    assert!(
        drawn_all * 10 > total_all,
        "screenshot looks blank ({drawn_all}/{total_all})"
    );
    // The rig views fill the upper centre (right of the 300 px side panel); the plots the
    // lower part.
    let (rig, rig_total) = drawn_pixels(img, 320, 40, w - 10, h / 2);
    assert!(
        rig * 20 > rig_total,
        "rig region nearly empty ({rig}/{rig_total})"
    );
    let (plots, plots_total) = drawn_pixels(img, 320, h * 2 / 3, w - 10, h - 10);
    assert!(
        plots * 100 > plots_total,
        "plot region nearly empty ({plots}/{plots_total})"
    );
    // The plots hold lane-coloured traces (blue classical, orange optimal).
    let lane_pixels = (320..w - 10)
        .flat_map(|x| (h * 2 / 3..h - 10).map(move |y| (x, y)))
        .filter(|&(x, y)| {
            let p = img.get_pixel(x, y).0;
            (p[2] > 200 && p[0] < 140) || (p[0] > 200 && p[1] > 110 && p[1] < 190 && p[2] < 110)
        })
        .count();
    assert!(
        lane_pixels > 200,
        "no algorithm traces in the plots ({lane_pixels} px)"
    );
}

#[test]
fn fly_window_screenshot_shows_rig_and_plots() {
    if let Some(img) = fly_screenshot("aircraft", &["--cueing", "classical,optimal"]) {
        assert_rig_and_plots(&img);
    }
}

#[test]
fn fly_window_on_a_replayed_recording() {
    // A recording of the roll-turn scenario, played into the window as a live source.
    let dir_tmp = tempfile::tempdir().unwrap();
    let dir = dir_tmp.path().join("out");
    let made = Command::new(env!("CARGO_BIN_EXE_washout"))
        .args(["run", "roll-turn", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        made.status.success(),
        "{}",
        String::from_utf8_lossy(&made.stderr)
    );
    let source = format!("replay:{}", dir.join("classical.csv").display());
    if let Some(img) = fly_screenshot(
        "replay",
        &["--cueing", "classical,optimal", "--source", &source],
    ) {
        assert_rig_and_plots(&img);
    }
}

#[test]
fn fly_with_a_rig_sends_only_park_frames_until_engage() {
    // The decimal16 profile pointed at a socket of this test.
    let listener = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    listener
        .set_read_timeout(Some(std::time::Duration::from_millis(200)))
        .unwrap();
    let port = listener.local_addr().unwrap().port();
    let dir_tmp = tempfile::tempdir().unwrap();
    let dir = dir_tmp.path().to_path_buf();
    let profile = include_str!("../rigs/decimal16.toml").replace(
        "transport = \"udp:127.0.0.1:4123\"",
        &format!("transport = \"udp:127.0.0.1:{port}\""),
    );
    let profile_path = dir.join("test-rig.toml");
    std::fs::write(&profile_path, profile).unwrap();
    let receiver = std::thread::spawn(move || {
        let mut frames = Vec::new();
        let mut buf = [0u8; 256];
        let mut quiet = 0;
        // Until the window has closed: 3 s without a frame after the first one.
        while quiet < 15 || frames.is_empty() && quiet < 600 {
            match listener.recv(&mut buf) {
                Ok(n) => {
                    frames.push(String::from_utf8_lossy(&buf[..n]).into_owned());
                    quiet = 0;
                }
                Err(_) => quiet += 1,
            }
        }
        frames
    });
    let img = fly_screenshot(
        "rig",
        &[
            "--cueing",
            "classical",
            "--rig",
            profile_path.to_str().unwrap(),
        ],
    );
    let frames = receiver.join().unwrap();
    if img.is_none() {
        return;
    }
    assert!(
        frames.len() > 100,
        "{} frames at 100 Hz over 5 s",
        frames.len()
    );
    // Park is every leg at its minimum: 0 of 65535, and nothing else is ever sent.
    assert!(
        frames.iter().all(|f| f == "0,0,0,0,0,0\n"),
        "a frame other than park before Engage: {:?}",
        frames.iter().find(|f| *f != "0,0,0,0,0,0\n")
    );
}
