//! motion-viewer: placeholder while the viewer is built.
fn main() {}
