//! Prediction model of one MPC channel: the platform's degrees of freedom as integrators,
//! the gravity-tilt contribution to the felt specific force, and the vestibular models
//! acting on the difference between the aircraft's and the platform's motion, so that the
//! outputs the cost weighs are *perceived* errors.
//!
//! Continuous model `ż = A z + B u + E r`:
//! - `u` are the controls (platform accelerations and angular rates), `r` the reference
//!   (aircraft specific-force departure from 1 g and body rate, scaled);
//! - the felt specific force is linearised (small angles, head offset included):
//!   surge `f_x = ẍ_h + g(θ_t + θ_r)`, sway `f_y = ÿ_h − g(φ_t + φ_r)`, heave `f_z + g = z̈`,
//!   and the felt rate is the sum of the angular-rate controls;
//! - the vestibular error states `ż_e = A_v z_e + B_v (r − felt)` give the perceived error
//!   `e = C_v z_e` (otolith `K(τ_A s + 1)/((τ_L s + 1)(τ_S s + 1))`, canal
//!   `T_L T_a s²/((T_L s + 1)(T_S s + 1)(T_a s + 1))`, reference sheet §4), which is exactly the
//!   aircraft's perceived signal minus the platform's because the models are linear.
//!
//! Translations are modelled at the pilot's head (`x_h`): the pose then holds
//! `x = x_h − r_z θ`, `y = y_h + r_z φ` with `r_z` the head's cab-frame z (negative, above
//! the cab origin), so a pitch about the cab origin is not felt as a surge the model does
//! not know about.

use crate::cueing::vestibular::{CanalParams, OtolithParams, Siso, canal, otolith};
use crate::frames::STANDARD_GRAVITY_MPS2;
use nalgebra::{DMatrix, DVector};

/// Which channel a model is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum ChannelKind {
    /// Surge + pitch: states `[x_h, ẋ_h, θ_t, θ_r, otolith(2), canal(3)]`, controls
    /// `[ẍ_h, θ̇_t, θ̇_r]`, reference `[f_x, q]`.
    Surge,
    /// Sway + roll: states `[y_h, ẏ_h, φ_t, φ_r, otolith(2), canal(3)]`, controls
    /// `[ÿ_h, φ̇_t, φ̇_r]`, reference `[f_y, p]`.
    Sway,
    /// Heave: states `[z, ż, otolith(2)]`, control `[z̈]`, reference `[f_z + g]`.
    Heave,
    /// Yaw: states `[ψ, canal(3)]`, control `[ψ̇]`, reference `[r]`.
    Yaw,
}

/// One bounded linear combination of the state, `|c·z| ≤ bound`.
#[derive(Debug, Clone, PartialEq)]
pub struct StateBound {
    /// What it is (for reports).
    pub name: &'static str,
    /// Row `c` (1×n_z).
    pub row: DVector<f64>,
    /// Bound in the unit of `c·z` (m, m/s or rad).
    pub bound: f64,
}

/// The continuous model of a channel and what the cost and the constraints read from it.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelModel {
    /// Which channel.
    pub kind: ChannelKind,
    /// State matrix A (n_z × n_z).
    pub a: DMatrix<f64>,
    /// Control matrix B (n_z × n_u).
    pub b: DMatrix<f64>,
    /// Reference matrix E (n_z × n_r).
    pub e: DMatrix<f64>,
    /// Cost outputs `y = C_y z` (n_y × n_z): perceived errors first, then the pull-back terms.
    pub cost_c: DMatrix<f64>,
    /// Weight per cost output, per second of horizon (unit⁻² s⁻¹).
    pub cost_w: DVector<f64>,
    /// Weight per control on its magnitude (unit⁻² s⁻¹).
    pub control_w: DVector<f64>,
    /// Weight per control on its rate of change (`(Δu/Δt)²`, (unit/s)⁻² s⁻¹).
    pub control_rate_w: DVector<f64>,
    /// Bound per control (|u_i| ≤ u_max_i).
    pub control_max: DVector<f64>,
    /// Bounded state combinations (workspace, velocity, angle).
    pub state_bounds: Vec<StateBound>,
    /// Rows reading the pose components this channel drives (`[x, θ]`, `[y, φ]`, `[z]`,
    /// `[ψ]`), with the pose index (0 x … 5 yaw) of each.
    pub pose_rows: Vec<(usize, DVector<f64>)>,
    /// Index of the first vestibular state and the two vestibular systems' orders
    /// (force, rate), with the reference index each one filters.
    pub vestibular: Vec<(usize, Siso, usize)>,
}

/// Weights and limits a channel is built from (SI units; weights per second of horizon).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelSpec {
    /// Q on the perceived specific-force error ((m/s²)⁻² s⁻¹).
    pub q_force: f64,
    /// Q on the perceived angular-rate error ((rad/s)⁻² s⁻¹).
    pub q_rate: f64,
    /// Pull back on the pose translation (m⁻² s⁻¹).
    pub w_position: f64,
    /// Pull back on the translational velocity ((m/s)⁻² s⁻¹).
    pub w_velocity: f64,
    /// Pull back on the tilt angle (rad⁻² s⁻¹).
    pub w_tilt: f64,
    /// Pull back on the rotational-cue angle (rad⁻² s⁻¹).
    pub w_angle: f64,
    /// Effort on the translational acceleration ((m/s²)⁻² s⁻¹).
    pub r_accel: f64,
    /// Effort on the angular rates ((rad/s)⁻² s⁻¹).
    pub r_rate: f64,
    /// Effort on the jerk `Δa/Δt` ((m/s³)⁻² s⁻¹).
    pub r_jerk: f64,
    /// Effort on the angular acceleration `Δω/Δt` ((rad/s²)⁻² s⁻¹).
    pub r_angular_accel: f64,
    /// Translation bound of the pose (m).
    pub position_max_m: f64,
    /// Angle bound of the pose (rad).
    pub angle_max_rad: f64,
    /// Translational velocity bound (m/s).
    pub velocity_max_mps: f64,
    /// Translational acceleration bound (m/s²).
    pub accel_max_mps2: f64,
    /// Tilt-rate bound (rad/s), at or below the perception threshold.
    pub tilt_rate_max_radps: f64,
    /// Rotational-cue rate bound (rad/s).
    pub rate_max_radps: f64,
    /// Head position in cab axes, z component (m, negative above the cab origin).
    pub head_z_m: f64,
}

fn place(m: &mut DMatrix<f64>, r0: usize, c0: usize, block: &DMatrix<f64>) {
    m.view_mut((r0, c0), block.shape()).copy_from(block);
}

fn unit(n: usize, i: usize) -> DVector<f64> {
    let mut v = DVector::zeros(n);
    v[i] = 1.0;
    v
}

impl ChannelModel {
    /// Build the model of `kind` from its weights and limits and the vestibular models.
    pub fn new(
        kind: ChannelKind,
        s: &ChannelSpec,
        oto: &OtolithParams,
        canal_params: &CanalParams,
    ) -> ChannelModel {
        let g = STANDARD_GRAVITY_MPS2;
        let o = otolith(oto);
        let c = canal(canal_params);
        match kind {
            ChannelKind::Surge | ChannelKind::Sway => {
                // Gravity sign σ (f_x = a + gθ, f_y = a − gφ) and pose lever arm.
                let (sigma, lever, pose_t, pose_r) = if kind == ChannelKind::Surge {
                    (1.0, -s.head_z_m, 0, 4)
                } else {
                    (-1.0, s.head_z_m, 1, 3)
                };
                let n = 9;
                let mut a = DMatrix::zeros(n, n);
                let mut b = DMatrix::zeros(n, 3);
                let mut e = DMatrix::zeros(n, 2);
                a[(0, 1)] = 1.0;
                b[(1, 0)] = 1.0;
                b[(2, 1)] = 1.0;
                b[(3, 2)] = 1.0;
                // Otolith on f_ref − (a + σ g (θ_t + θ_r)).
                place(&mut a, 4, 4, &o.a);
                for i in 0..2 {
                    let bo = o.b[i];
                    b[(4 + i, 0)] -= bo;
                    a[(4 + i, 2)] -= bo * sigma * g;
                    a[(4 + i, 3)] -= bo * sigma * g;
                    e[(4 + i, 0)] += bo;
                }
                // Canal on ω_ref − (ω_t + ω_r).
                place(&mut a, 6, 6, &c.a);
                for i in 0..3 {
                    let bc = c.b[i];
                    b[(6 + i, 1)] -= bc;
                    b[(6 + i, 2)] -= bc;
                    e[(6 + i, 1)] += bc;
                }
                let mut pose_pos = unit(n, 0);
                pose_pos[2] = lever;
                pose_pos[3] = lever;
                let mut angle = unit(n, 2);
                angle[3] = 1.0;
                let mut cost_c = DMatrix::zeros(6, n);
                cost_c.view_mut((0, 4), (1, 2)).copy_from(&o.c);
                cost_c.view_mut((1, 6), (1, 3)).copy_from(&c.c);
                cost_c.set_row(2, &pose_pos.transpose());
                cost_c[(3, 1)] = 1.0;
                cost_c[(4, 2)] = 1.0;
                cost_c[(5, 3)] = 1.0;
                ChannelModel {
                    kind,
                    a,
                    b,
                    e,
                    cost_c,
                    cost_w: DVector::from_vec(vec![
                        s.q_force,
                        s.q_rate,
                        s.w_position,
                        s.w_velocity,
                        s.w_tilt,
                        s.w_angle,
                    ]),
                    control_w: DVector::from_vec(vec![s.r_accel, s.r_rate, s.r_rate]),
                    control_rate_w: DVector::from_vec(vec![
                        s.r_jerk,
                        s.r_angular_accel,
                        s.r_angular_accel,
                    ]),
                    control_max: DVector::from_vec(vec![
                        s.accel_max_mps2,
                        s.tilt_rate_max_radps,
                        s.rate_max_radps,
                    ]),
                    state_bounds: vec![
                        StateBound {
                            name: "position",
                            row: pose_pos.clone(),
                            bound: s.position_max_m,
                        },
                        StateBound {
                            name: "velocity",
                            row: unit(n, 1),
                            bound: s.velocity_max_mps,
                        },
                        StateBound {
                            name: "angle",
                            row: angle.clone(),
                            bound: s.angle_max_rad,
                        },
                    ],
                    pose_rows: vec![(pose_t, pose_pos), (pose_r, angle)],
                    vestibular: vec![(4, o, 0), (6, c, 1)],
                }
            }
            ChannelKind::Heave => {
                let n = 4;
                let mut a = DMatrix::zeros(n, n);
                let mut b = DMatrix::zeros(n, 1);
                let mut e = DMatrix::zeros(n, 1);
                a[(0, 1)] = 1.0;
                b[(1, 0)] = 1.0;
                place(&mut a, 2, 2, &o.a);
                for i in 0..2 {
                    b[(2 + i, 0)] -= o.b[i];
                    e[(2 + i, 0)] += o.b[i];
                }
                let mut cost_c = DMatrix::zeros(3, n);
                cost_c.view_mut((0, 2), (1, 2)).copy_from(&o.c);
                cost_c[(1, 0)] = 1.0;
                cost_c[(2, 1)] = 1.0;
                ChannelModel {
                    kind,
                    a,
                    b,
                    e,
                    cost_c,
                    cost_w: DVector::from_vec(vec![s.q_force, s.w_position, s.w_velocity]),
                    control_w: DVector::from_vec(vec![s.r_accel]),
                    control_rate_w: DVector::from_vec(vec![s.r_jerk]),
                    control_max: DVector::from_vec(vec![s.accel_max_mps2]),
                    state_bounds: vec![
                        StateBound {
                            name: "position",
                            row: unit(n, 0),
                            bound: s.position_max_m,
                        },
                        StateBound {
                            name: "velocity",
                            row: unit(n, 1),
                            bound: s.velocity_max_mps,
                        },
                    ],
                    pose_rows: vec![(2, unit(n, 0))],
                    vestibular: vec![(2, o, 0)],
                }
            }
            ChannelKind::Yaw => {
                let n = 4;
                let mut a = DMatrix::zeros(n, n);
                let mut b = DMatrix::zeros(n, 1);
                let mut e = DMatrix::zeros(n, 1);
                b[(0, 0)] = 1.0;
                place(&mut a, 1, 1, &c.a);
                for i in 0..3 {
                    b[(1 + i, 0)] -= c.b[i];
                    e[(1 + i, 0)] += c.b[i];
                }
                let mut cost_c = DMatrix::zeros(2, n);
                cost_c.view_mut((0, 1), (1, 3)).copy_from(&c.c);
                cost_c[(1, 0)] = 1.0;
                ChannelModel {
                    kind,
                    a,
                    b,
                    e,
                    cost_c,
                    cost_w: DVector::from_vec(vec![s.q_rate, s.w_angle]),
                    control_w: DVector::from_vec(vec![s.r_rate]),
                    control_rate_w: DVector::from_vec(vec![s.r_angular_accel]),
                    control_max: DVector::from_vec(vec![s.rate_max_radps]),
                    state_bounds: vec![StateBound {
                        name: "angle",
                        row: unit(n, 0),
                        bound: s.angle_max_rad,
                    }],
                    pose_rows: vec![(5, unit(n, 0))],
                    vestibular: vec![(1, c, 0)],
                }
            }
        }
    }

    /// Number of states n_z.
    pub fn states(&self) -> usize {
        self.a.nrows()
    }

    /// Number of controls n_u.
    pub fn controls(&self) -> usize {
        self.b.ncols()
    }

    /// Number of reference inputs n_r.
    pub fn references(&self) -> usize {
        self.e.ncols()
    }

    /// Exact zero-order-hold discretisation for the step `dt_s`:
    /// `z[k+1] = A_d z[k] + B_d u[k] + E_d r[k]` with `[A_d B_d E_d] ` read off
    /// `exp([[A, B, E], [0, 0, 0]]·dt)`.
    pub fn discretise(&self, dt_s: f64) -> DiscreteModel {
        let (n, m, p) = (self.states(), self.controls(), self.references());
        let mut big = DMatrix::zeros(n + m + p, n + m + p);
        place(&mut big, 0, 0, &self.a);
        place(&mut big, 0, n, &self.b);
        place(&mut big, 0, n + m, &self.e);
        let ex = (big * dt_s).exp();
        DiscreteModel {
            a: ex.view((0, 0), (n, n)).into_owned(),
            b: ex.view((0, n), (n, m)).into_owned(),
            e: ex.view((0, n + m), (n, p)).into_owned(),
        }
    }

    /// The vestibular error states at rest for a constant error input `err` (one value per
    /// reference input): `z_e = −A_v⁻¹ B_v err`; the platform states are left as they are.
    pub fn rest_vestibular(&self, z: &mut DVector<f64>, err: &[f64]) {
        for (start, sys, input) in &self.vestibular {
            let k = sys.order();
            let rest = sys
                .a
                .clone()
                .try_inverse()
                .map(|inv| -(inv * &sys.b) * err[*input])
                .unwrap_or_else(|| DMatrix::zeros(k, 1));
            for i in 0..k {
                z[start + i] = rest[i];
            }
        }
    }
}

/// A channel model discretised for one step.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscreteModel {
    /// A_d (n_z × n_z).
    pub a: DMatrix<f64>,
    /// B_d (n_z × n_u).
    pub b: DMatrix<f64>,
    /// E_d (n_z × n_r).
    pub e: DMatrix<f64>,
}

impl DiscreteModel {
    /// One step: `z ← A_d z + B_d u + E_d r`.
    pub fn step(&self, z: &DVector<f64>, u: &DVector<f64>, r: &DVector<f64>) -> DVector<f64> {
        &self.a * z + &self.b * u + &self.e * r
    }
}
