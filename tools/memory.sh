#!/usr/bin/env bash
# Peak resident memory of the two long-flight cases of the README (Linux; needs python3 and
# /usr/bin/time from Debian's `time` package): `cue --cueing all` of a 3-hour recording at
# 100 Hz, and `run throttle-step` at 100 kHz logging every step. Writes several GB to a
# temporary folder and removes it.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
bin=target/release/washout
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
python3 - "$tmp/rec3h.csv" <<'PY'
import math, random, sys
random.seed(1)
with open(sys.argv[1], "w") as f:
    f.write("t_s,f_x_mps2,f_y_mps2,f_z_mps2,p_radps,q_radps,r_radps\n")
    for i in range(3 * 3600 * 100 + 1):
        t = i / 100
        f.write(f"{t:.2f},{0.8*math.sin(0.3*t)+0.1*random.gauss(0,1):.5f},"
                f"{0.5*math.sin(0.17*t):.5f},{-9.81+0.6*math.sin(0.5*t):.5f},"
                f"{0.05*math.sin(0.2*t):.5f},{0.03*math.sin(0.4*t):.5f},{0.02*math.sin(0.1*t):.5f}\n")
PY
peak() { /usr/bin/time -f "%M" "$@" 2>&1 >/dev/null | tail -1; }
echo "cue, 3-hour recording ($(du -h "$tmp/rec3h.csv" | cut -f1)), --cueing all: $(( $(peak $bin cue --input "$tmp/rec3h.csv" --cueing all --out "$tmp/cue") / 1024 )) MB peak resident"
rm -rf "$tmp/cue"
echo "run throttle-step at 100 kHz, every step logged: $(( $(peak $bin run throttle-step --rate 100000 --log-rate 100000 --out "$tmp/run") / 1024 )) MB peak resident"
