// Figures as shaded capsules: each instance is a bone from `a` to `b` with a radius in metres
// (at least `globals.viewport.z` pixels on screen), drawn as a screen-space quad around the
// segment whose fragments outside the capsule are discarded. Inside, a tube is lit from the
// upper left (`shade` 1) or filled flat (`shade` 0: ground shadows). A point (a == b) is a
// round joint.

struct Globals {
    view_proj: mat4x4<f32>,
    // xy: viewport size in physical pixels; z: smallest radius in pixels.
    viewport: vec4<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;

struct Capsule {
    @location(0) a: vec3<f32>,
    @location(1) radius_m: f32,
    @location(2) b: vec3<f32>,
    @location(3) shade: f32,
    @location(4) color: vec4<f32>,
};

struct VsOut {
    @builtin(position) position: vec4<f32>,
    @location(0) color: vec4<f32>,
    // The fragment's place in pixels: along the bone from `a` and across it.
    @location(1) local_px: vec2<f32>,
    // The bone's length and the capsule's radius in pixels, and the shading.
    @location(2) shape: vec3<f32>,
    // The bone's direction on screen (y up).
    @location(3) dir: vec2<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) vertex: u32, capsule: Capsule) -> VsOut {
    let ca = globals.view_proj * vec4<f32>(capsule.a, 1.0);
    let cb = globals.view_proj * vec4<f32>(capsule.b, 1.0);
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
    // The radius in pixels at the nearer end: y scale of the projection over the depth.
    let w = min(ca.w, cb.w);
    let radius_px = max(capsule.radius_m * globals.view_proj[1][1] * half_size.y / max(w, 1e-4), globals.viewport.z);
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
    // The quad reaches a radius (and a pixel for the edge's smoothing) past each end.
    let reach = radius_px + 1.0;
    let along = select(-reach, len + reach, at_b);
    let offset_px = normal * side * reach + dir * select(-reach, reach, at_b);
    var out: VsOut;
    out.position = vec4<f32>(clip.xy + offset_px / half_size * clip.w, clip.z, clip.w);
    out.color = capsule.color;
    out.local_px = vec2<f32>(along, side * reach);
    out.shape = vec3<f32>(len, radius_px, capsule.shade);
    out.dir = dir;
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let len = in.shape.x;
    let radius = in.shape.y;
    // From the nearest point of the bone's centre line.
    let nearest = vec2<f32>(clamp(in.local_px.x, 0.0, len), 0.0);
    let d = in.local_px - nearest;
    let dist = length(d);
    // One pixel of smoothing at the rim.
    let coverage = clamp(radius - dist + 0.5, 0.0, 1.0);
    if (coverage <= 0.0) {
        discard;
    }
    // The tube's normal: out to the rim in the screen plane, towards the viewer in the middle.
    let local = d / max(radius, 1e-4);
    let across = in.dir * local.x + vec2<f32>(-in.dir.y, in.dir.x) * local.y;
    let n = vec3<f32>(across, sqrt(max(1.0 - dot(across, across), 0.0)));
    let light = normalize(vec3<f32>(-0.45, 0.6, 0.65));
    let diffuse = max(dot(n, light), 0.0);
    let specular = pow(max(dot(reflect(-light, n), vec3<f32>(0.0, 0.0, 1.0)), 0.0), 24.0);
    let lit = in.color.rgb * (0.42 + 0.58 * diffuse) + vec3<f32>(0.35 * specular);
    let rgb = mix(in.color.rgb, lit, in.shape.z);
    return vec4<f32>(rgb, in.color.a * coverage);
}
