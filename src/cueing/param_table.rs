//! One table per algorithm family of its numeric parameters: the key as a parameter file
//! names it, a label and SI unit, the range a file may give, the range of the GUI slider
//! and the range `tune` searches, and where the value lives. Validation, the window's
//! sliders and the tuner all read these tables, so they cannot disagree.

use super::classical::ClassicalParams;
use super::optimal::OptimalParams;
use crate::config::Checker;
use crate::error::InputError;

/// How the window shows a parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slider {
    /// Range in display units.
    pub range: (f64, f64),
    /// Display value = SI value × this (e.g. rad/s → deg/s).
    pub display_scale: f64,
    /// The display unit.
    pub display_unit: &'static str,
    /// A logarithmic slider (weights spanning decades).
    pub logarithmic: bool,
}

/// One numeric parameter of an algorithm family `P`.
#[derive(Clone, Copy)]
pub struct Param<P> {
    /// Key in the family's table of a parameter file (`x.hp_wn_radps`).
    pub key: &'static str,
    /// Short label for the window (`x HP ωn`).
    pub label: &'static str,
    /// SI unit of the value ("" for ratios).
    pub unit: &'static str,
    /// The range a parameter file may give (inclusive).
    pub valid: (f64, f64),
    /// The window's slider, if the parameter has one.
    pub slider: Option<Slider>,
    /// The range `tune` searches, if it searches this parameter.
    pub tune: Option<(f64, f64)>,
    /// Whether the parameter applies to this parameter set (e.g. ω_b only at 3rd order).
    pub applies: fn(&P) -> bool,
    /// Where the value lives.
    pub value: fn(&mut P) -> &mut f64,
}

fn always<P>(_: &P) -> bool {
    true
}

impl<P: Copy> Param<P> {
    fn new(
        key: &'static str,
        label: &'static str,
        unit: &'static str,
        valid: (f64, f64),
        value: fn(&mut P) -> &mut f64,
    ) -> Self {
        Param {
            key,
            label,
            unit,
            valid,
            slider: None,
            tune: None,
            applies: always,
            value,
        }
    }

    fn slider(mut self, lo: f64, hi: f64) -> Self {
        self.slider = Some(Slider {
            range: (lo, hi),
            display_scale: 1.0,
            display_unit: self.unit,
            logarithmic: false,
        });
        self
    }

    /// A slider in degrees per second over a rad/s value; `lo`, `hi` in deg/s.
    fn slider_degps(mut self, lo: f64, hi: f64) -> Self {
        self.slider = Some(Slider {
            range: (lo, hi),
            display_scale: 180.0 / std::f64::consts::PI,
            display_unit: "°/s",
            logarithmic: false,
        });
        self
    }

    fn log_slider(mut self, lo: f64, hi: f64) -> Self {
        self = self.slider(lo, hi);
        if let Some(s) = &mut self.slider {
            s.logarithmic = true;
        }
        self
    }

    fn tune(mut self, lo: f64, hi: f64) -> Self {
        self.tune = Some((lo, hi));
        self
    }

    fn when(mut self, applies: fn(&P) -> bool) -> Self {
        self.applies = applies;
        self
    }

    /// The value in `p`.
    pub fn get(&self, p: &P) -> f64 {
        let mut copy = *p;
        *(self.value)(&mut copy)
    }

    /// Set the value in `p`.
    pub fn set(&self, p: &mut P, v: f64) {
        *(self.value)(p) = v;
    }

    /// Check the value in `p` against the valid range (`prefix` is the file's table).
    pub fn check(&self, p: &P, c: &Checker, prefix: &str) -> Result<(), InputError> {
        let (lo, hi) = self.valid;
        c.range(&format!("{prefix}{}", self.key), self.get(p), lo, hi)
            .map(|_| ())
    }
}

/// Check every applicable parameter of `p` against its table.
pub fn check_all<P: Copy>(
    table: &[Param<P>],
    p: &P,
    c: &Checker,
    prefix: &str,
) -> Result<(), InputError> {
    table
        .iter()
        .filter(|row| (row.applies)(p))
        .try_for_each(|row| row.check(p, c, prefix))
}

fn third_order(p: &ClassicalParams) -> bool {
    p.hp_order == Some(3)
}

fn has_deadzone(p: &ClassicalParams) -> bool {
    p.deadzone.is_some()
}

/// Largest scaled specific-force departure a rig could be asked to reproduce (m/s², 5 g).
pub const MAX_SPECIFIC_FORCE_LIMIT_MPS2: f64 = 50.0;
/// Largest scaled body rate a rig could be asked to reproduce (rad/s).
pub const MAX_ANGULAR_RATE_LIMIT_RADPS: f64 = 10.0;

/// The classical family (`classical`, `classical-3rd`, `deadzone`), in the order the
/// window lists them.
pub fn classical() -> Vec<Param<ClassicalParams>> {
    type P = Param<ClassicalParams>;
    vec![
        P::new("scale", "scale (force)", "", (0.0, 2.0), |p| &mut p.scale)
            .slider(0.0, 1.5)
            .tune(0.05, 1.5),
        P::new("rotational_scale", "scale (rate)", "", (0.0, 2.0), |p| {
            &mut p.rotational_scale
        })
        .slider(0.0, 1.5)
        .tune(0.05, 1.5),
        P::new(
            "specific_force_limit_mps2",
            "force limit",
            "m/s²",
            (1e-3, MAX_SPECIFIC_FORCE_LIMIT_MPS2),
            |p| &mut p.specific_force_limit_mps2,
        ),
        P::new(
            "angular_rate_limit_radps",
            "rate limit",
            "rad/s",
            (1e-3, MAX_ANGULAR_RATE_LIMIT_RADPS),
            |p| &mut p.angular_rate_limit_radps,
        ),
        P::new("x.hp_wn_radps", "x HP ωn", "rad/s", (1e-3, 100.0), |p| {
            &mut p.x.hp_wn_radps
        })
        .slider(0.2, 10.0)
        .tune(0.3, 8.0),
        P::new("y.hp_wn_radps", "y HP ωn", "rad/s", (1e-3, 100.0), |p| {
            &mut p.y.hp_wn_radps
        })
        .slider(0.2, 10.0)
        .tune(0.3, 8.0),
        P::new("z.hp_wn_radps", "z HP ωn", "rad/s", (1e-3, 100.0), |p| {
            &mut p.z.hp_wn_radps
        })
        .slider(0.2, 10.0)
        .tune(0.3, 8.0),
        P::new("x.hp_zeta", "x HP ζ", "", (0.05, 5.0), |p| {
            &mut p.x.hp_zeta
        })
        .slider(0.3, 2.0)
        .tune(0.4, 2.0),
        P::new("y.hp_zeta", "y HP ζ", "", (0.05, 5.0), |p| {
            &mut p.y.hp_zeta
        })
        .slider(0.3, 2.0)
        .tune(0.4, 2.0),
        P::new("z.hp_zeta", "z HP ζ", "", (0.05, 5.0), |p| {
            &mut p.z.hp_zeta
        })
        .slider(0.3, 2.0)
        .tune(0.4, 2.0),
        P::new("x.hp_wb_radps", "x HP ωb", "rad/s", (1e-3, 100.0), |p| {
            &mut p.x.hp_wb_radps
        })
        .slider(0.05, 5.0)
        .tune(0.05, 5.0)
        .when(third_order),
        P::new("y.hp_wb_radps", "y HP ωb", "rad/s", (1e-3, 100.0), |p| {
            &mut p.y.hp_wb_radps
        })
        .slider(0.05, 5.0)
        .tune(0.05, 5.0)
        .when(third_order),
        P::new("z.hp_wb_radps", "z HP ωb", "rad/s", (1e-3, 100.0), |p| {
            &mut p.z.hp_wb_radps
        })
        .slider(0.05, 5.0)
        .tune(0.05, 5.0)
        .when(third_order),
        P::new(
            "x.lp_wn_radps",
            "x tilt LP ωn",
            "rad/s",
            (1e-3, 100.0),
            |p| &mut p.x.lp_wn_radps,
        )
        .slider(0.2, 15.0)
        .tune(0.3, 15.0),
        P::new(
            "y.lp_wn_radps",
            "y tilt LP ωn",
            "rad/s",
            (1e-3, 100.0),
            |p| &mut p.y.lp_wn_radps,
        )
        .slider(0.2, 15.0)
        .tune(0.3, 15.0),
        P::new("x.lp_zeta", "x tilt LP ζ", "", (0.05, 5.0), |p| {
            &mut p.x.lp_zeta
        }),
        P::new("y.lp_zeta", "y tilt LP ζ", "", (0.05, 5.0), |p| {
            &mut p.y.lp_zeta
        }),
        P::new(
            "tilt_rate_limit_radps",
            "tilt-rate limit",
            "rad/s",
            (1e-3, 1.0),
            |p| &mut p.tilt_rate_limit_radps,
        )
        .slider_degps(0.5, 20.0)
        .tune(0.017, 0.105),
        P::new(
            "tilt_accel_limit_radps2",
            "tilt accel limit",
            "rad/s²",
            (1e-3, 100.0),
            |p| &mut p.tilt_accel_limit_radps2,
        )
        .slider(0.05, 5.0),
        P::new(
            "roll.hp_wn_radps",
            "roll HP ωb",
            "rad/s",
            (1e-3, 100.0),
            |p| &mut p.roll.hp_wn_radps,
        )
        .slider(0.1, 5.0)
        .tune(0.1, 5.0),
        P::new(
            "pitch.hp_wn_radps",
            "pitch HP ωb",
            "rad/s",
            (1e-3, 100.0),
            |p| &mut p.pitch.hp_wn_radps,
        )
        .slider(0.1, 5.0)
        .tune(0.1, 5.0),
        P::new(
            "yaw.hp_wn_radps",
            "yaw HP ωb",
            "rad/s",
            (1e-3, 100.0),
            |p| &mut p.yaw.hp_wn_radps,
        )
        .slider(0.1, 5.0)
        .tune(0.1, 5.0),
        P::new(
            "deadzone.threshold_mps2",
            "dead-zone threshold",
            "m/s²",
            (1e-3, 10.0),
            |p| {
                &mut p
                    .deadzone
                    .get_or_insert_with(Default::default)
                    .threshold_mps2
            },
        )
        .slider(0.05, 1.0)
        .tune(0.1, 0.5)
        .when(has_deadzone),
        P::new(
            "deadzone.return_accel_mps2",
            "return accel",
            "m/s²",
            (1e-3, 10.0),
            |p| {
                &mut p
                    .deadzone
                    .get_or_insert_with(Default::default)
                    .return_accel_mps2
            },
        )
        .slider(0.02, 1.0)
        .tune(0.05, 0.5)
        .when(has_deadzone),
    ]
}

/// The optimal family, in the order the window lists them.
pub fn optimal() -> Vec<Param<OptimalParams>> {
    type P = Param<OptimalParams>;
    let mut t = vec![
        P::new("scale", "scale (force)", "", (0.0, 2.0), |p| &mut p.scale)
            .slider(0.0, 1.5)
            .tune(0.1, 1.5),
        P::new("rotational_scale", "scale (rate)", "", (0.0, 2.0), |p| {
            &mut p.rotational_scale
        })
        .slider(0.0, 1.5)
        .tune(0.1, 1.5),
        P::new(
            "specific_force_limit_mps2",
            "force limit",
            "m/s²",
            (1e-3, MAX_SPECIFIC_FORCE_LIMIT_MPS2),
            |p| &mut p.specific_force_limit_mps2,
        ),
        P::new(
            "angular_rate_limit_radps",
            "rate limit",
            "rad/s",
            (1e-3, MAX_ANGULAR_RATE_LIMIT_RADPS),
            |p| &mut p.angular_rate_limit_radps,
        ),
        P::new(
            "input_bandwidth_radps",
            "input model γ",
            "rad/s",
            (1e-3, 100.0),
            |p| &mut p.input_bandwidth_radps,
        )
        .slider(0.1, 5.0)
        .tune(0.1, 5.0),
        P::new("otolith.gain", "otolith gain", "", (1e-3, 100.0), |p| {
            &mut p.otolith.gain
        }),
        P::new("otolith.tau_a_s", "otolith τa", "s", (1e-3, 1000.0), |p| {
            &mut p.otolith.tau_a_s
        }),
        P::new("otolith.tau_l_s", "otolith τL", "s", (1e-3, 1000.0), |p| {
            &mut p.otolith.tau_l_s
        }),
        P::new("otolith.tau_s_s", "otolith τs", "s", (1e-3, 1000.0), |p| {
            &mut p.otolith.tau_s_s
        }),
    ];
    t.extend(canal_rows());
    t.extend(coupled_rows());
    t.extend([
        P::new(
            "heave.q_force",
            "heave Q force error",
            "",
            (0.0, 1e9),
            |p| &mut p.heave.q_force,
        ),
        P::new(
            "heave.rd_position_integral",
            "heave R_d ∫x",
            "",
            (1e-9, 1e9),
            |p| &mut p.heave.rd_position_integral,
        ),
        P::new("heave.rd_position", "heave R_d x", "", (0.0, 1e9), |p| {
            &mut p.heave.rd_position
        }),
        P::new("heave.rd_velocity", "heave R_d ẋ", "", (0.0, 1e9), |p| {
            &mut p.heave.rd_velocity
        }),
        P::new("heave.r_accel", "heave R accel", "", (1e-9, 1e9), |p| {
            &mut p.heave.r_accel
        }),
        P::new("yaw.q_rate", "yaw Q rate error", "", (0.0, 1e9), |p| {
            &mut p.yaw.q_rate
        }),
        P::new(
            "yaw.rd_angle_integral",
            "yaw R_d ∫ψ",
            "",
            (1e-9, 1e9),
            |p| &mut p.yaw.rd_angle_integral,
        ),
        P::new("yaw.rd_angle", "yaw R_d ψ", "", (0.0, 1e9), |p| {
            &mut p.yaw.rd_angle
        }),
        P::new("yaw.r_rate", "yaw R rate", "", (1e-9, 1e9), |p| {
            &mut p.yaw.r_rate
        }),
    ]);
    t
}

/// The three time constants of one semicircular-canal model (s).
macro_rules! canal_rows {
    ($canal:ident, $name:literal) => {
        [
            Param::new(
                concat!(stringify!($canal), ".tau_l_s"),
                concat!($name, " canal τL"),
                "s",
                (1e-3, 1000.0),
                |p: &mut OptimalParams| &mut p.$canal.tau_l_s,
            ),
            Param::new(
                concat!(stringify!($canal), ".tau_s_s"),
                concat!($name, " canal τs"),
                "s",
                (1e-3, 1000.0),
                |p: &mut OptimalParams| &mut p.$canal.tau_s_s,
            ),
            Param::new(
                concat!(stringify!($canal), ".tau_a_s"),
                concat!($name, " canal τa"),
                "s",
                (1e-3, 1000.0),
                |p: &mut OptimalParams| &mut p.$canal.tau_a_s,
            ),
        ]
    };
}

fn canal_rows() -> Vec<Param<OptimalParams>> {
    let mut rows = Vec::with_capacity(9);
    rows.extend(canal_rows!(canal_roll, "roll"));
    rows.extend(canal_rows!(canal_pitch, "pitch"));
    rows.extend(canal_rows!(canal_yaw, "yaw"));
    rows
}

/// The weights of one coupled channel (`surge` or `sway`): Q on the perceived force and rate
/// errors, R_d on ∫x, x, ẋ and the tilt angle, R on the acceleration and tilt-rate commands.
macro_rules! coupled_rows {
    ($channel:ident) => {
        [
            Param::new(
                concat!(stringify!($channel), ".q_force"),
                concat!(stringify!($channel), " Q force error"),
                "",
                (0.0, 1e9),
                |p: &mut OptimalParams| &mut p.$channel.q_force,
            )
            .log_slider(0.01, 100.0)
            .tune(0.05, 20.0),
            Param::new(
                concat!(stringify!($channel), ".q_rate"),
                concat!(stringify!($channel), " Q rate error"),
                "",
                (0.0, 1e9),
                |p: &mut OptimalParams| &mut p.$channel.q_rate,
            )
            .log_slider(0.01, 100.0)
            .tune(0.5, 200.0),
            Param::new(
                concat!(stringify!($channel), ".rd_position_integral"),
                concat!(stringify!($channel), " R_d ∫position"),
                "",
                (1e-9, 1e9),
                |p: &mut OptimalParams| &mut p.$channel.rd_position_integral,
            ),
            Param::new(
                concat!(stringify!($channel), ".rd_position"),
                concat!(stringify!($channel), " R_d position"),
                "1/m²",
                (0.0, 1e9),
                |p: &mut OptimalParams| &mut p.$channel.rd_position,
            )
            .log_slider(0.01, 1000.0)
            .tune(0.5, 500.0),
            Param::new(
                concat!(stringify!($channel), ".rd_velocity"),
                concat!(stringify!($channel), " R_d velocity"),
                "",
                (0.0, 1e9),
                |p: &mut OptimalParams| &mut p.$channel.rd_velocity,
            )
            .tune(0.02, 50.0),
            Param::new(
                concat!(stringify!($channel), ".rd_angle"),
                concat!(stringify!($channel), " R_d tilt angle"),
                "",
                (0.0, 1e9),
                |p: &mut OptimalParams| &mut p.$channel.rd_angle,
            )
            .tune(0.002, 5.0),
            Param::new(
                concat!(stringify!($channel), ".r_accel"),
                concat!(stringify!($channel), " R accel"),
                "",
                (1e-9, 1e9),
                |p: &mut OptimalParams| &mut p.$channel.r_accel,
            )
            .log_slider(0.001, 10.0)
            .tune(0.002, 5.0),
            Param::new(
                concat!(stringify!($channel), ".r_rate"),
                concat!(stringify!($channel), " R tilt rate"),
                "",
                (1e-9, 1e9),
                |p: &mut OptimalParams| &mut p.$channel.r_rate,
            )
            .log_slider(0.01, 100.0)
            .tune(0.2, 500.0),
        ]
    };
}

/// Surge and sway weights (the two coupled channels).
fn coupled_rows() -> Vec<Param<OptimalParams>> {
    let mut rows = Vec::with_capacity(16);
    rows.extend(coupled_rows!(surge));
    rows.extend(coupled_rows!(sway));
    rows
}

/// The MPC family (`mpc`): weights per second of horizon, the horizon and grid in seconds,
/// the limits in SI units. `preview` is a boolean and not in this table.
pub fn mpc() -> Vec<Param<crate::cueing::mpc::MpcParams>> {
    type P = Param<crate::cueing::mpc::MpcParams>;
    let weight = |key, label, unit, value: fn(&mut crate::cueing::mpc::MpcParams) -> &mut f64| {
        P::new(key, label, unit, (0.0, 1e6), value).log_slider(1e-4, 1e4)
    };
    vec![
        P::new("scale", "scale (force)", "", (0.0, 2.0), |p| &mut p.scale).slider(0.0, 1.5),
        P::new("rotational_scale", "scale (rate)", "", (0.0, 2.0), |p| {
            &mut p.rotational_scale
        })
        .slider(0.0, 1.5),
        P::new(
            "specific_force_limit_mps2",
            "force limit",
            "m/s²",
            (1e-3, MAX_SPECIFIC_FORCE_LIMIT_MPS2),
            |p| &mut p.specific_force_limit_mps2,
        ),
        P::new(
            "angular_rate_limit_radps",
            "rate limit",
            "rad/s",
            (1e-3, MAX_ANGULAR_RATE_LIMIT_RADPS),
            |p| &mut p.angular_rate_limit_radps,
        ),
        P::new("horizon_s", "horizon", "s", (0.2, 10.0), |p| {
            &mut p.horizon_s
        })
        .slider(0.5, 4.0),
        P::new("grid_s", "grid step", "s", (0.005, 1.0), |p| &mut p.grid_s).slider(0.02, 0.3),
        P::new(
            "control_smoothing_s",
            "control smoothing",
            "s",
            (0.0, 1.0),
            |p| &mut p.control_smoothing_s,
        )
        .slider(0.0, 0.2),
        P::new("control_blocks", "control blocks", "", (1.0, 200.0), |p| {
            &mut p.control_blocks
        }),
        P::new(
            "control_rate_hz",
            "control rate",
            "Hz",
            (1.0, 1000.0),
            |p| &mut p.control_rate_hz,
        )
        .slider(10.0, 200.0),
        P::new(
            "reference_decay_radps",
            "reference decay",
            "rad/s",
            (0.0, 100.0),
            |p| &mut p.reference_decay_radps,
        )
        .slider(0.0, 5.0),
        P::new(
            "rate_reference_decay_radps",
            "rate reference decay",
            "rad/s",
            (0.0, 100.0),
            |p| &mut p.rate_reference_decay_radps,
        )
        .slider(0.0, 5.0),
        P::new("otolith.gain", "otolith gain", "", (1e-3, 100.0), |p| {
            &mut p.otolith.gain
        }),
        P::new("otolith.tau_a_s", "otolith τa", "s", (1e-3, 1000.0), |p| {
            &mut p.otolith.tau_a_s
        }),
        P::new("otolith.tau_l_s", "otolith τL", "s", (1e-3, 1000.0), |p| {
            &mut p.otolith.tau_l_s
        }),
        P::new("otolith.tau_s_s", "otolith τS", "s", (1e-3, 1000.0), |p| {
            &mut p.otolith.tau_s_s
        }),
        weight("q_force", "Q force", "(m/s²)⁻²/s", |p| &mut p.q_force).tune(0.1, 10.0),
        weight("q_force_z", "Q force z", "(m/s²)⁻²/s", |p| {
            &mut p.q_force_z
        })
        .tune(0.1, 10.0),
        weight("q_rate", "Q rate", "(rad/s)⁻²/s", |p| &mut p.q_rate).tune(1000.0, 300000.0),
        weight("w_position", "pull x", "m⁻²/s", |p| &mut p.w_position).tune(0.1, 20.0),
        weight("w_velocity", "pull ẋ", "(m/s)⁻²/s", |p| {
            &mut p.w_velocity
        })
        .tune(0.01, 10.0),
        weight("w_tilt", "pull tilt", "rad⁻²/s", |p| &mut p.w_tilt).tune(0.001, 1.0),
        weight("w_angle", "pull angle", "rad⁻²/s", |p| &mut p.w_angle).tune(0.1, 20.0),
        weight("r_accel", "R accel", "(m/s²)⁻²/s", |p| &mut p.r_accel).tune(1e-4, 0.1),
        weight("r_rate", "R rate", "(rad/s)⁻²/s", |p| &mut p.r_rate).tune(1e-3, 1.0),
        weight("r_jerk", "R jerk", "(m/s³)⁻²/s", |p| &mut p.r_jerk),
        weight("r_angular_accel", "R ang. accel", "(rad/s²)⁻²/s", |p| {
            &mut p.r_angular_accel
        }),
        P::new(
            "tilt_rate_limit_radps",
            "tilt rate limit",
            "rad/s",
            (1e-3, 1.0),
            |p| &mut p.tilt_rate_limit_radps,
        )
        .slider_degps(0.5, 10.0),
        P::new(
            "rate_limit_radps",
            "rate limit (cue)",
            "rad/s",
            (1e-3, 5.0),
            |p| &mut p.rate_limit_radps,
        )
        .slider_degps(1.0, 60.0),
        P::new(
            "velocity_limit_mps",
            "velocity limit",
            "m/s",
            (1e-3, 5.0),
            |p| &mut p.velocity_limit_mps,
        )
        .slider(0.05, 1.0),
        P::new(
            "accel_limit_mps2",
            "accel limit",
            "m/s²",
            (1e-3, 50.0),
            |p| &mut p.accel_limit_mps2,
        )
        .slider(0.5, 20.0),
        P::new(
            "leg_stroke_share",
            "leg stroke share",
            "",
            (0.05, 1.0),
            |p| &mut p.leg_stroke_share,
        )
        .slider(0.3, 1.0),
        P::new("workspace_share.x", "share x", "", (0.0, 1.0), |p| {
            &mut p.workspace_share.x
        }),
        P::new("workspace_share.y", "share y", "", (0.0, 1.0), |p| {
            &mut p.workspace_share.y
        }),
        P::new("workspace_share.z", "share z", "", (0.0, 1.0), |p| {
            &mut p.workspace_share.z
        }),
        P::new("workspace_share.roll", "share roll", "", (0.0, 1.0), |p| {
            &mut p.workspace_share.roll
        }),
        P::new(
            "workspace_share.pitch",
            "share pitch",
            "",
            (0.0, 1.0),
            |p| &mut p.workspace_share.pitch,
        ),
        P::new("workspace_share.yaw", "share yaw", "", (0.0, 1.0), |p| {
            &mut p.workspace_share.yaw
        }),
        P::new(
            "washout_radps",
            "fallback washout",
            "rad/s",
            (1e-3, 100.0),
            |p| &mut p.washout_radps,
        ),
        P::new(
            "solver_max_iter",
            "active-set changes",
            "",
            (1.0, 10_000.0),
            |p| &mut p.solver_max_iter,
        ),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn consistent<P: Copy>(table: &[Param<P>], defaults: &P) {
        for row in table {
            let (lo, hi) = row.valid;
            assert!(lo < hi, "{}", row.key);
            if let Some(s) = row.slider {
                let (a, b) = (s.range.0 / s.display_scale, s.range.1 / s.display_scale);
                assert!(
                    lo <= a && b <= hi,
                    "{}: slider {a}…{b} outside {lo}…{hi}",
                    row.key
                );
            }
            if let Some((a, b)) = row.tune {
                assert!(
                    lo <= a && b <= hi,
                    "{}: tune {a}…{b} outside {lo}…{hi}",
                    row.key
                );
            }
            if (row.applies)(defaults) {
                let v = row.get(defaults);
                assert!((lo..=hi).contains(&v), "{}: default {v}", row.key);
            }
        }
        let mut keys: Vec<&str> = table.iter().map(|r| r.key).collect();
        keys.sort();
        keys.dedup();
        assert_eq!(keys.len(), table.len(), "a key appears twice");
    }

    #[test]
    fn slider_and_tuning_ranges_lie_inside_the_valid_ranges() {
        for name in ["classical", "classical-3rd", "deadzone"] {
            if let Some(crate::cueing::params::AlgorithmParams::Classical(p)) =
                crate::cueing::params::built_in(name).map(|s| s.params)
            {
                consistent(&classical(), &p);
            }
        }
        consistent(&optimal(), &OptimalParams::default());
        consistent(&mpc(), &crate::cueing::mpc::MpcParams::default());
    }
}
