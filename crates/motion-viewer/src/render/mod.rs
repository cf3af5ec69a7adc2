//! The 3D view's rendering: camera, meshes, scene data and the wgpu renderer.

pub mod callback;
pub mod camera;
pub mod gpu;
pub mod lod;
pub mod mesh;
pub mod scene;

pub use camera::{OrbitCamera, UpAxisView};
pub use gpu::{DetailCounts, DrawCounts, SceneRenderer};
pub use scene::{SceneData, SceneInput};
