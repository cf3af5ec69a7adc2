//! The interface: the side panel, the 3D view with its gizmo, and the residual plot.

pub mod gizmo;
pub mod knots;
pub mod panel;
pub mod plot;
pub mod smoothing;
pub mod view;
