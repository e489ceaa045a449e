//! egui's shapes painted through a shader a software rasteriser runs cheaply.
//!
//! On lavapipe (llvmpipe behind Vulkan) egui's own fragment shader costs about 75 ns per
//! shaded pixel: llvmpipe runs a shader's branches for every pixel whatever the branch taken,
//! and egui's carries manual texture filtering and three wrap modes besides its texture read.
//! The editor's panels, text and timeline shade some 150 000 pixels a frame, about 11 ms of the
//! rasteriser's time. `shaders/ui_mesh.wgsl` computes the same colour (premultiplied vertex
//! colour times the font texture, for a gamma framebuffer) with one texture read at level 0,
//! about 6 ns per pixel.
//!
//! At the end of each frame's UI the shapes of every layer are tessellated as egui would and
//! replaced by paint callbacks that draw the meshes (the viewports' own callbacks stay where they
//! are, between them). Only on a software adapter with a non-sRGB target, and only for meshes
//! that use the font texture; anything else (layers with a transform, other textures, a frame in
//! which egui replaces its font texture) is left to egui.

use std::ops::Range;

use eframe::egui;
use eframe::egui_wgpu::{self, wgpu};

use super::pipeline;

/// Matches `Globals` in `shaders/ui_mesh.wgsl`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct UiGlobals {
    pub screen_size_points: [f32; 2],
    pub padding: [f32; 2],
}

/// One vertex as the shader reads it: position (points), texture coordinates, premultiplied
/// gamma colour.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct UiVertex {
    pub pos: [f32; 2],
    pub uv: [f32; 2],
    pub color: [u8; 4],
}

/// Most mesh runs painted this way per frame (each has its own buffers); later ones are left to
/// egui.
const MAX_SLOTS: usize = 64;

/// One run's buffers, kept between frames and grown when needed.
struct Slot {
    vertices: pipeline::GrowingBuffer,
    indices: pipeline::GrowingBuffer,
}

/// GPU resources in egui_wgpu's callback resources: the pipeline, the font texture's bind
/// group (remade when egui replaces the texture), the screen uniform and the runs' buffers.
pub struct UiMeshResources {
    pipeline: wgpu::RenderPipeline,
    texture_layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    globals: wgpu::Buffer,
    globals_bind_group: wgpu::BindGroup,
    font: Option<(wgpu::Texture, wgpu::BindGroup)>,
    slots: Vec<Slot>,
}

impl UiMeshResources {
    /// Builds the pipeline for egui's target and depth formats and stores it in the render
    /// state.
    pub fn install(render_state: &egui_wgpu::RenderState, depth: Option<wgpu::TextureFormat>) {
        let device = &render_state.device;
        let shader = pipeline::shader(
            device,
            "hstmm ui meshes",
            include_str!("../../shaders/ui_mesh.wgsl"),
        );
        let globals_layout = pipeline::vertex_uniform_layout(device, "hstmm ui globals");
        let texture_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("hstmm ui font"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let attributes = wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x2, 2 => Unorm8x4];
        let pipeline = pipeline::render_pipeline(
            device,
            pipeline::PipelineSpec {
                label: "hstmm ui meshes",
                shader: &shader,
                bind_group_layouts: &[&globals_layout, &texture_layout],
                vertex_buffer: wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<UiVertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &attributes,
                },
                // Drawn over whatever the viewports left in the depth buffer, as egui draws.
                depth_stencil: depth.map(|format| wgpu::DepthStencilState {
                    format,
                    depth_write_enabled: Some(false),
                    depth_compare: Some(wgpu::CompareFunction::Always),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                target: wgpu::ColorTargetState {
                    format: render_state.target_format,
                    blend: Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
                    write_mask: wgpu::ColorWrites::ALL,
                },
            },
        );
        // egui's font atlas is sampled linearly and clamped.
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("hstmm ui font"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let (globals, globals_bind_group) = pipeline::uniform_buffer(
            device,
            "hstmm ui globals",
            &globals_layout,
            std::mem::size_of::<UiGlobals>(),
        );
        render_state
            .renderer
            .write()
            .callback_resources
            .insert(UiMeshResources {
                pipeline,
                texture_layout,
                sampler,
                globals,
                globals_bind_group,
                font: None,
                slots: Vec::new(),
            });
    }

    /// Slot `id`'s buffers, made on first use.
    fn slot_mut(&mut self, device: &wgpu::Device, id: usize) -> &mut Slot {
        while self.slots.len() <= id {
            self.slots.push(Slot {
                vertices: pipeline::GrowingBuffer::new(
                    device,
                    "hstmm ui vertices",
                    wgpu::BufferUsages::VERTEX,
                    (4096 * std::mem::size_of::<UiVertex>()) as u64,
                ),
                indices: pipeline::GrowingBuffer::new(
                    device,
                    "hstmm ui indices",
                    wgpu::BufferUsages::INDEX,
                    8192 * 4,
                ),
            });
        }
        &mut self.slots[id]
    }
}

/// Paints egui's shapes through [`UiMeshResources`] on a software adapter.
pub struct SoftPainter {
    render_state: egui_wgpu::RenderState,
}

impl SoftPainter {
    /// The painter, when `render_state`'s adapter is a software one drawing to a gamma target
    /// (what the shader is written for); `None` leaves painting to egui.
    pub fn for_software_adapter(
        render_state: &egui_wgpu::RenderState,
        depth: Option<wgpu::TextureFormat>,
    ) -> Option<Self> {
        if !pipeline::is_software(&render_state.adapter) || render_state.target_format.is_srgb() {
            return None;
        }
        UiMeshResources::install(render_state, depth);
        Some(Self {
            render_state: render_state.clone(),
        })
    }

    /// Binds egui's current font texture; false when it cannot be used this frame (not made
    /// yet, or about to be replaced by a larger atlas).
    fn bind_font(&self, atlas_size: [usize; 2]) -> bool {
        let mut renderer = self.render_state.renderer.write();
        let Some(texture) = renderer
            .texture(&egui::TextureId::default())
            .and_then(|t| t.texture.clone())
        else {
            return false;
        };
        if [texture.width() as usize, texture.height() as usize] != atlas_size {
            return false;
        }
        let Some(r) = renderer.callback_resources.get_mut::<UiMeshResources>() else {
            return false;
        };
        if r.font.as_ref().is_some_and(|(t, _)| *t == texture) {
            return true;
        }
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let bind_group = self
            .render_state
            .device
            .create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("hstmm ui font"),
                layout: &r.texture_layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: wgpu::BindingResource::TextureView(&view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::Sampler(&r.sampler),
                    },
                ],
            });
        r.font = Some((texture, bind_group));
        true
    }

    /// Replaces the shapes of every layer painted so far this frame by paint callbacks. Call
    /// at the very end of the app's UI.
    pub fn take_over(&self, ctx: &egui::Context) {
        let atlas_size = ctx.fonts(|f| f.font_image_size());
        if !self.bind_font(atlas_size) {
            return;
        }
        let ppp = ctx.pixels_per_point();
        let screen = ctx.content_rect();
        let mut layers: Vec<egui::LayerId> = vec![egui::LayerId::background()];
        layers.extend(
            ctx.memory(|m| m.layer_ids().collect::<Vec<_>>())
                .into_iter()
                .filter(|l| *l != egui::LayerId::background()),
        );
        let mut next_slot = 0;
        for layer in layers {
            if ctx.layer_transform_to_global(layer).is_some() {
                continue;
            }
            let shapes: Vec<egui::epaint::ClippedShape> = ctx.graphics(|g| {
                g.get(layer)
                    .map(|list| list.all_entries().cloned().collect())
                    .unwrap_or_default()
            });
            if shapes.is_empty() || next_slot >= MAX_SLOTS {
                continue;
            }
            let primitives = ctx.tessellate(shapes, ppp);
            let mut replaced: Vec<(egui::Rect, egui::Shape)> = Vec::new();
            let mut run = MeshRun::default();
            for p in primitives {
                match p.primitive {
                    egui::epaint::Primitive::Mesh(mesh)
                        if mesh.texture_id == egui::TextureId::default()
                            && next_slot < MAX_SLOTS =>
                    {
                        run.push(p.clip_rect, &mesh);
                    }
                    primitive => {
                        if let Some(shape) = run.take_callback(&mut next_slot, screen) {
                            replaced.push((screen, shape));
                        }
                        replaced.push((
                            p.clip_rect,
                            match primitive {
                                egui::epaint::Primitive::Mesh(mesh) => egui::Shape::mesh(mesh),
                                egui::epaint::Primitive::Callback(cb) => egui::Shape::Callback(cb),
                            },
                        ));
                    }
                }
            }
            if let Some(shape) = run.take_callback(&mut next_slot, screen) {
                replaced.push((screen, shape));
            }
            ctx.graphics_mut(|g| {
                let list = g.entry(layer);
                for i in 0..list.next_idx().0 {
                    list.reset_shape(egui::layers::ShapeIdx(i));
                }
                for (clip, shape) in replaced {
                    list.add(clip, shape);
                }
            });
        }
    }
}

/// Consecutive meshes merged into one vertex and index list, with a scissor per draw.
#[derive(Default)]
struct MeshRun {
    vertices: Vec<UiVertex>,
    indices: Vec<u32>,
    draws: Vec<(egui::Rect, Range<u32>)>,
}

impl MeshRun {
    fn push(&mut self, clip: egui::Rect, mesh: &egui::Mesh) {
        let base = self.vertices.len() as u32;
        self.vertices.extend(mesh.vertices.iter().map(|v| UiVertex {
            pos: [v.pos.x, v.pos.y],
            uv: [v.uv.x, v.uv.y],
            color: v.color.to_array(),
        }));
        let start = self.indices.len() as u32;
        self.indices.extend(mesh.indices.iter().map(|i| base + i));
        let end = self.indices.len() as u32;
        match self.draws.last_mut() {
            Some((last, range)) if *last == clip && range.end == start => range.end = end,
            _ => self.draws.push((clip, start..end)),
        }
    }

    /// The run as one paint callback in the next slot (and an empty run), or nothing if empty.
    fn take_callback(&mut self, next_slot: &mut usize, screen: egui::Rect) -> Option<egui::Shape> {
        if self.draws.is_empty() {
            return None;
        }
        let run = std::mem::take(self);
        let callback = UiMeshCallback {
            slot: *next_slot,
            run,
            globals: UiGlobals {
                screen_size_points: [screen.width(), screen.height()],
                padding: [0.0; 2],
            },
        };
        *next_slot += 1;
        Some(egui_wgpu::Callback::new_paint_callback(screen, callback).into())
    }
}

/// One run of meshes for one frame: plain data.
struct UiMeshCallback {
    slot: usize,
    run: MeshRun,
    globals: UiGlobals,
}

/// `clip` (points) as a scissor rectangle in pixels inside a `screen_px` target; `None` when
/// nothing of it is on screen. Rounded as egui_wgpu rounds its own.
fn scissor_px(clip: egui::Rect, ppp: f32, screen_px: [u32; 2]) -> Option<[u32; 4]> {
    let px = |v: f32, max: u32| ((v * ppp).round().max(0.0) as u32).min(max);
    let (x0, y0) = (px(clip.min.x, screen_px[0]), px(clip.min.y, screen_px[1]));
    let (x1, y1) = (px(clip.max.x, screen_px[0]), px(clip.max.y, screen_px[1]));
    (x1 > x0 && y1 > y0).then(|| [x0, y0, x1 - x0, y1 - y0])
}

impl egui_wgpu::CallbackTrait for UiMeshCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen: &egui_wgpu::ScreenDescriptor,
        _encoder: &mut wgpu::CommandEncoder,
        resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let Some(r) = resources.get_mut::<UiMeshResources>() else {
            return Vec::new();
        };
        queue.write_buffer(&r.globals, 0, bytemuck::bytes_of(&self.globals));
        let slot = r.slot_mut(device, self.slot);
        slot.vertices
            .write(device, queue, bytemuck::cast_slice(&self.run.vertices));
        slot.indices
            .write(device, queue, bytemuck::cast_slice(&self.run.indices));
        Vec::new()
    }

    fn paint(
        &self,
        info: egui::PaintCallbackInfo,
        render_pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        let Some(r) = resources.get::<UiMeshResources>() else {
            return;
        };
        let (Some((_, font)), Some(slot)) = (r.font.as_ref(), r.slots.get(self.slot)) else {
            return;
        };
        let screen_px = info.screen_size_px;
        render_pass.set_viewport(0.0, 0.0, screen_px[0] as f32, screen_px[1] as f32, 0.0, 1.0);
        render_pass.set_pipeline(&r.pipeline);
        render_pass.set_bind_group(0, &r.globals_bind_group, &[]);
        render_pass.set_bind_group(1, font, &[]);
        let vertex_bytes = (self.run.vertices.len() * std::mem::size_of::<UiVertex>()) as u64;
        render_pass.set_vertex_buffer(0, slot.vertices.buffer().slice(..vertex_bytes.max(4)));
        render_pass.set_index_buffer(slot.indices.buffer().slice(..), wgpu::IndexFormat::Uint32);
        for (clip, range) in &self.run.draws {
            let Some([x, y, w, h]) = scissor_px(*clip, info.pixels_per_point, screen_px) else {
                continue;
            };
            render_pass.set_scissor_rect(x, y, w, h);
            render_pass.draw_indexed(range.clone(), 0, 0..1);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn consecutive_meshes_with_one_clip_are_one_draw_with_offset_indices() {
        let clip = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(100.0, 50.0));
        let mut a = egui::Mesh::default();
        a.add_colored_rect(
            egui::Rect::from_min_max(egui::pos2(1.0, 1.0), egui::pos2(5.0, 5.0)),
            egui::Color32::RED,
        );
        let mut run = MeshRun::default();
        run.push(clip, &a);
        run.push(clip, &a);
        run.push(clip.shrink(1.0), &a);
        assert_eq!(run.vertices.len(), 12);
        let offset: Vec<u32> = a.indices.iter().map(|i| i + 4).collect();
        assert_eq!(
            run.indices[6..12],
            offset[..],
            "the second mesh's indices after 4 vertices"
        );
        assert_eq!(run.draws.len(), 2);
        assert_eq!(run.draws[0].1, 0..12);
        assert_eq!(run.draws[1].1, 12..18);
        assert_eq!(run.vertices[0].color, [255, 0, 0, 255]);
        let mut slot = 3;
        let screen = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(640.0, 480.0));
        assert!(run.take_callback(&mut slot, screen).is_some());
        assert_eq!(slot, 4);
        assert!(run.draws.is_empty(), "taken");
        assert!(run.take_callback(&mut slot, screen).is_none());
    }

    #[test]
    fn scissors_are_rounded_to_pixels_and_kept_on_screen() {
        let r = |x0, y0, x1, y1| egui::Rect::from_min_max(egui::pos2(x0, y0), egui::pos2(x1, y1));
        assert_eq!(
            scissor_px(r(10.2, 5.0, 20.7, 9.0), 1.0, [100, 100]),
            Some([10, 5, 11, 4])
        );
        assert_eq!(
            scissor_px(r(10.0, 5.0, 20.0, 9.0), 2.0, [100, 100]),
            Some([20, 10, 20, 8])
        );
        assert_eq!(
            scissor_px(r(-5.0, -5.0, 500.0, 500.0), 1.0, [100, 80]),
            Some([0, 0, 100, 80])
        );
        assert_eq!(scissor_px(r(150.0, 0.0, 200.0, 10.0), 1.0, [100, 80]), None);
    }
}
