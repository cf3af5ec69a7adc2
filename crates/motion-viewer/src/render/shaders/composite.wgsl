// Draws the offscreen scene over the 3D view's rectangle in egui's pass. The texture is
// as large as the viewport, so each pixel copies its own texel: a load, no filtering.
// An MSAA scene is resolved here, by averaging its samples, rather than in a pass of its
// own: on a software rasteriser a resolve pass costs as much again as this one.

@group(0) @binding(0) var scene: texture_2d<f32>;
@group(0) @binding(1) var scene_msaa: texture_multisampled_2d<f32>;

// Samples a pixel of `scene_msaa` (set when the pipeline is built).
override SAMPLES: u32 = 4u;

struct Out {
    @builtin(position) position: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

@vertex
fn vs_composite(@builtin(vertex_index) index: u32) -> Out {
    // one triangle covering the viewport
    let uv = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    var out: Out;
    out.position = vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 0.0, 1.0);
    out.uv = uv;
    return out;
}

// The texel under `uv` (0..1 across the viewport) of a texture of `size`.
fn texel(uv: vec2<f32>, size: vec2<u32>) -> vec2<i32> {
    return vec2<i32>(min(vec2<u32>(uv * vec2<f32>(size)), size - vec2<u32>(1u)));
}

@fragment
fn fs_composite(in: Out) -> @location(0) vec4<f32> {
    return textureLoad(scene, texel(in.uv, textureDimensions(scene)), 0);
}

@fragment
fn fs_composite_msaa(in: Out) -> @location(0) vec4<f32> {
    let at = texel(in.uv, textureDimensions(scene_msaa));
    var sum = vec4<f32>(0.0);
    for (var i = 0u; i < SAMPLES; i++) {
        sum += textureLoad(scene_msaa, at, i32(i));
    }
    return sum / f32(SAMPLES);
}
