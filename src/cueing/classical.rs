//! Classical washout (Reid & Nahon), as in seed `001_eeea96b7f9c6a8b8.txt` Fig. 1:
//!
//! * translational: `f_s` (scaled, limited) → `a_I = L_IS(β) f_s + g` → high-pass
//!   `W_HP(s)` → integrated twice. 2nd order `s²/(s² + 2ζωₙs + ωₙ²)` or 3rd order
//!   `s³/((s² + 2ζωₙs + ωₙ²)(s + ω_b))` (seed `002`). The two integrations are folded into
//!   the filter: displacement = `W_HP(s)/s²`, realised exactly with the acceleration and
//!   velocity as further outputs of the same state;
//! * tilt coordination: `f_sx, f_sy` → low-pass `ωₙ²/(s² + 2ζωₙs + ωₙ²)` →
//!   `θ = asin(f_x/g)`, `φ = −asin(f_y/(g cosθ))` → rate limit;
//! * rotational: `ω_s` → Euler rates `T_s(β) ω_s` → high-pass `s/(s + ω_b)` → integrated
//!   (realised as `1/(s + ω_b)`);
//! * attitude = high-passed + tilt.
//!
//! With `deadzone` set, the translational acceleration passes the dead-zone block
//! ([`super::deadzone`]) and that block's own double integration gives the displacement.

use super::deadzone::{DeadZoneAxis, DeadZoneParams};
use super::linear::{Continuous, Discrete, companion, derivative_row};
use super::{
    ChannelSignals, CueOutput, CueingAlgorithm, MotionSample, scale_rates, scale_specific_force,
};
use crate::config::Checker;
use crate::error::InputError;
use crate::frames::{
    EulerTrig, Pose, PoseTrig, STANDARD_GRAVITY_MPS2, euler_rates_from_body_rates,
};
use nalgebra::{SMatrix, Vector1, Vector3};
use serde::{Deserialize, Serialize};

/// Surge or sway axis: translational high-pass and tilt low-pass.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HorizontalAxisParams {
    /// Natural frequency ωₙ of the translational high-pass (rad/s).
    pub hp_wn_radps: f64,
    /// Damping ratio ζ of the translational high-pass.
    pub hp_zeta: f64,
    /// Extra first-order washout break ω_b of the 3rd-order high-pass (rad/s).
    pub hp_wb_radps: f64,
    /// Natural frequency ωₙ of the tilt-coordination low-pass (rad/s).
    pub lp_wn_radps: f64,
    /// Damping ratio ζ of the tilt-coordination low-pass.
    pub lp_zeta: f64,
}

/// Heave axis: translational high-pass only.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HeaveAxisParams {
    /// Natural frequency ωₙ of the translational high-pass (rad/s).
    pub hp_wn_radps: f64,
    /// Damping ratio ζ of the translational high-pass.
    pub hp_zeta: f64,
    /// Extra first-order washout break ω_b of the 3rd-order high-pass (rad/s).
    pub hp_wb_radps: f64,
}

/// Rotational axis: first-order high-pass break frequency.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RotationalAxisParams {
    /// Break frequency ω_b of the high-pass `s/(s + ω_b)` (rad/s).
    pub hp_wn_radps: f64,
}

/// Parameters of the classical family (`classical`, `classical-3rd`, `deadzone`).
/// Defaults: seed 001 Table 1 (Nahon & Reid 1990).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ClassicalParams {
    /// Scale of the specific force's departure from 1 g (translational and tilt channels).
    pub scale: f64,
    /// Scale of the body rates (rotational channel).
    pub rotational_scale: f64,
    /// Limit of the scaled specific-force departure, per axis (m/s²).
    pub specific_force_limit_mps2: f64,
    /// Limit of the scaled body rates, per axis (rad/s); 34.4 deg/s.
    pub angular_rate_limit_radps: f64,
    /// Tilt-coordination rate limit (rad/s); 3 deg/s (Groen & Bles 2004).
    pub tilt_rate_limit_radps: f64,
    /// Tilt-coordination angular-acceleration limit (rad/s²): the rate limiter changes the
    /// tilt rate by at most this much a second and brakes in time for the target, so its
    /// corners are not felt as a one-step jolt of r·α at the head (a pure rate clamp gives
    /// tens of m/s² for one step). 0.2 rad/s²: r·α ≤ 0.2 m/s² at a head 1 m above the
    /// platform, below the 0.28 m/s² specific-force threshold.
    pub tilt_accel_limit_radps2: f64,
    /// Order of the translational high-pass: 2 or 3. `None`: the algorithm's default.
    pub hp_order: Option<u8>,
    /// Surge: high-pass, and the low-pass of the pitch tilt coordination.
    pub x: HorizontalAxisParams,
    /// Sway: high-pass, and the low-pass of the roll tilt coordination.
    pub y: HorizontalAxisParams,
    /// Heave high-pass.
    pub z: HeaveAxisParams,
    /// Roll-rate high-pass.
    pub roll: RotationalAxisParams,
    /// Pitch-rate high-pass.
    pub pitch: RotationalAxisParams,
    /// Yaw-rate high-pass.
    pub yaw: RotationalAxisParams,
    /// The dead-zone washout block; `None`: the algorithm's default (on only for `deadzone`).
    pub deadzone: Option<DeadZoneParams>,
}

impl Default for HorizontalAxisParams {
    fn default() -> Self {
        HorizontalAxisParams {
            hp_wn_radps: 2.5,
            hp_zeta: 1.0,
            hp_wb_radps: 0.5,
            lp_wn_radps: 5.0,
            lp_zeta: 1.0,
        }
    }
}

impl Default for HeaveAxisParams {
    fn default() -> Self {
        HeaveAxisParams {
            hp_wn_radps: 4.0,
            hp_zeta: 1.0,
            hp_wb_radps: 1.0,
        }
    }
}

impl Default for RotationalAxisParams {
    fn default() -> Self {
        RotationalAxisParams { hp_wn_radps: 1.0 }
    }
}

impl Default for ClassicalParams {
    fn default() -> Self {
        ClassicalParams {
            scale: 0.5,
            rotational_scale: 0.5,
            specific_force_limit_mps2: 10.0,
            angular_rate_limit_radps: 34.4f64.to_radians(),
            tilt_rate_limit_radps: 3.0f64.to_radians(),
            tilt_accel_limit_radps2: 0.2,
            hp_order: None,
            x: HorizontalAxisParams::default(),
            y: HorizontalAxisParams {
                hp_wn_radps: 4.0,
                hp_zeta: 1.0,
                hp_wb_radps: 1.0,
                lp_wn_radps: 8.0,
                lp_zeta: 1.0,
            },
            z: HeaveAxisParams::default(),
            roll: RotationalAxisParams::default(),
            pitch: RotationalAxisParams::default(),
            yaw: RotationalAxisParams::default(),
            deadzone: None,
        }
    }
}

impl ClassicalParams {
    /// Check every value; `prefix` is the TOML table these came from (for error places).
    pub fn validate(&self, c: &Checker, prefix: &str) -> Result<(), InputError> {
        if let Some(order) = self.hp_order
            && order != 2
            && order != 3
        {
            return Err(c.error(
                &format!("{prefix}hp_order"),
                format!("hp_order must be 2 or 3, not {order}"),
            ));
        }
        super::param_table::check_all(&super::param_table::classical(), self, c, prefix)?;
        match &self.deadzone {
            Some(dz) => dz.check_return(c, prefix),
            None => Ok(()),
        }
    }
}

/// `D(s)` of the order-N translational high-pass, lowest power first (monic).
fn hp_denominator<const N: usize>(wn: f64, zeta: f64, wb: f64) -> [f64; N] {
    let second = [wn * wn, 2.0 * zeta * wn];
    let mut out = [0.0; N];
    if N == 2 {
        out.copy_from_slice(&second);
    } else {
        // (s² + 2ζωs + ω²)(s + ω_b) = s³ + (2ζω + ω_b)s² + (ω² + 2ζωω_b)s + ω²ω_b.
        out.copy_from_slice(&[
            wn * wn * wb,
            wn * wn + 2.0 * zeta * wn * wb,
            2.0 * zeta * wn + wb,
        ]);
    }
    out
}

/// Translational high-pass with outputs [displacement, velocity, acceleration].
fn translational_filter<const N: usize>(
    wn: f64,
    zeta: f64,
    wb: f64,
    dt_s: f64,
) -> Discrete<N, 1, 3> {
    let den = hp_denominator::<N>(wn, zeta, wb);
    let (a, b) = companion(den);
    let mut c = SMatrix::<f64, 3, N>::zeros();
    let mut d = SMatrix::<f64, 3, 1>::zeros();
    for (row, k) in [N - 2, N - 1, N].into_iter().enumerate() {
        let (cr, dr) = derivative_row(den, k);
        c.set_row(row, &cr);
        d[row] = dr;
    }
    Discrete::new(Continuous { a, b, c, d }, dt_s).expect("stable filter discretises")
}

/// Tilt low-pass `ωₙ²/(s² + 2ζωₙs + ωₙ²)`.
fn low_pass(wn: f64, zeta: f64, dt_s: f64) -> Discrete<2, 1, 1> {
    let den = [wn * wn, 2.0 * zeta * wn];
    let (a, b) = companion(den);
    let (c, _) = derivative_row(den, 0);
    Discrete::new(
        Continuous {
            a,
            b,
            c: c * (wn * wn),
            d: SMatrix::zeros(),
        },
        dt_s,
    )
    .expect("stable filter discretises")
}

/// Rotational high-pass, integrated: outputs [angle = u/(s + ω_b), rate = s·u/(s + ω_b)].
fn rotational_filter(wb: f64, dt_s: f64) -> Discrete<1, 1, 2> {
    let den = [wb];
    let (a, b) = companion(den);
    let c = SMatrix::<f64, 2, 1>::new(1.0, -wb);
    let d = SMatrix::<f64, 2, 1>::new(0.0, 1.0);
    Discrete::new(Continuous { a, b, c, d }, dt_s).expect("stable filter discretises")
}

/// One step of the tilt limiter (rad, rad/s): the tilt follows `target` with its rate within
/// `±rate_max`, its rate changing by at most `accel_max·dt` a step, and braking in time to
/// stop at the target: the wanted rate is `clamp(e/dt, ±min(rate_max, √(2·accel_max·|e|)))`
/// for the error `e = target − tilt`. A target moving at rate v is followed with the lag
/// `v²/(2·accel_max)`.
pub fn limited_tilt_step(
    tilt_rad: f64,
    rate_radps: f64,
    target_rad: f64,
    rate_max: f64,
    accel_max: f64,
    dt_s: f64,
) -> (f64, f64) {
    let error = target_rad - tilt_rad;
    let allowed = rate_max.min((2.0 * accel_max * error.abs()).sqrt());
    let wanted = (error / dt_s).clamp(-allowed, allowed);
    let step = accel_max * dt_s;
    let rate = wanted.clamp(rate_radps - step, rate_radps + step);
    (tilt_rad + rate * dt_s, rate)
}

/// The classical algorithm with an order-N translational high-pass.
#[derive(Debug, Clone)]
pub struct Classical<const N: usize> {
    params: ClassicalParams,
    dt_s: f64,
    translational: [Discrete<N, 1, 3>; 3],
    tilt_low_pass: [Discrete<2, 1, 1>; 2],
    rotational: [Discrete<1, 1, 2>; 3],
    /// Rate-limited tilt (roll, pitch) (rad).
    tilt_rad: [f64; 2],
    /// Its rate (rad/s).
    tilt_rate_radps: [f64; 2],
    dead_zone: Option<(DeadZoneParams, [DeadZoneAxis; 3])>,
    /// Attitude of the last output (roll, pitch, yaw), used by `L_IS` and `T_s`.
    attitude_rad: Vector3<f64>,
    /// The sines and cosines of `attitude_rad`.
    attitude_trig: EulerTrig,
}

/// Build a classical-family algorithm with a resolved order (2 or 3).
pub fn build(params: ClassicalParams, dt_s: f64) -> Box<dyn CueingAlgorithm> {
    match params.hp_order.unwrap_or(2) {
        3 => Box::new(Classical::<3>::new(params, dt_s)),
        _ => Box::new(Classical::<2>::new(params, dt_s)),
    }
}

impl<const N: usize> Classical<N> {
    /// Discretise every filter for the step `dt_s` (s); the state starts at zero (call
    /// `reset` before the first step).
    pub fn new(params: ClassicalParams, dt_s: f64) -> Self {
        let p = &params;
        Classical {
            translational: [
                translational_filter(p.x.hp_wn_radps, p.x.hp_zeta, p.x.hp_wb_radps, dt_s),
                translational_filter(p.y.hp_wn_radps, p.y.hp_zeta, p.y.hp_wb_radps, dt_s),
                translational_filter(p.z.hp_wn_radps, p.z.hp_zeta, p.z.hp_wb_radps, dt_s),
            ],
            tilt_low_pass: [
                low_pass(p.y.lp_wn_radps, p.y.lp_zeta, dt_s),
                low_pass(p.x.lp_wn_radps, p.x.lp_zeta, dt_s),
            ],
            rotational: [
                rotational_filter(p.roll.hp_wn_radps, dt_s),
                rotational_filter(p.pitch.hp_wn_radps, dt_s),
                rotational_filter(p.yaw.hp_wn_radps, dt_s),
            ],
            tilt_rad: [0.0; 2],
            tilt_rate_radps: [0.0; 2],
            dead_zone: p.deadzone.map(|dz| (dz, [DeadZoneAxis::default(); 3])),
            attitude_rad: Vector3::zeros(),
            attitude_trig: EulerTrig::new(0.0, 0.0, 0.0),
            params,
            dt_s,
        }
    }

    fn scaled(&self, input: &MotionSample) -> (Vector3<f64>, Vector3<f64>) {
        let p = &self.params;
        (
            scale_specific_force(
                &input.specific_force_mps2,
                p.scale,
                p.specific_force_limit_mps2,
            ),
            scale_rates(
                &input.rates_radps,
                p.rotational_scale,
                p.angular_rate_limit_radps,
            ),
        )
    }

    /// Euler-angle rates of the body rates `w_s` at the last commanded attitude. The
    /// commanded pitch (before the workspace limiter) can pass ±90° under extreme input;
    /// there `T_s` is singular and turned any roll or yaw rate into an unbounded yaw rate
    /// that did not wash out. The conversion uses the pitch clamped to ±84°, where it is
    /// exact for every pose a rig can reach.
    fn euler_rates(&self, trig: &EulerTrig, w_s: &Vector3<f64>) -> Vector3<f64> {
        const MAX_CONVERSION_PITCH_RAD: f64 = std::f64::consts::FRAC_PI_2 - 0.1;
        let pitch = self.attitude_rad.y;
        if pitch.abs() <= MAX_CONVERSION_PITCH_RAD {
            trig.euler_rates_from_body_rates(*w_s)
        } else {
            let clamped = pitch.clamp(-MAX_CONVERSION_PITCH_RAD, MAX_CONVERSION_PITCH_RAD);
            euler_rates_from_body_rates(self.attitude_rad.x, clamped, *w_s)
        }
    }

    /// Sines and cosines of `attitude_rad`, computed.
    fn trig_of_attitude(&self) -> EulerTrig {
        let a = self.attitude_rad;
        EulerTrig::new(a.x, a.y, a.z)
    }

    /// Tilt angles (roll, pitch) that make gravity reproduce the low-passed specific force.
    fn tilt_target(f_lp_x: f64, f_lp_y: f64) -> [f64; 2] {
        let g = STANDARD_GRAVITY_MPS2;
        let sin_pitch = (f_lp_x / g).clamp(-1.0, 1.0);
        let pitch = sin_pitch.asin();
        // cos(asin s) = √(1 − s²), θ ∈ [−π/2, π/2]; kept above 0 so that at |s| = 1 a zero
        // lateral force gives roll 0 (not 0/0).
        let cos_pitch = (1.0 - sin_pitch * sin_pitch).sqrt().max(f64::MIN_POSITIVE);
        let roll = -(f_lp_y / (g * cos_pitch)).clamp(-1.0, 1.0).asin();
        [roll, pitch]
    }

    /// Inertial acceleration demand `a_I = L_IS(β) f_s + g`.
    fn inertial_demand(trig: &EulerTrig, f_s: &Vector3<f64>) -> Vector3<f64> {
        trig.rotation() * f_s + Vector3::new(0.0, 0.0, STANDARD_GRAVITY_MPS2)
    }

    fn compose(
        &self,
        translation: [[f64; 3]; 3],
        rot: [[f64; 2]; 3],
        tilt_rate: [f64; 2],
    ) -> CueOutput {
        CueOutput {
            pose: Pose {
                x_m: translation[0][0],
                y_m: translation[1][0],
                z_m: translation[2][0],
                roll_rad: rot[0][0] + self.tilt_rad[0],
                pitch_rad: rot[1][0] + self.tilt_rad[1],
                yaw_rad: rot[2][0],
            },
            channels: ChannelSignals {
                hp_accel_mps2: [translation[0][2], translation[1][2], translation[2][2]],
                tilt_rad: self.tilt_rad,
                tilt_rate_radps: tilt_rate,
                hp_rate_radps: [rot[0][1], rot[1][1], rot[2][1]],
            },
            pose_trig: None,
        }
    }
}

impl<const N: usize> CueingAlgorithm for Classical<N> {
    fn reset(&mut self, input: &MotionSample) -> CueOutput {
        let (f_s, w_s) = self.scaled(input);
        let lp_y = self.tilt_low_pass[0].reset_steady(&Vector1::new(f_s.y))[0];
        let lp_x = self.tilt_low_pass[1].reset_steady(&Vector1::new(f_s.x))[0];
        self.tilt_rad = Self::tilt_target(lp_x, lp_y);
        self.tilt_rate_radps = [0.0; 2];
        // The rotational high-pass rests at zero rate; a sustained rate would leave the
        // constant angle u/ω_b, which is the filter's true rest state.
        self.attitude_rad = Vector3::new(self.tilt_rad[0], self.tilt_rad[1], 0.0);
        let euler = self.euler_rates(&self.trig_of_attitude(), &w_s);
        let rot: [[f64; 2]; 3] = std::array::from_fn(|i| {
            let y = self.rotational[i].reset_steady(&Vector1::new(euler[i]));
            [y[0], y[1]]
        });
        self.attitude_rad += Vector3::new(rot[0][0], rot[1][0], rot[2][0]);
        self.attitude_trig = self.trig_of_attitude();
        let a_i = Self::inertial_demand(&self.attitude_trig, &f_s);
        let mut translation: [[f64; 3]; 3] = std::array::from_fn(|i| {
            let y = self.translational[i].reset_steady(&Vector1::new(a_i[i]));
            [y[0], y[1], y[2]]
        });
        if let Some((_, axes)) = &mut self.dead_zone {
            *axes = [DeadZoneAxis::default(); 3];
            translation = [[0.0; 3]; 3];
        }
        let mut out = self.compose(translation, rot, [0.0; 2]);
        out.pose_trig = Some(PoseTrig::of(&out.pose));
        out
    }

    fn step(&mut self, input: &MotionSample) -> CueOutput {
        let (f_s, w_s) = self.scaled(input);
        // Tilt coordination with rate limit.
        let lp_y = self.tilt_low_pass[0].step(&Vector1::new(f_s.y))[0];
        let lp_x = self.tilt_low_pass[1].step(&Vector1::new(f_s.x))[0];
        let target = Self::tilt_target(lp_x, lp_y);
        let (rate_max, accel_max) = (
            self.params.tilt_rate_limit_radps,
            self.params.tilt_accel_limit_radps2,
        );
        for ((tilt, rate), target) in self
            .tilt_rad
            .iter_mut()
            .zip(&mut self.tilt_rate_radps)
            .zip(target)
        {
            (*tilt, *rate) =
                limited_tilt_step(*tilt, *rate, target, rate_max, accel_max, self.dt_s);
        }
        let tilt_rate = self.tilt_rate_radps;
        // Rotational channel; the sines and cosines of the last attitude serve `T_s` and
        // `L_IS`.
        let trig = self.attitude_trig;
        let euler = self.euler_rates(&trig, &w_s);
        let rot: [[f64; 2]; 3] = std::array::from_fn(|i| {
            let y = self.rotational[i].step(&Vector1::new(euler[i]));
            [y[0], y[1]]
        });
        // Translational channel, with the attitude of the previous step.
        let a_i = Self::inertial_demand(&trig, &f_s);
        let mut translation: [[f64; 3]; 3] = std::array::from_fn(|i| {
            let y = self.translational[i].step(&Vector1::new(a_i[i]));
            [y[0], y[1], y[2]]
        });
        if let Some((params, axes)) = &mut self.dead_zone {
            for i in 0..3 {
                let s = axes[i].step(translation[i][2], params, self.dt_s);
                translation[i] = [s.position_m, s.velocity_mps, s.accel_mps2];
            }
        }
        let mut out = self.compose(translation, rot, tilt_rate);
        self.attitude_rad = Vector3::new(out.pose.roll_rad, out.pose.pitch_rad, out.pose.yaw_rad);
        // Those of the next step's attitude, handed on to the limiter with the pose.
        let kept = PoseTrig::of(&out.pose);
        self.attitude_trig = kept.trig();
        out.pose_trig = Some(kept);
        out
    }

    fn parameters(&self) -> serde_json::Value {
        let mut p = self.params;
        p.hp_order = Some(N as u8);
        serde_json::to_value(p).unwrap_or(serde_json::Value::Null)
    }
}

#[cfg(test)]
mod tests {
    use super::limited_tilt_step;

    #[test]
    fn tilt_target_is_finite_at_and_beyond_one_g() {
        use super::{Classical, STANDARD_GRAVITY_MPS2};
        let g = STANDARD_GRAVITY_MPS2;
        for (f_x, f_y) in [(g, 0.0), (-2.0 * g, 0.0), (2.0 * g, -0.0), (g, 1.0)] {
            let [roll, pitch] = Classical::<2>::tilt_target(f_x, f_y);
            assert!(roll.is_finite() && pitch.is_finite(), "{f_x}, {f_y}");
            assert!(pitch.abs() == std::f64::consts::FRAC_PI_2, "{pitch}");
            if f_y == 0.0 {
                assert_eq!(roll, 0.0);
            }
        }
    }

    /// Run the limiter to a step target at `rate_hz` for `t_end` s; returns the largest rate
    /// and acceleration and the final tilt and rate.
    fn run(rate_hz: f64, t_end: f64) -> (f64, f64, f64, f64) {
        let dt = 1.0 / rate_hz;
        let (rate_max, accel_max, target) = (0.05, 0.2, 0.1);
        let (mut tilt, mut rate) = (0.0, 0.0);
        let (mut peak_rate, mut peak_accel) = (0.0f64, 0.0f64);
        for _ in 0..(t_end * rate_hz).round() as usize {
            let (t, r) = limited_tilt_step(tilt, rate, target, rate_max, accel_max, dt);
            peak_accel = peak_accel.max(((r - rate) / dt).abs());
            peak_rate = peak_rate.max(r.abs());
            (tilt, rate) = (t, r);
        }
        (peak_rate, peak_accel, tilt, rate)
    }

    #[test]
    fn reaches_the_target_with_bounded_rate_and_acceleration_at_any_loop_rate() {
        for hz in [100.0, 1000.0, 10_000.0] {
            let (peak_rate, peak_accel, tilt, rate) = run(hz, 5.0);
            assert!(peak_rate <= 0.05 + 1e-12, "{hz} Hz: rate {peak_rate}");
            assert!(
                peak_accel <= 0.2 + 1e-9,
                "{hz} Hz: acceleration {peak_accel}"
            );
            assert!((tilt - 0.1).abs() < 1e-4, "{hz} Hz: tilt {tilt}");
            assert!(rate.abs() < 1e-3, "{hz} Hz: still moving at {rate}");
        }
        // Loop-rate independent: the same tilt after 1 s at 1 kHz and 10 kHz.
        let (_, _, a, _) = run(1000.0, 1.0);
        let (_, _, b, _) = run(10_000.0, 1.0);
        assert!((a - b).abs() < 1e-4, "{a} vs {b}");
    }

    #[test]
    fn a_pure_rate_clamp_would_jolt_and_this_one_does_not() {
        // The corner where the rate limit stops acting: a pure clamp changes the rate from
        // 0.05 rad/s to the target's own rate within one step; here it takes ≥ 0.25 s.
        let dt = 1e-3;
        let (mut tilt, mut rate) = (0.0, 0.05);
        let mut changes = Vec::new();
        for _ in 0..2000 {
            let (t, r) = limited_tilt_step(tilt, rate, 0.02, 0.05, 0.2, dt);
            changes.push((r - rate).abs());
            (tilt, rate) = (t, r);
        }
        assert!(changes.iter().all(|c| *c <= 0.2 * dt + 1e-12));
        assert!((tilt - 0.02).abs() < 1e-4);
    }
}
