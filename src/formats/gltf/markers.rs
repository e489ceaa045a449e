//! Markers (C3D, TRC, CSV, UNIPEN) as glTF nodes with translation channels.

use glam::{DQuat, DVec3};
use gltf_json as json;

use super::buffer::{BufferBuilder, Element, Target};
use super::{animation, channel, mesh, node, shapes, vec3_f32};
use crate::motion::Motion;

/// Adds a parent node named after the motion with one child per marker seen in some frame, a
/// shared octahedron, and one animation; returns the scene's root nodes.
pub(super) fn add(
    root: &mut json::Root,
    buffer: &mut BufferBuilder,
    motion: &Motion,
    times_s: &[f32],
    gltf_from_motion: DQuat,
) -> Result<Vec<json::Index<json::Node>>, String> {
    let frames = motion.frame_count();
    let points = motion.point_count();
    let position = |f: usize, p: usize| {
        motion
            .position(f, p)
            .filter(|_| motion.is_present(f, p))
            .map(|xyz| gltf_from_motion * DVec3::from_array(xyz))
    };
    let (lo, hi) = (0..frames)
        .flat_map(|f| (0..points).filter_map(move |p| position(f, p)))
        .fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), v| (lo.min(v), hi.max(v)),
        );
    if !lo.is_finite() {
        return Err("no marker is seen in any frame".into());
    }
    let radius_m = (0.01 * (hi - lo).max_element()).clamp(0.002, 0.03);
    let octahedron = mesh(
        root,
        buffer,
        "marker",
        &[(shapes::marker(DVec3::ZERO, radius_m), 0)],
        false,
    );

    let mut all_frames = None;
    let mut anim = animation(&motion.name);
    let mut marker_nodes = Vec::with_capacity(points);
    for (p, name) in motion.point_names().iter().enumerate() {
        let seen: Vec<(usize, DVec3)> = (0..frames)
            .filter_map(|f| position(f, p).map(|v| (f, v)))
            .collect();
        // A marker never seen has nothing to show.
        let Some(&(_, first)) = seen.first() else {
            continue;
        };
        let mut n = node(name);
        n.translation = Some(vec3_f32(first));
        n.mesh = Some(octahedron);
        let node_idx = root.push(n);
        marker_nodes.push(node_idx);
        if seen.len() < 2 {
            continue;
        }
        let input = if seen.len() == frames {
            *all_frames.get_or_insert_with(|| {
                buffer.floats(root, times_s, Element::Scalar, Target::None, true)
            })
        } else {
            let times: Vec<f32> = seen.iter().map(|&(f, _)| times_s[f]).collect();
            buffer.floats(root, &times, Element::Scalar, Target::None, true)
        };
        let values: Vec<f32> = seen.iter().flat_map(|&(_, v)| vec3_f32(v)).collect();
        let output = buffer.floats(root, &values, Element::Vec3, Target::None, false);
        channel(
            &mut anim,
            input,
            output,
            node_idx,
            json::animation::Property::Translation,
        );
    }
    let mut parent = node(&motion.name);
    parent.children = Some(marker_nodes);
    let parent = root.push(parent);
    if !anim.channels.is_empty() {
        root.animations.push(anim);
    }
    Ok(vec![parent])
}
