//! `washout live --source flightgear:…` against scripted native-FDM packets on loopback:
//! 60 Hz with jitter, 5 % loss, duplicates and a 1 s pause. The recorded cue follows the sent
//! motion, fades to 1 g level flight during the pause, resumes without a jump, and run.json
//! counts the dropped packets.

use rand::{Rng, SeedableRng};
use std::net::UdpSocket;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A v24 native-FDM packet with this pilot specific force (ft/s²) and pitch-angle rate.
fn packet(accel_fps2: [f32; 3], thetadot_radps: f32) -> Vec<u8> {
    let mut b = vec![0u8; 408];
    b[0..4].copy_from_slice(&24u32.to_be_bytes());
    b[60..64].copy_from_slice(&thetadot_radps.to_be_bytes());
    for (k, at) in [100, 104, 108].into_iter().enumerate() {
        b[at..at + 4].copy_from_slice(&accel_fps2[k].to_be_bytes());
    }
    b
}

/// Start `washout live ARGS --record DIR` and wait until it listens; returns the child and
/// its stderr, positioned after the `listening on` line.
fn start_live(
    args: &[&str],
    dir: &std::path::Path,
) -> (
    std::process::Child,
    std::io::BufReader<std::process::ChildStderr>,
) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_washout"))
        .arg("live")
        .args(args)
        .arg("--record")
        .arg(dir)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Send only once it listens, so that every packet sent is received.
    let mut stderr = std::io::BufReader::new(child.stderr.take().unwrap());
    let mut line = String::new();
    while !line.contains("listening on") {
        line.clear();
        assert!(std::io::BufRead::read_line(&mut stderr, &mut line).unwrap() > 0);
    }
    (child, stderr)
}

fn free_port() -> u16 {
    UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

#[test]
fn live_flightgear_follows_fades_and_resumes() {
    let port = free_port();
    let dir_tmp = tempfile::tempdir().unwrap();
    let dir = dir_tmp.path().join("out");
    let source = format!("flightgear:127.0.0.1:{port}");
    let (mut child, mut stderr) = start_live(
        &[
            "--source",
            &source,
            "--cueing",
            "classical",
            "--exit-after",
            "6",
        ],
        &dir,
    );
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(5);
    let start = Instant::now();
    let (mut sent, mut lost, mut duplicated) = (0, 0, 0);
    // Sender time: f_x = 1.2 m/s² throughout; packets stop from 2.5 s to 3.5 s.
    let fx_fps2 = (1.2 / 0.3048) as f32;
    let mut k = 0u32;
    while start.elapsed() < Duration::from_secs_f64(5.0) {
        let t = start.elapsed().as_secs_f64();
        let paused = (2.5..3.5).contains(&t);
        // A changing pitch rate makes every packet distinct, as a flying simulator's are.
        let p = packet([fx_fps2, 0.0, -32.174], 0.01 * (k as f32 * 0.1).sin());
        if !paused {
            if rng.random_bool(0.05) {
                lost += 1;
            } else {
                socket.send_to(&p, ("127.0.0.1", port)).unwrap();
                sent += 1;
                if rng.random_bool(0.05) {
                    socket.send_to(&p, ("127.0.0.1", port)).unwrap();
                    duplicated += 1;
                }
            }
        }
        k += 1;
        // 60 Hz with ±4 ms jitter.
        std::thread::sleep(Duration::from_secs_f64(
            1.0 / 60.0 + rng.random_range(-0.004..0.004),
        ));
    }
    let status = child.wait().unwrap();
    let mut err = String::new();
    std::io::Read::read_to_string(&mut stderr, &mut err).unwrap();
    assert!(status.success(), "{err}");
    assert!(
        sent > 200 && lost > 0 && duplicated > 0,
        "{sent} {lost} {duplicated}"
    );

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).unwrap()).unwrap();
    let packets = &json["source"]["packets"];
    assert_eq!(packets["duplicate"], duplicated, "{err}");
    assert_eq!(packets["accepted"], sent, "{err}");

    let csv = std::fs::read_to_string(dir.join("classical.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (t, fx, fz, pitch) = (
        col("t_s"),
        col("f_x_mps2"),
        col("f_z_mps2"),
        col("plat_pitch_rad"),
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    let at = |time: f64| rows.iter().find(|r| r[t] >= time).unwrap();
    // Sender time ≈ flight time (it starts once washout listens). Live: the cue is the sent
    // specific force.
    for time in [1.5, 2.3] {
        let r = at(time);
        assert!((r[fx] - 1.2).abs() < 1e-5, "t {time}: f_x {}", r[fx]);
        assert!((r[fz] + 9.8066).abs() < 1e-3, "t {time}: f_z {}", r[fz]);
    }
    // Paused from 2.5 s: stale after 0.2 s, at rest 0.5 s later, until 3.5 s.
    for time in [3.3, 3.45] {
        let r = at(time);
        assert!(
            r[fx].abs() < 1e-9,
            "t {time}: f_x {} during the pause",
            r[fx]
        );
        assert!((r[fz] + 9.80665).abs() < 1e-9, "t {time}: f_z {}", r[fz]);
    }
    // Back after the pause.
    assert!((at(4.8)[fx] - 1.2).abs() < 1e-5);
    // No jump anywhere: the cue and the platform move smoothly (10 ms rows).
    for w in rows.windows(2) {
        assert!(
            (w[1][fx] - w[0][fx]).abs() < 0.05,
            "f_x jumps at {}",
            w[1][t]
        );
        assert!(
            (w[1][pitch] - w[0][pitch]).abs() < 2e-3,
            "pitch jumps at {}",
            w[1][t]
        );
    }
}

/// The generic protocol: lines as `protocols/washout.xml` makes FlightGear send them, with
/// a repeated and an out-of-order time stamp, and a malformed line.
#[test]
fn live_flightgear_generic_uses_body_rates_and_drops_stale_lines() {
    let port = free_port();
    let dir_tmp = tempfile::tempdir().unwrap();
    let dir = dir_tmp.path().join("out");
    let source = format!("flightgear-generic:127.0.0.1:{port}");
    let (mut child, _stderr) = start_live(&["--source", &source, "--exit-after", "2"], &dir);
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    let send = |text: &str| {
        socket
            .send_to(text.as_bytes(), ("127.0.0.1", port))
            .unwrap()
    };
    for k in 0..90 {
        let t = 100.0 + k as f64 / 60.0;
        send(&format!(
            "{t:.6},0.000000,0.000000,-32.174049,0.020000,0.030000,-0.010000\n"
        ));
        if k == 30 {
            send(&format!("{t:.6},9.0,0,-32.17,0,0,0\n")); // same time stamp: duplicate
            send("99.0,9.0,0,-32.17,0,0,0\n"); // older: out of order
            send("garbage\n");
        }
        std::thread::sleep(Duration::from_secs_f64(1.0 / 60.0));
    }
    assert!(child.wait().unwrap().success());
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).unwrap()).unwrap();
    let packets = &json["source"]["packets"];
    assert_eq!(packets["accepted"], 90);
    assert_eq!(packets["duplicate"], 1);
    assert_eq!(packets["out_of_order"], 1);
    assert_eq!(packets["malformed"], 1);
    let csv = std::fs::read_to_string(dir.join("classical.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let q = header.iter().position(|h| *h == "q_radps").unwrap();
    let fx = header.iter().position(|h| *h == "f_x_mps2").unwrap();
    let late: Vec<Vec<f64>> = csv
        .lines()
        .skip(101)
        .take(30)
        .map(|l| {
            l.split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    assert!(late.iter().all(|r| (r[q] - 0.03).abs() < 1e-9), "q as sent");
    assert!(
        late.iter().all(|r| r[fx].abs() < 1e-9),
        "the stale f_x = 9 never used"
    );
}
