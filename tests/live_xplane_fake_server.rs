//! `washout live --source xplane:…` against a fake X-Plane on loopback that answers RREF
//! subscriptions: washout subscribes to every dataref, its cue follows the replies (level
//! flight reads 1 g up; a forward acceleration is a positive f_x), it subscribes again when
//! the replies stop for over a second (X-Plane restarted), and it unsubscribes on exit.

use std::collections::HashMap;
use std::net::{SocketAddr, UdpSocket};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use washout::sources::xplane::{DATAREFS, parse_rref_request, rref_reply};

#[test]
fn live_xplane_subscribes_follows_resubscribes_and_unsubscribes() {
    let xplane = UdpSocket::bind("127.0.0.1:0").unwrap();
    xplane
        .set_read_timeout(Some(Duration::from_millis(2)))
        .unwrap();
    let port = xplane.local_addr().unwrap().port();
    let dir_tmp = tempfile::tempdir().unwrap();
    let dir = dir_tmp.path().join("out");
    let mut child = Command::new(env!("CARGO_BIN_EXE_washout"))
        .args([
            "live",
            "--source",
            &format!("xplane:127.0.0.1:{port}"),
            "--exit-after",
            "5.5",
            "--record",
        ])
        .arg(&dir)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // (freq, path) of every request, by arrival order, and who to answer.
    let mut requests: Vec<(Instant, i32, i32, String)> = Vec::new();
    let mut client: Option<SocketAddr> = None;
    let mut indices: HashMap<String, i32> = HashMap::new();
    let start = Instant::now();
    let mut next_reply = start;
    let mut buf = [0u8; 1024];
    while start.elapsed() < Duration::from_secs(7) {
        if let Ok((n, from)) = xplane.recv_from(&mut buf)
            && let Some((freq, index, path)) = parse_rref_request(&buf[..n])
        {
            requests.push((Instant::now(), freq, index, path.to_string()));
            if freq > 0 {
                indices.insert(path.to_string(), index);
                client = Some(from);
            }
        }
        let t = start.elapsed().as_secs_f64();
        // Replies at 60 Hz, except from 2.0 s to 3.5 s ("X-Plane restarted").
        if let Some(to) = client
            && Instant::now() >= next_reply
            && !(2.0..3.5).contains(&t)
            && t < 5.5
        {
            next_reply += Duration::from_secs_f64(1.0 / 60.0);
            let g_axil = if t > 1.0 { -0.1f32 } else { 0.0 };
            let value = |path: &str| match path {
                "sim/flightmodel/forces/g_axil" => g_axil,
                "sim/flightmodel/forces/g_nrml" => 1.0,
                "sim/flightmodel/position/Qrad" => 0.02,
                "sim/time/total_running_time_sec" => 100.0 + t as f32,
                _ => 0.0,
            };
            let pairs: Vec<(i32, f32)> = indices.iter().map(|(p, i)| (*i, value(p))).collect();
            xplane.send_to(&rref_reply(&pairs), to).unwrap();
        }
    }
    let status = child.wait().unwrap();
    let mut err = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
    assert!(status.success(), "{err}");

    // Subscribed to every dataref at the start, again after the pause, and 0 Hz at the end.
    let first: Vec<&String> = requests.iter().take(DATAREFS.len()).map(|r| &r.3).collect();
    assert_eq!(first, DATAREFS.iter().collect::<Vec<_>>());
    assert!(requests.iter().take(DATAREFS.len()).all(|r| r.1 > 0));
    let resubscribed = requests
        .iter()
        .filter(|r| r.1 > 0 && r.0.duration_since(start) > Duration::from_secs(2))
        .count();
    assert!(resubscribed >= DATAREFS.len(), "{requests:?}");
    let unsubscribed: Vec<&String> = requests.iter().filter(|r| r.1 == 0).map(|r| &r.3).collect();
    assert_eq!(unsubscribed.len(), DATAREFS.len(), "{err}");

    let csv = std::fs::read_to_string(dir.join("classical.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    let at = |time: f64| rows.iter().find(|r| r[col("t_s")] >= time).unwrap();
    // Live before and after the pause: f = g0·(−g_axil, g_side, −g_nrml), q as sent.
    for time in [1.8, 4.8] {
        let r = at(time);
        assert!(
            (r[col("f_x_mps2")] - 0.980665).abs() < 1e-5,
            "t {time}: {}",
            r[col("f_x_mps2")]
        );
        assert!((r[col("f_z_mps2")] + 9.80665).abs() < 1e-5);
        assert!((r[col("q_radps")] - 0.02).abs() < 1e-7);
    }
    // At rest during the pause.
    assert!(at(3.3)[col("f_x_mps2")].abs() < 1e-9);
}
