//! The eframe window: the rig views in the centre (the same wgpu scene as headless, drawn
//! into textures shown by egui), live plots below, instruments and algorithm settings on the
//! left, session controls on top.

use super::input::{ControlsConfig, InputMapper, KeyState};
use super::joystick::Joystick;
use super::params_ui;
use super::session::{LiveSession, MAX_CATCH_UP_S};
use crate::cueing::AlgorithmSpec;
use crate::render::gpu::{DEFAULT_SAMPLE_COUNT, SceneRenderer, Target};
use crate::render::{OrbitCamera, RigState, scene};
use eframe::egui;
use egui_plot::{HLine, Legend, Line, Plot, PlotPoints};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// What `washout fly` was asked for.
pub struct FlyOptions {
    pub session: LiveSession,
    pub controls: ControlsConfig,
    pub exit_after_s: Option<f64>,
    pub screenshot: Option<PathBuf>,
    /// Ignore stored settings (window layout and camera still saved on exit).
    pub fresh: bool,
    /// Algorithms given on the command line (override the stored ones).
    pub cueing_given: bool,
}

/// Settings kept between sessions.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default)]
struct Settings {
    camera: OrbitCamera,
    algorithms: Vec<String>,
    plot_page: PlotPage,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            camera: OrbitCamera::default(),
            algorithms: vec!["classical".into()],
            plot_page: PlotPage::SpecificForce,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
enum PlotPage {
    SpecificForce,
    AngularRate,
    Channels,
    Legs,
}

const SETTINGS_KEY: &str = "washout-settings";

/// One rig view: its own renderer (own instance buffers) and egui texture.
struct RigView {
    renderer: SceneRenderer,
    texture: Option<(
        wgpu::Texture,
        wgpu::TextureView,
        egui::TextureId,
        (u32, u32),
    )>,
}

const VIEW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

const LANE_COLORS: [egui::Color32; 4] = [
    egui::Color32::from_rgb(90, 170, 255),
    egui::Color32::from_rgb(255, 150, 60),
    egui::Color32::from_rgb(120, 220, 120),
    egui::Color32::from_rgb(230, 110, 220),
];
const AIRCRAFT_COLOR: egui::Color32 = egui::Color32::from_rgb(235, 235, 235);

struct WashoutApp {
    session: LiveSession,
    mapper: InputMapper,
    joystick: Joystick,
    settings: Settings,
    views: Vec<RigView>,
    last_frame: Option<Instant>,
    started: Instant,
    frame_ms: VecDeque<f64>,
    ui_ms: VecDeque<f64>,
    rate_samples: Vec<f64>,
    exit_after_s: Option<f64>,
    screenshot: Option<PathBuf>,
    screenshot_requested: bool,
    screenshot_done: Arc<AtomicBool>,
    status: String,
    persist: bool,
    live_metrics: Vec<(String, crate::evaluate::Metrics)>,
    metrics_at: Option<Instant>,
}

impl WashoutApp {
    fn new(cc: &eframe::CreationContext<'_>, options: FlyOptions) -> Self {
        let mut settings: Settings = if options.fresh {
            Settings::default()
        } else {
            cc.storage
                .and_then(|s| eframe::get_value(s, SETTINGS_KEY))
                .unwrap_or_default()
        };
        let mut session = options.session;
        if options.cueing_given {
            settings.algorithms = session
                .lanes
                .iter()
                .map(|l| l.lane.spec.label.clone())
                .collect();
        } else if let Ok(specs) = crate::cueing::parse_list(&settings.algorithms.join(",")) {
            // Stored built-in algorithms; stored files that no longer exist are skipped.
            if !specs.is_empty() && specs.len() <= 4 {
                session.lanes.clear();
                for s in specs {
                    let _ = session.add_lane(s);
                }
            }
        }
        // On a software (CPU) adapter, egui's feathered anti-aliasing of shapes doubles the
        // triangles of every plot line; plain edges keep the window near 30 fps there.
        // WASHOUT_WINDOW_AA=1 keeps it.
        let software = cc
            .wgpu_render_state
            .as_ref()
            .is_some_and(|rs| rs.adapter.get_info().device_type == wgpu::DeviceType::Cpu);
        if software && std::env::var("WASHOUT_WINDOW_AA").as_deref() != Ok("1") {
            cc.egui_ctx
                .tessellation_options_mut(|o| o.feathering = false);
        }
        let mut mapper = InputMapper::new(options.controls, session.trim.controls);
        let joystick = Joystick::new(&mut mapper);
        WashoutApp {
            session,
            mapper,
            joystick,
            settings,
            views: Vec::new(),
            last_frame: None,
            started: Instant::now(),
            frame_ms: VecDeque::new(),
            ui_ms: VecDeque::new(),
            rate_samples: Vec::new(),
            exit_after_s: options.exit_after_s,
            screenshot: options.screenshot,
            screenshot_requested: false,
            screenshot_done: Arc::new(AtomicBool::new(false)),
            status: String::new(),
            persist: !options.fresh,
            live_metrics: Vec::new(),
            metrics_at: None,
        }
    }

    fn keys(ctx: &egui::Context) -> KeyState {
        if ctx.egui_wants_keyboard_input() {
            return KeyState::default();
        }
        ctx.input(|i| KeyState {
            push: i.key_down(egui::Key::ArrowUp),
            pull: i.key_down(egui::Key::ArrowDown),
            roll_left: i.key_down(egui::Key::ArrowLeft),
            roll_right: i.key_down(egui::Key::ArrowRight),
            yaw_left: i.key_down(egui::Key::Z),
            yaw_right: i.key_down(egui::Key::X),
            throttle_up: i.key_down(egui::Key::PageUp)
                || i.key_down(egui::Key::Plus)
                || i.key_down(egui::Key::Equals),
            throttle_down: i.key_down(egui::Key::PageDown) || i.key_down(egui::Key::Minus),
        })
    }

    fn top_bar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            let s = &mut self.session;
            if ui
                .button(if s.paused { "Resume" } else { "Pause" })
                .clicked()
                || ui.input(|i| i.key_pressed(egui::Key::P))
            {
                s.paused = !s.paused;
            }
            if ui.button("Reset to trim").clicked() {
                s.scenario = None;
                match s.reset_to_trim() {
                    Ok(()) => self.mapper.set_trim(s.trim.controls),
                    Err(e) => self.status = e.to_string(),
                }
            }
            if ui.button("Re-trim here").clicked() {
                match s.retrim_here() {
                    Ok(()) => self.mapper.set_trim(s.trim.controls),
                    Err(e) => self.status = format!("cannot re-trim here: {e}"),
                }
            }
            ui.menu_button("Play scenario", |ui| {
                for (name, _) in crate::scenario::script::BUILT_IN {
                    if ui.button(*name).clicked() {
                        match crate::scenario::Scenario::load(name).and_then(|sc| {
                            s.play_scenario(sc)
                                .map_err(|e| crate::error::InputError::new(*name, e.to_string()))
                        }) {
                            Ok(()) => self.mapper.set_trim(s.trim.controls),
                            Err(e) => self.status = e.to_string(),
                        }
                        ui.close();
                    }
                }
                if s.scenario.is_some() && ui.button("Stop scenario").clicked() {
                    s.scenario = None;
                    ui.close();
                }
            });
            if s.is_recording() {
                if ui.button("Stop recording").clicked() {
                    self.status = save_recording(s.stop_recording());
                }
            } else if ui.button("Record").clicked() {
                s.start_recording();
            }
            ui.separator();
            let rate = s.sim_rate_hz();
            let target = 1.0 / s.dt_s;
            let rate_text = format!("sim {:.0} Hz / {:.0} Hz", rate, target);
            if s.behind_real_time()
                || (rate > 0.0
                    && rate < 0.99 * target
                    && !s.paused
                    && self.started.elapsed().as_secs_f64() > 2.0)
            {
                ui.colored_label(
                    egui::Color32::from_rgb(255, 170, 60),
                    format!("{rate_text}: BEHIND real time"),
                );
            } else {
                ui.label(rate_text);
            }
            let frame_ms = median(&self.frame_ms);
            ui.label(format!("frame {frame_ms:.1} ms"));
            ui.label(format!("t = {:.1} s", s.t_s));
            if let Some((sc, _)) = &s.scenario {
                ui.label(format!("playing scenario {}", sc.name));
            }
            if let Some(w) = self.mapper.warning() {
                ui.colored_label(
                    egui::Color32::from_rgb(255, 90, 90),
                    format!("WARNING: {w}"),
                );
            } else if let Some(name) = self.joystick.active_name() {
                ui.label(format!("joystick: {name}"));
            } else {
                ui.label("keyboard: arrows, Z/X, PgUp/PgDn");
            }
            if let Some(e) = &s.ended {
                ui.colored_label(
                    egui::Color32::from_rgb(255, 90, 90),
                    format!("STOPPED: {e}"),
                );
            }
            if !self.status.is_empty() {
                ui.label(&self.status);
            }
        });
    }

    fn side_panel(&mut self, ui: &mut egui::Ui) {
        let o = &self.session.last_outputs;
        let c = &self.session.last_controls;
        ui.heading("Flight");
        egui::Grid::new("instruments")
            .num_columns(2)
            .show(ui, |ui| {
                ui.label("airspeed");
                ui.label(format!(
                    "{:.1} m/s ({:.0} kt)",
                    o.airspeed_mps,
                    o.airspeed_mps / 0.514444
                ));
                ui.end_row();
                ui.label("altitude");
                ui.label(format!(
                    "{:.0} m ({:.0} ft)",
                    o.altitude_m,
                    o.altitude_m / 0.3048
                ));
                ui.end_row();
                ui.label("climb");
                ui.label(format!("{:+.1} m/s", o.climb_mps));
                ui.end_row();
                ui.label("roll / pitch");
                ui.label(format!(
                    "{:+.1}° / {:+.1}°",
                    o.roll_rad.to_degrees(),
                    o.pitch_rad.to_degrees()
                ));
                ui.end_row();
                ui.label("heading");
                ui.label(format!("{:.0}°", o.yaw_rad.to_degrees().rem_euclid(360.0)));
                ui.end_row();
                ui.label("α / β");
                ui.label(format!(
                    "{:+.1}° / {:+.1}°",
                    o.alpha_rad.to_degrees(),
                    o.beta_rad.to_degrees()
                ));
                ui.end_row();
            });
        ui.add(
            egui::ProgressBar::new(c.throttle as f32)
                .text(format!("throttle {:.0} %", c.throttle * 100.0)),
        );
        ui.label(format!(
            "elevator {:+.2}  aileron {:+.2}  rudder {:+.2}",
            c.elevator, c.aileron, c.rudder
        ));
        ui.separator();
        ui.heading("Metrics (last 60 s)");
        if self
            .metrics_at
            .is_none_or(|t| t.elapsed().as_secs_f64() > 1.0)
        {
            self.live_metrics = self.session.live_metrics();
            self.metrics_at = Some(Instant::now());
        }
        egui::Grid::new("metrics")
            .num_columns(6)
            .striped(true)
            .show(ui, |ui| {
                for h in ["", "score", "f_x rms", "q rms", "false s", "stroke %"] {
                    ui.label(h);
                }
                ui.end_row();
                for (label, m) in &self.live_metrics {
                    let false_cues: f64 = m
                        .specific_force
                        .iter()
                        .chain(m.rate.iter())
                        .map(|a| a.false_cue_s)
                        .sum();
                    let peak = m
                        .workspace
                        .peak_stroke_use_pct
                        .iter()
                        .cloned()
                        .fold(0.0, f64::max);
                    ui.label(label);
                    ui.label(format!("{:.3}", m.perceived_error_score()));
                    ui.label(format!("{:.3}", m.specific_force[0].rms_error));
                    ui.label(format!("{:.3}", m.rate[1].rms_error.to_degrees()));
                    ui.label(format!("{false_cues:.1}"));
                    ui.label(format!("{peak:.0}"));
                    ui.end_row();
                }
            });
        ui.separator();
        ui.heading("Algorithms");
        let mut remove = None;
        let mut switch: Option<(usize, AlgorithmSpec)> = None;
        let lanes = self.session.lanes.len();
        for (i, l) in self.session.lanes.iter().enumerate() {
            ui.push_id(i, |ui| {
                ui.horizontal(|ui| {
                    let (swatch, _) =
                        ui.allocate_exact_size(egui::vec2(10.0, 10.0), egui::Sense::hover());
                    ui.painter().rect_filled(swatch, 2.0, LANE_COLORS[i % 4]);
                    let mut chosen = l.lane.spec.algorithm.clone();
                    egui::ComboBox::from_id_salt("algorithm")
                        .selected_text(&l.lane.spec.label)
                        .show_ui(ui, |ui| {
                            for name in crate::cueing::params::BUILT_IN_NAMES {
                                ui.selectable_value(&mut chosen, name.to_string(), *name);
                            }
                        });
                    if chosen != l.lane.spec.algorithm
                        && let Some(spec) = crate::cueing::params::built_in(&chosen)
                    {
                        switch = Some((i, spec));
                    }
                    if lanes > 1
                        && ui
                            .small_button("x")
                            .on_hover_text("remove from side-by-side")
                            .clicked()
                    {
                        remove = Some(i);
                    }
                });
                egui::CollapsingHeader::new("parameters")
                    .default_open(false)
                    .show(ui, |ui| {
                        if let Some(spec) = params_ui::edit(ui, &l.lane.spec) {
                            switch = Some((i, spec));
                        }
                    });
            });
        }
        if let Some((i, spec)) = switch {
            if let Err(e) = self.session.switch_algorithm(i, spec) {
                self.status = e.to_string();
            }
            self.settings.algorithms = self
                .session
                .lanes
                .iter()
                .map(|l| l.lane.spec.algorithm.clone())
                .collect();
        }
        if let Some(i) = remove {
            self.session.remove_lane(i);
            self.settings.algorithms = self
                .session
                .lanes
                .iter()
                .map(|l| l.lane.spec.algorithm.clone())
                .collect();
        }
        if lanes < 4 && ui.button("+ add algorithm (side by side)").clicked() {
            let next = crate::cueing::params::BUILT_IN_NAMES[lanes % 4];
            if let Some(mut spec) = crate::cueing::params::built_in(next) {
                while self
                    .session
                    .lanes
                    .iter()
                    .any(|l| l.lane.spec.label == spec.label)
                {
                    spec.label.push('\'');
                }
                if let Err(e) = self.session.add_lane(spec) {
                    self.status = e.to_string();
                }
                self.settings.algorithms = self
                    .session
                    .lanes
                    .iter()
                    .map(|l| l.lane.spec.algorithm.clone())
                    .collect();
            }
        }
    }

    fn plots(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            for (page, name) in [
                (PlotPage::SpecificForce, "specific force"),
                (PlotPage::AngularRate, "angular rate"),
                (PlotPage::Channels, "washout channels"),
                (PlotPage::Legs, "leg lengths"),
            ] {
                ui.selectable_value(&mut self.settings.plot_page, page, name);
            }
            ui.label("(white: aircraft; colours: what each platform delivers)");
        });
        let height = (ui.available_height() - 8.0).max(60.0);
        let s = &self.session;
        let width = (ui.available_width() / 3.0 - 8.0).max(100.0);
        let plot = |id: &str, y_label: &str| {
            Plot::new(id.to_string())
                .height(height)
                .width(width)
                .show_crosshair(false)
                .show_background(false)
                .allow_scroll(false)
                .legend(Legend::default())
                .y_axis_label(y_label.to_string())
                .x_axis_label("t (s)")
        };
        ui.horizontal(|ui| match self.settings.plot_page {
            PlotPage::SpecificForce | PlotPage::AngularRate => {
                let force = self.settings.plot_page == PlotPage::SpecificForce;
                for axis in 0..3 {
                    let (name, unit) = if force {
                        (["f_x", "f_y", "f_z"][axis], "m/s²")
                    } else {
                        (["p", "q", "r"][axis], "rad/s")
                    };
                    plot(name, &format!("{name} ({unit})")).show(ui, |p| {
                        let a = if force {
                            &s.aircraft_history.f[axis]
                        } else {
                            &s.aircraft_history.w[axis]
                        };
                        p.line(
                            Line::new(format!("aircraft {name}"), PlotPoints::Borrowed(a.points()))
                                .color(AIRCRAFT_COLOR),
                        );
                        for (i, l) in s.lanes.iter().enumerate() {
                            let h = if force {
                                &l.history.sim_f[axis]
                            } else {
                                &l.history.sim_w[axis]
                            };
                            p.line(
                                Line::new(
                                    format!("{} sim {name}", l.lane.spec.label),
                                    PlotPoints::Borrowed(h.points()),
                                )
                                .color(LANE_COLORS[i % 4]),
                            );
                        }
                    });
                }
            }
            PlotPage::Channels => {
                plot("hp_accel", "high-passed accel (m/s²)").show(ui, |p| {
                    lane_axis_lines(p, s, &["x", "y", "z"], |h| &h.hp_accel);
                });
                plot("tilt", "tilt (rad), tilt rate (rad/s)").show(ui, |p| {
                    let limit = 3f64.to_radians();
                    p.hline(HLine::new("tilt-rate limit", limit).color(egui::Color32::RED));
                    p.hline(HLine::new("−limit", -limit).color(egui::Color32::RED));
                    for (i, l) in s.lanes.iter().enumerate() {
                        for (k, n) in ["roll", "pitch"].iter().enumerate() {
                            p.line(
                                Line::new(
                                    format!("{} tilt {n}", l.lane.spec.label),
                                    PlotPoints::Borrowed(l.history.tilt[k].points()),
                                )
                                .color(LANE_COLORS[i % 4].gamma_multiply(1.0 - 0.3 * k as f32)),
                            );
                            p.line(
                                Line::new(
                                    format!("{} tilt rate {n}", l.lane.spec.label),
                                    PlotPoints::Borrowed(l.history.tilt_rate[k].points()),
                                )
                                .color(LANE_COLORS[i % 4].gamma_multiply(0.5))
                                .style(egui_plot::LineStyle::dashed_dense()),
                            );
                        }
                    }
                });
                plot("hp_rate", "high-passed rates (rad/s)").show(ui, |p| {
                    lane_axis_lines(p, s, &["roll", "pitch", "yaw"], |h| &h.hp_rate);
                });
            }
            PlotPage::Legs => {
                for (k, lanes) in [(0usize, 0..3usize), (1, 3..6)] {
                    plot(&format!("legs{k}"), "leg length (m)").show(ui, |p| {
                        p.hline(HLine::new("min", s.rig.leg_min_m).color(egui::Color32::RED));
                        p.hline(HLine::new("max", s.rig.leg_max_m).color(egui::Color32::RED));
                        for (i, l) in s.lanes.iter().enumerate() {
                            for leg in lanes.clone() {
                                p.line(
                                    Line::new(
                                        format!("{} leg {}", l.lane.spec.label, leg + 1),
                                        PlotPoints::Borrowed(l.history.legs[leg].points()),
                                    )
                                    .color(
                                        LANE_COLORS[i % 4]
                                            .gamma_multiply(1.0 - 0.2 * (leg % 3) as f32),
                                    ),
                                );
                            }
                        }
                    });
                }
                plot("pose", "stroke use (%)").show(ui, |p| {
                    for (i, l) in s.lanes.iter().enumerate() {
                        if let Some(row) = &l.last {
                            let use_ = scene::stroke_use(&s.rig, &row.legs_m);
                            let bars: Vec<egui_plot::Bar> = use_
                                .iter()
                                .enumerate()
                                .map(|(k, u)| {
                                    egui_plot::Bar::new((k + 1) as f64 + 0.18 * i as f64, u * 100.0)
                                        .width(0.16)
                                })
                                .collect();
                            p.bar_chart(
                                egui_plot::BarChart::new(l.lane.spec.label.clone(), bars)
                                    .color(LANE_COLORS[i % 4]),
                            );
                        }
                    }
                });
            }
        });
    }

    fn rig_views(&mut self, ui: &mut egui::Ui, frame: &eframe::Frame) {
        let Some(render_state) = frame.wgpu_render_state() else {
            ui.label("the 3D view needs the wgpu renderer");
            return;
        };
        let n = self.session.lanes.len().max(1);
        while self.views.len() < n {
            self.views.push(RigView {
                renderer: SceneRenderer::new(
                    &render_state.device,
                    VIEW_FORMAT,
                    window_sample_count(&render_state.adapter),
                ),
                texture: None,
            });
        }
        self.views.truncate(n);
        let avail = ui.available_size();
        let cell = egui::vec2((avail.x / n as f32 - 6.0).max(32.0), avail.y.max(32.0));
        let ppp = ui.ctx().pixels_per_point();
        let size_px = ((cell.x * ppp) as u32, (cell.y * ppp) as u32);
        let mut camera = self.settings.camera;
        ui.horizontal(|ui| {
            for (i, view) in self.views.iter_mut().enumerate() {
                let Some(lane) = self.session.lanes.get(i) else {
                    continue;
                };
                let state = lane
                    .last
                    .map(|r| crate::render::frames::rig_state(&r))
                    .unwrap_or_else(|| RigState::neutral(&self.session.rig));
                let items = scene::build(&self.session.rig, &state);
                let device = &render_state.device;
                if view.texture.as_ref().is_none_or(|t| t.3 != size_px) {
                    let texture = device.create_texture(&wgpu::TextureDescriptor {
                        label: Some("rig view"),
                        size: wgpu::Extent3d {
                            width: size_px.0.max(1),
                            height: size_px.1.max(1),
                            depth_or_array_layers: 1,
                        },
                        mip_level_count: 1,
                        sample_count: 1,
                        dimension: wgpu::TextureDimension::D2,
                        format: VIEW_FORMAT,
                        usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                            | wgpu::TextureUsages::TEXTURE_BINDING,
                        view_formats: &[],
                    });
                    let tv = texture.create_view(&Default::default());
                    let mut r = render_state.renderer.write();
                    let id = match view.texture.take() {
                        Some((_, _, id, _)) => {
                            r.update_egui_texture_from_wgpu_texture(
                                device,
                                &tv,
                                wgpu::FilterMode::Linear,
                                id,
                            );
                            id
                        }
                        None => r.register_native_texture(device, &tv, wgpu::FilterMode::Linear),
                    };
                    view.texture = Some((texture, tv, id, size_px));
                }
                let (_, tv, id, _) = view.texture.as_ref().expect("texture was just created");
                let mut encoder = device.create_command_encoder(&Default::default());
                view.renderer.render(
                    device,
                    &render_state.queue,
                    &mut encoder,
                    Target {
                        view: tv,
                        size: size_px,
                    },
                    &items,
                    &camera,
                );
                render_state.queue.submit([encoder.finish()]);
                let response = ui.add(
                    egui::Image::new(egui::load::SizedTexture::new(*id, cell))
                        .sense(egui::Sense::click_and_drag()),
                );
                ui.painter().text(
                    response.rect.left_top() + egui::vec2(8.0, 6.0),
                    egui::Align2::LEFT_TOP,
                    &lane.lane.spec.label,
                    egui::FontId::proportional(16.0),
                    LANE_COLORS[i % 4],
                );
                if response.dragged_by(egui::PointerButton::Primary) {
                    let d = response.drag_delta();
                    camera.orbit(-d.x as f64 * 0.4, d.y as f64 * 0.3);
                }
                if response.dragged_by(egui::PointerButton::Secondary)
                    || response.dragged_by(egui::PointerButton::Middle)
                {
                    let d = response.drag_delta();
                    camera.pan(-d.x as f64 / cell.x as f64, d.y as f64 / cell.y as f64);
                }
                if response.hovered() {
                    let scroll = ui.input(|inp| inp.smooth_scroll_delta.y);
                    if scroll != 0.0 {
                        camera.zoom((-scroll as f64 * 0.002).exp());
                    }
                }
            }
        });
        self.settings.camera = camera;
    }
}

/// One line per lane and axis of a three-axis channel, shaded per axis.
fn lane_axis_lines<'a>(
    p: &mut egui_plot::PlotUi<'a>,
    session: &'a LiveSession,
    axes: &[&str; 3],
    series: impl Fn(&'a super::session::LaneHistory) -> &'a [super::history::Series; 3],
) {
    for (i, l) in session.lanes.iter().enumerate() {
        for (k, n) in axes.iter().enumerate() {
            p.line(
                Line::new(
                    format!("{} {n}", l.lane.spec.label),
                    PlotPoints::Borrowed(series(&l.history)[k].points()),
                )
                .color(LANE_COLORS[i % 4].gamma_multiply(1.0 - 0.25 * k as f32)),
            );
        }
    }
}

fn median(v: &VecDeque<f64>) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let mut s: Vec<f64> = v.iter().copied().collect();
    s.sort_by(f64::total_cmp);
    s[s.len() / 2]
}

/// Write recorded lanes as `recordings/<unix time>/<label>.csv` (the `run` CSV format).
fn save_recording(lanes: Vec<(String, Vec<crate::scenario::Row>)>) -> String {
    let stamp = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    let dir = PathBuf::from("recordings").join(stamp.to_string());
    if let Err(e) = std::fs::create_dir_all(&dir) {
        return format!("cannot record into {}: {e}", dir.display());
    }
    for (label, rows) in &lanes {
        let path = dir.join(format!("{label}.csv"));
        if let Err(e) = std::fs::write(&path, crate::scenario::recorder::csv_text(rows)) {
            return format!("cannot write {}: {e}", path.display());
        }
    }
    format!("recorded {} lane(s) into {}", lanes.len(), dir.display())
}

impl eframe::App for WashoutApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        let now = Instant::now();
        let ui_start = now;
        let wall_dt = self
            .last_frame
            .map(|t| (now - t).as_secs_f64())
            .unwrap_or(0.0);
        self.last_frame = Some(now);
        if wall_dt > 0.0 {
            self.frame_ms.push_back(wall_dt * 1e3);
            if self.frame_ms.len() > 120 {
                self.frame_ms.pop_front();
            }
        }
        // Input and simulation.
        self.joystick.poll(&mut self.mapper);
        let keys = Self::keys(&ctx);
        let controls = self.mapper.update(&keys, wall_dt.min(MAX_CATCH_UP_S));
        self.session.advance(wall_dt, controls);

        // Panels draw no background of their own: the window's clear colour is the panel
        // colour. On a software rasterizer each full-window fill costs about 12 ms a frame.
        let bare = |margin: f32| egui::Frame::NONE.inner_margin(margin);
        egui::Panel::top("top")
            .frame(bare(4.0))
            .show(ui, |ui| self.top_bar(ui));
        egui::Panel::left("side")
            .frame(bare(6.0))
            .default_size(300.0)
            .resizable(true)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.side_panel(ui));
            });
        let plot_height = (ui.available_height() * 0.42).max(140.0);
        egui::Panel::bottom("plots")
            .frame(bare(4.0))
            .default_size(plot_height)
            .min_size(plot_height)
            .resizable(true)
            .show(ui, |ui| self.plots(ui));
        egui::CentralPanel::default()
            .frame(bare(4.0))
            .show(ui, |ui| self.rig_views(ui, frame));

        // Scripted exit with a screenshot (documentation and the smoke test).
        if let Some(after) = self.exit_after_s
            && self.started.elapsed().as_secs_f64() >= after
        {
            match (&self.screenshot, self.screenshot_requested) {
                (Some(path), false) => {
                    let path = path.clone();
                    let done = self.screenshot_done.clone();
                    ctx.request_screenshot(move |image| {
                        let [w, h] = image.size;
                        let bytes: Vec<u8> =
                            image.pixels.iter().flat_map(|c| c.to_array()).collect();
                        match image::RgbaImage::from_raw(w as u32, h as u32, bytes)
                            .map(|img| img.save(&path))
                        {
                            Some(Ok(())) => eprintln!("saved screenshot {}", path.display()),
                            other => eprintln!(
                                "washout: cannot save screenshot {}: {other:?}",
                                path.display()
                            ),
                        }
                        done.store(true, Ordering::SeqCst);
                    });
                    self.screenshot_requested = true;
                }
                (Some(_), true) if !self.screenshot_done.load(Ordering::SeqCst) => {}
                _ => ctx.send_viewport_cmd(egui::ViewportCommand::Close),
            }
        }
        // One sim-rate sample per second of wall time, for the exit report.
        if self.started.elapsed().as_secs_f64() >= self.rate_samples.len() as f64 + 1.0 {
            self.rate_samples.push(self.session.sim_rate_hz());
        }
        self.ui_ms.push_back(ui_start.elapsed().as_secs_f64() * 1e3);
        if self.ui_ms.len() > 120 {
            self.ui_ms.pop_front();
        }
        ctx.request_repaint();
    }

    fn persist_egui_memory(&self) -> bool {
        self.persist
    }

    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        visuals.panel_fill.to_normalized_gamma_f32()
    }

    fn on_exit(&mut self) {
        // Skip the first 3 s (start-up); report the simulation rate over the rest.
        let rates: Vec<f64> = self.rate_samples.iter().skip(3).copied().collect();
        let (min, max) = rates.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), r| {
            (lo.min(*r), hi.max(*r))
        });
        eprintln!(
            "frame median {:.1} ms (washout's ui() {:.1} ms); sim rate over {} s: min {:.1} Hz, max {:.1} Hz, target {:.0} Hz",
            median(&self.frame_ms),
            median(&self.ui_ms),
            rates.len(),
            min,
            max,
            1.0 / self.session.dt_s
        );
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        if self.persist {
            eframe::set_value(storage, SETTINGS_KEY, &self.settings);
        }
    }
}

/// Open the window and run until it is closed.
pub fn run(options: FlyOptions) -> Result<(), String> {
    let native = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_inner_size([1280.0, 720.0])
            .with_title("washout"),
        renderer: eframe::Renderer::Wgpu,
        // Dithering costs a noise evaluation per pixel; the views are not gradient-heavy.
        dithering: false,
        wgpu_options: eframe::egui_wgpu::WgpuConfiguration {
            surface: eframe::egui_wgpu::SurfaceConfig {
                present_mode: wgpu::PresentMode::AutoNoVsync,
                ..eframe::egui_wgpu::SurfaceConfig::LOW_LATENCY
            },
            ..Default::default()
        },
        ..Default::default()
    };
    eframe::run_native(
        "washout",
        native,
        Box::new(move |cc| Ok(Box::new(WashoutApp::new(cc, options)))),
    )
    .map_err(|e| e.to_string())
}

/// Multisampling of the rig views: 4× on a GPU, 1× on a software (CPU) adapter, where 4×
/// costs more than the whole rest of the frame; `WASHOUT_WINDOW_MSAA=1|4` overrides.
fn window_sample_count(adapter: &wgpu::Adapter) -> u32 {
    match std::env::var("WASHOUT_WINDOW_MSAA").as_deref() {
        Ok("1") => 1,
        Ok("4") => DEFAULT_SAMPLE_COUNT,
        _ if adapter.get_info().device_type == wgpu::DeviceType::Cpu => 1,
        _ => DEFAULT_SAMPLE_COUNT,
    }
}
