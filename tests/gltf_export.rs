//! glTF export read back by an evaluator written here from the glTF 2.0 specification (node
//! TRS, the scene graph, linear animation keys, skins): it shares no code with the writer, so a
//! wrong axis, order, unit or key would show as positions that differ from the motion's.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::path::Path;

use glam::{DMat4, DQuat, DVec3};
use gltf_json as json;
use hstmm::formats::{read_bytes, write_file, Format, OutputFormat, ReadOptions, WriteError};
use hstmm::motion::UpAxis;
use hstmm::Motion;

/// A written glTF: its JSON and its buffer.
struct Gltf {
    root: json::Root,
    bin: Vec<u8>,
}

fn u32_at(bytes: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap())
}

impl Gltf {
    /// Reads a `.glb` (checking its container) or a `.gltf` and the buffer its URI names.
    fn read(path: &Path) -> Self {
        let bytes = std::fs::read(path).unwrap();
        if path.extension().unwrap() == "glb" {
            assert_eq!(&bytes[0..4], b"glTF");
            assert_eq!(u32_at(&bytes, 4), 2, "GLB version");
            assert_eq!(u32_at(&bytes, 8) as usize, bytes.len(), "GLB length");
            let json_len = u32_at(&bytes, 12) as usize;
            assert_eq!(&bytes[16..20], b"JSON");
            assert_eq!(json_len % 4, 0);
            let bin_at = 20 + json_len;
            let bin_len = u32_at(&bytes, bin_at) as usize;
            assert_eq!(&bytes[bin_at + 4..bin_at + 8], b"BIN\0");
            assert_eq!(bin_at + 8 + bin_len, bytes.len());
            let root = json::Root::from_slice(&bytes[20..bin_at]).unwrap();
            assert!(root.buffers[0].uri.is_none());
            Self {
                root,
                bin: bytes[bin_at + 8..].to_vec(),
            }
        } else {
            let root = json::Root::from_slice(&bytes).unwrap();
            let uri = root.buffers[0]
                .uri
                .clone()
                .expect("a .gltf names its buffer");
            let name = uri.replace("%20", " ");
            let bin = std::fs::read(path.parent().unwrap().join(name)).unwrap();
            assert_eq!(bin.len() as u64, root.buffers[0].byte_length.0);
            Self { root, bin }
        }
    }

    fn view_bytes(&self, accessor: json::Index<json::Accessor>, size: usize) -> (&[u8], usize) {
        let a = &self.root.accessors[accessor.value()];
        let view = &self.root.buffer_views[a.buffer_view.unwrap().value()];
        let start = view.byte_offset.map_or(0, |o| o.0 as usize)
            + a.byte_offset.map_or(0, |o| o.0 as usize);
        let width = match a.type_.as_ref().unwrap() {
            json::accessor::Type::Scalar => 1,
            json::accessor::Type::Vec3 => 3,
            json::accessor::Type::Vec4 => 4,
            json::accessor::Type::Mat4 => 16,
            other => panic!("unexpected accessor type {other:?}"),
        };
        let n = a.count.0 as usize * width;
        assert!(
            start + n * size
                <= view.byte_offset.map_or(0, |o| o.0 as usize) + view.byte_length.0 as usize
        );
        (&self.bin[start..start + n * size], n)
    }

    fn floats(&self, accessor: json::Index<json::Accessor>) -> Vec<f64> {
        let (bytes, _) = self.view_bytes(accessor, 4);
        bytes
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes(c.try_into().unwrap()) as f64)
            .collect()
    }

    fn u16s(&self, accessor: json::Index<json::Accessor>) -> Vec<u16> {
        let (bytes, _) = self.view_bytes(accessor, 2);
        bytes
            .chunks_exact(2)
            .map(|c| u16::from_le_bytes(c.try_into().unwrap()))
            .collect()
    }

    /// Every node's local (translation, rotation) at `time_s`: its own TRS, replaced by the
    /// animation's key at that time where a channel has one (keys are sampled, never between).
    fn local_at(&self, time_s: f64) -> Vec<(DVec3, DQuat)> {
        let mut local: Vec<(DVec3, DQuat)> = self
            .root
            .nodes
            .iter()
            .map(|n| {
                assert!(n.matrix.is_none() && n.scale.is_none());
                let t = n
                    .translation
                    .map_or(DVec3::ZERO, |t| DVec3::from_array(t.map(f64::from)));
                let r = n.rotation.map_or(DQuat::IDENTITY, |q| {
                    let [x, y, z, w] = q.0.map(f64::from);
                    DQuat::from_xyzw(x, y, z, w)
                });
                (t, r)
            })
            .collect();
        for animation in &self.root.animations {
            for channel in &animation.channels {
                let sampler = &animation.samplers[channel.sampler.value()];
                let times = self.floats(sampler.input);
                let Some(key) = times.iter().position(|&t| (t - time_s).abs() < 1e-6) else {
                    continue;
                };
                let values = self.floats(sampler.output);
                let node = channel.target.node.value();
                match channel.target.path.as_ref().unwrap() {
                    json::animation::Property::Translation => {
                        local[node].0 = DVec3::from_slice(&values[key * 3..key * 3 + 3]);
                    }
                    json::animation::Property::Rotation => {
                        let q = &values[key * 4..key * 4 + 4];
                        let q = DQuat::from_xyzw(q[0], q[1], q[2], q[3]);
                        assert!((q.length() - 1.0).abs() < 1e-6, "rotation keys are unit");
                        local[node].1 = q;
                    }
                    other => panic!("unexpected channel {other:?}"),
                }
            }
        }
        local
    }

    /// Every node's world transform, composed down from the default scene's nodes.
    fn world(&self, local: &[(DVec3, DQuat)]) -> Vec<Option<DMat4>> {
        let mut world = vec![None; local.len()];
        let scene = &self.root.scenes[self.root.scene.unwrap().value()];
        let mut stack: Vec<(usize, DMat4)> = scene
            .nodes
            .iter()
            .map(|n| (n.value(), DMat4::IDENTITY))
            .collect();
        while let Some((n, parent)) = stack.pop() {
            let (t, r) = local[n];
            let me = parent * DMat4::from_rotation_translation(r, t);
            assert!(world[n].is_none(), "node {n} reached twice");
            world[n] = Some(me);
            for c in self.root.nodes[n].children.iter().flatten() {
                stack.push((c.value(), me));
            }
        }
        world
    }

    /// World positions of the named nodes at `time_s`.
    fn positions_at(&self, time_s: f64) -> Vec<(String, DVec3)> {
        let world = self.world(&self.local_at(time_s));
        self.root
            .nodes
            .iter()
            .zip(world)
            .filter_map(|(n, w)| Some((n.name.clone()?, w?.w_axis.truncate())))
            .collect()
    }
}

fn bvh_motion() -> Motion {
    read_bytes(
        common::fixtures::bvh_text(121, "\n").as_bytes(),
        Format::Bvh,
        "mixed",
        None,
        &ReadOptions::default(),
    )
    .unwrap()
}

/// Every point of `motion` equals the node of its name at every frame, within `tol_m`;
/// `gltf_from_motion` maps the motion's axes to glTF's.
fn assert_nodes_follow(gltf: &Gltf, motion: &Motion, gltf_from_motion: DQuat, tol_m: f64) {
    let mut compared = 0;
    for f in 0..motion.frame_count() {
        let at = gltf.positions_at(f as f64 / motion.fps());
        for (p, name) in motion.point_names().iter().enumerate() {
            if !motion.is_present(f, p) {
                continue;
            }
            let want = gltf_from_motion * DVec3::from_array(motion.position(f, p).unwrap());
            let (_, got) = at
                .iter()
                .find(|(n, _)| n == name)
                .unwrap_or_else(|| panic!("no node named {name}"));
            assert!(
                (*got - want).length() < tol_m,
                "{name} at frame {f}: glTF {got:?}, motion {want:?}"
            );
            compared += 1;
        }
    }
    assert!(compared > motion.frame_count());
}

#[test]
fn a_skeleton_exports_as_a_skinned_armature_whose_animation_is_its_forward_kinematics() {
    let motion = bvh_motion();
    let sk = motion.skeleton().unwrap();
    let dir = tempfile::tempdir().unwrap();
    for ext in ["glb", "gltf"] {
        let path = dir.path().join(format!("mixed.{ext}"));
        let format = write_file(&motion, &path).unwrap();
        assert_eq!(format, OutputFormat::from_extension(&path).unwrap());
        let gltf = Gltf::read(&path);
        // Every joint and end site is a node named after it.
        let names: Vec<String> = gltf
            .root
            .nodes
            .iter()
            .filter_map(|n| n.name.clone())
            .collect();
        for point in motion.point_names() {
            assert!(names.contains(point), "{point} is a node");
        }
        // f32 storage: well under a micrometre for this figure of half a metre.
        assert_nodes_follow(&gltf, &motion, DQuat::IDENTITY, 1e-5);

        // The skin binds every joint and end site at the rest pose: each inverse bind matrix
        // undoes its joint's world transform with the animation left out.
        let skin = &gltf.root.skins[0];
        assert_eq!(skin.joints.len(), motion.point_count());
        let ibm = gltf.floats(skin.inverse_bind_matrices.unwrap());
        let rest: Vec<(DVec3, DQuat)> = gltf
            .root
            .nodes
            .iter()
            .map(|n| {
                let t = n
                    .translation
                    .map_or(DVec3::ZERO, |t| DVec3::from_array(t.map(f64::from)));
                (t, DQuat::IDENTITY)
            })
            .collect();
        let rest_world = gltf.world(&rest);
        for (k, joint) in skin.joints.iter().enumerate() {
            let m: [f64; 16] = ibm[k * 16..k * 16 + 16].try_into().unwrap();
            let product = DMat4::from_cols_array(&m) * rest_world[joint.value()].unwrap();
            assert!(
                product.abs_diff_eq(DMat4::IDENTITY, 1e-6),
                "joint {k}: {product:?}"
            );
        }
        // A figure to see: one mesh of bones, each vertex bound wholly to a joint of the skin.
        let figure = gltf.root.nodes.iter().find(|n| n.skin.is_some()).unwrap();
        let primitive = &gltf.root.meshes[figure.mesh.unwrap().value()].primitives[0];
        let attr = |s| {
            *primitive
                .attributes
                .get(&json::validation::Checked::Valid(s))
                .unwrap()
        };
        let joints = gltf.u16s(attr(json::mesh::Semantic::Joints(0)));
        let weights = gltf.floats(attr(json::mesh::Semantic::Weights(0)));
        assert!(joints.iter().all(|&j| (j as usize) < skin.joints.len()));
        assert!(weights.chunks(4).all(|w| w == [1.0, 0.0, 0.0, 0.0]));
        // One bone per edge of the stick figure, but for edges to a joint whose position channels
        // move (no rigid shape spans them).
        let moving = sk.moving_joints();
        let points = sk.joint_points();
        let rigid = sk
            .edges()
            .iter()
            .filter(|[_, to]| !moving.iter().any(|&j| points[j] == *to))
            .count();
        assert!(!moving.is_empty() && rigid < sk.edges().len());
        assert_eq!(joints.len(), 4 * 6 * rigid);
        // Rotation of every joint; translation of the root and of the joint with position channels.
        let anim = &gltf.root.animations[0];
        assert_eq!(
            anim.channels.len(),
            sk.joints.len() + sk.moving_joints().len().max(1)
        );
        let times = gltf.floats(anim.samplers[0].input);
        assert_eq!(times.len(), motion.frame_count());
        assert!((times[120] - 120.0 / motion.fps()).abs() < 1e-6);
    }
}

#[test]
fn z_up_markers_with_gaps_export_as_named_nodes_turned_to_y_up() {
    // Three markers, Z up, the second missing in frames 3-5 and the third never seen.
    let frames = 10;
    let mut positions = Vec::new();
    let mut present = Vec::new();
    for f in 0..frames {
        let t = f as f64 * 0.1;
        for (p, seen) in [(0.0, true), (0.5, !(3..6).contains(&f)), (1.0, false)] {
            positions.extend([t + p, 0.2 * p, 1.0 + t * t]);
            present.push(seen);
        }
    }
    let names = ["LASI", "RASI", "LOST"].map(String::from).to_vec();
    let mut motion = Motion::new("trial 1", 100.0, names, positions, Some(present)).unwrap();
    motion.up_axis = UpAxis::Z;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("trial 1.gltf");
    assert_eq!(write_file(&motion, &path).unwrap(), OutputFormat::Gltf);
    let gltf = Gltf::read(&path);
    assert_eq!(gltf.root.buffers[0].uri.as_deref(), Some("trial%201.bin"));
    // (x, y, z) → (x, z, −y): a point one metre up is one metre up the glTF Y axis.
    let z_up_to_y_up = DQuat::from_rotation_x(-std::f64::consts::FRAC_PI_2);
    assert_nodes_follow(&gltf, &motion, z_up_to_y_up, 1e-6);
    let up = gltf.positions_at(0.0);
    let lasi = up.iter().find(|(n, _)| n == "LASI").unwrap().1;
    assert!((lasi - DVec3::new(0.0, 1.0, 0.0)).length() < 1e-6);
    // The marker never seen is left out; the gap is a shorter key list.
    assert!(up.iter().all(|(n, _)| n != "LOST"));
    let anim = &gltf.root.animations[0];
    let key_counts: Vec<usize> = anim
        .samplers
        .iter()
        .map(|s| gltf.floats(s.input).len())
        .collect();
    assert_eq!(key_counts, [10, 7]);
}

#[test]
fn exports_that_cannot_be_written_say_why_and_leave_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let one_frame = bvh_motion().slice(0, 1).unwrap();
    for name in ["one.gltf", "one.glb"] {
        let path = dir.path().join(name);
        let e = write_file(&one_frame, &path).unwrap_err();
        assert!(
            matches!(e, WriteError::TooFewFrames { frames: 1, .. }),
            "{e}"
        );
    }
    let e = write_file(&bvh_motion(), &dir.path().join("out.gltf2")).unwrap_err();
    assert!(e.to_string().contains(".gltf or .glb"), "{e}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    // A folder that is not there: the path and the system's reason, and no .bin left alone.
    let e = write_file(&bvh_motion(), &dir.path().join("missing/out.gltf")).unwrap_err();
    assert!(e.to_string().contains("missing"), "{e}");
}
