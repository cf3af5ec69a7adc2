// The 3D scene: instanced meshes (triads, bodies) and screen-space line segments (grid,
// axes, paths, control polygons), drawn with depth.

struct Frame {
    view_proj: mat4x4<f32>,
    // xyz: direction towards the light, world space
    light: vec4<f32>,
    // xy: viewport size in pixels
    viewport: vec4<f32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;

struct MeshOut {
    @builtin(position) position: vec4<f32>,
    @location(0) colour: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

@vertex
fn vs_mesh(
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) colour: vec3<f32>,
    @location(3) m0: vec4<f32>,
    @location(4) m1: vec4<f32>,
    @location(5) m2: vec4<f32>,
    @location(6) m3: vec4<f32>,
    @location(7) tint: vec4<f32>,
) -> MeshOut {
    let model = mat4x4<f32>(m0, m1, m2, m3);
    var out: MeshOut;
    out.position = frame.view_proj * model * vec4<f32>(position, 1.0);
    // models are rotations with a uniform scale, so the model matrix maps normals too
    out.normal = (model * vec4<f32>(normal, 0.0)).xyz;
    out.colour = colour * tint.rgb;
    return out;
}

@fragment
fn fs_mesh(in: MeshOut) -> @location(0) vec4<f32> {
    let n = normalize(in.normal);
    let shade = 0.5 + 0.5 * max(dot(n, frame.light.xyz), 0.0);
    return vec4<f32>(in.colour * shade, 1.0);
}

struct SegmentOut {
    @builtin(position) position: vec4<f32>,
    @location(0) colour: vec4<f32>,
};

// Clip-space w below which a point counts as behind the eye.
const NEAR_W: f32 = 1e-5;

// A segment: xyz of its ends, w of `start` its width in pixels; its colours at the
// start and at the end, blended along it.
struct Segment {
    start: vec4<f32>,
    end: vec4<f32>,
    colour: vec4<f32>,
    end_colour: vec4<f32>,
};

@group(1) @binding(0) var<storage, read> segments: array<Segment>;

// Six vertices a segment, in one draw (not instanced): segment `index / 6`, corner
// `index % 6`.
@vertex
fn vs_segment(@builtin(vertex_index) index: u32) -> SegmentOut {
    let segment = segments[index / 6u];
    let corner = index % 6u;
    let start = segment.start;
    let end = segment.end;
    var out: SegmentOut;
    // two triangles: corners 0..5 -> (end, side)
    let at_end = corner == 1u || corner == 2u || corner == 4u;
    out.colour = select(segment.colour, segment.end_colour, at_end);
    var a = frame.view_proj * vec4<f32>(start.xyz, 1.0);
    var b = frame.view_proj * vec4<f32>(end.xyz, 1.0);
    if (a.w < NEAR_W && b.w < NEAR_W) {
        out.position = vec4<f32>(2.0, 2.0, 2.0, 1.0); // outside the clip volume
        return out;
    }
    // clip to the near side so the screen direction stays meaningful
    if (a.w < NEAR_W) {
        a = mix(a, b, (NEAR_W - a.w) / (b.w - a.w));
    }
    if (b.w < NEAR_W) {
        b = mix(b, a, (NEAR_W - b.w) / (a.w - b.w));
    }
    let half_size = frame.viewport.xy * 0.5;
    let sa = a.xy / a.w * half_size;
    let sb = b.xy / b.w * half_size;
    var dir = sb - sa;
    let len = length(dir);
    if (len < 1e-6) {
        dir = vec2<f32>(1.0, 0.0);
    } else {
        dir = dir / len;
    }
    let normal = vec2<f32>(-dir.y, dir.x);
    let side = select(-1.0, 1.0, corner == 2u || corner == 4u || corner == 5u);
    let half_width = start.w * 0.5;
    var p = select(a, b, at_end);
    // square caps: extend each end by half the width so path segments join
    let along = select(-half_width, half_width, at_end);
    let offset = (normal * side * half_width + dir * along) / half_size;
    p = vec4<f32>(p.xy + offset * p.w, p.z, p.w);
    out.position = p;
    return out;
}

// A segment a pixel wide as a line primitive: two vertices, segment `index / 2`.
@vertex
fn vs_thin(@builtin(vertex_index) index: u32) -> SegmentOut {
    let segment = segments[index / 2u];
    var out: SegmentOut;
    let at_end = (index & 1u) == 1u;
    out.colour = select(segment.colour, segment.end_colour, at_end);
    let p = select(segment.start.xyz, segment.end.xyz, at_end);
    out.position = frame.view_proj * vec4<f32>(p, 1.0);
    return out;
}

@fragment
fn fs_segment(in: SegmentOut) -> @location(0) vec4<f32> {
    return in.colour;
}

// The view's background when the scene is drawn straight into egui's pass: one
// triangle over the viewport, in the colour the offscreen texture is cleared to.
override BACKGROUND_R: f32 = 0.0;
override BACKGROUND_G: f32 = 0.0;
override BACKGROUND_B: f32 = 0.0;
override BACKGROUND_A: f32 = 1.0;

@vertex
fn vs_fill(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    let uv = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    return vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 1.0, 1.0);
}

@fragment
fn fs_fill() -> @location(0) vec4<f32> {
    return vec4<f32>(BACKGROUND_R, BACKGROUND_G, BACKGROUND_B, BACKGROUND_A);
}
