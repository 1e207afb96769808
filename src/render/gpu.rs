//! The wgpu side of the scene: pipeline, mesh and instance buffers, and a `render` that draws
//! the items into any colour texture view (a window's egui texture or an offscreen target),
//! with a depth buffer and 4× multisampling resolved into the target.

use super::camera::OrbitCamera;
use super::mesh::{self, Mesh, Vertex};
use super::scene::{Instance, Item, Shape};
use bytemuck::{Pod, Zeroable};
use wgpu::util::DeviceExt;

/// Source of the scene shader (validated by naga in the tests).
pub const SCENE_WGSL: &str = include_str!("../../shaders/scene.wgsl");
/// Default multisampling of the window view; headless frames choose their own.
pub const DEFAULT_SAMPLE_COUNT: u32 = 4;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
const SHAPES: [Shape; 3] = [Shape::Cylinder, Shape::Cube, Shape::Sphere];

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct Globals {
    clip_from_world: [[f32; 4]; 4],
    light_dir: [f32; 4],
    eye: [f32; 4],
    ambient: [f32; 4],
}

struct GpuMesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
}

struct Targets {
    size: (u32, u32),
    /// Multisampled colour, absent when the sample count is 1.
    msaa: Option<wgpu::TextureView>,
    depth: wgpu::TextureView,
}

/// A colour texture view to draw into and its size in pixels.
#[derive(Clone, Copy)]
pub struct Target<'a> {
    /// The single-sampled colour view; with multisampling the renderer resolves into it.
    pub view: &'a wgpu::TextureView,
    /// Its size (width, height) (px).
    pub size: (u32, u32),
}

/// Background colour (linear RGB).
pub const CLEAR: wgpu::Color = wgpu::Color {
    r: 0.055,
    g: 0.06,
    b: 0.075,
    a: 1.0,
};

/// GPU resources of the scene for one colour format.
pub struct SceneRenderer {
    format: wgpu::TextureFormat,
    sample_count: u32,
    pipeline: wgpu::RenderPipeline,
    grid_pipeline: wgpu::RenderPipeline,
    grid: wgpu::Buffer,
    grid_vertex_count: u32,
    globals: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    meshes: Vec<GpuMesh>,
    instances: wgpu::Buffer,
    instance_capacity: usize,
    targets: Option<Targets>,
}

/// Depth test and write, nearer wins.
fn depth_state() -> wgpu::DepthStencilState {
    wgpu::DepthStencilState {
        format: DEPTH_FORMAT,
        depth_write_enabled: Some(true),
        depth_compare: Some(wgpu::CompareFunction::Less),
        stencil: Default::default(),
        bias: Default::default(),
    }
}

/// Opaque colour output.
fn color_target(format: wgpu::TextureFormat) -> wgpu::ColorTargetState {
    wgpu::ColorTargetState {
        format,
        blend: Some(wgpu::BlendState::REPLACE),
        write_mask: wgpu::ColorWrites::ALL,
    }
}

fn upload(device: &wgpu::Device, m: &Mesh) -> GpuMesh {
    GpuMesh {
        vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("mesh vertices"),
            contents: bytemuck::cast_slice(&m.vertices),
            usage: wgpu::BufferUsages::VERTEX,
        }),
        indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("mesh indices"),
            contents: bytemuck::cast_slice(&m.indices),
            usage: wgpu::BufferUsages::INDEX,
        }),
        index_count: m.indices.len() as u32,
    }
}

fn instance_buffer(device: &wgpu::Device, capacity: usize) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("instances"),
        size: (capacity * std::mem::size_of::<Instance>()) as u64,
        usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

impl SceneRenderer {
    /// Pipeline for colour `format` with `sample_count` samples per pixel (1 or 4).
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat, sample_count: u32) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("scene.wgsl"),
            source: wgpu::ShaderSource::Wgsl(SCENE_WGSL.into()),
        });
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("globals"),
            size: std::mem::size_of::<Globals>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("globals layout"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("globals"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: globals.as_entire_binding(),
            }],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("scene layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let vertex_attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
        let instance_attributes = wgpu::vertex_attr_array![
            2 => Float32x4, 3 => Float32x4, 4 => Float32x4, 5 => Float32x4,
            6 => Float32x4, 7 => Float32x4, 8 => Float32x4, 9 => Float32x4
        ];
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("scene"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[
                    Some(wgpu::VertexBufferLayout {
                        array_stride: std::mem::size_of::<Vertex>() as u64,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &vertex_attributes,
                    }),
                    Some(wgpu::VertexBufferLayout {
                        array_stride: std::mem::size_of::<Instance>() as u64,
                        step_mode: wgpu::VertexStepMode::Instance,
                        attributes: &instance_attributes,
                    }),
                ],
            },
            primitive: wgpu::PrimitiveState {
                cull_mode: Some(wgpu::Face::Back),
                ..Default::default()
            },
            depth_stencil: Some(depth_state()),
            multisample: wgpu::MultisampleState {
                count: sample_count,
                ..Default::default()
            },
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(color_target(format))],
            }),
            multiview_mask: None,
            cache: None,
        });
        let grid_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("grid"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_line"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<Vertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &vertex_attributes,
                })],
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::LineList,
                ..Default::default()
            },
            depth_stencil: Some(depth_state()),
            multisample: wgpu::MultisampleState {
                count: sample_count,
                ..Default::default()
            },
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_line"),
                compilation_options: Default::default(),
                targets: &[Some(color_target(format))],
            }),
            multiview_mask: None,
            cache: None,
        });
        let grid_vertices = mesh::grid_lines(2.0, 0.25, 0.045);
        let grid = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("grid"),
            contents: bytemuck::cast_slice(&grid_vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let meshes = vec![
            upload(device, &mesh::cylinder(18)),
            upload(device, &mesh::cube()),
            upload(device, &mesh::sphere(8, 14)),
        ];
        let instance_capacity = 256;
        SceneRenderer {
            format,
            sample_count,
            pipeline,
            grid_pipeline,
            grid,
            grid_vertex_count: grid_vertices.len() as u32,
            globals,
            bind_group,
            meshes,
            instances: instance_buffer(device, instance_capacity),
            instance_capacity,
            targets: None,
        }
    }

    /// The colour format this renderer's pipelines draw into.
    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    fn ensure_targets(&mut self, device: &wgpu::Device, size: (u32, u32)) {
        if self.targets.as_ref().is_some_and(|t| t.size == size) {
            return;
        }
        let extent = wgpu::Extent3d {
            width: size.0,
            height: size.1,
            depth_or_array_layers: 1,
        };
        let make = |format, label| {
            device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: extent,
                    mip_level_count: 1,
                    sample_count: self.sample_count,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                    view_formats: &[],
                })
                .create_view(&Default::default())
        };
        self.targets = Some(Targets {
            size,
            msaa: (self.sample_count > 1).then(|| make(self.format, "msaa colour")),
            depth: make(DEPTH_FORMAT, "depth"),
        });
    }

    /// Record the drawing of `items` into `target` (this renderer's format).
    pub fn render(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        target: Target<'_>,
        items: &[Item],
        camera: &OrbitCamera,
    ) {
        let size = (target.size.0.max(1), target.size.1.max(1));
        let target = target.view;
        self.ensure_targets(device, size);
        // Instances grouped by shape, in SHAPES order.
        let mut instances: Vec<Instance> = Vec::with_capacity(items.len());
        let mut ranges = [0u32..0u32, 0..0, 0..0];
        for (k, shape) in SHAPES.iter().enumerate() {
            let start = instances.len() as u32;
            instances.extend(
                items
                    .iter()
                    .filter(|i| i.shape == *shape)
                    .map(|i| i.instance),
            );
            ranges[k] = start..instances.len() as u32;
        }
        if instances.len() > self.instance_capacity {
            self.instance_capacity = instances.len().next_power_of_two();
            self.instances = instance_buffer(device, self.instance_capacity);
        }
        queue.write_buffer(&self.instances, 0, bytemuck::cast_slice(&instances));
        let eye = camera.eye_m();
        let clip = camera.clip_from_world(size.0 as f64 / size.1 as f64);
        let globals = Globals {
            clip_from_world: std::array::from_fn(|c| std::array::from_fn(|r| clip[(r, c)] as f32)),
            // Light from above (−z), front-left.
            light_dir: [0.35, -0.45, -0.82, 0.0],
            eye: [eye.x as f32, eye.y as f32, eye.z as f32, 1.0],
            ambient: [0.28, 0.29, 0.32, 0.0],
        };
        queue.write_buffer(&self.globals, 0, bytemuck::bytes_of(&globals));
        let targets = self
            .targets
            .as_ref()
            .expect("targets exist after ensure_targets");
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("scene"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: targets.msaa.as_ref().unwrap_or(target),
                depth_slice: None,
                resolve_target: targets.msaa.as_ref().map(|_| target),
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(CLEAR),
                    store: if targets.msaa.is_some() {
                        wgpu::StoreOp::Discard
                    } else {
                        wgpu::StoreOp::Store
                    },
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &targets.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_pipeline(&self.grid_pipeline);
        pass.set_vertex_buffer(0, self.grid.slice(..));
        pass.draw(0..self.grid_vertex_count, 0..1);
        pass.set_pipeline(&self.pipeline);
        pass.set_vertex_buffer(1, self.instances.slice(..));
        for (k, m) in self.meshes.iter().enumerate() {
            if ranges[k].is_empty() {
                continue;
            }
            pass.set_vertex_buffer(0, m.vertices.slice(..));
            pass.set_index_buffer(m.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..m.index_count, 0, ranges[k].clone());
        }
    }
}
