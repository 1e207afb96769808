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
        let (u, v, w) = (
            velocity_body_mps.x,
            velocity_body_mps.y,
            velocity_body_mps.z,
        );
        let uw = (u * u + w * w).sqrt();
        let airspeed = (uw * uw + v * v).sqrt();
        let (sin_alpha, cos_alpha) = if uw > 1e-12 {
            (w / uw, u / uw)
        } else {
            (0.0, 1.0)
        };
        let (sin_beta, cos_beta) = if airspeed > 1e-9 {
            ((v / airspeed).clamp(-1.0, 1.0), uw / airspeed)
        } else {
            (0.0, 1.0)
        };
        Flow {
            airspeed_mps: airspeed,
            alpha_rad: w.atan2(u),
            beta_rad: sin_beta.asin(),
            dynamic_pressure_pa: 0.5 * density_kgpm3 * airspeed * airspeed,
            sin_alpha,
            cos_alpha,
            sin_beta,
            cos_beta,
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
    let a = &model.file().aero;
    let g = &model.file().geometry;
    let (alpha, beta) = (flow.alpha_rad, flow.beta_rad);
    let v = flow.airspeed_mps.max(MIN_AIRSPEED_FOR_RATES_MPS);
    let (p, q, r) = (rates_body_radps.x, rates_body_radps.y, rates_body_radps.z);
    let chord_factor = g.mean_chord_m / (2.0 * v);
    let span_factor = g.wing_span_m / (2.0 * v);
    let (de, da, dr) = (
        deflections.elevator_rad,
        deflections.aileron_rad,
        deflections.rudder_rad,
    );

    let cl = a.lift_alpha_table.eval(alpha)
        + a.lift_elevator_per_rad * de
        + chord_factor * (a.lift_q_per_rad * q + a.lift_alpha_dot_per_rad * alpha_dot_radps);
    let cd_alpha = match &a.drag_alpha_table {
        Some(table) => table.eval(alpha),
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
