//! The eframe window: the app struct that owns the session and the panels, wires them
//! together each frame, and the eframe glue. Layout: the top bar, the side panel on the left,
//! the plots below and the rig views in the centre.

use super::frame_stats::FrameStats;
use super::input::{ControlsConfig, InputMapper};
use super::joystick::Joystick;
use super::keyboard;
use super::plots::Plots;
use super::recordings;
use super::rig_view::RigViews;
use super::scripted_exit::ScriptedExit;
use super::session::{LiveSession, MAX_CATCH_UP_S};
use super::settings::{self, SETTINGS_KEY, Settings};
use super::side_panel::SidePanel;
use super::status::Status;
use super::top_bar::{TopBar, TopBarInputs};
use eframe::egui;
use std::path::PathBuf;
use std::time::Instant;

/// What `washout fly` was asked for.
pub struct FlyOptions {
    /// The session to fly (trimmed, lanes from `--cueing`, maybe a scenario playing).
    pub session: LiveSession,
    /// Joystick and keyboard mapping.
    pub controls: ControlsConfig,
    /// Close the window after this many seconds.
    pub exit_after_s: Option<f64>,
    /// Save a screenshot here before closing (with `exit_after_s`).
    pub screenshot: Option<PathBuf>,
    /// Ignore stored settings and store none (eframe still keeps the window size).
    pub fresh: bool,
    /// Algorithms given on the command line (override the stored ones).
    pub cueing_given: bool,
    /// Rig output profile to connect at start (parked until Engage).
    pub rig_profile: Option<String>,
}

/// The app: the session, the input, the panels.
struct WashoutApp {
    session: LiveSession,
    mapper: InputMapper,
    joystick: Joystick,
    status: Status,
    stats: FrameStats,
    exit: ScriptedExit,
    top_bar: TopBar,
    side_panel: SidePanel,
    plots: Plots,
    rig_views: RigViews,
    /// Whether settings are stored (not with `--fresh`).
    persist: bool,
}

impl WashoutApp {
    fn new(cc: &eframe::CreationContext<'_>, options: FlyOptions) -> Self {
        let stored: Settings = if options.fresh {
            Settings::default()
        } else {
            cc.storage
                .and_then(|s| eframe::get_value(s, SETTINGS_KEY))
                .unwrap_or_default()
        };
        let mut session = options.session;
        let mut status = Status::default();
        if !options.cueing_given {
            let warnings = settings::restore_lanes(&mut session, &stored.algorithms);
            if !warnings.is_empty() {
                status.warn(warnings.join("; "));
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
        let mut mapper = InputMapper::new(options.controls, session.trim().controls);
        let joystick = Joystick::new(&mut mapper);
        let side_panel = SidePanel::new(&session, options.rig_profile.as_deref(), &mut status);
        WashoutApp {
            session,
            mapper,
            joystick,
            status,
            stats: FrameStats::new(),
            exit: ScriptedExit::new(options.exit_after_s, options.screenshot),
            top_bar: TopBar,
            side_panel,
            plots: Plots::new(stored.plot_page),
            rig_views: RigViews::new(stored.camera),
            persist: !options.fresh,
        }
    }

    /// The settings of the session as it is now (the one place they are taken from).
    fn settings(&self) -> Settings {
        Settings::capture(&self.session, self.rig_views.camera, self.plots.page)
    }

    /// Save every recording the session finished by itself (reset, re-trim, scenario start,
    /// removed lane).
    fn save_finished_recordings(&mut self) {
        for recording in self.session.take_finished_recordings() {
            recordings::save(&recording, &mut self.status);
        }
    }
}

impl eframe::App for WashoutApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        let began = Instant::now();
        let wall_dt = self.stats.begin_frame(began);

        // Input and simulation.
        self.joystick.poll(&mut self.mapper);
        let keys = keyboard::keys(&ctx);
        let controls = self.mapper.update(&keys, wall_dt.min(MAX_CATCH_UP_S));
        self.session.advance(wall_dt, controls);
        self.side_panel.rig.keys(&ctx);
        self.side_panel.rig.feed(&self.session);

        // Panels draw no background of their own: the window's clear colour is the panel
        // colour. On a software rasterizer each full-window fill costs about 12 ms a frame.
        let bare = |margin: f32| egui::Frame::NONE.inner_margin(margin);
        egui::Panel::top("top").frame(bare(4.0)).show(ui, |ui| {
            let inputs = TopBarInputs {
                mapper: &mut self.mapper,
                joystick: &self.joystick,
                stats: &self.stats,
            };
            self.top_bar
                .ui(ui, &mut self.session, inputs, &mut self.status);
        });
        egui::Panel::left("side")
            .frame(bare(6.0))
            .default_size(300.0)
            .resizable(true)
            .show(ui, |ui| {
                let changed = egui::ScrollArea::vertical()
                    .show(ui, |ui| {
                        self.side_panel.ui(ui, &mut self.session, &mut self.status)
                    })
                    .inner;
                if changed {
                    self.mapper.set_trim(self.session.trim().controls);
                }
            });
        let plot_height = (ui.available_height() * 0.42).max(140.0);
        egui::Panel::bottom("plots")
            .frame(bare(4.0))
            .default_size(plot_height)
            .min_size(plot_height)
            .resizable(true)
            .show(ui, |ui| self.plots.ui(ui, &self.session));
        egui::CentralPanel::default()
            .frame(bare(4.0))
            .show(ui, |ui| self.rig_views.ui(ui, frame, &self.session));
        self.save_finished_recordings();

        self.exit.update(&ctx, self.stats.uptime_s());
        self.stats.end_frame(began, self.session.sim_rate_hz());
        ctx.request_repaint();
    }

    fn persist_egui_memory(&self) -> bool {
        self.persist
    }

    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        visuals.panel_fill.to_normalized_gamma_f32()
    }

    fn on_exit(&mut self) {
        // A recording still running is finished, not lost.
        if self.session.is_recording() {
            let recording = self.session.stop_recording();
            recordings::save(&recording, &mut self.status);
            eprintln!("{}", self.status.text());
        }
        eprintln!("{}", self.stats.report(1.0 / self.session.dt_s()));
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        if self.persist {
            eframe::set_value(storage, SETTINGS_KEY, &self.settings());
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
