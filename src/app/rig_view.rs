//! The rig views in the centre: one per lane, each the same wgpu scene as headless rendering
//! drawn into its own texture that egui shows, side by side under one orbit camera (drag to
//! orbit, right/middle-drag to pan, scroll to zoom).

use super::palette;
use super::session::LiveSession;
use crate::render::gpu::{DEFAULT_SAMPLE_COUNT, SceneRenderer, Target};
use crate::render::{OrbitCamera, RigState, scene};
use eframe::egui;
use eframe::egui_wgpu::RenderState;

const VIEW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// A view's texture: the wgpu texture, its view, egui's id for it and its size (px).
struct ViewTexture {
    _texture: wgpu::Texture,
    view: wgpu::TextureView,
    id: egui::TextureId,
    size_px: (u32, u32),
}

/// One rig view: its own renderer (own instance buffers) and texture.
struct RigView {
    renderer: SceneRenderer,
    texture: Option<ViewTexture>,
}

/// The rig views panel.
pub struct RigViews {
    views: Vec<RigView>,
    /// The camera every view shares.
    pub camera: OrbitCamera,
}

impl RigViews {
    /// No views yet, looking through `camera`.
    pub fn new(camera: OrbitCamera) -> Self {
        RigViews {
            views: Vec::new(),
            camera,
        }
    }

    /// Render and show one view per lane; the pointer moves the camera.
    pub fn ui(&mut self, ui: &mut egui::Ui, frame: &eframe::Frame, session: &LiveSession) {
        let Some(render_state) = frame.wgpu_render_state() else {
            ui.label("the 3D view needs the wgpu renderer");
            return;
        };
        let n = session.lane_count().max(1);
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
        let camera = &mut self.camera;
        ui.horizontal(|ui| {
            for (i, (view, (spec, lane))) in self.views.iter_mut().zip(session.lanes()).enumerate()
            {
                let state = lane
                    .last
                    .map(|r| crate::render::frames::rig_state(&r))
                    .unwrap_or_else(|| RigState::neutral(session.rig()));
                let items = scene::build(session.rig(), &state);
                let texture = texture_of_size(&mut view.texture, render_state, size_px);
                let mut encoder = render_state
                    .device
                    .create_command_encoder(&Default::default());
                view.renderer.render(
                    &render_state.device,
                    &render_state.queue,
                    &mut encoder,
                    Target {
                        view: &texture.view,
                        size: size_px,
                    },
                    &items,
                    camera,
                );
                render_state.queue.submit([encoder.finish()]);
                let response = ui.add(
                    egui::Image::new(egui::load::SizedTexture::new(texture.id, cell))
                        .sense(egui::Sense::click_and_drag()),
                );
                ui.painter().text(
                    response.rect.left_top() + egui::vec2(8.0, 6.0),
                    egui::Align2::LEFT_TOP,
                    &spec.label,
                    egui::FontId::proportional(16.0),
                    palette::lane(i),
                );
                camera_ui(ui, &response, cell, camera);
            }
        });
    }
}

/// A view's texture at `size_px`, (re)created and registered with egui when the size changed.
fn texture_of_size<'a>(
    slot: &'a mut Option<ViewTexture>,
    rs: &RenderState,
    size_px: (u32, u32),
) -> &'a ViewTexture {
    if slot.as_ref().is_none_or(|t| t.size_px != size_px) {
        let device = &rs.device;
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
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let view = texture.create_view(&Default::default());
        let mut r = rs.renderer.write();
        let id = match slot.take() {
            Some(old) => {
                r.update_egui_texture_from_wgpu_texture(
                    device,
                    &view,
                    wgpu::FilterMode::Linear,
                    old.id,
                );
                old.id
            }
            None => r.register_native_texture(device, &view, wgpu::FilterMode::Linear),
        };
        *slot = Some(ViewTexture {
            _texture: texture,
            view,
            id,
            size_px,
        });
    }
    slot.as_ref().expect("texture was just created")
}

/// Orbit, pan and zoom the camera with the pointer over a view.
fn camera_ui(ui: &egui::Ui, response: &egui::Response, cell: egui::Vec2, camera: &mut OrbitCamera) {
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
