//! motion-viewer: design and inspect rational B-spline motions interactively.
//!
//! The paper's program done properly: load poses, turn the methods on and off, drag
//! the controls and watch the motions change. egui (eframe) draws the interface; the
//! 3D view is rendered with wgpu through an `egui_wgpu` paint callback, the same
//! renderer that writes headless screenshots (`--screenshot`).
//!
//! Layout: [`app`] holds the state, its frame loop and everything that changes it
//! (the [`app::Action`]s a user can take and their application, loading and
//! watching files, the motions and the worker that computes them, export); [`ui`]
//! draws the panel and the view from that state, read only, and pushes actions;
//! [`render`] the camera, meshes, scene data and GPU renderer; [`input`] reading,
//! watching and dialogs; [`headless`] offscreen frames; [`window`] the frame loop
//! that ties app and interface together; [`error`] the one error type.

pub mod app;
pub mod cli;
pub mod error;
pub mod headless;
pub mod input;
pub mod layers;
pub mod render;
pub mod ui;
pub mod window;

pub use app::ViewerApp;
pub use cli::Args;
pub use error::ViewerError;

/// The bundled default input: four poses spread through space (seed format).
pub const DEFAULT_POSES: &[u8] = include_bytes!("../../../assets/poses.txt");
