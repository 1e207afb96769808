//! The LQR design of the optimal washout (seed `000_720a1c5cc89aa1fc.txt` §3, reference
//! sheet §3): per channel, the augmented system of vestibular error states, platform states
//! and the input model, its cost weights, the CARE solution ([`super::care`]) and the
//! resulting washout filter `W(s)` as a continuous state-space system. [`super::optimal`]
//! discretises and runs it.

use super::care::{self, CareSolution};
use super::optimal::{CoupledWeights, OptimalParams};
use super::vestibular::{CanalParams, OtolithParams, Siso, canal, otolith};
use crate::frames::STANDARD_GRAVITY_MPS2;
use nalgebra::DMatrix;
use serde::Serialize;
/// The LQR problem of one channel and its solution.
#[derive(Debug, Clone)]
pub struct ChannelDesign {
    /// Channel name (`longitudinal (surge + pitch)`, `lateral (sway + roll)`, `heave`, `yaw`).
    pub name: &'static str,
    /// The parameter-file weights of this channel (`optimal.surge.q_force = 1, …`).
    pub weights: String,
    /// System matrix A of the augmented state `x = [x_e, x_d, x_n]` (sensation error,
    /// platform, input model).
    pub a: DMatrix<f64>,
    /// Control matrix B (control δ).
    pub b: DMatrix<f64>,
    /// State weight `Q = diag(C_vᵀ Q_e C_v, R_d, 0)`.
    pub q: DMatrix<f64>,
    /// Control weight R (diagonal).
    pub r: DMatrix<f64>,
    /// Cross weight N; `None`: zero.
    pub n: Option<DMatrix<f64>>,
    /// The CARE solution P and the gain K.
    pub solution: CareSolution,
    /// Eigenvalues of the closed loop `A − BK` as (real, imaginary) (rad/s).
    pub closed_loop_eigenvalues: Vec<(f64, f64)>,
    /// The washout filter `W(s)`: input `u` (aircraft motion), output
    /// `[platform states selected by the channel…, δ…]`. State matrix `A_z − B_z K_z`.
    pub filter_a: DMatrix<f64>,
    /// Input matrix of `W(s)`: `H − B_z K_n`.
    pub filter_b: DMatrix<f64>,
    /// Output matrix of `W(s)`: selected platform states, then `−K_z`.
    pub filter_c: DMatrix<f64>,
    /// Feedthrough of `W(s)`: zero rows, then `−K_n`.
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cueing::vestibular::OtolithParams;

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

    #[test]
    fn unpenalised_modes_name_the_weights() {
        let mut p = OptimalParams::default();
        p.surge.q_force = 0.0;
        p.surge.rd_angle = 0.0;
        let e = design(&p).unwrap_err();
        let text = e.to_string();
        assert!(matches!(e, DesignError::Riccati { .. }), "{text}");
        assert!(
            text.contains("optimal.surge.q_force = 0")
                && text.contains("optimal.surge.rd_angle = 0"),
            "{text}"
        );
    }
}
