//! The rendered hexapod: CPU-side meshes and scene instances (pure), the wgpu renderer that
//! draws them into any texture view, offscreen rendering with read-back, and the headless
//! frame writer.

pub mod camera;
pub mod frames;
pub mod gpu;
pub mod mesh;
pub mod offscreen;
pub mod scene;

pub use camera::OrbitCamera;
pub use offscreen::{Offscreen, RenderError};
pub use scene::RigState;
