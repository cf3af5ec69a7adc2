//! motion-cli: placeholder.
fn main() {}
