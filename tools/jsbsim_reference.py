#!/usr/bin/env python3
"""Fly JSBSim's c172p through the manoeuvre set and write the reference CSVs.

    pip install jsbsim        # 1.3.3 was used
    python3 tools/jsbsim_reference.py [--out tests/reference/jsbsim]

Not run by CI. The manoeuvres are defined once, in tests/reference/jsbsim/manoeuvres.toml,
which tests/fidelity_jsbsim.rs reads too; the closed-loop controller below is the one
documented there and implemented identically in the Rust test.

Setup (1 kHz, ISA, no wind, 1000 m geometric altitude, true airspeed):
* Engine: magnetos both (3), `propulsion/set-running = -1` starts it; the mixture is leaned
  (`fcs/mixture-cmd-norm`, one value for all runs, found below) so that full-throttle shaft
  power at 1000 m and 50 m/s matches the Lycoming O-320 rating corrected for altitude and
  shaft speed, P = 160 hp * (sigma - (1 - sigma)/7.55) * n/2700 rpm, like a pilot leaning for
  altitude. Full rich gives 166 kW (222 hp) there, 39 % above the 160 hp rating: JSBSim's piston model
  is the doubtful part, so the engine rows of the Rust test use published figures instead.
* Trim: JSBSim's full trim (`simulation/do_simple_trim = 1`): throttle, pitch trim, alpha,
  aileron and rudder (the last two against the propeller torque and p-factor).
* Signs converted to washout's: JSBSim's `fcs/rudder-cmd-norm` > 0 yaws the nose LEFT
  (washout's rudder +1 yaws right), so rudder_washout = -rudder_cmd. Elevator (+ = push, TE
  down, 23 deg; - = 28 deg up) and aileron (+ = roll right, 15 deg) have washout's signs and
  travel (checked in the data: +aileron gives p > 0, +elevator gives q < 0).

CSV columns (SI, body axes x fwd y right z down, washout's control signs), one file per
manoeuvre and airspeed, `<manoeuvre>_<V>mps.csv`:
  t_s, airspeed_mps (true), alpha_rad, beta_rad, p_radps, q_radps, r_radps, roll_rad,
  pitch_rad, altitude_m, climb_mps, fx_mps2 (specific force at the cg, body x: (aero +
  propulsion force)/m), throttle, elevator, aileron, rudder (normalised commands incl. trim),
  power_w (engine shaft power).
trim.csv: one row per airspeed: airspeed_mps, alpha_rad, elevator_rad (deflection, + TE down),
  elevator, aileron, rudder, throttle, power_w, rpm, thrust_n, fx_mps2, mixture.
"""

import argparse
import math
import os
import sys
import tomllib

import jsbsim

FT = 0.3048
LBF = 4.4482216152605
HP = 745.699872
HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_OUT = os.path.join(HERE, "..", "tests", "reference", "jsbsim")

COLUMNS = [
    "t_s", "airspeed_mps", "alpha_rad", "beta_rad", "p_radps", "q_radps", "r_radps",
    "roll_rad", "pitch_rad", "altitude_m", "climb_mps", "fx_mps2", "throttle", "elevator",
    "aileron", "rudder", "power_w",
]


def isa_density(h_m):
    """ISA density (troposphere), geopotential altitude h_m."""
    t = 288.15 - 0.0065 * h_m
    return 101325.0 * (t / 288.15) ** (9.80665 / (287.05287 * 0.0065)) / (287.05287 * t)


def rated_power_w(h_m, rpm):
    sigma = isa_density(h_m * 6356766.0 / (6356766.0 + h_m)) / 1.225
    return 160.0 * HP * (sigma - (1.0 - sigma) / 7.55) * rpm / 2700.0


class Sim:
    def __init__(self, cfg, airspeed_mps, mixture):
        self.cfg = cfg
        fdm = jsbsim.FGFDMExec(None)
        fdm.set_debug_level(0)
        fdm.load_model("c172p")
        fdm.set_dt(cfg["dt_s"])
        fdm["ic/h-sl-ft"] = cfg["altitude_m"] / FT
        fdm["ic/vt-fps"] = airspeed_mps / FT
        fdm["ic/gamma-deg"] = 0.0
        fdm["ic/psi-true-deg"] = 0.0
        fdm.run_ic()
        fdm["propulsion/magneto_cmd"] = 3
        fdm["propulsion/set-running"] = -1
        # After set-running, which starts the engine full rich.
        fdm["fcs/mixture-cmd-norm"] = mixture
        fdm["fcs/throttle-cmd-norm"] = 0.7
        for _ in range(1000):  # let the engine settle before trimming
            fdm.run()
        fdm["simulation/do_simple_trim"] = 1
        self.fdm = fdm
        self.mixture = mixture
        self.t0 = fdm.get_sim_time()
        self.trim = self.controls()
        self.pitch_trim = fdm["fcs/pitch-trim-cmd-norm"]
        self.aileron_trim_cmd = fdm["fcs/aileron-cmd-norm"]
        self.rudder_trim_cmd = fdm["fcs/rudder-cmd-norm"]
        self.elevator_trim_cmd = fdm["fcs/elevator-cmd-norm"]

    def controls(self):
        f = self.fdm
        de_deg = math.degrees(f["fcs/elevator-pos-rad"])
        elevator = de_deg / 23.0 if de_deg >= 0 else de_deg / 28.0
        return {
            "throttle": f["fcs/throttle-cmd-norm"],
            "elevator": elevator,
            "aileron": f["fcs/aileron-cmd-norm"] + f["fcs/roll-trim-cmd-norm"],
            "rudder": -(f["fcs/rudder-cmd-norm"] + f["fcs/yaw-trim-cmd-norm"]),
        }

    def set_controls(self, throttle, elevator, aileron, rudder):
        """Washout-convention commands, trim included."""
        f = self.fdm
        f["fcs/throttle-cmd-norm"] = throttle
        f["fcs/elevator-cmd-norm"] = elevator - self.pitch_trim_norm()
        f["fcs/aileron-cmd-norm"] = aileron
        f["fcs/rudder-cmd-norm"] = -rudder

    def pitch_trim_norm(self):
        # elevator = clip(elevator_cmd + pitch_trim); the trimmed elevator is pitch_trim +
        # elevator_cmd (= 0 after the trim).
        return self.pitch_trim

    def t(self):
        return self.fdm.get_sim_time() - self.t0

    def mass_kg(self):
        return self.fdm["inertia/mass-slugs"] * 14.593903

    def row(self):
        f = self.fdm
        c = self.controls()
        return [
            self.t(),
            f["velocities/vt-fps"] * FT,
            f["aero/alpha-rad"],
            f["aero/beta-rad"],
            f["velocities/p-rad_sec"],
            f["velocities/q-rad_sec"],
            f["velocities/r-rad_sec"],
            f["attitude/phi-rad"],
            f["attitude/theta-rad"],
            f["position/h-sl-ft"] * FT,
            f["velocities/h-dot-fps"] * FT,
            f["forces/fbx-total-lbs"] * LBF / self.mass_kg(),
            c["throttle"],
            c["elevator"],
            c["aileron"],
            c["rudder"],
            f["propulsion/engine/power-hp"] * HP,
        ]


def trim_row(sim, v):
    f = sim.fdm
    c = sim.trim
    return [
        v, f["aero/alpha-rad"], f["fcs/elevator-pos-rad"], c["elevator"], c["aileron"],
        c["rudder"], c["throttle"], f["propulsion/engine/power-hp"] * HP,
        f["propulsion/engine/engine-rpm"], f["propulsion/engine/thrust-lbs"] * LBF,
        f["forces/fbx-total-lbs"] * LBF / sim.mass_kg(), sim.mixture,
    ]


def fly(cfg, name, v, mixture):
    """Fly manoeuvre `name` at airspeed v; rows decimated to the manoeuvre's output rate."""
    m = cfg[name]
    sim = Sim(cfg, v, mixture)
    trim = dict(sim.trim)
    at_trim = trim_row(sim, v)
    dt = cfg["dt_s"]
    every = max(1, round(1.0 / (m["output_rate_hz"] * dt)))
    steps = round(m["duration_s"] / dt)
    rows = []
    integral = 0.0
    h_ref = cfg["altitude_m"]
    f = sim.fdm
    for k in range(steps + 1):
        t = k * dt
        if k % every == 0:
            rows.append(sim.row())
        if k == steps:
            break
        thr, de, da, dr = trim["throttle"], trim["elevator"], trim["aileron"], trim["rudder"]
        start = m["start_s"]
        on = t >= start - 1e-9
        pulse = on and t < start + m.get("length_s", math.inf) - 1e-9
        if name == "throttle_step" and on:
            thr = m["throttle"]
        elif name == "elevator_step" and on:
            de += m["elevator_delta"]
        elif name == "phugoid" and pulse:
            de += m["elevator_delta"]
        elif name == "aileron_step" and pulse:
            da += m["aileron_delta"]
        elif name == "rudder_step" and pulse:
            dr += m["rudder_delta"]
        elif name == "full_throttle_climb" and on:
            thr = m["throttle"]
            err = f["velocities/vt-fps"] * FT - v
            integral += err * dt
            de = (trim["elevator"] - m["kv_per_mps"] * err - m["ki_per_m"] * integral
                  + m["kq_per_radps"] * f["velocities/q-rad_sec"])
        elif name == "idle_deceleration" and on:
            thr = m["throttle"]
            h = f["position/h-sl-ft"] * FT
            hdot = f["velocities/h-dot-fps"] * FT
            de = (trim["elevator"] + m["kh_per_m"] * (h - h_ref) + m["khdot_per_mps"] * hdot
                  + m["kq_per_radps"] * f["velocities/q-rad_sec"])
        de = min(1.0, max(-1.0, de))
        # JSBSim's elevator channel sums command and pitch trim before the scale; the
        # deflection scale differs up/down, so command the deflection's normalised value.
        sim.set_controls(thr, de, da, dr)
        f.run()
    return at_trim, rows


def full_throttle_power(cfg, v, mixture):
    sim = Sim(cfg, v, mixture)
    sim.fdm["fcs/throttle-cmd-norm"] = 1.0
    for _ in range(round(5.0 / cfg["dt_s"])):
        sim.fdm.run()
    return sim.fdm["propulsion/engine/power-hp"] * HP, sim.fdm["propulsion/engine/engine-rpm"]


def find_mixture(cfg):
    """Mixture whose full-throttle power at 50 m/s matches the rated power for that rpm."""
    lo, hi = 0.65, 1.0  # at 0.6 the engine is too lean to trim
    for _ in range(12):
        mid = 0.5 * (lo + hi)
        p, rpm = full_throttle_power(cfg, 50.0, mid)
        if p > rated_power_w(cfg["altitude_m"], rpm):
            hi = mid
        else:
            lo = mid
    return round(0.5 * (lo + hi), 4)


def fmt(x):
    return f"{x:.6g}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=DEFAULT_OUT)
    args = ap.parse_args()
    with open(os.path.join(args.out, "manoeuvres.toml"), "rb") as fh:
        cfg = tomllib.load(fh)
    mixture = find_mixture(cfg)
    p, rpm = full_throttle_power(cfg, 50.0, mixture)
    print(f"mixture {mixture}: full throttle at 50 m/s {p / 1000:.1f} kW at {rpm:.0f} rpm "
          f"(rated-for-rpm {rated_power_w(cfg['altitude_m'], rpm) / 1000:.1f} kW)",
          file=sys.stderr)
    header = "# JSBSim " + jsbsim.__version__ + " c172p, tools/jsbsim_reference.py; SI units\n"
    trims = []
    manoeuvres = ["throttle_step", "elevator_step", "phugoid", "aileron_step", "rudder_step",
                  "full_throttle_climb", "idle_deceleration"]
    for v in cfg["airspeeds_mps"]:
        for name in manoeuvres:
            at_trim, rows = fly(cfg, name, v, mixture)
            if name == manoeuvres[0]:
                trims.append(at_trim)
            path = os.path.join(args.out, f"{name}_{v:g}mps.csv")
            with open(path, "w") as fh:
                fh.write(header)
                fh.write(",".join(COLUMNS) + "\n")
                for r in rows:
                    fh.write(",".join(fmt(x) for x in r) + "\n")
            print(f"{path}: {len(rows)} rows", file=sys.stderr)
    with open(os.path.join(args.out, "trim.csv"), "w") as fh:
        fh.write(header)
        fh.write("airspeed_mps,alpha_rad,elevator_rad,elevator,aileron,rudder,throttle,power_w,"
                 "rpm,thrust_n,fx_mps2,mixture\n")
        for r in trims:
            fh.write(",".join(fmt(x) for x in r) + "\n")


if __name__ == "__main__":
    main()
