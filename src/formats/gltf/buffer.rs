//! The one binary buffer of an export: little-endian data, every view 4-byte aligned, and the
//! accessors that read it.

use gltf_json as json;
use json::accessor::{ComponentType, GenericComponentType, Type};
use json::validation::{Checked, USize64};

/// Views and accessors appended to a [`json::Root`] as their data is appended to the bytes.
pub(super) struct BufferBuilder {
    pub bytes: Vec<u8>,
}

/// What an accessor's elements are.
#[derive(Clone, Copy)]
pub(super) enum Element {
    Scalar,
    Vec3,
    Vec4,
    Mat4,
}

impl Element {
    fn width(self) -> usize {
        match self {
            Self::Scalar => 1,
            Self::Vec3 => 3,
            Self::Vec4 => 4,
            Self::Mat4 => 16,
        }
    }
    fn gltf_type(self) -> Type {
        match self {
            Self::Scalar => Type::Scalar,
            Self::Vec3 => Type::Vec3,
            Self::Vec4 => Type::Vec4,
            Self::Mat4 => Type::Mat4,
        }
    }
}

/// Whether a view holds vertex data, indices, or neither (animation and skin data).
#[derive(Clone, Copy)]
pub(super) enum Target {
    Vertices,
    Indices,
    None,
}

impl BufferBuilder {
    pub fn new() -> Self {
        Self { bytes: Vec::new() }
    }

    fn view(
        &mut self,
        root: &mut json::Root,
        data: &[u8],
        target: Target,
    ) -> json::Index<json::buffer::View> {
        let offset = self.bytes.len();
        self.bytes.extend_from_slice(data);
        while self.bytes.len() % 4 != 0 {
            self.bytes.push(0);
        }
        root.push(json::buffer::View {
            buffer: json::Index::new(0),
            byte_length: USize64::from(data.len()),
            byte_offset: Some(USize64::from(offset)),
            byte_stride: None,
            name: None,
            target: match target {
                Target::Vertices => Some(Checked::Valid(json::buffer::Target::ArrayBuffer)),
                Target::Indices => Some(Checked::Valid(json::buffer::Target::ElementArrayBuffer)),
                Target::None => None,
            },
            extensions: None,
            extras: Default::default(),
        })
    }

    /// An accessor of f32 elements; `bounds` adds the per-component min and max (required for
    /// vertex positions and animation inputs, and computed from the f32 values written).
    pub fn floats(
        &mut self,
        root: &mut json::Root,
        values: &[f32],
        element: Element,
        target: Target,
        bounds: bool,
    ) -> json::Index<json::Accessor> {
        let width = element.width();
        let mut data = Vec::with_capacity(values.len() * 4);
        for v in values {
            data.extend_from_slice(&v.to_le_bytes());
        }
        let view = self.view(root, &data, target);
        let (min, max) = if bounds {
            let mut lo = vec![f32::INFINITY; width];
            let mut hi = vec![f32::NEG_INFINITY; width];
            for chunk in values.chunks_exact(width) {
                for (c, &v) in chunk.iter().enumerate() {
                    lo[c] = lo[c].min(v);
                    hi[c] = hi[c].max(v);
                }
            }
            (Some(json::Value::from(lo)), Some(json::Value::from(hi)))
        } else {
            (None, None)
        };
        root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64::from(values.len() / width),
            component_type: Checked::Valid(GenericComponentType(ComponentType::F32)),
            extensions: None,
            extras: Default::default(),
            type_: Checked::Valid(element.gltf_type()),
            min,
            max,
            name: None,
            normalized: false,
            sparse: None,
        })
    }

    /// An accessor of u16 elements (triangle indices, or the joints of skinned vertices).
    pub fn u16s(
        &mut self,
        root: &mut json::Root,
        values: &[u16],
        element: Element,
        target: Target,
    ) -> json::Index<json::Accessor> {
        let mut data = Vec::with_capacity(values.len() * 2);
        for v in values {
            data.extend_from_slice(&v.to_le_bytes());
        }
        let view = self.view(root, &data, target);
        root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64::from(values.len() / element.width()),
            component_type: Checked::Valid(GenericComponentType(ComponentType::U16)),
            extensions: None,
            extras: Default::default(),
            type_: Checked::Valid(element.gltf_type()),
            min: None,
            max: None,
            name: None,
            normalized: false,
            sparse: None,
        })
    }
}
