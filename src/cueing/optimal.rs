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

use super::care::{self, CareSolution};
use super::linear::{Continuous, Discrete};
use super::vestibular::{CanalParams, OtolithParams, Siso, canal, otolith};
use super::{
    ChannelSignals, CueOutput, CueingAlgorithm, MotionSample, scale_rates, scale_specific_force,
};
use crate::config::Checker;
use crate::error::InputError;
use crate::frames::{Pose, STANDARD_GRAVITY_MPS2};
use nalgebra::{DMatrix, SMatrix, SVector, Vector1, Vector2};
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
    pub rd_position: f64,
    pub rd_velocity: f64,
    pub rd_angle: f64,
    /// R on the platform acceleration ((m/s²)⁻²) and angular rate ((rad/s)⁻²) commands.
    pub r_accel: f64,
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
    pub q_force: f64,
    pub rd_position_integral: f64,
    pub rd_position: f64,
    pub rd_velocity: f64,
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
    pub q_rate: f64,
    pub rd_angle_integral: f64,
    pub rd_angle: f64,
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
    pub scale: f64,
    pub rotational_scale: f64,
    pub specific_force_limit_mps2: f64,
    pub angular_rate_limit_radps: f64,
    /// Break frequency γ of the first-order input (aircraft motion) model (rad/s).
    pub input_bandwidth_radps: f64,
    pub otolith: OtolithParams,
    pub canal_roll: CanalParams,
    pub canal_pitch: CanalParams,
    pub canal_yaw: CanalParams,
    pub surge: CoupledWeights,
    pub sway: CoupledWeights,
    pub heave: HeaveWeights,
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
    pub fn validate(&self, c: &Checker, prefix: &str) -> Result<(), InputError> {
        let p = |k: &str| format!("{prefix}{k}");
        super::validate_scaling(
            c,
            prefix,
            self.scale,
            self.rotational_scale,
            self.specific_force_limit_mps2,
            self.angular_rate_limit_radps,
        )?;
        c.range(
            &p("input_bandwidth_radps"),
            self.input_bandwidth_radps,
            1e-3,
            100.0,
        )?;
        let o = &self.otolith;
        c.range(&p("otolith.gain"), o.gain, 1e-3, 100.0)?;
        for (k, v) in [
            ("tau_a_s", o.tau_a_s),
            ("tau_l_s", o.tau_l_s),
            ("tau_s_s", o.tau_s_s),
        ] {
            c.range(&p(&format!("otolith.{k}")), v, 1e-3, 1000.0)?;
        }
        for (name, cp) in [
            ("canal_roll", &self.canal_roll),
            ("canal_pitch", &self.canal_pitch),
            ("canal_yaw", &self.canal_yaw),
        ] {
            for (k, v) in [
                ("tau_l_s", cp.tau_l_s),
                ("tau_s_s", cp.tau_s_s),
                ("tau_a_s", cp.tau_a_s),
            ] {
                c.range(&p(&format!("{name}.{k}")), v, 1e-3, 1000.0)?;
            }
        }
        for (name, w) in [("surge", &self.surge), ("sway", &self.sway)] {
            for (k, v, min) in [
                ("q_force", w.q_force, 0.0),
                ("q_rate", w.q_rate, 0.0),
                ("rd_position_integral", w.rd_position_integral, 1e-9),
                ("rd_position", w.rd_position, 0.0),
                ("rd_velocity", w.rd_velocity, 0.0),
                ("rd_angle", w.rd_angle, 0.0),
                ("r_accel", w.r_accel, 1e-9),
                ("r_rate", w.r_rate, 1e-9),
            ] {
                c.range(&p(&format!("{name}.{k}")), v, min, 1e9)?;
            }
        }
        let h = &self.heave;
        for (k, v, min) in [
            ("q_force", h.q_force, 0.0),
            ("rd_position_integral", h.rd_position_integral, 1e-9),
            ("rd_position", h.rd_position, 0.0),
            ("rd_velocity", h.rd_velocity, 0.0),
            ("r_accel", h.r_accel, 1e-9),
        ] {
            c.range(&p(&format!("heave.{k}")), v, min, 1e9)?;
        }
        let y = &self.yaw;
        for (k, v, min) in [
            ("q_rate", y.q_rate, 0.0),
            ("rd_angle_integral", y.rd_angle_integral, 1e-9),
            ("rd_angle", y.rd_angle, 0.0),
            ("r_rate", y.r_rate, 1e-9),
        ] {
            c.range(&p(&format!("yaw.{k}")), v, min, 1e9)?;
        }
        Ok(())
    }
}

/// The LQR problem of one channel and its solution.
#[derive(Debug, Clone)]
pub struct ChannelDesign {
    pub name: &'static str,
    /// The parameter-file weights of this channel (`optimal.surge.q_force = 1, …`).
    pub weights: String,
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub q: DMatrix<f64>,
    pub r: DMatrix<f64>,
    pub n: Option<DMatrix<f64>>,
    pub solution: CareSolution,
    pub closed_loop_eigenvalues: Vec<(f64, f64)>,
    /// The washout filter `W(s)`: input `u` (aircraft motion), output
    /// `[platform states selected by the channel…, δ…]`.
    pub filter_a: DMatrix<f64>,
    pub filter_b: DMatrix<f64>,
    pub filter_c: DMatrix<f64>,
    pub filter_d: DMatrix<f64>,
}

/// Block-diagonal stack of SISO vestibular models.
fn stack(models: &[Siso]) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let n: usize = models.iter().map(|m| m.order()).sum();
    let k = models.len();
    let (mut a, mut b, mut c) = (
        DMatrix::zeros(n, n),
        DMatrix::zeros(n, k),
        DMatrix::zeros(k, n),
    );
    let mut off = 0;
    for (i, m) in models.iter().enumerate() {
        let o = m.order();
        a.view_mut((off, off), (o, o)).copy_from(&m.a);
        b.view_mut((off, i), (o, 1)).copy_from(&m.b);
        c.view_mut((i, off), (1, o)).copy_from(&m.c);
        off += o;
    }
    (a, b, c)
}

/// A channel's structure before weighting.
struct ChannelSpec {
    name: &'static str,
    /// The parameter-file weights of this channel, for messages (`surge.q_force = 1, …`).
    weights: String,
    vestibular: Vec<Siso>,
    /// Platform kinematics ẋ_d = A_d x_d + B_d δ.
    a_d: DMatrix<f64>,
    b_d: DMatrix<f64>,
    /// Felt input u_s = C_d x_d + D_d δ.
    c_d: DMatrix<f64>,
    d_d: DMatrix<f64>,
    q_e: Vec<f64>,
    r_d: Vec<f64>,
    r: Vec<f64>,
    gamma: f64,
    /// Indices into x_d reported as filter outputs (before the δ outputs).
    outputs: Vec<usize>,
}

fn design_channel(spec: ChannelSpec) -> Result<ChannelDesign, DesignError> {
    let (a_v, b_v, c_v) = stack(&spec.vestibular);
    let ne = a_v.nrows();
    let nd = spec.a_d.nrows();
    let nu = b_v.ncols();
    let nz = ne + nd;
    let n = nz + nu;
    let m = spec.b_d.ncols();
    let mut a = DMatrix::zeros(n, n);
    a.view_mut((0, 0), (ne, ne)).copy_from(&a_v);
    a.view_mut((0, ne), (ne, nd))
        .copy_from(&(-&b_v * &spec.c_d));
    a.view_mut((0, nz), (ne, nu)).copy_from(&b_v);
    a.view_mut((ne, ne), (nd, nd)).copy_from(&spec.a_d);
    for i in 0..nu {
        a[(nz + i, nz + i)] = -spec.gamma;
    }
    let mut b = DMatrix::zeros(n, m);
    b.view_mut((0, 0), (ne, m)).copy_from(&(-&b_v * &spec.d_d));
    b.view_mut((ne, 0), (nd, m)).copy_from(&spec.b_d);
    let mut q = DMatrix::zeros(n, n);
    let qe = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(spec.q_e.clone()));
    q.view_mut((0, 0), (ne, ne))
        .copy_from(&(c_v.transpose() * qe * &c_v));
    for (i, w) in spec.r_d.iter().enumerate() {
        q[(ne + i, ne + i)] = *w;
    }
    let r = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(spec.r.clone()));
    let solution = care::solve(&a, &b, &q, &r, None).map_err(|cause| DesignError::Riccati {
        channel: spec.name,
        weights: spec.weights.clone(),
        cause,
    })?;
    let k = &solution.k;
    let closed = &a - &b * k;
    let closed_loop_eigenvalues = closed
        .complex_eigenvalues()
        .iter()
        .map(|c| (c.re, c.im))
        .collect();
    let k_z = k.columns(0, nz).into_owned();
    let k_n = k.columns(nz, nu).into_owned();
    let a_z = a.view((0, 0), (nz, nz)).into_owned();
    let b_z = b.rows(0, nz).into_owned();
    let h = a.view((0, nz), (nz, nu)).into_owned();
    let filter_a = &a_z - &b_z * &k_z;
    let filter_b = &h - &b_z * &k_n;
    let no = spec.outputs.len() + m;
    let mut filter_c = DMatrix::zeros(no, nz);
    let mut filter_d = DMatrix::zeros(no, nu);
    for (row, idx) in spec.outputs.iter().enumerate() {
        filter_c[(row, ne + idx)] = 1.0;
    }
    filter_c
        .view_mut((spec.outputs.len(), 0), (m, nz))
        .copy_from(&(-&k_z));
    filter_d
        .view_mut((spec.outputs.len(), 0), (m, nu))
        .copy_from(&(-&k_n));
    Ok(ChannelDesign {
        name: spec.name,
        weights: spec.weights,
        a,
        b,
        q,
        r,
        n: None,
        solution,
        closed_loop_eigenvalues,
        filter_a,
        filter_b,
        filter_c,
        filter_d,
    })
}

/// Coupled translation + rotation: x_d = [∫x, x, ẋ, angle], δ = [ẍ, angle rate],
/// u_s = [ẍ + g_sign·g·angle, angle rate]. Outputs [x, angle, ẍ, angle rate].
fn coupled_spec(
    name: &'static str,
    oto: &OtolithParams,
    scc: &CanalParams,
    w: &CoupledWeights,
    gravity_sign: f64,
    gamma: f64,
) -> ChannelSpec {
    let mut a_d = DMatrix::zeros(4, 4);
    a_d[(0, 1)] = 1.0;
    a_d[(1, 2)] = 1.0;
    let mut b_d = DMatrix::zeros(4, 2);
    b_d[(2, 0)] = 1.0;
    b_d[(3, 1)] = 1.0;
    let mut c_d = DMatrix::zeros(2, 4);
    c_d[(0, 3)] = gravity_sign * STANDARD_GRAVITY_MPS2;
    ChannelSpec {
        name,
        weights: String::new(),
        vestibular: vec![otolith(oto), canal(scc)],
        a_d,
        b_d,
        c_d,
        d_d: DMatrix::identity(2, 2),
        q_e: vec![w.q_force, w.q_rate],
        r_d: vec![
            w.rd_position_integral,
            w.rd_position,
            w.rd_velocity,
            w.rd_angle,
        ],
        r: vec![w.r_accel, w.r_rate],
        gamma,
        outputs: vec![1, 3],
    }
}

/// Single-axis channel with x_d = [∫x, x, ẋ] (heave) or [∫ψ, ψ] (yaw); δ the highest
/// derivative; u_s = δ. Outputs [x, δ].
fn single_spec(
    name: &'static str,
    model: Siso,
    q_e: f64,
    r_d: Vec<f64>,
    r: f64,
    gamma: f64,
) -> ChannelSpec {
    let nd = r_d.len();
    let mut a_d = DMatrix::zeros(nd, nd);
    for i in 0..nd - 1 {
        a_d[(i, i + 1)] = 1.0;
    }
    let mut b_d = DMatrix::zeros(nd, 1);
    b_d[nd - 1] = 1.0;
    ChannelSpec {
        name,
        weights: String::new(),
        vestibular: vec![model],
        a_d,
        b_d,
        c_d: DMatrix::zeros(1, nd),
        d_d: DMatrix::identity(1, 1),
        q_e: vec![q_e],
        r_d,
        r: vec![r],
        gamma,
        outputs: vec![1],
    }
}

/// Design all four channels: longitudinal, lateral, heave, yaw.
pub fn design(p: &OptimalParams) -> Result<Vec<ChannelDesign>, DesignError> {
    let g = p.input_bandwidth_radps;
    let h = &p.heave;
    let y = &p.yaw;
    let named = |mut spec: ChannelSpec, weights: String| {
        spec.weights = weights;
        spec
    };
    Ok(vec![
        design_channel(named(
            coupled_spec(
                "longitudinal (surge + pitch)",
                &p.otolith,
                &p.canal_pitch,
                &p.surge,
                1.0,
                g,
            ),
            weights_text("surge", &p.surge),
        ))?,
        design_channel(named(
            coupled_spec(
                "lateral (sway + roll)",
                &p.otolith,
                &p.canal_roll,
                &p.sway,
                -1.0,
                g,
            ),
            weights_text("sway", &p.sway),
        ))?,
        design_channel(named(
            single_spec(
                "heave",
                otolith(&p.otolith),
                h.q_force,
                vec![h.rd_position_integral, h.rd_position, h.rd_velocity],
                h.r_accel,
                g,
            ),
            weights_text("heave", h),
        ))?,
        design_channel(named(
            single_spec(
                "yaw",
                canal(&p.canal_yaw),
                y.q_rate,
                vec![y.rd_angle_integral, y.rd_angle],
                y.r_rate,
                g,
            ),
            weights_text("yaw", y),
        ))?,
    ])
}

/// `table.key = value, …` of a weights table, as a parameter file names them.
fn weights_text(table: &str, weights: &impl Serialize) -> String {
    let value = serde_json::to_value(weights).unwrap_or_default();
    let Some(map) = value.as_object() else {
        return String::new();
    };
    map.iter()
        .map(|(k, v)| format!("optimal.{table}.{k} = {v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Why the optimal algorithm cannot be designed from its parameters.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DesignError {
    /// The channel's Riccati equation has no stabilising solution for these weights.
    #[error("{channel} channel cannot be designed with {weights}: {cause}")]
    Riccati {
        /// Channel name.
        channel: &'static str,
        /// The channel's weights.
        weights: String,
        /// The solver's reason.
        cause: care::CareError,
    },
    /// The Riccati solution is not accurate enough.
    #[error("{channel} channel with {weights}: Riccati residual {residual:e} is above 1e-9")]
    Residual {
        /// Channel name.
        channel: &'static str,
        /// The channel's weights.
        weights: String,
        /// Relative residual.
        residual: f64,
    },
    /// The closed loop is not stable.
    #[error("{channel} channel with {weights}: the closed loop is not stable")]
    Unstable {
        /// Channel name.
        channel: &'static str,
        /// The channel's weights.
        weights: String,
    },
    /// The washout filter cannot be discretised at this step.
    #[error("{channel} channel: the washout filter cannot be discretised at this step")]
    Discretise {
        /// Channel name.
        channel: &'static str,
    },
    /// A filter of unexpected size (a bug).
    #[error("{channel} channel: unexpected filter size")]
    FilterSize {
        /// Channel name.
        channel: &'static str,
    },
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference sheet §3.3 test vector: otolith, states [x_e1, x_e2, ∫x, x, ẋ, x_n],
    /// control = platform acceleration, γ = 1, Q_e = 1, R_d = diag(0.01, 1, 1), R = 0.1 →
    /// K = [−1.20445, −0.22013, 0.31623, 3.61076, 4.80288, 0.59653] (x_e in the sheet's
    /// realisation, whose state order is the reverse of ours).
    #[test]
    fn reference_lqr_gains() {
        let spec = single_spec(
            "test",
            otolith(&OtolithParams::default()),
            1.0,
            vec![0.01, 1.0, 1.0],
            0.1,
            1.0,
        );
        let d = design_channel(spec).unwrap();
        let k = &d.solution.k;
        let expected = [-0.22013, -1.20445, 0.31623, 3.61076, 4.80288, 0.59653];
        for (i, e) in expected.iter().enumerate() {
            assert!((k[i] - e).abs() < 2e-5, "K[{i}] = {} vs {e}", k[i]);
        }
        assert!(d.solution.relative_residual < 1e-9);
        assert!((k[2] - (0.01f64 / 0.1).sqrt()).abs() < 1e-9);
    }

    #[test]
    fn default_design_residuals_and_stability() {
        let designs = design(&OptimalParams::default()).unwrap();
        assert_eq!(designs.len(), 4);
        for d in designs {
            assert!(
                d.solution.relative_residual < 1e-9,
                "{}: {}",
                d.name,
                d.solution.relative_residual
            );
            assert!(
                d.closed_loop_eigenvalues.iter().all(|e| e.0 < 0.0),
                "{}",
                d.name
            );
        }
    }
}
