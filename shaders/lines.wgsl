// Stick figures, markers and the ground grid as screen-space quads: each instance is a segment
// from `a` to `b` drawn `width_px` wide (a point when a == b), depth-tested.

struct Globals {
    view_proj: mat4x4<f32>,
    // xy: viewport size in physical pixels.
    viewport: vec4<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;

struct Segment {
    @location(0) a: vec3<f32>,
    @location(1) width_px: f32,
    @location(2) b: vec3<f32>,
    @location(3) depth_bias: f32,
    @location(4) color: vec4<f32>,
};

struct VsOut {
    @builtin(position) position: vec4<f32>,
    @location(0) color: vec4<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) vertex: u32, segment: Segment) -> VsOut {
    let ca = globals.view_proj * vec4<f32>(segment.a, 1.0);
    let cb = globals.view_proj * vec4<f32>(segment.b, 1.0);
    let half_size = globals.viewport.xy * 0.5;
    let sa = ca.xy / ca.w * half_size;
    let sb = cb.xy / cb.w * half_size;
    var dir = sb - sa;
    let len = length(dir);
    if (len < 1e-4) {
        dir = vec2<f32>(1.0, 0.0);
    } else {
        dir = dir / len;
    }
    let normal = vec2<f32>(-dir.y, dir.x);
    // Corners 0: a-, 1: a+, 2: b-, 3: b+; triangles (0, 1, 2) and (2, 1, 3).
    var corner: u32 = 0u;
    switch vertex {
        case 0u: { corner = 0u; }
        case 1u, 4u: { corner = 1u; }
        case 2u, 3u: { corner = 2u; }
        default: { corner = 3u; }
    }
    let at_b = corner >= 2u;
    let side = select(-1.0, 1.0, (corner & 1u) == 1u);
    let clip = select(ca, cb, at_b);
    // Square caps: reach half a width past each end.
    let along = select(-dir, dir, at_b);
    let offset_px = (normal * side + along) * segment.width_px * 0.5;
    var out: VsOut;
    out.position = vec4<f32>(clip.xy + offset_px / half_size * clip.w, clip.z - segment.depth_bias * clip.w, clip.w);
    out.color = segment.color;
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    return in.color;
}
