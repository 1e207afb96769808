//! Every shipped template profile, over loopback UDP and over a pseudo-terminal pair
//! (`TTYPort::pair`): the frames received decode back to the legs sent within one
//! least-significant bit.

use serialport::{SerialPort, TTYPort};
use std::io::Read;
use std::net::UdpSocket;
use std::time::Duration;
use washout::platform::Rig;
use washout::rig::profile::{BUILT_IN, Protocol};
use washout::rig::sweep::Sweep;
use washout::rig::{FrameDecoder, Profile, RigOutput};

/// Drive `output` through a soft start and part of the rig-test sweep; returns the legs of
/// every frame sent, calling `received` after each frame for what arrived.
fn drive(
    output: &mut RigOutput,
    rig: &Rig,
    frames: usize,
    mut received: impl FnMut(),
) -> Vec<[f64; 6]> {
    let sweep = Sweep::new(rig, 1.0);
    output.engage().unwrap();
    let mut sent = Vec::new();
    for n in 0..frames {
        let target = sweep
            .legs_at(n as f64 * output.dt_s())
            .unwrap_or(sweep.neutral_m());
        output.frame(Some(&target));
        sent.push(output.legs_m());
        received();
    }
    sent
}

fn check(decoder: &FrameDecoder, frames: &[Vec<u8>], sent: &[[f64; 6]], name: &str) {
    assert_eq!(frames.len(), sent.len(), "{name}: every frame arrives");
    let lsb = decoder.lsb_m();
    let mut moved = 0.0f64;
    for (frame, legs) in frames.iter().zip(sent) {
        let d = decoder
            .decode(frame)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        for i in 0..6 {
            let got = d.legs_m[i].unwrap_or_else(|| panic!("{name}: leg {i} missing"));
            assert!(
                (got - legs[i]).abs() <= lsb,
                "{name}: leg {i} {got} vs {} (LSB {lsb})",
                legs[i]
            );
            moved = moved.max(legs[i] - sent[0][i]);
        }
    }
    assert!(moved > 0.05, "{name}: the legs moved ({moved} m)");
}

fn template_profiles() -> Vec<Profile> {
    BUILT_IN
        .iter()
        .map(|(n, _)| Profile::load(n).unwrap())
        .filter(|p| p.protocol == Protocol::Template)
        .collect()
}

#[test]
fn every_template_profile_round_trips_over_udp() {
    let rig = Rig::load("default").unwrap();
    let profiles = template_profiles();
    assert_eq!(profiles.len(), 4);
    for profile in profiles {
        let name = profile.name.clone();
        let listener = UdpSocket::bind("127.0.0.1:0").unwrap();
        listener
            .set_read_timeout(Some(Duration::from_secs(2)))
            .unwrap();
        let addr = listener.local_addr().unwrap();
        let profile = profile.with_transport(&format!("udp:{addr}")).unwrap();
        let decoder = FrameDecoder::new(&profile, &rig);
        let mut output = RigOutput::open(profile, &rig).unwrap();
        let mut frames = Vec::new();
        let mut buf = [0u8; 512];
        let sent = drive(&mut output, &rig, 500, || {
            let n = listener.recv(&mut buf).unwrap();
            frames.push(buf[..n].to_vec());
        });
        check(&decoder, &frames, &sent, &name);
        assert_eq!(output.safety().clamped(), 0);
    }
}

#[test]
fn every_template_profile_round_trips_over_a_pseudo_terminal() {
    let rig = Rig::load("default").unwrap();
    for profile in template_profiles() {
        let name = profile.name.clone();
        let (mut master, slave) = TTYPort::pair().unwrap();
        master.set_timeout(Duration::from_millis(200)).unwrap();
        let path = slave.name().unwrap();
        let profile = profile
            .with_transport(&format!("serial:{path}:115200"))
            .unwrap();
        let decoder = FrameDecoder::new(&profile, &rig);
        let mut output = RigOutput::open(profile, &rig).unwrap();
        let mut stream = Vec::new();
        let mut frames = Vec::new();
        let mut buf = [0u8; 4096];
        let sent = drive(&mut output, &rig, 400, || {
            // Read what has arrived so far and cut it into frames.
            while master.bytes_to_read().unwrap_or(0) > 0 {
                let n = master.read(&mut buf).unwrap();
                stream.extend_from_slice(&buf[..n]);
            }
            frames.extend(decoder.split_stream(&mut stream));
        });
        let deadline = std::time::Instant::now() + Duration::from_secs(2);
        while frames.len() < sent.len() && std::time::Instant::now() < deadline {
            if let Ok(n) = master.read(&mut buf) {
                stream.extend_from_slice(&buf[..n]);
            }
            frames.extend(decoder.split_stream(&mut stream));
        }
        check(&decoder, &frames, &sent, &name);
        assert!(stream.is_empty(), "{name}: no stray bytes");
        drop(slave);
    }
}
