#!/usr/bin/env python3
"""How well could any cueing algorithm do on this flight and rig? A lower bound of the
perceived-error score, and what a causal receding-horizon controller reaches.

    pip install numpy scipy cvxpy       # numpy 2.4, scipy 1.17, cvxpy 1.9 (Clarabel, OSQP)
    python3 tools/cueing_bounds.py OUT/pull-up/tuned-mpc.csv [--causal] [--foresight]
        [--horizon-s S] [--weights F_X,F_Y,F_Z,P,Q,R]

Not run by CI. Reads one lane CSV written by `washout run` or `compare` (the aircraft's
columns `f_x_mps2 … r_radps`; the lane's own `sim_*` columns are scored for comparison) and
the platform file, and prints up to four scores, each the sum of the six perceived RMS errors in
m/s² and deg/s as `compare` computes it (`Metrics::perceived_error_score`):

* **lane**: the lane's own felt motion, scored here (agrees with `metrics.csv` to about
  0.2 %; the filters are discretised differently);
* **preview bound**: the least score of any platform motion over the whole flight, the
  future known (a second-order cone program over the pose on a `--grid-s` grid, Clarabel);
* **causal** (`--causal`): a receding-horizon controller that knows only the past and holds
  the present aircraft signals over its `--horizon-s` horizon, re-planned every grid step, its
  squared-error weights `1/RMS` of the preview bound's errors (or `--weights`), a tiny pull to
  neutral. It is one causal design, not a bound: better predictors may do better;
* **foresight** (`--foresight`): the same controller handed the aircraft's true motion over
  each horizon, which no causal algorithm knows: what this controller scores with a perfect
  predictor over its horizon. Not a bound on other predictors or horizons: the closed-loop
  score is not the horizon's objective, so a wrong prediction can score better.

The model is linearised as the MPC's is (`src/cueing/mpc/model.rs`), with the comparison's
vestibular models (the MPC's own canals adapt over 10 s by default, these over 30 s): felt
`f_x = ẍ_h + gθ`, `f_y = ÿ_h − gφ`, `f_z + g = z̈`, felt rates `φ̇, θ̇, ψ̇`, head
translations `x_h = x + r_z θ`, `y_h = y − r_z φ` (`r_z` the head's cab z, negative), the
otolith `0.4(13.2s + 1)/((5.33s + 1)(0.66s + 1))` and the canals
`T_L·30 s²/((T_L s + 1)(0.1 s + 1)(30 s + 1))`, `T_L` 6.1 / 5.3 / 10.2 s (roll, pitch, yaw;
`src/cueing/vestibular.rs`). The workspace: every leg's length linearised about neutral
within `--stroke-share` of its half stroke (less the margin), and yaw within `--yaw-share`
of its single-axis range (exact inverse kinematics, legs only; joint angles are not
checked). So the bound is a bound of this model; it ignores the joints and the
nonlinearity of the legs.
"""

import argparse
import contextlib
import csv
import io
import math
import sys
import tomllib

import numpy as np
from scipy import linalg, signal

G = 9.80665
R2D = 180.0 / math.pi
AXES = ["f_x", "f_y", "f_z", "p", "q", "r"]
CANAL_TL_S = [6.1, 5.3, 10.2]


def load_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"{path}: no rows")
    need = ["t_s"] + [f"f_{a}_mps2" for a in "xyz"] + [f"{a}_radps" for a in "pqr"]
    missing = [c for c in need if c not in rows[0]]
    if missing:
        sys.exit(f"{path}: missing columns {missing} (a lane CSV of `washout run` or `compare`)")

    def col(name):
        try:
            return np.array([float(r[name]) for r in rows])
        except ValueError as e:
            sys.exit(f"{path}: column {name}: {e}")

    return {name: col(name) for name in rows[0] if name != "limited"}


class Rig:
    """A radial Stewart platform from a washout platform file."""

    def __init__(self, path):
        with open(path, "rb") as f:
            p = tomllib.load(f)
        if "radial" not in p:
            sys.exit(f"{path}: only platforms with a [radial] table are supported")
        r = p["radial"]
        margin = p.get("leg_margin_m", 0.0)
        self.leg_lo = p["leg_min_m"] + margin
        self.leg_hi = p["leg_max_m"] - margin
        self.height = p["neutral_height_m"]
        self.head_z = p.get("pilot_head_m", [0.0, 0.0, 0.0])[2]
        tops, bases = [], []
        for k in range(3):
            ct = math.radians(r["top_first_pair_azimuth_deg"] + 120 * k)
            cb = ct - math.radians(60)
            for s in (-1, 1):
                a = ct + s * r["top_pair_separation_rad"] / 2
                tops.append([r["top_radius_m"] * math.cos(a), r["top_radius_m"] * math.sin(a), 0])
                a = cb + s * r["base_pair_separation_rad"] / 2
                bases.append([r["base_radius_m"] * math.cos(a), r["base_radius_m"] * math.sin(a), 0])
        self.tops = np.array(tops)
        bases = np.array(bases)
        # Each top joint's leg goes to the nearest base joint.
        self.bases = np.array([bases[np.argmin(np.linalg.norm(bases - t, axis=1))] for t in self.tops])
        self.neutral = self.legs(np.zeros(6))
        eps = 1e-6
        self.jacobian = np.array(
            [(self.legs(e * eps) - self.legs(-e * eps)) / (2 * eps) for e in np.eye(6)]
        ).T

    def legs(self, q):
        cr, sr = math.cos(q[3]), math.sin(q[3])
        cp, sp = math.cos(q[4]), math.sin(q[4])
        cy, sy = math.cos(q[5]), math.sin(q[5])
        rot = np.array(
            [
                [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                [-sp, cp * sr, cp * cr],
            ]
        )
        centre = np.array([q[0], q[1], q[2] - self.height])
        return np.linalg.norm(centre + self.tops @ rot.T - self.bases, axis=1)

    def single_axis(self, j):
        """The DOF's range alone (the smaller side), legs only, by bisection."""
        sides = []
        for s in (1, -1):
            lo, hi = 0.0, 2.0
            for _ in range(60):
                m = (lo + hi) / 2
                q = np.zeros(6)
                q[j] = s * m
                L = self.legs(q)
                if np.all(L >= self.leg_lo) and np.all(L <= self.leg_hi):
                    lo = m
                else:
                    hi = m
            sides.append(lo)
        return min(sides)


def toeplitz_of(num, den, n, dt):
    """Lower-triangular Toeplitz matrix of a continuous transfer function, ZOH at `dt`."""
    with contextlib.redirect_stderr(io.StringIO()):
        d = signal.cont2discrete((num, den), dt, method="zoh")
        _, (h,) = signal.dimpulse((d[0], d[1], dt), n=n)
    h = np.squeeze(h)
    return linalg.toeplitz(h, np.r_[h[0], np.zeros(n - 1)])


def perceived_mats(n, dt):
    oto = toeplitz_of([0.4 * 13.2, 0.4], np.polymul([5.33, 1], [0.66, 1]), n, dt)
    canals = [
        R2D * toeplitz_of(np.polymul([tl, 0], [30, 0]), np.polymul(np.polymul([tl, 1], [0.1, 1]), [30, 1]), n, dt)
        for tl in CANAL_TL_S
    ]
    return [oto, oto, oto] + canals


def error_mats(n, dt, head_z):
    """Per axis `(A, F)`: perceived error = A·vec(X) − F·reference, X the pose (n × 6,
    column-major: x, y, z, roll, pitch, yaw)."""
    d1 = (np.eye(n) - np.eye(n, k=-1)) / dt
    d2 = d1 @ d1
    eye = np.eye(n)
    filt = perceived_mats(n, dt)

    def on(cols):
        m = np.zeros((n, 6 * n))
        for j, block in cols.items():
            m[:, j * n : (j + 1) * n] = block
        return m

    felt = [
        on({0: d2, 4: head_z * d2 + G * eye}),
        on({1: d2, 3: -head_z * d2 - G * eye}),
        on({2: d2}),
        on({3: d1}),
        on({4: d1}),
        on({5: d1}),
    ]
    return [f @ m for f, m in zip(filt, felt)], filt


def references(data, step):
    ref = [data[f"f_{a}_mps2"][::step] for a in "xyz"] + [data[f"{a}_radps"][::step] for a in "pqr"]
    ref[2] = ref[2] + G
    return ref


def lane_score(data):
    """The lane's own score at the log rate (its `sim_*` columns)."""
    t = data["t_s"]
    dt = float(t[1] - t[0])
    n = len(t)
    filt = perceived_mats(n, dt)
    errs = []
    for i, a in enumerate(AXES):
        ac = data[f"{a}_mps2" if i < 3 else f"{a}_radps"]
        sim = data[f"sim_{a}_mps2" if i < 3 else f"sim_{a}_radps"]
        errs.append(float(np.sqrt(np.mean((filt[i] @ (sim - ac)) ** 2))))
    return errs


def leg_rows(x, rig, stroke_share):
    """The linearised legs within `stroke_share` of their half stroke about mid-stroke (as
    `LegPolytope`), whatever the neutral length: lower ≤ L0 + J·q ≤ upper."""
    mid, half = (rig.leg_hi + rig.leg_lo) / 2, (rig.leg_hi - rig.leg_lo) / 2 * stroke_share
    lengths = x @ rig.jacobian.T
    return [lengths <= mid + half - rig.neutral, lengths >= mid - half - rig.neutral]


def preview_bound(ref, dt, rig, stroke_share, yaw_max):
    import cvxpy as cp

    n = len(ref[0])
    amats, filt = error_mats(n, dt, rig.head_z)
    x = cp.Variable((n, 6))
    v = cp.vec(x, order="F")
    errs = [a @ v - f @ r for a, f, r in zip(amats, filt, ref)]
    problem = cp.Problem(
        cp.Minimize(sum(cp.norm(e, 2) for e in errs) / math.sqrt(n)),
        leg_rows(x, rig, stroke_share) + [cp.abs(x[:, 5]) <= yaw_max],
    )
    problem.solve(solver="CLARABEL")
    if x.value is None:
        sys.exit(f"preview bound: the solver returned {problem.status}")
    return [float(np.sqrt(np.mean(e.value**2))) for e in errs], x.value


def causal(ref, dt, rig, stroke_share, yaw_max, horizon_steps, weights, pull=1e-3, foresight=False):
    """The receding-horizon controller's six RMS errors and the number of solves OSQP did
    not report optimal (inaccurate ones are used as they are). With `foresight` it is handed
    the aircraft's true motion over each horizon instead of the present value held, which
    no causal algorithm knows."""
    import cvxpy as cp

    n = len(ref[0])
    big = n + horizon_steps
    amats, filt = error_mats(big, dt, rig.head_z)
    h = horizon_steps
    # The error rows of the next `h` steps on the next `h` poses: the same block at every
    # step (Toeplitz), so one parameterised QP serves the whole flight.
    cols = [j * big + i for j in range(6) for i in range(h)]
    sub = [a[:h][:, cols] for a in amats]
    u = cp.Variable((h, 6))
    uv = cp.vec(u, order="F")
    free = [cp.Parameter(h) for _ in range(6)]
    errs = [s @ uv + c for s, c in zip(sub, free)]
    problem = cp.Problem(
        cp.Minimize(sum(w * cp.sum_squares(e) for w, e in zip(weights, errs)) / h + pull * cp.sum_squares(uv)),
        leg_rows(u, rig, stroke_share) + [cp.abs(u[:, 5]) <= yaw_max],
    )
    pose = np.zeros((big, 6))
    not_optimal = 0
    for k in range(n):
        past = pose.copy()
        past[k:] = 0.0
        past_v = past.T.reshape(-1)
        for i in range(6):
            # The reference as the controller knows it: the past, then the present held, or
            # with foresight the true motion over the horizon (then its last value held).
            known = np.empty(big)
            known[: k + 1] = ref[i][: k + 1]
            end = min(k + 1 + h, n) if foresight else k + 1
            known[k + 1 : end] = ref[i][k + 1 : end]
            known[end:] = ref[i][end - 1]
            free[i].value = (amats[i] @ past_v - filt[i] @ known)[k : k + h]
        problem.solve(solver="OSQP", warm_start=True, eps_abs=1e-6, eps_rel=1e-6, max_iter=20000)
        if u.value is None:
            sys.exit(f"causal: step {k}: the solver returned {problem.status}")
        not_optimal += problem.status != "optimal"
        pose[k] = u.value[0]
    pose = pose[:n]
    amats, filt = error_mats(n, dt, rig.head_z)
    v = pose.T.reshape(-1)
    errs = [float(np.sqrt(np.mean((a @ v - f @ r) ** 2))) for a, f, r in zip(amats, filt, ref)]
    return errs, not_optimal


def show(name, errs, extra=""):
    parts = " ".join(f"{a} {e:.3f}" for a, e in zip(AXES, errs))
    print(f"{name:<14} {sum(errs):.4f}   {parts}{extra}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("csv", help="a lane CSV of `washout run` or `compare`")
    ap.add_argument("--platform", default="platforms/default.toml")
    ap.add_argument("--stroke-share", type=float, default=0.75, help="share of each leg's half stroke")
    ap.add_argument("--yaw-share", type=float, default=1.0, help="share of the single-axis yaw range")
    ap.add_argument("--grid-s", type=float, default=0.1, help="grid step (s); a multiple of the CSV's")
    ap.add_argument("--causal", action="store_true", help="also fly the causal receding-horizon controller")
    ap.add_argument("--horizon-s", type=float, help="receding horizon (s); default 4")
    ap.add_argument(
        "--weights",
        help="six squared-error weights f_x,f_y,f_z,p,q,r per (m/s²)² and (deg/s)² for the "
        "receding-horizon controller, in place of 1/RMS of the preview bound's errors",
    )
    ap.add_argument(
        "--foresight",
        action="store_true",
        help="also fly the receding-horizon controller handed the true motion over each horizon",
    )
    args = ap.parse_args()
    if not (0 < args.stroke_share <= 1 and 0 < args.yaw_share <= 1):
        sys.exit("--stroke-share and --yaw-share must be in (0, 1]")
    for given, name in [(args.horizon_s, "--horizon-s"), (args.weights, "--weights")]:
        if given is not None and not (args.causal or args.foresight):
            sys.exit(f"{name} is for the receding-horizon controller: give --causal or --foresight")
    horizon_s = 4.0 if args.horizon_s is None else args.horizon_s
    if not (math.isfinite(horizon_s) and horizon_s > 0):
        sys.exit("--horizon-s must be a finite number of seconds > 0")
    given_weights = None
    if args.weights is not None:
        try:
            given_weights = [float(w) for w in args.weights.split(",")]
        except ValueError as e:
            sys.exit(f"--weights: {e}")
        if (
            len(given_weights) != 6
            or not all(math.isfinite(w) and w >= 0 for w in given_weights)
            or max(given_weights) <= 0
        ):
            sys.exit("--weights: six finite weights ≥ 0, one of them > 0: f_x,f_y,f_z,p,q,r")
    data = load_csv(args.csv)
    rig = Rig(args.platform)
    t = data["t_s"]
    log_dt = float(t[1] - t[0])
    step = max(1, round(args.grid_s / log_dt))
    dt = step * log_dt
    yaw_max = rig.single_axis(5) * args.yaw_share
    print(
        f"{args.csv}: {t[-1]:.1f} s; grid {dt:.3f} s; legs within {args.stroke_share:.0%} of the half "
        f"stroke; yaw within {yaw_max:.3f} rad"
    )
    show("lane", lane_score(data))
    ref = references(data, step)
    bound, pose = preview_bound(ref, dt, rig, args.stroke_share, yaw_max)
    mid = (rig.leg_hi + rig.leg_lo) / 2
    peak = np.abs(rig.neutral + pose @ rig.jacobian.T - mid).max() / ((rig.leg_hi - rig.leg_lo) / 2)
    show("preview bound", bound, f"   (peak stroke {peak:.0%})")
    weights = given_weights or [1.0 / max(e, 1e-3) for e in bound]
    steps = max(2, round(horizon_s / dt))
    for name, flag, foresight in [("causal", args.causal, False), ("foresight", args.foresight, True)]:
        if flag:
            errs, not_optimal = causal(ref, dt, rig, args.stroke_share, yaw_max, steps, weights, foresight=foresight)
            show(f"{name} {steps * dt:g} s", errs, f"   ({not_optimal} of {len(ref[0])} solves not optimal)")


if __name__ == "__main__":
    main()
