//! glTF 2.0 export: `.gltf` with its buffer in a `.bin` beside it, or one binary `.glb`.
//!
//! - A motion with a BVH hierarchy becomes a node per joint (and per end site, named
//!   `<joint>_End`) carrying the rest offsets, a skin with inverse bind matrices so that
//!   importers build an armature, an octahedral bone mesh skinned to it so that viewers show a
//!   figure, and one animation: every joint's rotation, and the translation of the root and of
//!   every joint whose position channels move, sampled at the motion's rate.
//! - Any other motion (C3D, TRC, CSV, UNIPEN) becomes a node per marker under one parent named
//!   after the motion, each with a small octahedron and a translation channel over the frames
//!   where the marker was seen (a gap is interpolated by the viewer).
//!
//! Units are metres. Axes are glTF's: Y up, and +Z the figure's front. A Y-up motion (BVH by
//! convention, and any motion read as Y up) keeps its axes. A Z-up motion (most C3D and many
//! TRC files) is turned −90° about X, `(x, y, z) → (x, z, −y)`, the same mapping Blender's
//! glTF exporter uses, so that Blender's importer gives back the recorded coordinates.
//! Every node is named after its joint or marker.

mod buffer;
mod container;
mod markers;
mod shapes;
mod skeleton;

use glam::{DQuat, DVec3};
use gltf_json as json;

use crate::motion::{Motion, UpAxis};

pub use container::{glb, percent_encode};

/// Rotation from the motion's axes to glTF's.
pub fn gltf_from_motion(up: UpAxis) -> DQuat {
    match up {
        UpAxis::Y => DQuat::IDENTITY,
        UpAxis::Z => DQuat::from_rotation_x(-std::f64::consts::FRAC_PI_2),
    }
}

/// A glTF document and the bytes of its one buffer.
pub struct Document {
    pub root: json::Root,
    pub bin: Vec<u8>,
}

/// Builds the glTF document of a motion (at least two frames; [`crate::formats::write_file`]
/// checks). `Err` says why the motion cannot be written.
pub fn document(motion: &Motion) -> Result<Document, String> {
    let times = frame_times_s(motion.frame_count(), motion.fps())?;
    let mut root = json::Root {
        asset: json::Asset {
            generator: Some(format!("hstmm {}", env!("CARGO_PKG_VERSION"))),
            ..Default::default()
        },
        ..Default::default()
    };
    let mut buffer = buffer::BufferBuilder::new();
    let gltf_from_motion = gltf_from_motion(motion.up_axis);
    let scene_nodes = match motion.skeleton() {
        Some(sk) => skeleton::add(&mut root, &mut buffer, motion, sk, &times, gltf_from_motion),
        None => markers::add(&mut root, &mut buffer, motion, &times, gltf_from_motion)?,
    };
    let scene = root.push(json::Scene {
        extensions: None,
        extras: Default::default(),
        name: Some(motion.name.clone()),
        nodes: scene_nodes,
    });
    root.scene = Some(scene);
    if buffer.bytes.len() > u32::MAX as usize - 1024 {
        return Err(format!(
            "its animation needs {} bytes, more than a glTF buffer can hold (4 GiB)",
            buffer.bytes.len()
        ));
    }
    root.buffers.push(json::Buffer {
        byte_length: json::validation::USize64::from(buffer.bytes.len()),
        name: None,
        uri: None,
        extensions: None,
        extras: Default::default(),
    });
    Ok(Document {
        root,
        bin: buffer.bytes,
    })
}

/// The time of every frame in seconds from the first, as glTF stores it (f32), checked to
/// increase: a recording so long that f32 cannot tell two frames apart is refused.
fn frame_times_s(frames: usize, fps: f64) -> Result<Vec<f32>, String> {
    let times: Vec<f32> = (0..frames).map(|f| (f as f64 / fps) as f32).collect();
    if let Some(k) = times.windows(2).position(|w| w[1] <= w[0] || w[1].is_nan()) {
        return Err(format!(
            "frames {k} and {} fall at the same time in glTF's 32-bit seconds ({} s): the \
             recording is too long at {} fps",
            k + 1,
            times[k],
            fps
        ));
    }
    Ok(times)
}

fn vec3_f32(v: DVec3) -> [f32; 3] {
    v.as_vec3().to_array()
}

/// A unit quaternion as glTF's (x, y, z, w) in f32.
fn quat_f32(q: DQuat) -> [f32; 4] {
    let q = q.normalize();
    [q.x as f32, q.y as f32, q.z as f32, q.w as f32]
}

fn node(name: &str) -> json::Node {
    json::Node {
        name: Some(name.to_string()),
        ..Default::default()
    }
}

/// A linear sampler from `input` to `output` and its channel on `node`'s `property`.
fn channel(
    animation: &mut json::Animation,
    input: json::Index<json::Accessor>,
    output: json::Index<json::Accessor>,
    node: json::Index<json::Node>,
    property: json::animation::Property,
) {
    use json::validation::Checked::Valid;
    let sampler = json::Index::push(
        &mut animation.samplers,
        json::animation::Sampler {
            extensions: None,
            extras: Default::default(),
            input,
            interpolation: Valid(json::animation::Interpolation::Linear),
            output,
        },
    );
    animation.channels.push(json::animation::Channel {
        sampler,
        target: json::animation::Target {
            extensions: None,
            extras: Default::default(),
            node,
            path: Valid(property),
        },
        extensions: None,
        extras: Default::default(),
    });
}

fn animation(name: &str) -> json::Animation {
    json::Animation {
        extensions: None,
        extras: Default::default(),
        channels: Vec::new(),
        name: Some(name.to_string()),
        samplers: Vec::new(),
    }
}

/// A mesh of one triangle list; `skin` adds each vertex's one joint (weight 1).
fn mesh(
    root: &mut json::Root,
    buffer: &mut buffer::BufferBuilder,
    name: &str,
    shapes: &[(shapes::Shape, u16)],
    skinned: bool,
) -> json::Index<json::Mesh> {
    use buffer::{Element, Target};
    use json::validation::Checked::Valid;
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    let mut joints = Vec::new();
    let mut weights = Vec::new();
    for (shape, joint) in shapes {
        let first = (positions.len() / 3) as u16;
        for p in &shape.positions {
            positions.extend(vec3_f32(*p));
            joints.extend([*joint, 0, 0, 0]);
            weights.extend([1.0f32, 0.0, 0.0, 0.0]);
        }
        for t in &shape.triangles {
            indices.extend(t.map(|i| first + i));
        }
    }
    let mut attributes = std::collections::BTreeMap::new();
    attributes.insert(
        Valid(json::mesh::Semantic::Positions),
        buffer.floats(root, &positions, Element::Vec3, Target::Vertices, true),
    );
    if skinned {
        attributes.insert(
            Valid(json::mesh::Semantic::Joints(0)),
            buffer.u16s(root, &joints, Element::Vec4, Target::Vertices),
        );
        attributes.insert(
            Valid(json::mesh::Semantic::Weights(0)),
            buffer.floats(root, &weights, Element::Vec4, Target::Vertices, false),
        );
    }
    let indices = buffer.u16s(root, &indices, Element::Scalar, Target::Indices);
    root.push(json::Mesh {
        extensions: None,
        extras: Default::default(),
        name: Some(name.to_string()),
        primitives: vec![json::mesh::Primitive {
            attributes,
            extensions: None,
            extras: Default::default(),
            indices: Some(indices),
            material: None,
            mode: Valid(json::mesh::Mode::Triangles),
            targets: None,
        }],
        weights: None,
    })
}

/// The vertices one mesh may index with u16 indices.
const MAX_VERTICES: usize = u16::MAX as usize;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_times_increase_in_f32_or_the_recording_is_refused() {
        let times = frame_times_s(1000, 120.0).unwrap();
        assert_eq!(times[120], 1.0);
        // 2^24 + a few frames at 1 kHz: f32 seconds past 16,777 s step by ~2 ms.
        let e = frame_times_s((1 << 24) + 10, 1000.0).unwrap_err();
        assert!(e.contains("too long at 1000 fps"), "{e}");
    }

    #[test]
    fn z_up_turns_to_gltf_y_up_as_blender_does() {
        let v = gltf_from_motion(UpAxis::Z) * DVec3::new(1.0, 2.0, 3.0);
        assert!((v - DVec3::new(1.0, 3.0, -2.0)).length() < 1e-12);
        assert_eq!(gltf_from_motion(UpAxis::Y), DQuat::IDENTITY);
    }
}
