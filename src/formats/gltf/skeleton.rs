//! A BVH hierarchy as glTF nodes, a skin, an octahedral bone mesh and one animation.

use glam::{DMat4, DQuat, DVec3};
use gltf_json as json;

use super::buffer::{BufferBuilder, Element, Target};
use super::{animation, channel, mesh, node, quat_f32, shapes, vec3_f32, MAX_VERTICES};
use crate::motion::{Motion, Skeleton};

/// Adds the skeleton's nodes, skin, mesh and animation; returns the scene's root nodes.
pub(super) fn add(
    root: &mut json::Root,
    buffer: &mut BufferBuilder,
    motion: &Motion,
    sk: &Skeleton,
    times_s: &[f32],
    gltf_from_motion: DQuat,
) -> Vec<json::Index<json::Node>> {
    let joint_count = sk.joints.len();
    let metres = sk.metres_per_unit;
    // Rest pose: every offset, no rotation; the axis change sits on the roots.
    let rest: Vec<(DVec3, DQuat)> = sk
        .joints
        .iter()
        .map(|j| {
            let offset = DVec3::from_array(j.offset) * metres;
            match j.parent {
                None => (gltf_from_motion * offset, gltf_from_motion),
                Some(_) => (offset, DQuat::IDENTITY),
            }
        })
        .collect();
    let world_from_joint = world_from_local(sk, &rest);

    // Nodes: joints in file order, then end sites in joint order.
    let mut end_nodes = Vec::new();
    for (j, joint) in sk.joints.iter().enumerate() {
        let mut n = node(&joint.name);
        n.translation = Some(vec3_f32(rest[j].0));
        if joint.parent.is_none() {
            n.rotation = Some(json::scene::UnitQuaternion(quat_f32(rest[j].1)));
        }
        root.nodes.push(n);
        if let Some(end) = joint.end_site {
            end_nodes.push((j, DVec3::from_array(end) * metres));
        }
    }
    for (j, end) in &end_nodes {
        let mut n = node(&format!("{}_End", sk.joints[*j].name));
        n.translation = Some(vec3_f32(*end));
        root.nodes.push(n);
    }
    let mut children: Vec<Vec<json::Index<json::Node>>> = vec![Vec::new(); joint_count];
    for (j, joint) in sk.joints.iter().enumerate() {
        if let Some(p) = joint.parent {
            children[p].push(json::Index::new(j as u32));
        }
    }
    for (k, (j, _)) in end_nodes.iter().enumerate() {
        children[*j].push(json::Index::new((joint_count + k) as u32));
    }
    for (j, kids) in children.into_iter().enumerate() {
        if !kids.is_empty() {
            root.nodes[j].children = Some(kids);
        }
    }

    // Skin: every joint and end site, bound at the rest pose.
    let mut bind: Vec<(DVec3, DQuat)> = world_from_joint.clone();
    bind.extend(end_nodes.iter().map(|(j, end)| {
        (
            world_from_joint[*j].0 + world_from_joint[*j].1 * *end,
            world_from_joint[*j].1,
        )
    }));
    let inverse_bind: Vec<f32> = bind
        .iter()
        .flat_map(|&(pos, rot)| {
            DMat4::from_rotation_translation(rot, pos)
                .inverse()
                .to_cols_array()
                .map(|v| v as f32)
        })
        .collect();
    let ibm = buffer.floats(root, &inverse_bind, Element::Mat4, Target::None, false);
    let roots: Vec<json::Index<json::Node>> = sk
        .joints
        .iter()
        .enumerate()
        .filter(|(_, j)| j.parent.is_none())
        .map(|(j, _)| json::Index::new(j as u32))
        .collect();
    let skin = root.push(json::Skin {
        extensions: None,
        extras: Default::default(),
        inverse_bind_matrices: Some(ibm),
        joints: (0..bind.len())
            .map(|k| json::Index::new(k as u32))
            .collect(),
        name: Some(motion.name.clone()),
        skeleton: roots.first().copied(),
    });

    let mut scene_nodes = roots.clone();
    if let Some(figure) = bone_mesh(root, buffer, sk, &bind, &end_nodes, &motion.name) {
        let mut n = node(&format!("{} figure", motion.name));
        n.mesh = Some(figure);
        n.skin = Some(skin);
        scene_nodes.push(root.push(n));
    }

    add_animation(root, buffer, motion, sk, times_s, gltf_from_motion);
    scene_nodes
}

/// Each joint's world transform (metres, glTF axes) from local ones.
fn world_from_local(sk: &Skeleton, local: &[(DVec3, DQuat)]) -> Vec<(DVec3, DQuat)> {
    let mut world: Vec<(DVec3, DQuat)> = Vec::with_capacity(local.len());
    for (joint, &(t, r)) in sk.joints.iter().zip(local) {
        world.push(match joint.parent {
            Some(p) => (world[p].0 + world[p].1 * t, world[p].1 * r),
            None => (t, r),
        });
    }
    world
}

/// One octahedral bone from each joint to each child whose offset is fixed and to its end site,
/// skinned to the joint; `None` when no bone has a length or there are too many for one mesh.
fn bone_mesh(
    root: &mut json::Root,
    buffer: &mut BufferBuilder,
    sk: &Skeleton,
    bind: &[(DVec3, DQuat)],
    end_nodes: &[(usize, DVec3)],
    name: &str,
) -> Option<json::Index<json::Mesh>> {
    let joint_count = sk.joints.len();
    let (lo, hi) = bind.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), (p, _)| (lo.min(*p), hi.max(*p)),
    );
    let max_radius = 0.03 * (hi - lo).max_element();
    // A joint whose position channels move is no rigid bone's end: no shape reaches it.
    let moving = sk.moving_joints();
    let mut pairs: Vec<(usize, usize)> = sk
        .joints
        .iter()
        .enumerate()
        .filter(|(j, _)| !moving.contains(j))
        .filter_map(|(j, joint)| joint.parent.map(|p| (p, j)))
        .collect();
    pairs.extend(
        end_nodes
            .iter()
            .enumerate()
            .map(|(k, (j, _))| (*j, joint_count + k)),
    );
    let bones: Vec<(shapes::Shape, u16)> = pairs
        .iter()
        .filter_map(|&(head, tail)| {
            let shape = shapes::bone(bind[head].0, bind[tail].0, max_radius)?;
            Some((shape, u16::try_from(head).ok()?))
        })
        .collect();
    let vertices: usize = bones.iter().map(|(s, _)| s.positions.len()).sum();
    if bones.is_empty() || vertices > MAX_VERTICES {
        return None;
    }
    Some(mesh(root, buffer, &format!("{name} bones"), &bones, true))
}

/// One animation: every joint's rotation; the roots' translation and that of joints whose
/// position channels move.
fn add_animation(
    root: &mut json::Root,
    buffer: &mut BufferBuilder,
    motion: &Motion,
    sk: &Skeleton,
    times_s: &[f32],
    gltf_from_motion: DQuat,
) {
    let joint_count = sk.joints.len();
    let frames = sk.frame_count();
    let metres = sk.metres_per_unit;
    let mut rotations: Vec<Vec<f32>> = vec![Vec::with_capacity(frames * 4); joint_count];
    let mut translations: Vec<Vec<f32>> = vec![Vec::with_capacity(frames * 3); joint_count];
    let mut previous: Vec<DQuat> = vec![DQuat::IDENTITY; joint_count];
    for f in 0..frames {
        for (j, (t, r)) in sk.local_pose(f).into_iter().enumerate() {
            let (t, mut r) = match sk.joints[j].parent {
                None => (gltf_from_motion * (t * metres), gltf_from_motion * r),
                Some(_) => (t * metres, r),
            };
            // The sign that keeps the path short, so that slerp between keys turns the short way.
            if f > 0 && r.dot(previous[j]) < 0.0 {
                r = -r;
            }
            previous[j] = r;
            rotations[j].extend(quat_f32(r));
            translations[j].extend(vec3_f32(t));
        }
    }
    let mut translated = vec![false; joint_count];
    for j in sk.moving_joints() {
        translated[j] = true;
    }
    for (j, joint) in sk.joints.iter().enumerate() {
        translated[j] |= joint.parent.is_none();
    }
    let input = buffer.floats(root, times_s, Element::Scalar, Target::None, true);
    let mut anim = animation(&motion.name);
    for j in 0..joint_count {
        let node_idx = json::Index::new(j as u32);
        let output = buffer.floats(root, &rotations[j], Element::Vec4, Target::None, false);
        channel(
            &mut anim,
            input,
            output,
            node_idx,
            json::animation::Property::Rotation,
        );
        if translated[j] {
            let output = buffer.floats(root, &translations[j], Element::Vec3, Target::None, false);
            channel(
                &mut anim,
                input,
                output,
                node_idx,
                json::animation::Property::Translation,
            );
        }
    }
    root.animations.push(anim);
}
