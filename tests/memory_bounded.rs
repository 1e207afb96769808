//! Memory stays bounded on long flights: `run` streams its rows to the CSV instead of keeping
//! them. 400,000 logged rows (throttle-step at 10 kHz, every step logged) would take about
//! 200 MB in memory (some 500 bytes a row); streamed, the process's peak resident memory (VmHWM, read from /proc
//! while it runs) stays far below. Linux only (/proc).

use std::process::Command;
use std::time::Duration;

/// Peak resident memory so far of process `pid` (kB), from /proc/PID/status.
fn peak_kb(pid: u32) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

#[test]
fn a_run_logging_every_step_at_10_khz_stays_small() {
    if !std::path::Path::new("/proc/self/status").exists() {
        eprintln!("SKIPPED: no /proc");
        return;
    }
    let dir_tmp = tempfile::tempdir().unwrap();
    let dir = dir_tmp.path().join("out");
    let mut child = Command::new(env!("CARGO_BIN_EXE_washout"))
        .args([
            "run",
            "throttle-step",
            "--rate",
            "10000",
            "--log-rate",
            "10000",
            "--out",
        ])
        .arg(&dir)
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut peak = 0;
    let status = loop {
        if let Some(kb) = peak_kb(child.id()) {
            peak = peak.max(kb);
        }
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    assert!(status.success());
    let csv = std::fs::read_to_string(dir.join("classical.csv")).unwrap();
    let rows = csv.lines().count() - 1;
    assert_eq!(rows, 400_001, "every step of 40 s at 10 kHz");
    eprintln!("peak resident memory {} MB for {rows} rows", peak / 1024);
    assert!(peak > 0, "VmHWM was read");
    assert!(
        peak < 60 * 1024,
        "peak resident memory {} MB: the rows are kept, not streamed",
        peak / 1024
    );
}
