//! motion-viewer: design and inspect rational B-spline motions interactively.
//!
//! The paper's program done properly: load poses, turn the methods on and off, drag
//! the controls and watch the motions change. egui (eframe) draws the interface; the
//! 3D view is rendered with wgpu through an `egui_wgpu` paint callback, the same
//! renderer that writes headless screenshots (`--screenshot`).
//!
//! Layout: [`app`] holds the state and the worker thread that computes motions,
//! [`ui`] the panel and view, [`render`] the camera, meshes, scene data and GPU
//! renderer, [`input`] loading, watching and dialogs, [`headless`] offscreen frames,
//! [`error`] the one error type.

pub mod app;
pub mod cli;
pub mod error;
pub mod headless;
pub mod input;
pub mod layers;
pub mod render;
pub mod ui;

pub use app::ViewerApp;
pub use cli::Args;
pub use error::ViewerError;

/// The bundled default input: four poses spread through space (seed format).
pub const DEFAULT_POSES: &[u8] = include_bytes!("../../../assets/poses.txt");
