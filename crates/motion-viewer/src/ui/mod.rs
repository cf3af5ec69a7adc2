//! The interface: the side panel, the 3D view with its gizmo, the residual plot and
//! the keyboard shortcuts, and the timeline of the played motion.
//! It reads the app immutably and pushes [`Action`](crate::app::Action)s, which the
//! app applies after the frame.

pub mod gizmo;
pub mod keys;
pub mod knots;
pub mod overlay;
pub mod panel;
pub mod plot;
pub mod smoothing;
pub mod timeline;
pub mod view;
pub mod widgets;
