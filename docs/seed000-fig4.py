#!/usr/bin/env python3
"""Numbers of docs/seed000-fig4.md, computed from the lane CSVs of a `washout compare` run.

    python3 docs/seed000-fig4.py docs/seed000-fig4 [PLAIN_DIR]

PLAIN_DIR (optional): a `compare roll-turn --cueing optimal,classical` run, to show what the
dead-zone block changes. Perceived roll rate: the aircraft's and the platform's roll rate
(`p_radps`, `sim_p_radps`) through the roll canal model of src/cueing/vestibular.rs
(tau_L 6.1 s, tau_s 0.1 s, tau_a 30 s), run by the same trapezoidal rule as
src/evaluate/perception.rs (so the RMS error reproduces metrics.csv's).
Only numpy is needed.
"""

import csv
import sys
from pathlib import Path

import numpy as np

TAU_L, TAU_S, TAU_A = 6.1, 0.1, 30.0


def canal(u, dt):
    """Tustin run of tau_L tau_a s^2 / ((tau_L s + 1)(tau_s s + 1)(tau_a s + 1)), at rest."""
    num = np.array([TAU_L * TAU_A, 0.0, 0.0])
    den = np.polymul(np.polymul([TAU_L, 1.0], [TAU_S, 1.0]), [TAU_A, 1.0])
    num, den = num / den[0], den / den[0]
    n = len(den) - 1
    a = np.zeros((n, n))
    a[:-1, 1:] = np.eye(n - 1)
    a[-1, :] = -den[1:][::-1]
    b = np.zeros(n)
    b[-1] = 1.0
    c = num[::-1]
    eye = np.eye(n)
    m_inv = np.linalg.inv(eye - a * dt / 2)
    a_d = m_inv @ (eye + a * dt / 2)
    b_d = m_inv @ b * dt / 2
    x = -np.linalg.solve(a, b) * u[0]
    prev, out = u[0], np.empty(len(u))
    for k, v in enumerate(u):
        x = a_d @ x + b_d * (prev + v)
        prev = v
        out[k] = c @ x
    return out


def load(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def corr(a, p):
    a, p = a - a.mean(), p - p.mean()
    return float((a * p).sum() / np.sqrt((a * a).sum() * (p * p).sum()))


def lanes(folder):
    return {p.stem: load(p) for p in sorted(Path(folder).glob("*.csv")) if p.stem != "metrics"}


def main():
    folder = sys.argv[1] if len(sys.argv) > 1 else "docs/seed000-fig4"
    runs = lanes(folder)
    first = next(iter(runs.values()))
    t = first["t_s"]
    dt = t[1] - t[0]
    deg = np.degrees
    aircraft = canal(first["p_radps"], dt)
    roll_in, roll_out = (t >= 10) & (t < 15), (t >= 25) & (t < 30)
    print(f"aircraft: perceived p peak {deg(aircraft.max()):+.2f} deg/s at "
          f"{t[aircraft.argmax()]:.2f} s, {deg(aircraft.min()):+.2f} deg/s at {t[aircraft.argmin()]:.2f} s")
    print("| lane | perceived p peak, roll-in (deg/s) | share of aircraft's | peak, roll-out (deg/s) "
          "| RMS error 0–40 s (deg/s) | correlation | peak platform roll (deg) | peak roll rate (deg/s) |")
    print("|---|---|---|---|---|---|---|---|")
    for label, r in runs.items():
        sim = canal(r["sim_p_radps"], dt)
        peak_in = sim[roll_in].max()
        print(f"| {label} | {deg(peak_in):+.2f} at {t[roll_in][sim[roll_in].argmax()]:.2f} s "
              f"| {peak_in / aircraft[roll_in].max():.0%} | {deg(sim[roll_out].min()):+.2f} "
              f"| {deg(np.sqrt(np.mean((sim - aircraft) ** 2))):.3f} | {corr(aircraft, sim):.3f} "
              f"| {deg(np.abs(r['plat_roll_rad']).max()):.2f} | {deg(np.abs(r['sim_p_radps']).max()):.2f} |")
    print()
    print("| lane | block passes the command, x / y / z (% of time) | peak displacement x / y / z (mm) "
          f"| peak felt f_y (m/s²; aircraft {np.abs(first['f_y_mps2']).max():.2f}) |")
    print("|---|---|---|---|")
    for label, r in runs.items():
        passing = [np.mean(np.abs(r[f"hp_a{a}_mps2"]) > 0.28) for a in "xyz"]
        peaks = [1e3 * np.abs(r[f"plat_{a}_m"]).max() for a in "xyz"]
        print(f"| {label} | {' / '.join(f'{v:.1%}' for v in passing)} "
              f"| {' / '.join(f'{v:.1f}' for v in peaks)} | {np.abs(r['sim_f_y_mps2']).max():.2f} |")
    if len(sys.argv) > 2:
        plain = lanes(sys.argv[2])
        print()
        print("| lane | same lane without the block | largest perceived p difference (deg/s) "
              "| peak y displacement with / without (mm) | peak x with / without (mm) |")
        print("|---|---|---|---|---|")
        for label, r in runs.items():
            base = label.replace("+deadzone", "")
            if base not in plain:
                continue
            q = plain[base]
            diff = np.abs(canal(r["sim_p_radps"], dt) - canal(q["sim_p_radps"], dt)).max()
            print(f"| {label} | {base} | {deg(diff):.2e} | {1e3 * np.abs(r['plat_y_m']).max():.1f} / "
                  f"{1e3 * np.abs(q['plat_y_m']).max():.1f} | {1e3 * np.abs(r['plat_x_m']).max():.1f} / "
                  f"{1e3 * np.abs(q['plat_x_m']).max():.1f} |")


if __name__ == "__main__":
    main()
