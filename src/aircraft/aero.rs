//! Aerodynamic forces and moments from non-dimensional coefficients.
//!
//! `CL = CL(α) + CL_δe δe + (c̄/2V)(CL_q q + CL_α̇ α̇)`, past the stall the table itself falls;
//! `CD = CD₀ + k CL² + CD_β|β| + CD_δe|δe| + CD_stall·max(0, |α| − α_stall)`, or with a
//! drag table `CD = CD₀ + ΔCD(α) + CD_β|β| + CD_δe|δe|` (JSBSim's CDwbh);
//! `CY = CY_β β + CY_δr δr + (b/2V)(CY_p p + CY_r r)`;
//! `Cl = Cl_β β + Cl_δa δa + Cl_δr δr + (b/2V)(Cl_p p + Cl_r r)`;
//! `Cm = Cm₀ + Cm_α α + k_s Cm_δe δe + (c̄/2V)(Cm_q q + Cm_α̇ α̇)`;
//! `Cn = Cn_β β + Cn_δa δa + k_s Cn_δr δr + (b/2V)(Cn_p p + Cn_r r)`,
//! where `k_s = q̄_s/q̄` is the slipstream ratio at the tail (1 unless the aircraft file puts
//! the tail in the slipstream; JSBSim c172p's formulation, see [`super::propulsion`]).
//! Lift acts normal to the velocity in the body x–z plane, drag against the velocity, side
//! force along body y. The coefficients' moments are about the aerodynamic reference point
//! `r_ref` (relative to the cg); about the cg `M = q̄S(b Cl, c̄ Cm, b Cn) + r_ref × F_aero`.

use super::fastmath::AngleGrid;
use super::model::AircraftModel;
use nalgebra::Vector3;

/// Surface deflections in rad (signs as in [`super::model::AeroCoefficients`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Deflections {
    /// Elevator deflection δe (rad), positive trailing edge down (nose down).
    pub elevator_rad: f64,
    /// Aileron deflection δa (rad), positive rolls right.
    pub aileron_rad: f64,
    /// Rudder deflection δr (rad), positive yaws the nose left.
    pub rudder_rad: f64,
}

/// Air-relative flow angles and dynamic pressure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flow {
    /// Airspeed V = |v| (m/s).
    pub airspeed_mps: f64,
    /// Angle of attack α = atan2(w, u) (rad).
    pub alpha_rad: f64,
    /// Sideslip angle β = asin(v/V) (rad).
    pub beta_rad: f64,
    /// Dynamic pressure q̄ = ½ρV² (Pa).
    pub dynamic_pressure_pa: f64,
    /// sin and cos of α and β, from the velocity components (no trigonometry needed).
    pub sin_alpha: f64,
    /// cos α = u/√(u² + w²).
    pub cos_alpha: f64,
    /// sin β = v/V.
    pub sin_beta: f64,
    /// cos β = √(u² + w²)/V.
    pub cos_beta: f64,
}

/// Below this airspeed (m/s) the rate terms are evaluated at this speed (no division by zero).
const MIN_AIRSPEED_FOR_RATES_MPS: f64 = 1.0;

impl Flow {
    /// Flow from the air-relative velocity in body axes (m/s) and the air density (kg/m³).
    pub fn from_body_velocity(velocity_body_mps: &Vector3<f64>, density_kgpm3: f64) -> Flow {
        let (u, w) = (velocity_body_mps.x, velocity_body_mps.z);
        Self::with_alpha(velocity_body_mps, density_kgpm3, w.atan2(u))
    }

    /// As [`Flow::from_body_velocity`], with α found from a nearby reference velocity's
    /// known α (the same step's start): `α = α_ref + atan δ`,
    /// `δ = tan(α − α_ref) = (w u_ref − u w_ref)/(u u_ref + w w_ref)`, and for |δ| ≤ 0.01
    /// `atan δ = δ − δ³/3 + δ⁵/5 − δ⁷/7` (the next term, δ⁹/9 ≤ 1.2·10⁻¹⁹, is below
    /// round-off), otherwise `atan2(w, u)` — so α equals `atan2(w, u)` to round-off without
    /// calling it in every derivative evaluation of a step.
    #[inline(always)]
    pub(crate) fn near(
        velocity_body_mps: &Vector3<f64>,
        density_kgpm3: f64,
        reference: &AlphaReference,
    ) -> Flow {
        let (u, w) = (velocity_body_mps.x, velocity_body_mps.z);
        let num = w * reference.u_mps - u * reference.w_mps;
        let den = u * reference.u_mps + w * reference.w_mps;
        let alpha = if den > 0.0 && num.abs() <= 0.01 * den && reference.alpha_rad.abs() < 3.0 {
            let d = num / den;
            reference.alpha_rad + super::fastmath::atan_small(d)
        } else {
            w.atan2(u)
        };
        Self::with_alpha(velocity_body_mps, density_kgpm3, alpha)
    }

    #[inline(always)]
    fn with_alpha(velocity_body_mps: &Vector3<f64>, density_kgpm3: f64, alpha_rad: f64) -> Flow {
        let (u, v, w) = (
            velocity_body_mps.x,
            velocity_body_mps.y,
            velocity_body_mps.z,
        );
        let uw2 = u * u + w * w;
        let uw = uw2.sqrt();
        let airspeed2 = uw2 + v * v;
        let airspeed = airspeed2.sqrt();
        let (sin_alpha, cos_alpha) = if uw > 1e-12 {
            let inv = 1.0 / uw;
            (w * inv, u * inv)
        } else {
            (0.0, 1.0)
        };
        let (sin_beta, cos_beta) = if airspeed > 1e-9 {
            let inv = 1.0 / airspeed;
            ((v * inv).clamp(-1.0, 1.0), uw * inv)
        } else {
            (0.0, 1.0)
        };
        Flow {
            airspeed_mps: airspeed,
            alpha_rad,
            beta_rad: super::fastmath::asin(sin_beta),
            dynamic_pressure_pa: 0.5 * density_kgpm3 * airspeed2,
            sin_alpha,
            cos_alpha,
            sin_beta,
            cos_beta,
        }
    }
}

/// A velocity whose α is known (the start of an integration step), for [`Flow::near`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct AlphaReference {
    /// Body u (m/s).
    pub u_mps: f64,
    /// Body w (m/s).
    pub w_mps: f64,
    /// `atan2(w, u)` (rad).
    pub alpha_rad: f64,
}

impl AlphaReference {
    /// The reference for this body velocity, its `atan2` from `grid` (equal to the library
    /// function to round-off, and a function of the velocity only).
    pub(crate) fn new(velocity_body_mps: &Vector3<f64>, grid: &mut AngleGrid) -> Self {
        let (u, w) = (velocity_body_mps.x, velocity_body_mps.z);
        AlphaReference {
            u_mps: u,
            w_mps: w,
            alpha_rad: grid.atan2(w, u),
        }
    }
}

/// Aerodynamic force (N) and moment (N·m), body axes.
pub fn forces_and_moments(
    model: &AircraftModel,
    flow: &Flow,
    rates_body_radps: &Vector3<f64>,
    alpha_dot_radps: f64,
    deflections: &Deflections,
    slipstream_ratio: f64,
) -> (Vector3<f64>, Vector3<f64>) {
    let hints = AlphaHints::new(model, flow.alpha_rad);
    forces_and_moments_near(
        model,
        flow,
        rates_body_radps,
        alpha_dot_radps,
        deflections,
        slipstream_ratio,
        &hints,
    )
}

/// Where α was in the CL(α) and ΔCD(α) tables at a nearby α (the step's start), so each
/// evaluation of the step finds its table segment with two comparisons ([`super::lookup`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct AlphaHints {
    lift: usize,
    drag: usize,
}

impl AlphaHints {
    /// No segments: a search from these starts from scratch.
    pub(crate) const NONE: AlphaHints = AlphaHints {
        lift: usize::MAX,
        drag: usize::MAX,
    };

    /// The segments holding `alpha_rad`.
    pub(crate) fn new(model: &AircraftModel, alpha_rad: f64) -> Self {
        let t = model.tables();
        AlphaHints {
            lift: t.lift_alpha.locate(alpha_rad),
            drag: t.drag_alpha.as_ref().map_or(0, |d| d.locate(alpha_rad)),
        }
    }

    /// [`AlphaHints::new`], first trying the segments of `previous` (a nearby α's): the
    /// same segments, found with fewer steps.
    pub(crate) fn from_previous(model: &AircraftModel, alpha_rad: f64, previous: &Self) -> Self {
        let t = model.tables();
        AlphaHints {
            lift: t.lift_alpha.locate_from(alpha_rad, previous.lift),
            drag: t
                .drag_alpha
                .as_ref()
                .map_or(0, |d| d.locate_from(alpha_rad, previous.drag)),
        }
    }
}

/// [`forces_and_moments`] with the table segments expected from `hints`.
#[inline(always)]
pub(crate) fn forces_and_moments_near(
    model: &AircraftModel,
    flow: &Flow,
    rates_body_radps: &Vector3<f64>,
    alpha_dot_radps: f64,
    deflections: &Deflections,
    slipstream_ratio: f64,
    hints: &AlphaHints,
) -> (Vector3<f64>, Vector3<f64>) {
    let a = &model.file().aero;
    let g = &model.file().geometry;
    let (alpha, beta) = (flow.alpha_rad, flow.beta_rad);
    let v = flow.airspeed_mps.max(MIN_AIRSPEED_FOR_RATES_MPS);
    let (p, q, r) = (rates_body_radps.x, rates_body_radps.y, rates_body_radps.z);
    let half_inv_v = 0.5 / v;
    let chord_factor = g.mean_chord_m * half_inv_v;
    let span_factor = g.wing_span_m * half_inv_v;
    let tables = model.tables();
    let (de, da, dr) = (
        deflections.elevator_rad,
        deflections.aileron_rad,
        deflections.rudder_rad,
    );

    let cl = tables.lift_alpha.eval_near(alpha, hints.lift)
        + a.lift_elevator_per_rad * de
        + chord_factor * (a.lift_q_per_rad * q + a.lift_alpha_dot_per_rad * alpha_dot_radps);
    let cd_alpha = match &tables.drag_alpha {
        Some(table) => table.eval_near(alpha, hints.drag),
        None => {
            a.drag_induced_factor * cl * cl
                + a.drag_post_stall_per_rad * (alpha.abs() - model.alpha_stall_rad()).max(0.0)
        }
    };
    let cd = a.drag_zero_lift
        + cd_alpha
        + a.drag_beta_per_rad * beta.abs()
        + a.drag_elevator_per_rad * de.abs();
    let cy = a.side_beta_per_rad * beta
        + a.side_rudder_per_rad * dr
        + span_factor * (a.side_p_per_rad * p + a.side_r_per_rad * r);
    let c_roll = a.roll_beta_per_rad * beta
        + a.roll_aileron_per_rad * da
        + a.roll_rudder_per_rad * dr
        + span_factor * (a.roll_p_per_rad * p + a.roll_r_per_rad * r);
    let c_pitch = a.pitch_zero_lift
        + a.pitch_alpha_per_rad * alpha
        + slipstream_ratio * a.pitch_elevator_per_rad * de
        + chord_factor * (a.pitch_q_per_rad * q + a.pitch_alpha_dot_per_rad * alpha_dot_radps);
    let c_yaw = a.yaw_beta_per_rad * beta
        + a.yaw_aileron_per_rad * da
        + slipstream_ratio * a.yaw_rudder_per_rad * dr
        + span_factor * (a.yaw_p_per_rad * p + a.yaw_r_per_rad * r);

    let qs = flow.dynamic_pressure_pa * g.wing_area_m2;
    let (sa, ca) = (flow.sin_alpha, flow.cos_alpha);
    let (sb, cb) = (flow.sin_beta, flow.cos_beta);
    // Unit vectors in body axes: along the velocity, and the lift direction.
    let along_velocity = Vector3::new(ca * cb, sb, sa * cb);
    let lift_direction = Vector3::new(sa, 0.0, -ca);
    let force = qs * (-cd * along_velocity + cl * lift_direction + Vector3::new(0.0, cy, 0.0));
    let moment =
        qs * Vector3::new(
            g.wing_span_m * c_roll,
            g.mean_chord_m * c_pitch,
            g.wing_span_m * c_yaw,
        ) + model.aero_reference_point_m().cross(&force);
    (force, moment)
}
