//! Rendering without a window: an own wgpu device (any adapter, software included: lavapipe
//! or llvmpipe), a colour texture, and read-back into an RGBA image.

use super::camera::OrbitCamera;
use super::gpu::{DEFAULT_SAMPLE_COUNT, SceneRenderer, Target};
use super::scene::Item;

/// Why offscreen rendering is unavailable.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No graphics adapter could be found.
    #[error(
        "no graphics adapter found (install a Vulkan or OpenGL driver; software ones such as mesa's lavapipe or llvmpipe work): {0}"
    )]
    NoAdapter(String),
    /// The adapter's device could not be opened.
    #[error("cannot open the graphics device: {0}")]
    Device(String),
    /// Copying or mapping the rendered frame failed.
    #[error("reading the frame back failed: {0}")]
    Readback(String),
}

/// An RGBA8 (sRGB) frame.
pub type Frame = image::RgbaImage;

/// What adapter was used.
#[derive(Debug, Clone)]
pub struct AdapterDescription {
    /// Adapter (GPU or software renderer) name.
    pub name: String,
    /// Graphics backend (`Vulkan`, `Gl`, …).
    pub backend: String,
    /// Device type (`DiscreteGpu`, `Cpu`, …).
    pub device_type: String,
}

/// An own wgpu device with a colour target of fixed size, rendering scenes into images.
pub struct Offscreen {
    device: wgpu::Device,
    queue: wgpu::Queue,
    /// The adapter the device was opened on.
    pub adapter: AdapterDescription,
    renderer: SceneRenderer,
    size: (u32, u32),
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    readback: wgpu::Buffer,
    padded_row_bytes: u32,
}

const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

impl Offscreen {
    /// Open a device (honouring `WGPU_BACKEND` and friends) and targets of `width × height`,
    /// with 4× multisampling.
    pub fn new(width: u32, height: u32) -> Result<Offscreen, RenderError> {
        Self::with_options(width, height, None, DEFAULT_SAMPLE_COUNT)
    }

    /// `backends`: restrict the adapter search (tests pin Vulkan so golden images come from
    /// one driver). `sample_count`: 1 (no anti-aliasing, fastest on software adapters) or 4.
    pub fn with_options(
        width: u32,
        height: u32,
        backends: Option<wgpu::Backends>,
        sample_count: u32,
    ) -> Result<Offscreen, RenderError> {
        if sample_count != 1 && sample_count != 4 {
            return Err(RenderError::Device(format!(
                "sample count {sample_count} is not 1 or 4"
            )));
        }
        quiet_device_select_probe();
        let mut descriptor = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        if let Some(b) = backends {
            descriptor.backends = b;
        }
        let instance = wgpu::Instance::new(descriptor);
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::from_env().unwrap_or_default(),
            force_fallback_adapter: false,
            compatible_surface: None,
            apply_limit_buckets: false,
        }))
        .map_err(|e| RenderError::NoAdapter(e.to_string()))?;
        let info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("washout offscreen"),
            required_limits: wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
            ..Default::default()
        }))
        .map_err(|e| RenderError::Device(e.to_string()))?;
        let renderer = SceneRenderer::new(&device, FORMAT, sample_count);
        let (texture, view, readback, padded_row_bytes) = Self::targets(&device, width, height);
        Ok(Offscreen {
            adapter: AdapterDescription {
                name: info.name.clone(),
                backend: format!("{:?}", info.backend),
                device_type: format!("{:?}", info.device_type),
            },
            device,
            queue,
            renderer,
            size: (width, height),
            texture,
            view,
            readback,
            padded_row_bytes,
        })
    }

    fn targets(
        device: &wgpu::Device,
        width: u32,
        height: u32,
    ) -> (wgpu::Texture, wgpu::TextureView, wgpu::Buffer, u32) {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("offscreen colour"),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = texture.create_view(&Default::default());
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let padded = (width * 4).div_ceil(align) * align;
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: (padded * height) as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        (texture, view, readback, padded)
    }

    /// Frame size (width, height) (px).
    pub fn size(&self) -> (u32, u32) {
        self.size
    }

    /// Draw `items` and read the frame back.
    pub fn render(&mut self, items: &[Item], camera: &OrbitCamera) -> Result<Frame, RenderError> {
        let (w, h) = self.size;
        let mut encoder = self.device.create_command_encoder(&Default::default());
        self.renderer.render(
            &self.device,
            &self.queue,
            &mut encoder,
            Target {
                view: &self.view,
                size: self.size,
            },
            items,
            camera,
        );
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row_bytes),
                    rows_per_image: Some(h),
                },
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        self.queue.submit([encoder.finish()]);
        let slice = self.readback.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        rx.recv()
            .map_err(|e| RenderError::Readback(e.to_string()))?
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let mut pixels = Vec::with_capacity((w * h * 4) as usize);
        {
            let data = slice
                .get_mapped_range()
                .map_err(|e| RenderError::Readback(e.to_string()))?;
            for row in 0..h as usize {
                let start = row * self.padded_row_bytes as usize;
                pixels.extend_from_slice(&data[start..start + (w * 4) as usize]);
            }
        }
        self.readback.unmap();
        Frame::from_raw(w, h, pixels)
            .ok_or_else(|| RenderError::Readback("frame size mismatch".into()))
    }
}

/// Mesa's implicit Vulkan layer `VK_LAYER_MESA_device_select` asks the Wayland compositor
/// which GPU drives the display; without `XDG_RUNTIME_DIR` (headless runs, CI) libwayland
/// prints `error: XDG_RUNTIME_DIR is invalid or not set in the environment.` to stderr on
/// every instance, although nothing failed. Offscreen rendering has no display to match, so
/// where no Wayland session can exist the layer is switched off with its own documented
/// switch (`NODEVICE_SELECT=1`) before the first instance. A user's explicit setting of
/// `NODEVICE_SELECT` is kept.
fn quiet_device_select_probe() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let runtime_dir_ok = std::env::var_os("XDG_RUNTIME_DIR")
            .is_some_and(|d| std::path::Path::new(&d).is_absolute());
        if !runtime_dir_ok && std::env::var_os("NODEVICE_SELECT").is_none() {
            // SAFETY: runs once, before this process creates its first wgpu instance, so no
            // graphics driver code is reading the environment concurrently; Rust's own
            // environment access is serialised by std.
            unsafe { std::env::set_var("NODEVICE_SELECT", "1") };
        }
    });
}
