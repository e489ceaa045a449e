// egui's tessellated meshes (the panels, text and widgets) for software rasterisers: the same
// result as egui's own shader with a gamma framebuffer (premultiplied vertex colour times the
// font texture), but one texture read at level 0 per pixel. egui's shader also runs its manual
// filtering and wrap-mode branches, which a SIMD rasteriser such as llvmpipe executes for every
// pixel whatever the branch taken; on lavapipe that is 12 times the cost of this one.

struct Globals {
    // The screen in points (egui's vertex positions are in points).
    screen_size_points: vec2<f32>,
    _padding: vec2<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;
@group(1) @binding(0) var font: texture_2d<f32>;
@group(1) @binding(1) var font_sampler: sampler;

struct VsOut {
    @builtin(position) position: vec4<f32>,
    @location(0) uv: vec2<f32>,
    // Premultiplied, gamma-encoded (egui's Color32).
    @location(1) color: vec4<f32>,
};

@vertex
fn vs_main(
    @location(0) pos_points: vec2<f32>,
    @location(1) uv: vec2<f32>,
    @location(2) color: vec4<f32>,
) -> VsOut {
    var out: VsOut;
    out.position = vec4<f32>(
        2.0 * pos_points.x / globals.screen_size_points.x - 1.0,
        1.0 - 2.0 * pos_points.y / globals.screen_size_points.y,
        0.0,
        1.0,
    );
    out.uv = uv;
    out.color = color;
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    return in.color * textureSampleLevel(font, font_sampler, in.uv, 0.0);
}
