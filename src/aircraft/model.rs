//! Aircraft data files (`aircraft/*.toml`): mass, inertia, geometry, aerodynamic coefficients,
//! control limits, engine and propeller. Every field carries its unit in its name; unknown
//! fields are an error. Angles in the file are in degrees only where the name ends in `_deg`.

use crate::config::Source;
use crate::error::InputError;
use crate::table::Table1;
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// The aircraft files built into the binary.
pub const BUILT_IN: &[(&str, &str)] = &[
    ("c172", include_str!("../../aircraft/c172.toml")),
    ("navion", include_str!("../../aircraft/navion.toml")),
];

/// One aircraft data file (`aircraft/*.toml`) as written, before conversion to SI.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AircraftFile {
    /// The aircraft's name.
    pub name: String,
    /// Free text about the aircraft and its data sources (optional).
    #[serde(default)]
    pub description: String,
    /// Mass and inertia (`[mass]`).
    pub mass: MassFile,
    /// Wing geometry and pilot position (`[geometry]`).
    pub geometry: GeometryFile,
    /// Aerodynamic coefficients (`[aero]`).
    pub aero: AeroCoefficients,
    /// Control-surface travel (`[controls]`).
    pub controls: ControlLimitsFile,
    /// Piston engine (`[engine]`).
    pub engine: EngineFile,
    /// Fixed-pitch propeller (`[propeller]`).
    pub propeller: PropellerFile,
}

/// Mass and inertia about the centre of gravity, body axes (`[mass]`).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MassFile {
    /// Mass m (kg).
    pub mass_kg: f64,
    /// Roll moment of inertia Ixx (kg·m²).
    pub ixx_kgm2: f64,
    /// Pitch moment of inertia Iyy (kg·m²).
    pub iyy_kgm2: f64,
    /// Yaw moment of inertia Izz (kg·m²).
    pub izz_kgm2: f64,
    /// Product of inertia Ixz (kg·m²), entering the tensor as −Ixz; 0 if omitted.
    #[serde(default)]
    pub ixz_kgm2: f64,
}

/// Reference geometry for the coefficients, and the pilot's position (`[geometry]`).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeometryFile {
    /// Reference wing area S (m²).
    pub wing_area_m2: f64,
    /// Wing span b (m).
    pub wing_span_m: f64,
    /// Mean aerodynamic chord c̄ (m).
    pub mean_chord_m: f64,
    /// Pilot's head relative to the centre of gravity, body axes (x fwd, y right, z down), m.
    pub pilot_position_m: [f64; 3],
}

/// Non-dimensional aerodynamic coefficients and stability/control derivatives. Rate
/// derivatives multiply the non-dimensional rates `q c̄/(2V)`, `p b/(2V)`, `r b/(2V)`,
/// `α̇ c̄/(2V)`; control derivatives multiply the surface deflection in rad.
/// Sign conventions: positive elevator deflection is trailing edge down (nose down),
/// positive aileron deflection rolls right, positive rudder deflection yaws the nose left
/// (Nelson / JSBSim); the cockpit `rudder` command is positive for nose right.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AeroCoefficients {
    /// Lift coefficient vs angle of attack, rows `[alpha_rad, CL]`; the stall is in the table.
    pub lift_alpha_table: Table1,
    /// Lift due to elevator CL_δe (1/rad).
    pub lift_elevator_per_rad: f64,
    /// Lift due to pitch rate CL_q (1/rad, per unit `q c̄/(2V)`).
    pub lift_q_per_rad: f64,
    /// Lift due to angle-of-attack rate CL_α̇ (1/rad, per unit `α̇ c̄/(2V)`).
    pub lift_alpha_dot_per_rad: f64,
    /// Drag polar `CD = cd0 + k·CL² + CD_β|β| + CD_stall·max(0, |α| − α_stall)`.
    pub drag_zero_lift: f64,
    /// Induced-drag factor k in `k·CL²`.
    pub drag_induced_factor: f64,
    /// Drag due to sideslip CD_β, multiplies |β| (1/rad).
    pub drag_beta_per_rad: f64,
    /// Post-stall drag slope CD_stall, multiplies `max(0, |α| − α_stall)` (1/rad).
    pub drag_post_stall_per_rad: f64,
    /// Side force due to sideslip CY_β (1/rad).
    pub side_beta_per_rad: f64,
    /// Side force due to rudder CY_δr (1/rad).
    pub side_rudder_per_rad: f64,
    /// Side force due to roll rate CY_p (1/rad, per unit `p b/(2V)`).
    pub side_p_per_rad: f64,
    /// Side force due to yaw rate CY_r (1/rad, per unit `r b/(2V)`).
    pub side_r_per_rad: f64,
    /// Rolling moment due to sideslip Cl_β (dihedral effect, 1/rad).
    pub roll_beta_per_rad: f64,
    /// Roll damping Cl_p (1/rad, per unit `p b/(2V)`).
    pub roll_p_per_rad: f64,
    /// Rolling moment due to yaw rate Cl_r (1/rad, per unit `r b/(2V)`).
    pub roll_r_per_rad: f64,
    /// Rolling moment due to aileron Cl_δa (1/rad).
    pub roll_aileron_per_rad: f64,
    /// Rolling moment due to rudder Cl_δr (1/rad).
    pub roll_rudder_per_rad: f64,
    /// Pitching moment at zero angle of attack Cm₀.
    pub pitch_zero_lift: f64,
    /// Pitch stiffness Cm_α (1/rad).
    pub pitch_alpha_per_rad: f64,
    /// Pitch damping Cm_q (1/rad, per unit `q c̄/(2V)`).
    pub pitch_q_per_rad: f64,
    /// Pitching moment due to angle-of-attack rate Cm_α̇ (1/rad, per unit `α̇ c̄/(2V)`).
    pub pitch_alpha_dot_per_rad: f64,
    /// Pitching moment due to elevator Cm_δe (1/rad).
    pub pitch_elevator_per_rad: f64,
    /// Yawing moment due to sideslip Cn_β (weathercock stability, 1/rad).
    pub yaw_beta_per_rad: f64,
    /// Yawing moment due to roll rate Cn_p (1/rad, per unit `p b/(2V)`).
    pub yaw_p_per_rad: f64,
    /// Yaw damping Cn_r (1/rad, per unit `r b/(2V)`).
    pub yaw_r_per_rad: f64,
    /// Yawing moment due to aileron Cn_δa (adverse yaw, 1/rad).
    pub yaw_aileron_per_rad: f64,
    /// Yawing moment due to rudder Cn_δr (1/rad).
    pub yaw_rudder_per_rad: f64,
}

/// Control-surface travel at full control, in degrees as the file gives it (`[controls]`).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlLimitsFile {
    /// Trailing-edge-up deflection at elevator command −1 (pull), degrees.
    pub elevator_max_up_deg: f64,
    /// Trailing-edge-down deflection at elevator command +1 (push), degrees.
    pub elevator_max_down_deg: f64,
    /// Aileron deflection at full aileron command, either way (degrees).
    pub aileron_max_deg: f64,
    /// Rudder deflection at full rudder command, either way (degrees).
    pub rudder_max_deg: f64,
}

/// Piston engine (`[engine]`).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EngineFile {
    /// Sea-level shaft power at full throttle and rated speed (W).
    pub max_power_w: f64,
    /// Rated engine speed (rev/min).
    pub rated_rpm: f64,
    /// Fraction of full-throttle torque delivered at throttle 0.
    pub idle_torque_fraction: f64,
    /// First-order lag of engine power behind the throttle (s).
    pub power_time_constant_s: f64,
}

/// Fixed-pitch propeller (`[propeller]`).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PropellerFile {
    /// Propeller diameter D (m).
    pub diameter_m: f64,
    /// Rotating inertia of propeller and engine (kg·m²).
    pub inertia_kgm2: f64,
    /// Thrust coefficient C_T vs advance ratio J, rows `[J, C_T]`.
    pub thrust_coefficient_table: Table1,
    /// Power coefficient C_P vs advance ratio J, rows `[J, C_P]`.
    pub power_coefficient_table: Table1,
}

/// Surface travel at full control deflection (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlLimits {
    /// Trailing edge up (full pull).
    pub elevator_up_rad: f64,
    /// Trailing edge down (full push).
    pub elevator_down_rad: f64,
    /// Either way.
    pub aileron_rad: f64,
    /// Either way.
    pub rudder_rad: f64,
}

/// An aircraft in SI units, ready for the equations of motion. The values derived from the
/// file are read through accessors so they cannot disagree with it.
#[derive(Debug, Clone)]
pub struct AircraftModel {
    /// The aircraft's name (from its file).
    pub name: String,
    /// Where the model came from (a file path or `built-in aircraft NAME`), for messages.
    source_name: String,
    file: AircraftFile,
    mass_kg: f64,
    inertia_kgm2: Matrix3<f64>,
    inertia_inv: Matrix3<f64>,
    pilot_position_m: Vector3<f64>,
    elevator_max_up_rad: f64,
    elevator_max_down_rad: f64,
    aileron_max_rad: f64,
    rudder_max_rad: f64,
    alpha_stall_rad: f64,
}

impl AircraftModel {
    /// The file's values as given (coefficients, engine, propeller).
    pub fn file(&self) -> &AircraftFile {
        &self.file
    }

    /// Mass (kg).
    pub fn mass_kg(&self) -> f64 {
        self.mass_kg
    }

    /// Inertia tensor about the cg, body axes (kg·m²).
    pub fn inertia_kgm2(&self) -> &Matrix3<f64> {
        &self.inertia_kgm2
    }

    /// Inverse of the inertia tensor (1/(kg·m²)).
    pub fn inertia_inv(&self) -> &Matrix3<f64> {
        &self.inertia_inv
    }

    /// Pilot's head relative to the cg, body axes (m).
    pub fn pilot_position_m(&self) -> &Vector3<f64> {
        &self.pilot_position_m
    }

    /// Elevator travel up and down, aileron and rudder travel at full control (rad).
    pub fn control_limits_rad(&self) -> ControlLimits {
        ControlLimits {
            elevator_up_rad: self.elevator_max_up_rad,
            elevator_down_rad: self.elevator_max_down_rad,
            aileron_rad: self.aileron_max_rad,
            rudder_rad: self.rudder_max_rad,
        }
    }

    /// Angle of attack of the lift table's maximum (rad).
    pub fn alpha_stall_rad(&self) -> f64 {
        self.alpha_stall_rad
    }

    /// Where the model came from: a file path or `built-in aircraft NAME`.
    pub fn source_name(&self) -> &str {
        &self.source_name
    }

    /// Load a built-in aircraft by name, or a file by path.
    pub fn load(name_or_path: &str) -> Result<Self, InputError> {
        let (name, text) = crate::config::read_named(BUILT_IN, name_or_path, "aircraft")?;
        Self::from_toml(&Source::new(name, &text))
    }

    /// Parse and check an aircraft file's text; errors name the field and line.
    pub fn from_toml(source: &Source) -> Result<Self, InputError> {
        let file: AircraftFile = source.parse()?;
        let c = source.checker();
        let m = &file.mass;
        c.positive("mass.mass_kg", m.mass_kg)?;
        c.positive("mass.ixx_kgm2", m.ixx_kgm2)?;
        c.positive("mass.iyy_kgm2", m.iyy_kgm2)?;
        c.positive("mass.izz_kgm2", m.izz_kgm2)?;
        c.finite("mass.ixz_kgm2", m.ixz_kgm2)?;
        if m.ixz_kgm2.powi(2) >= m.ixx_kgm2 * m.izz_kgm2 {
            return Err(c.error("mass.ixz_kgm2", "inertia matrix is not positive definite"));
        }
        let g = &file.geometry;
        c.positive("geometry.wing_area_m2", g.wing_area_m2)?;
        c.positive("geometry.wing_span_m", g.wing_span_m)?;
        c.positive("geometry.mean_chord_m", g.mean_chord_m)?;
        for v in g.pilot_position_m {
            c.range("geometry.pilot_position_m", v, -20.0, 20.0)?;
        }
        let a = &file.aero;
        for (name, v) in [
            ("lift_elevator_per_rad", a.lift_elevator_per_rad),
            ("lift_q_per_rad", a.lift_q_per_rad),
            ("lift_alpha_dot_per_rad", a.lift_alpha_dot_per_rad),
            ("drag_beta_per_rad", a.drag_beta_per_rad),
            ("side_beta_per_rad", a.side_beta_per_rad),
            ("side_rudder_per_rad", a.side_rudder_per_rad),
            ("side_p_per_rad", a.side_p_per_rad),
            ("side_r_per_rad", a.side_r_per_rad),
            ("roll_beta_per_rad", a.roll_beta_per_rad),
            ("roll_p_per_rad", a.roll_p_per_rad),
            ("roll_r_per_rad", a.roll_r_per_rad),
            ("roll_aileron_per_rad", a.roll_aileron_per_rad),
            ("roll_rudder_per_rad", a.roll_rudder_per_rad),
            ("pitch_zero_lift", a.pitch_zero_lift),
            ("pitch_alpha_per_rad", a.pitch_alpha_per_rad),
            ("pitch_q_per_rad", a.pitch_q_per_rad),
            ("pitch_alpha_dot_per_rad", a.pitch_alpha_dot_per_rad),
            ("pitch_elevator_per_rad", a.pitch_elevator_per_rad),
            ("yaw_beta_per_rad", a.yaw_beta_per_rad),
            ("yaw_p_per_rad", a.yaw_p_per_rad),
            ("yaw_r_per_rad", a.yaw_r_per_rad),
            ("yaw_aileron_per_rad", a.yaw_aileron_per_rad),
            ("yaw_rudder_per_rad", a.yaw_rudder_per_rad),
        ] {
            c.range(&format!("aero.{name}"), v, -100.0, 100.0)?;
        }
        c.range("aero.drag_zero_lift", a.drag_zero_lift, 0.0, 1.0)?;
        c.range("aero.drag_induced_factor", a.drag_induced_factor, 0.0, 1.0)?;
        c.range(
            "aero.drag_post_stall_per_rad",
            a.drag_post_stall_per_rad,
            0.0,
            10.0,
        )?;
        let k = &file.controls;
        c.range(
            "controls.elevator_max_up_deg",
            k.elevator_max_up_deg,
            0.0,
            60.0,
        )?;
        c.range(
            "controls.elevator_max_down_deg",
            k.elevator_max_down_deg,
            0.0,
            60.0,
        )?;
        c.range("controls.aileron_max_deg", k.aileron_max_deg, 0.0, 60.0)?;
        c.range("controls.rudder_max_deg", k.rudder_max_deg, 0.0, 60.0)?;
        let e = &file.engine;
        c.positive("engine.max_power_w", e.max_power_w)?;
        c.positive("engine.rated_rpm", e.rated_rpm)?;
        c.range(
            "engine.idle_torque_fraction",
            e.idle_torque_fraction,
            0.0,
            1.0,
        )?;
        c.range(
            "engine.power_time_constant_s",
            e.power_time_constant_s,
            0.001,
            60.0,
        )?;
        let p = &file.propeller;
        c.positive("propeller.diameter_m", p.diameter_m)?;
        c.positive("propeller.inertia_kgm2", p.inertia_kgm2)?;

        let inertia = Matrix3::new(
            m.ixx_kgm2,
            0.0,
            -m.ixz_kgm2,
            0.0,
            m.iyy_kgm2,
            0.0,
            -m.ixz_kgm2,
            0.0,
            m.izz_kgm2,
        );
        let inertia_inv = inertia
            .try_inverse()
            .ok_or_else(|| c.error("mass.ixx_kgm2", "inertia matrix is singular"))?;
        Ok(AircraftModel {
            name: file.name.clone(),
            source_name: source.name.clone(),
            mass_kg: m.mass_kg,
            inertia_kgm2: inertia,
            inertia_inv,
            pilot_position_m: Vector3::from(g.pilot_position_m),
            elevator_max_up_rad: k.elevator_max_up_deg.to_radians(),
            elevator_max_down_rad: k.elevator_max_down_deg.to_radians(),
            aileron_max_rad: k.aileron_max_deg.to_radians(),
            rudder_max_rad: k.rudder_max_deg.to_radians(),
            alpha_stall_rad: a.lift_alpha_table.argmax_x(),
            file,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn built_in_aircraft_load() {
        for (name, _) in BUILT_IN {
            let m = AircraftModel::load(name).unwrap();
            assert_eq!(&m.name, name);
            assert!(m.mass_kg > 500.0);
        }
    }

    #[test]
    fn unknown_field_is_named() {
        let text = BUILT_IN[0].1.replace("mass_kg", "mass_lb");
        let err = AircraftModel::from_toml(&Source::new("x.toml", &text)).unwrap_err();
        assert_eq!(err.field.as_deref(), Some("mass_lb"));
        assert!(err.line.is_some());
    }
}
