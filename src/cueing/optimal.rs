//! Optimal-control washout (Sivan, Ish-Shalom & Huang; Reid & Nahon form), seed
//! `000_720a1c5cc89aa1fc.txt` §3 and reference sheet §3.
//!
//! Per channel: vestibular models (otolith for specific force, canals for rate), the
//! sensation-error states `ẋ_e = A_v x_e + B_v (u − u_s)`, `e = C_v x_e`; platform states
//! `x_d` driven by the control `δ` (platform acceleration, tilt/rotation rate), with the
//! simulator's felt input `u_s = C_d x_d + D_d δ` (`f_s ≈ ẍ + g θ` linearised); the input
//! model `ẋ_n = −γ x_n + w`, `u = x_n`. Cost `J = ∫ eᵀQe + x_dᵀR_d x_d + δᵀRδ dt`;
//! `δ = −K x` from the CARE ([`super::care`]); the washout filter is
//! `W(s) = −K_z (sI − A_z + B_z K_z)⁻¹ (H − B_z K_n) − K_n`, run as a discrete state-space
//! system whose state holds the platform states, so the pose is read off the state.
//!
//! Channels: longitudinal (surge + pitch, coupled through tilt), lateral (sway + roll),
//! heave, yaw. Each translational channel carries `∫x` as a state: a stable closed loop then
//! forces the displacement to zero for any sustained input (`W(0)` washes out).

use super::linear::{Continuous, Discrete};
pub use super::optimal_design::{ChannelDesign, DesignError, design};
use super::vestibular::{CanalParams, OtolithParams};
use super::{
    ChannelSignals, CueOutput, CueingAlgorithm, MotionSample, scale_rates, scale_specific_force,
};
use crate::config::Checker;
use crate::error::InputError;
use crate::frames::{Pose, STANDARD_GRAVITY_MPS2};
use nalgebra::{SMatrix, SVector, Vector1, Vector2};
use serde::{Deserialize, Serialize};

/// Weights of a coupled translation + rotation channel (surge/pitch or sway/roll).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CoupledWeights {
    /// Q on the perceived specific-force error ((m/s²)⁻²).
    pub q_force: f64,
    /// Q on the perceived angular-rate error ((rad/s)⁻²).
    pub q_rate: f64,
    /// R_d on ∫x (m·s)⁻², x (m⁻²), ẋ ((m/s)⁻²), tilt angle (rad⁻²).
    pub rd_position_integral: f64,
    /// R_d on the platform displacement x (m⁻²).
    pub rd_position: f64,
    /// R_d on the platform velocity ẋ ((m/s)⁻²).
    pub rd_velocity: f64,
    /// R_d on the platform tilt angle (rad⁻²).
    pub rd_angle: f64,
    /// R on the platform acceleration ((m/s²)⁻²) and angular rate ((rad/s)⁻²) commands.
    pub r_accel: f64,
    /// R on the platform angular-rate command ((rad/s)⁻²).
    pub r_rate: f64,
}

impl Default for CoupledWeights {
    fn default() -> Self {
        CoupledWeights {
            q_force: 1.0,
            q_rate: 10.0,
            rd_position_integral: 0.5,
            rd_position: 10.0,
            rd_velocity: 1.0,
            rd_angle: 0.1,
            r_accel: 0.1,
            r_rate: 10.0,
        }
    }
}

/// Weights of the heave channel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HeaveWeights {
    /// Q on the perceived vertical specific-force error ((m/s²)⁻²).
    pub q_force: f64,
    /// R_d on the heave displacement integral ∫z ((m·s)⁻²).
    pub rd_position_integral: f64,
    /// R_d on the heave displacement z (m⁻²).
    pub rd_position: f64,
    /// R_d on the heave velocity ż ((m/s)⁻²).
    pub rd_velocity: f64,
    /// R on the heave acceleration command z̈ ((m/s²)⁻²).
    pub r_accel: f64,
}

impl Default for HeaveWeights {
    fn default() -> Self {
        HeaveWeights {
            q_force: 1.0,
            rd_position_integral: 0.5,
            rd_position: 10.0,
            rd_velocity: 1.0,
            r_accel: 0.1,
        }
    }
}

/// Weights of the yaw channel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct YawWeights {
    /// Q on the perceived yaw-rate error ((rad/s)⁻²).
    pub q_rate: f64,
    /// R_d on the yaw angle integral ∫ψ ((rad·s)⁻²).
    pub rd_angle_integral: f64,
    /// R_d on the yaw angle ψ (rad⁻²).
    pub rd_angle: f64,
    /// R on the yaw-rate command ψ̇ ((rad/s)⁻²).
    pub r_rate: f64,
}

impl Default for YawWeights {
    fn default() -> Self {
        YawWeights {
            q_rate: 10.0,
            rd_angle_integral: 0.5,
            rd_angle: 5.0,
            r_rate: 0.5,
        }
    }
}

/// Parameters of the optimal algorithm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OptimalParams {
    /// Scale of the specific force's departure from 1 g.
    pub scale: f64,
    /// Scale of the body rates.
    pub rotational_scale: f64,
    /// Limit of the scaled specific-force departure, per axis (m/s²).
    pub specific_force_limit_mps2: f64,
    /// Limit of the scaled body rates, per axis (rad/s).
    pub angular_rate_limit_radps: f64,
    /// Break frequency γ of the first-order input (aircraft motion) model (rad/s).
    pub input_bandwidth_radps: f64,
    /// Otolith model, shared by the surge, sway and heave channels.
    pub otolith: OtolithParams,
    /// Semicircular-canal model of the roll axis.
    pub canal_roll: CanalParams,
    /// Semicircular-canal model of the pitch axis.
    pub canal_pitch: CanalParams,
    /// Semicircular-canal model of the yaw axis.
    pub canal_yaw: CanalParams,
    /// Weights of the longitudinal channel (surge + pitch).
    pub surge: CoupledWeights,
    /// Weights of the lateral channel (sway + roll).
    pub sway: CoupledWeights,
    /// Weights of the heave channel.
    pub heave: HeaveWeights,
    /// Weights of the yaw channel.
    pub yaw: YawWeights,
}

impl Default for OptimalParams {
    fn default() -> Self {
        OptimalParams {
            scale: 0.5,
            rotational_scale: 0.5,
            specific_force_limit_mps2: 10.0,
            angular_rate_limit_radps: 34.4f64.to_radians(),
            input_bandwidth_radps: 1.0,
            otolith: OtolithParams::default(),
            canal_roll: CanalParams::ROLL,
            canal_pitch: CanalParams::PITCH,
            canal_yaw: CanalParams::YAW,
            surge: CoupledWeights::default(),
            sway: CoupledWeights::default(),
            heave: HeaveWeights::default(),
            yaw: YawWeights::default(),
        }
    }
}

impl OptimalParams {
    /// Check every value; `prefix` is the TOML table these came from (for error places).
    pub fn validate(&self, c: &Checker, prefix: &str) -> Result<(), InputError> {
        super::param_table::check_all(&super::param_table::optimal(), self, c, prefix)
    }
}

fn to_fixed<const N: usize, const M: usize, const P: usize>(
    d: &ChannelDesign,
    dt_s: f64,
) -> Result<Discrete<N, M, P>, DesignError> {
    let ok = d.filter_a.shape() == (N, N)
        && d.filter_b.shape() == (N, M)
        && d.filter_c.shape() == (P, N);
    if !ok {
        return Err(DesignError::FilterSize { channel: d.name });
    }
    let cont = Continuous {
        a: SMatrix::<f64, N, N>::from_fn(|i, j| d.filter_a[(i, j)]),
        b: SMatrix::<f64, N, M>::from_fn(|i, j| d.filter_b[(i, j)]),
        c: SMatrix::<f64, P, N>::from_fn(|i, j| d.filter_c[(i, j)]),
        d: SMatrix::<f64, P, M>::from_fn(|i, j| d.filter_d[(i, j)]),
    };
    Discrete::new(cont, dt_s).ok_or(DesignError::Discretise { channel: d.name })
}

/// The optimal algorithm: four discrete filters designed from the parameters.
#[derive(Debug, Clone)]
pub struct Optimal {
    params: OptimalParams,
    longitudinal: Discrete<9, 2, 4>,
    lateral: Discrete<9, 2, 4>,
    heave: Discrete<5, 1, 2>,
    yaw: Discrete<5, 1, 2>,
    worst_residual: f64,
}

impl Optimal {
    /// Design the four channels (LQR) and discretise their washout filters for the step
    /// `dt_s` (s); fails when a channel has no accurate, stabilising solution.
    pub fn new(params: OptimalParams, dt_s: f64) -> Result<Self, DesignError> {
        let designs = design(&params)?;
        let worst_residual = designs
            .iter()
            .map(|d| d.solution.relative_residual)
            .fold(0.0, f64::max);
        for d in &designs {
            if d.solution.relative_residual > 1e-9 {
                return Err(DesignError::Residual {
                    channel: d.name,
                    weights: d.weights.clone(),
                    residual: d.solution.relative_residual,
                });
            }
            if d.closed_loop_eigenvalues.iter().any(|e| e.0 >= 0.0) {
                return Err(DesignError::Unstable {
                    channel: d.name,
                    weights: d.weights.clone(),
                });
            }
        }
        Ok(Optimal {
            params,
            longitudinal: to_fixed(&designs[0], dt_s)?,
            lateral: to_fixed(&designs[1], dt_s)?,
            heave: to_fixed(&designs[2], dt_s)?,
            yaw: to_fixed(&designs[3], dt_s)?,
            worst_residual,
        })
    }

    /// Largest relative CARE residual over the four channels.
    pub fn worst_residual(&self) -> f64 {
        self.worst_residual
    }

    fn inputs(
        &self,
        input: &MotionSample,
    ) -> (Vector2<f64>, Vector2<f64>, Vector1<f64>, Vector1<f64>) {
        let p = &self.params;
        let f = scale_specific_force(
            &input.specific_force_mps2,
            p.scale,
            p.specific_force_limit_mps2,
        );
        let w = scale_rates(
            &input.rates_radps,
            p.rotational_scale,
            p.angular_rate_limit_radps,
        );
        (
            Vector2::new(f.x, w.y),
            Vector2::new(f.y, w.x),
            Vector1::new(f.z + STANDARD_GRAVITY_MPS2),
            Vector1::new(w.z),
        )
    }

    fn compose(
        lon: SVector<f64, 4>,
        lat: SVector<f64, 4>,
        heave: SVector<f64, 2>,
        yaw: SVector<f64, 2>,
    ) -> CueOutput {
        CueOutput {
            pose: Pose {
                x_m: lon[0],
                y_m: lat[0],
                z_m: heave[0],
                roll_rad: lat[1],
                pitch_rad: lon[1],
                yaw_rad: yaw[0],
            },
            channels: ChannelSignals {
                hp_accel_mps2: [lon[2], lat[2], heave[1]],
                tilt_rad: [lat[1], lon[1]],
                tilt_rate_radps: [lat[3], lon[3]],
                hp_rate_radps: [lat[3], lon[3], yaw[1]],
            },
            pose_trig: None,
        }
    }
}

impl CueingAlgorithm for Optimal {
    fn reset(&mut self, input: &MotionSample) -> CueOutput {
        let (lon, lat, heave, yaw) = self.inputs(input);
        Self::compose(
            self.longitudinal.reset_steady(&lon),
            self.lateral.reset_steady(&lat),
            self.heave.reset_steady(&heave),
            self.yaw.reset_steady(&yaw),
        )
    }

    fn step(&mut self, input: &MotionSample) -> CueOutput {
        let (lon, lat, heave, yaw) = self.inputs(input);
        Self::compose(
            self.longitudinal.step(&lon),
            self.lateral.step(&lat),
            self.heave.step(&heave),
            self.yaw.step(&yaw),
        )
    }

    fn parameters(&self) -> serde_json::Value {
        serde_json::to_value(self.params).unwrap_or(serde_json::Value::Null)
    }
}
