//! Nonlinear 6-DOF rigid-body equations of motion in body axes over a flat, non-rotating
//! Earth (NED), quaternion attitude, integrated at a fixed step by the two-step
//! Adams–Bashforth method (one derivative evaluation a step) or classical RK4 (four); see
//! [`Integrator`].
//!
//! `v̇ = F/m + Rᵀg − ω × v`, `ω̇ = I⁻¹(M − ω × Iω)`, `q̇ = ½ q ⊗ (0, ω)`, `ṗ = R v`,
//! plus the engine power lag and the propeller speed (see [`super::propulsion`]).
//! `F = F_aero + (T, 0, 0)`; `M = M_aero,cg + r_prop × (T, 0, 0) + (−s Q_e, 0, 0) − ω × h`
//! (thrust-line offset, engine torque reaction, propeller gyroscopic moment with
//! `h = (s I_prop 2πn, 0, 0)`; see [`super::aero`] for the reference-point transfer).
//!
//! What does not change within a step is computed once per step (`StepInputs`): air
//! density at the step's altitude (the aircraft moves < 0.1 m vertically in a 1 ms step: a
//! relative density change < 10⁻⁵), the surface deflections and the commanded engine power
//! (they depend only on the controls, held constant over the step).
//! The α̇ used by the `α̇` derivatives is taken from the previous step's derivative and held
//! through the step (each RK4 stage), so the equations stay explicit.
//!
//! Cost (the same equations, different round-off): each stage finds α from the step's
//! starting α (`α = α₀ + atan δ`, [`Flow`]'s `near`), β by a short series, and its table
//! segments from the step's start (`super::lookup`, the search begun at the last step's);
//! the model keeps the reciprocals of its constants; the step's starting α, the Euler angles
//! and the density come from kept nearby references (`super::fastmath`); the rotation matrix
//! is built once per evaluation and serves gravity, the NED velocity and the Euler angles.
//! Results agree with evaluating every function directly to round-off (the fidelity table
//! is unchanged to its printed digits).

use super::aero::{self, AlphaHints, AlphaReference, Deflections, Flow};
use super::atmosphere::{density_kgpm3, geopotential_altitude_m};
use super::fastmath::{AngleGrid, DensityGrid};
use super::model::AircraftModel;
use super::propulsion;
use crate::frames::STANDARD_GRAVITY_MPS2;
use nalgebra::{Matrix3, Quaternion, Rotation3, SVector, UnitQuaternion, Vector3};

/// Pilot controls, normalised.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Controls {
    /// 0 (idle) … 1 (full).
    pub throttle: f64,
    /// −1 (full pull, nose up) … +1 (full push, nose down).
    pub elevator: f64,
    /// −1 (roll left) … +1 (roll right).
    pub aileron: f64,
    /// −1 (nose left) … +1 (nose right).
    pub rudder: f64,
}

impl Controls {
    /// Clamped to the valid ranges; a non-finite value becomes neutral (0), documented as the
    /// safe fallback for live inputs.
    pub fn sanitized(self) -> Controls {
        let clean = |v: f64, lo: f64, hi: f64| if v.is_finite() { v.clamp(lo, hi) } else { 0.0 };
        Controls {
            throttle: clean(self.throttle, 0.0, 1.0),
            elevator: clean(self.elevator, -1.0, 1.0),
            aileron: clean(self.aileron, -1.0, 1.0),
            rudder: clean(self.rudder, -1.0, 1.0),
        }
    }
}

/// The aircraft's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AircraftState {
    /// Centre of gravity, north-east-down from the origin (m). Altitude is `−z`.
    pub position_ned_m: Vector3<f64>,
    /// Velocity of the cg relative to the air (no wind: to the ground), body axes (m/s).
    pub velocity_body_mps: Vector3<f64>,
    /// `ned_from_body`.
    pub attitude: UnitQuaternion<f64>,
    /// Body angular rates ω = (p, q, r) (rad/s).
    pub rates_body_radps: Vector3<f64>,
    /// Engine shaft power P, lagging the commanded power (W).
    pub engine_power_w: f64,
    /// Propeller (shaft) speed n (rev/s).
    pub prop_speed_rps: f64,
    /// Held α̇ for the α̇ aerodynamic derivatives (rad/s).
    pub alpha_dot_radps: f64,
}

/// Where each quantity lives in the integrator's state vector.
mod index {
    /// Position north, east, down (3).
    pub const POSITION: usize = 0;
    /// Body velocity u, v, w (3).
    pub const VELOCITY: usize = 3;
    /// Body velocity u (forward).
    pub const U: usize = VELOCITY;
    /// Body velocity v (right).
    pub const V: usize = VELOCITY + 1;
    /// Body velocity w (down).
    pub const W: usize = VELOCITY + 2;
    /// Attitude quaternion w, i, j, k (4).
    pub const QUATERNION: usize = 6;
    /// Body rates p, q, r (3).
    pub const RATES: usize = 10;
    /// Roll rate p.
    pub const P: usize = RATES;
    /// Pitch rate q.
    pub const Q: usize = RATES + 1;
    /// Yaw rate r.
    pub const R: usize = RATES + 2;
    /// Engine power (W).
    pub const ENGINE_POWER: usize = 13;
    /// Propeller speed (rev/s).
    pub const PROP_SPEED: usize = 14;
    /// Length of the state vector.
    pub const LEN: usize = 15;
}

const STATE_LEN: usize = index::LEN;
type StateVector = SVector<f64, STATE_LEN>;

impl AircraftState {
    fn to_vector(self) -> StateVector {
        let q = self.attitude.quaternion();
        let mut v = StateVector::zeros();
        v.fixed_rows_mut::<3>(index::POSITION)
            .copy_from(&self.position_ned_m);
        v.fixed_rows_mut::<3>(index::VELOCITY)
            .copy_from(&self.velocity_body_mps);
        v[index::QUATERNION] = q.w;
        v[index::QUATERNION + 1] = q.i;
        v[index::QUATERNION + 2] = q.j;
        v[index::QUATERNION + 3] = q.k;
        v.fixed_rows_mut::<3>(index::RATES)
            .copy_from(&self.rates_body_radps);
        v[index::ENGINE_POWER] = self.engine_power_w;
        v[index::PROP_SPEED] = self.prop_speed_rps;
        v
    }

    fn from_vector(v: &StateVector, alpha_dot_radps: f64) -> Self {
        AircraftState {
            position_ned_m: v.fixed_rows::<3>(index::POSITION).into(),
            velocity_body_mps: v.fixed_rows::<3>(index::VELOCITY).into(),
            attitude: UnitQuaternion::new_normalize(Quaternion::new(
                v[index::QUATERNION],
                v[index::QUATERNION + 1],
                v[index::QUATERNION + 2],
                v[index::QUATERNION + 3],
            )),
            rates_body_radps: v.fixed_rows::<3>(index::RATES).into(),
            engine_power_w: v[index::ENGINE_POWER],
            prop_speed_rps: v[index::PROP_SPEED],
            alpha_dot_radps,
        }
    }

    /// Altitude above the origin, `−z` of the NED position (m).
    pub fn altitude_m(&self) -> f64 {
        -self.position_ned_m.z
    }

    /// Whether every integrated quantity (position, velocity, attitude, rates, engine
    /// power, propeller speed) is finite.
    pub fn is_finite(&self) -> bool {
        self.to_vector().iter().all(|v| v.is_finite())
    }
}

/// What the rest of the pipeline reads from the aircraft at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AircraftOutputs {
    /// Specific force at the pilot's head, body axes (m/s²):
    /// `f_pilot = f_cg + ω̇ × r + ω × (ω × r)`.
    pub specific_force_pilot_mps2: Vector3<f64>,
    /// Body angular rates ω = (p, q, r) (rad/s).
    pub rates_body_radps: Vector3<f64>,
    /// Airspeed (m/s).
    pub airspeed_mps: f64,
    /// Angle of attack (rad).
    pub alpha_rad: f64,
    /// Sideslip angle (rad).
    pub beta_rad: f64,
    /// Altitude, `−z` of the NED position (m).
    pub altitude_m: f64,
    /// Rate of climb, `−ż` of the NED position (m/s).
    pub climb_mps: f64,
    /// Roll angle φ, Z-Y-X Euler angles of `ned_from_body` (rad).
    pub roll_rad: f64,
    /// Pitch angle θ, positive nose up (rad).
    pub pitch_rad: f64,
    /// Yaw (heading) angle ψ (rad).
    pub yaw_rad: f64,
    /// Propeller thrust (N).
    pub thrust_n: f64,
    /// Specific force at the centre of gravity, body axes: (aerodynamic + propulsive
    /// force)/m (m/s²).
    pub specific_force_cg_mps2: Vector3<f64>,
    /// Engine shaft power delivered to the propeller, `Q_e·2πn` (W).
    pub shaft_power_w: f64,
}

/// Time derivative of the state and the quantities computed on the way.
struct Evaluation {
    derivative: StateVector,
    specific_force_cg_mps2: Vector3<f64>,
    angular_accel_radps2: Vector3<f64>,
    flow: Flow,
    thrust_n: f64,
    velocity_ned_mps: Vector3<f64>,
    ned_from_body: Matrix3<f64>,
}

/// Deflections (rad) for normalised commands.
pub fn deflections(model: &AircraftModel, controls: &Controls) -> Deflections {
    let limits = model.control_limits_rad();
    let elevator_rad = if controls.elevator >= 0.0 {
        controls.elevator * limits.elevator_down_rad
    } else {
        controls.elevator * limits.elevator_up_rad
    };
    Deflections {
        elevator_rad,
        aileron_rad: controls.aileron * limits.aileron_rad,
        // Positive deflection yaws the nose left in the coefficient convention.
        rudder_rad: -controls.rudder * limits.rudder_rad,
    }
}

/// What stays constant through one step's derivative evaluations (one, or RK4's four).
#[derive(Debug, Clone, Copy)]
struct StepInputs {
    density_kgpm3: f64,
    deflections: Deflections,
    commanded_power_w: f64,
    /// The step's starting velocity and its α, from which each stage's α is found
    /// ([`Flow::near`]).
    alpha_reference: AlphaReference,
    /// Table segments at the step's start (α and the advance ratio J).
    alpha_hints: AlphaHints,
    propeller_hint: usize,
    /// 2/(ρA) for the actuator disc's induced velocity (m/kg).
    two_per_rho_disc_area: f64,
}

impl StepInputs {
    fn new(model: &AircraftModel, state: &AircraftState, controls: &Controls) -> Self {
        let density_kgpm3 = density_kgpm3(geopotential_altitude_m(state.altitude_m()));
        let mut alpha_grid = AngleGrid::default();
        Self::with_density(
            model,
            state,
            controls,
            density_kgpm3,
            &TableHints::NONE,
            &mut alpha_grid,
        )
    }

    /// The inputs at `state`, the table segments searched from `previous` (a nearby state's:
    /// the same segments, found with fewer steps), α from `alpha_grid`.
    fn with_density(
        model: &AircraftModel,
        state: &AircraftState,
        controls: &Controls,
        density_kgpm3: f64,
        previous: &TableHints,
        alpha_grid: &mut AngleGrid,
    ) -> Self {
        let alpha_reference = AlphaReference::new(&state.velocity_body_mps, alpha_grid);
        let alpha = alpha_reference.alpha_rad;
        let advance_ratio =
            propulsion::advance_ratio(model, state.velocity_body_mps.norm(), state.prop_speed_rps);
        StepInputs {
            density_kgpm3,
            deflections: deflections(model, controls),
            commanded_power_w: propulsion::commanded_power_w(
                model,
                controls.throttle,
                density_kgpm3,
            ),
            alpha_reference,
            two_per_rho_disc_area: 2.0 / (density_kgpm3 * model.disc_area_m2()),
            alpha_hints: AlphaHints::from_previous(model, alpha, &previous.alpha),
            propeller_hint: model
                .tables()
                .thrust_coefficient
                .locate_from(advance_ratio, previous.propeller),
        }
    }

    /// The table segments found, for the next step's search.
    fn hints(&self) -> TableHints {
        TableHints {
            alpha: self.alpha_hints,
            propeller: self.propeller_hint,
        }
    }
}

/// The table segments of the last step's start, where the next step's search begins.
#[derive(Debug, Clone, Copy)]
struct TableHints {
    alpha: AlphaHints,
    propeller: usize,
}

impl TableHints {
    /// No segments (before the first step): the searches start from scratch.
    const NONE: TableHints = TableHints {
        alpha: AlphaHints::NONE,
        propeller: usize::MAX,
    };
}

impl Default for TableHints {
    fn default() -> Self {
        TableHints::NONE
    }
}

fn evaluate(model: &AircraftModel, state: &AircraftState, controls: &Controls) -> Evaluation {
    let inputs = StepInputs::new(model, state, controls);
    evaluate_with(model, &state.to_vector(), state.alpha_dot_radps, &inputs)
}

/// The state derivative at the integrator state `x` (its quaternion normalised here, as
/// [`UnitQuaternion::new_normalize`] would), with α̇ held at `alpha_dot_radps`.
#[inline(always)]
fn evaluate_with(
    model: &AircraftModel,
    x: &StateVector,
    alpha_dot_radps: f64,
    k: &StepInputs,
) -> Evaluation {
    let rho = k.density_kgpm3;
    let v = Vector3::new(x[index::U], x[index::V], x[index::W]);
    let w = Vector3::new(x[index::P], x[index::Q], x[index::R]);
    let prop_speed_rps = x[index::PROP_SPEED];
    let flow = Flow::near(&v, rho, &k.alpha_reference);
    let prop = propulsion::evaluate_near(
        model,
        k.commanded_power_w,
        rho,
        flow.airspeed_mps,
        prop_speed_rps,
        x[index::ENGINE_POWER],
        k.propeller_hint,
    );
    let file = model.file();
    let slipstream_ratio = if file.aero.tail_in_slipstream && flow.airspeed_mps > 1.0 {
        let u = v.x;
        // v_i = ½(−u + √(u² + 2T/(ρA))) (propulsion::induced_velocity_mps), 2/(ρA) kept.
        let vi = if prop.thrust_n > 0.0 {
            let u = u.max(0.0);
            0.5 * (-u + (u * u + prop.thrust_n * k.two_per_rho_disc_area).sqrt())
        } else {
            0.0
        };
        let v_s = u + 2.0 * vi;
        // 1/V² needs only the airspeed: it is ready before the thrust is.
        v_s * v_s * (1.0 / (flow.airspeed_mps * flow.airspeed_mps))
    } else {
        1.0
    };
    let (aero_force, aero_moment) = aero::forces_and_moments_near(
        model,
        &flow,
        &w,
        alpha_dot_radps,
        &k.deflections,
        slipstream_ratio,
        &k.alpha_hints,
    );
    let thrust = Vector3::new(prop.thrust_n, 0.0, 0.0);
    let force = aero_force + thrust;
    let sense = file.propeller.rotation_sense;
    let spin_momentum = model.derived().spin_momentum_per_rps * prop_speed_rps;
    let propeller_moment = model.propeller_position_m().cross(&thrust)
        + Vector3::new(
            -sense * prop.engine_torque_nm,
            -w.z * spin_momentum,
            w.y * spin_momentum,
        );
    let moment = aero_moment + propeller_moment;
    let specific_force = force * model.derived().inv_mass_per_kg;
    // The unit quaternion (w, i, j, k) and its rotation matrix ned_from_body; one matrix
    // serves both directions.
    let inv = super::fastmath::inverse_sqrt_near_one(
        x[index::QUATERNION] * x[index::QUATERNION]
            + x[index::QUATERNION + 1] * x[index::QUATERNION + 1]
            + x[index::QUATERNION + 2] * x[index::QUATERNION + 2]
            + x[index::QUATERNION + 3] * x[index::QUATERNION + 3],
    );
    let (qw, qi, qj, qk) = (
        x[index::QUATERNION] * inv,
        x[index::QUATERNION + 1] * inv,
        x[index::QUATERNION + 2] * inv,
        x[index::QUATERNION + 3] * inv,
    );
    let ned_from_body = rotation_matrix(qw, qi, qj, qk);
    // Rᵀ(0, 0, g): the third row of R times g.
    let gravity_body = Vector3::new(
        ned_from_body[(2, 0)],
        ned_from_body[(2, 1)],
        ned_from_body[(2, 2)],
    ) * STANDARD_GRAVITY_MPS2;
    let v_dot = specific_force + gravity_body - w.cross(&v);
    let i = model.inertia_kgm2();
    let w_dot = model.inertia_inv() * (moment - w.cross(&(i * w)));
    let velocity_ned = ned_from_body * v;

    let mut d = StateVector::zeros();
    d[index::POSITION] = velocity_ned.x;
    d[index::POSITION + 1] = velocity_ned.y;
    d[index::POSITION + 2] = velocity_ned.z;
    d[index::U] = v_dot.x;
    d[index::V] = v_dot.y;
    d[index::W] = v_dot.z;
    // q̇ = ½ q ⊗ (0, ω).
    d[index::QUATERNION] = 0.5 * (-qi * w.x - qj * w.y - qk * w.z);
    d[index::QUATERNION + 1] = 0.5 * (qw * w.x + qj * w.z - qk * w.y);
    d[index::QUATERNION + 2] = 0.5 * (qw * w.y + qk * w.x - qi * w.z);
    d[index::QUATERNION + 3] = 0.5 * (qw * w.z + qi * w.y - qj * w.x);
    d[index::P] = w_dot.x;
    d[index::Q] = w_dot.y;
    d[index::R] = w_dot.z;
    d[index::ENGINE_POWER] = prop.engine_power_dot_wps;
    d[index::PROP_SPEED] = prop.prop_speed_dot_rps2;
    Evaluation {
        derivative: d,
        specific_force_cg_mps2: specific_force,
        angular_accel_radps2: w_dot,
        flow,
        thrust_n: prop.thrust_n,
        velocity_ned_mps: velocity_ned,
        ned_from_body,
    }
}

/// Rotation matrix of the unit quaternion (w, i, j, k) (the same expressions as nalgebra's
/// `UnitQuaternion::to_rotation_matrix`).
#[inline(always)]
fn rotation_matrix(w: f64, i: f64, j: f64, k: f64) -> Matrix3<f64> {
    let (ww, ii, jj, kk) = (w * w, i * i, j * j, k * k);
    let (ij, wk, ik, wj, jk, wi) = (i * j, w * k, i * k, w * j, j * k, w * i);
    Matrix3::new(
        ww + ii - jj - kk,
        2.0 * (ij - wk),
        2.0 * (wj + ik),
        2.0 * (wk + ij),
        ww - ii + jj - kk,
        2.0 * (jk - wi),
        2.0 * (ik - wj),
        2.0 * (wi + jk),
        ww - ii - jj + kk,
    )
}

/// The fixed-step method that advances the state `x` by `h` with `ẋ = f(x, u)`, the controls
/// `u` held over the step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Integrator {
    /// Two-step Adams–Bashforth, `x₁ = x₀ + h(3/2 f₀ − 1/2 f₋₁)`: one evaluation a step
    /// (the one that gives the step's outputs), local error `5/12 h³ x⃛`, stable on the real
    /// axis for `hλ ≥ −1`. It is what JSBSim integrates its translational rates with (at
    /// 120 Hz, `FGPropagate`). `f₋₁` was evaluated with the last step's controls, so a
    /// control that jumps would act on the state half a step early (`h/2` times the jump's
    /// change of `f`): a step on which a control moves by more than [`CONTROL_JUMP`] is an
    /// RK4 step instead, as are the first step, a step from a state other than the one the
    /// last step ended in (set from outside; compared bit for bit) and a step of another
    /// length (the method needs a last step of the same length, on the same trajectory).
    #[default]
    AdamsBashforth2,
    /// Classical fourth-order Runge–Kutta: four evaluations a step, local error `O(h⁵)`,
    /// stable on the real axis for `hλ ≥ −2.78`.
    RungeKutta4,
}

/// A control's change in one step, in its normalised units (throttle 0…1, surfaces −1…1: a
/// thousandth of the throttle's range, half a thousandth of a surface's), beyond which
/// [`Integrator::AdamsBashforth2`] takes an RK4 step: a scripted step or a jump of the stick.
/// A change below it acts on the state half a step early, `h/2` times its change of `f`: for the c172's elevator at 50 m/s and 1 kHz, `q̄S c̄ C_mδe δ/I_yy · h/2`,
/// about 5·10⁻⁶ rad/s of pitch rate for a change of 0.001 (an estimate from the
/// coefficients). `tests/integrator_accuracy.rs` flies sampled sticks with steps above and
/// below this bound.
pub const CONTROL_JUMP: f64 = 0.001;

/// What the two-step method keeps of the last step: its derivative `f₋₁`, its length, its
/// controls and the state it ended in (as the integrator's vector and α̇; a different state at
/// the next step, bit for bit, means it was set from outside).
#[derive(Debug, Clone, Copy)]
struct LastStep {
    derivative: StateVector,
    dt_s: f64,
    end: StateVector,
    end_alpha_dot_radps: f64,
    controls: Controls,
}

impl LastStep {
    /// Whether the next step, from `x0` (α̇ `alpha_dot_radps`) with length `dt_s` and
    /// `controls`, continues this one: the two-step method may use its derivative.
    fn continued_by(
        &self,
        x0: &StateVector,
        alpha_dot_radps: f64,
        dt_s: f64,
        controls: &Controls,
    ) -> bool {
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits();
        same(self.dt_s, dt_s)
            && same(self.end_alpha_dot_radps, alpha_dot_radps)
            && x0.iter().zip(self.end.iter()).all(|(a, b)| same(*a, *b))
            && controls_close(&self.controls, controls)
    }
}

/// Whether no control moved by more than [`CONTROL_JUMP`] from `a` to `b`.
fn controls_close(a: &Controls, b: &Controls) -> bool {
    (a.throttle - b.throttle).abs() <= CONTROL_JUMP
        && (a.elevator - b.elevator).abs() <= CONTROL_JUMP
        && (a.aileron - b.aileron).abs() <= CONTROL_JUMP
        && (a.rudder - b.rudder).abs() <= CONTROL_JUMP
}

/// The aircraft: model, state, and the fixed-step integrator.
#[derive(Debug, Clone)]
pub struct Aircraft {
    /// The aircraft's data in SI units. Changing it between steps keeps the last step's
    /// derivative, of the model before, for the two-step method's next step: fly another
    /// model with a new [`Aircraft`].
    pub model: AircraftModel,
    /// The state at the current time.
    pub state: AircraftState,
    /// The method [`Aircraft::step`] integrates with.
    pub integrator: Integrator,
    /// The last step, for the two-step method (none before the first step).
    last_step: Option<LastStep>,
    /// Reference values for the step's α, density and Euler angles (`super::fastmath`) and the
    /// table segments the last step found; they save work only and never change a result.
    references: References,
}

/// See [`Aircraft::references`].
#[derive(Debug, Clone, Copy, Default)]
struct References {
    density: DensityGrid,
    roll: AngleGrid,
    yaw: AngleGrid,
    /// For the angle of attack at the step's start.
    alpha: AngleGrid,
    /// The last step's table segments ([`TableHints::NONE`] before the first step).
    tables: TableHints,
}

impl Aircraft {
    /// An aircraft with this model starting from this state.
    pub fn new(model: AircraftModel, state: AircraftState) -> Self {
        Aircraft {
            model,
            state,
            integrator: Integrator::default(),
            last_step: None,
            references: References::default(),
        }
    }

    /// This aircraft integrated with `integrator`.
    pub fn with_integrator(mut self, integrator: Integrator) -> Self {
        self.integrator = integrator;
        self
    }

    /// Outputs at the current state for these controls (no time passes).
    pub fn outputs(&self, controls: &Controls) -> AircraftOutputs {
        let ev = evaluate(&self.model, &self.state, &controls.sanitized());
        let (roll, pitch, yaw) = Rotation3::from_matrix_unchecked(ev.ned_from_body).euler_angles();
        self.outputs_from(&ev, (roll, pitch, yaw))
    }

    /// Time derivatives of (u, v, w, p, q, r, n) at the current state: what trim drives to
    /// zero.
    pub(crate) fn trim_residual(&self, controls: &Controls) -> [f64; 7] {
        let d = evaluate(&self.model, &self.state, controls).derivative;
        [
            d[index::U],
            d[index::V],
            d[index::W],
            d[index::P],
            d[index::Q],
            d[index::R],
            d[index::PROP_SPEED],
        ]
    }

    /// Z-Y-X Euler angles (roll, pitch, yaw) of `ned_from_body`, as nalgebra's
    /// `Rotation3::euler_angles` (`φ = atan2(R₃₂, R₃₃)`, `θ = −asin R₃₁`,
    /// `ψ = atan2(R₂₁, R₁₁)`), the two atan2 from the kept grid angles.
    fn euler_angles(&mut self, r: &Matrix3<f64>) -> (f64, f64, f64) {
        if r[(2, 0)].abs() < 0.99 {
            (
                self.references.roll.atan2(r[(2, 1)], r[(2, 2)]),
                -r[(2, 0)].asin(),
                self.references.yaw.atan2(r[(1, 0)], r[(0, 0)]),
            )
        } else {
            Rotation3::from_matrix_unchecked(*r).euler_angles()
        }
    }

    fn outputs_from(&self, ev: &Evaluation, euler: (f64, f64, f64)) -> AircraftOutputs {
        let w = self.state.rates_body_radps;
        let r = *self.model.pilot_position_m();
        let (roll, pitch, yaw) = euler;
        AircraftOutputs {
            specific_force_pilot_mps2: ev.specific_force_cg_mps2
                + ev.angular_accel_radps2.cross(&r)
                + w.cross(&w.cross(&r)),
            rates_body_radps: w,
            airspeed_mps: ev.flow.airspeed_mps,
            alpha_rad: ev.flow.alpha_rad,
            beta_rad: ev.flow.beta_rad,
            altitude_m: self.state.altitude_m(),
            climb_mps: -ev.velocity_ned_mps.z,
            roll_rad: roll,
            pitch_rad: pitch,
            yaw_rad: yaw,
            thrust_n: ev.thrust_n,
            specific_force_cg_mps2: ev.specific_force_cg_mps2,
            shaft_power_w: self.state.engine_power_w * self.state.prop_speed_rps * 60.0
                / self.model.file().engine.rated_rpm,
        }
    }

    /// Returns the outputs at the start of the step (time t), then advances the state to
    /// t + dt under constant controls with [`Aircraft::integrator`].
    pub fn step(&mut self, controls: &Controls, dt_s: f64) -> AircraftOutputs {
        let controls = controls.sanitized();
        let m = &self.model;
        let density = self
            .references
            .density
            .density_kgpm3(geopotential_altitude_m(self.state.altitude_m()));
        let inputs = StepInputs::with_density(
            m,
            &self.state,
            &controls,
            density,
            &self.references.tables,
            &mut self.references.alpha,
        );
        self.references.tables = inputs.hints();
        let alpha_dot = self.state.alpha_dot_radps;
        let x0 = self.state.to_vector();
        let k1_eval = evaluate_with(m, &x0, alpha_dot, &inputs);
        let euler = self.euler_angles(&k1_eval.ned_from_body);
        let outputs = self.outputs_from(&k1_eval, euler);
        let m = &self.model;
        let k1 = k1_eval.derivative;
        // The last step's derivative, where the two-step method may use it (borrowed: the
        // record is some 260 bytes).
        let last = match self.integrator {
            Integrator::AdamsBashforth2 => self
                .last_step
                .as_ref()
                .filter(|l| l.continued_by(&x0, alpha_dot, dt_s, &controls)),
            Integrator::RungeKutta4 => None,
        };
        let x1 = match last {
            Some(last) => x0 + (k1 * 1.5 - last.derivative * 0.5) * dt_s,
            None => {
                let stage = |x: StateVector| evaluate_with(m, &x, alpha_dot, &inputs).derivative;
                let k2 = stage(x0 + k1 * (0.5 * dt_s));
                let k3 = stage(x0 + k2 * (0.5 * dt_s));
                let k4 = stage(x0 + k3 * dt_s);
                x0 + (k1 + (k2 + k3) * 2.0 + k4) * (dt_s / 6.0)
            }
        };
        // α̇ = (u ẇ − w u̇)/(u² + w²) from the start-of-step derivative.
        let (u, w) = (
            self.state.velocity_body_mps.x,
            self.state.velocity_body_mps.z,
        );
        let uw2 = (u * u + w * w).max(1e-6);
        let new_alpha_dot = (u * k1[index::W] - w * k1[index::U]) / uw2;
        self.state = AircraftState::from_vector(&x1, new_alpha_dot);
        self.last_step = Some(LastStep {
            derivative: k1,
            dt_s,
            end: self.state.to_vector(),
            end_alpha_dot_radps: new_alpha_dot,
            controls,
        });
        outputs
    }
}
