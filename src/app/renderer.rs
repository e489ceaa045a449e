//! The viewports' own wgpu pipelines (an egui_wgpu paint callback): the grid, pen traces and
//! trails as screen-space lines (`shaders/lines.wgsl`), and figures as shaded capsules with
//! round joints (`shaders/capsules.wgsl`), drawn as screen-space quads straight into egui's
//! render pass, depth-tested where that pass
//! has a depth buffer (the editor asks eframe for one) and always drawn back to front. Drawing
//! into egui's pass rather than into a texture copied in later saves a full-viewport pass, which
//! on a software renderer is a quarter of the frame. The pipeline is built once and kept in the
//! callback resources; each frame's callback carries only plain data (the segments and the
//! camera).

use eframe::egui_wgpu::{self, wgpu};

use super::pipeline;

/// One segment; matches `Segment` in `shaders/lines.wgsl`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Segment {
    pub a: [f32; 3],
    pub width_px: f32,
    pub b: [f32; 3],
    /// Pulled towards the camera by this much clip depth (markers over bones).
    pub depth_bias: f32,
    pub color: [f32; 4],
}

/// One bone or joint of a figure; matches `Capsule` in `shaders/capsules.wgsl`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Capsule {
    pub a: [f32; 3],
    /// Its radius in metres (on screen at least [`Globals::viewport`]'s third value, pixels).
    pub radius_m: f32,
    /// The other end (`a` again for a round joint).
    pub b: [f32; 3],
    /// 1: lit as a tube; 0: flat (ground shadows).
    pub shade: f32,
    pub color: [f32; 4],
}

/// Matches `Globals` in `shaders/lines.wgsl` and `shaders/capsules.wgsl`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Globals {
    pub view_proj: [[f32; 4]; 4],
    pub viewport: [f32; 4],
}

/// The depth format the editor asks eframe for (`NativeOptions::depth_buffer = 32`).
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// What one view (the main viewport, the PA-10 view) keeps between frames.
struct View {
    globals: wgpu::Buffer,
    globals_bind_group: wgpu::BindGroup,
    instances: pipeline::GrowingBuffer,
    instance_count: u32,
    capsules: pipeline::GrowingBuffer,
    capsule_count: u32,
}

/// GPU resources of the viewports, stored in egui_wgpu's callback resources: the pipeline once,
/// and per view its buffers.
pub struct ViewportResources {
    line_pipeline: wgpu::RenderPipeline,
    capsule_pipeline: wgpu::RenderPipeline,
    globals_layout: wgpu::BindGroupLayout,
    views: Vec<View>,
}

/// Most views the resources keep (the main viewport, the PA-10 view, presentation's insets).
pub const MAX_VIEWS: usize = 16;

impl ViewportResources {
    /// Builds the pipeline for egui's target format and, when egui's pass has one, its depth
    /// buffer (`depth`), and stores it in the render state.
    pub fn install(render_state: &egui_wgpu::RenderState, depth: Option<wgpu::TextureFormat>) {
        let device = &render_state.device;
        let format = render_state.target_format;
        let lines = pipeline::shader(
            device,
            "hstmm lines",
            include_str!("../../shaders/lines.wgsl"),
        );
        let globals_layout = pipeline::vertex_uniform_layout(device, "hstmm globals");
        // Both draw 48-byte instances of the same attribute layout.
        let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32, 2 => Float32x3, 3 => Float32, 4 => Float32x4];
        let build = |label: &'static str, shader: &wgpu::ShaderModule, stride: usize| {
            pipeline::render_pipeline(
                device,
                pipeline::PipelineSpec {
                    label,
                    shader,
                    bind_group_layouts: &[&globals_layout],
                    vertex_buffer: wgpu::VertexBufferLayout {
                        array_stride: stride as u64,
                        step_mode: wgpu::VertexStepMode::Instance,
                        attributes: &attributes,
                    },
                    depth_stencil: depth.map(|format| wgpu::DepthStencilState {
                        format,
                        depth_write_enabled: Some(true),
                        depth_compare: Some(wgpu::CompareFunction::LessEqual),
                        stencil: Default::default(),
                        bias: Default::default(),
                    }),
                    target: wgpu::ColorTargetState {
                        format,
                        blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                        write_mask: wgpu::ColorWrites::ALL,
                    },
                },
            )
        };
        let line_pipeline = build("hstmm lines", &lines, std::mem::size_of::<Segment>());
        let capsules = pipeline::shader(
            device,
            "hstmm capsules",
            include_str!("../../shaders/capsules.wgsl"),
        );
        let capsule_pipeline = build("hstmm capsules", &capsules, std::mem::size_of::<Capsule>());
        render_state
            .renderer
            .write()
            .callback_resources
            .insert(ViewportResources {
                line_pipeline,
                capsule_pipeline,
                globals_layout,
                views: Vec::new(),
            });
    }

    /// View `id`'s buffers, made on first use.
    fn view_mut(&mut self, device: &wgpu::Device, id: usize) -> &mut View {
        while self.views.len() <= id {
            let (globals, globals_bind_group) = pipeline::uniform_buffer(
                device,
                "hstmm globals",
                &self.globals_layout,
                std::mem::size_of::<Globals>(),
            );
            let instances = pipeline::GrowingBuffer::new(
                device,
                "hstmm segments",
                wgpu::BufferUsages::VERTEX,
                (4096 * std::mem::size_of::<Segment>()) as u64,
            );
            let capsules = pipeline::GrowingBuffer::new(
                device,
                "hstmm capsules",
                wgpu::BufferUsages::VERTEX,
                (4096 * std::mem::size_of::<Capsule>()) as u64,
            );
            self.views.push(View {
                globals,
                globals_bind_group,
                instances,
                instance_count: 0,
                capsules,
                capsule_count: 0,
            });
        }
        &mut self.views[id]
    }
}

/// What one frame of a view draws: plain data.
pub struct ViewportCallback {
    /// Which view (0: the main viewport) below [`MAX_VIEWS`].
    pub view_id: usize,
    /// Back to front (the pass may have no depth buffer); drawn first.
    pub segments: Vec<Segment>,
    /// Back to front, after the lines.
    pub capsules: Vec<Capsule>,
    pub globals: Globals,
}

impl egui_wgpu::CallbackTrait for ViewportCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen: &egui_wgpu::ScreenDescriptor,
        _encoder: &mut wgpu::CommandEncoder,
        resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let Some(r) = resources.get_mut::<ViewportResources>() else {
            return Vec::new();
        };
        if self.view_id >= MAX_VIEWS {
            return Vec::new();
        }
        let view = r.view_mut(device, self.view_id);
        queue.write_buffer(&view.globals, 0, bytemuck::bytes_of(&self.globals));
        view.instances
            .write(device, queue, bytemuck::cast_slice(&self.segments));
        view.instance_count = self.segments.len() as u32;
        view.capsules
            .write(device, queue, bytemuck::cast_slice(&self.capsules));
        view.capsule_count = self.capsules.len() as u32;
        Vec::new()
    }

    fn paint(
        &self,
        _info: eframe::egui::PaintCallbackInfo,
        render_pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        let Some(r) = resources.get::<ViewportResources>() else {
            return;
        };
        let Some(view) = r.views.get(self.view_id) else {
            return;
        };
        // egui has set the viewport to the callback's rectangle and the scissor to its clip.
        render_pass.set_bind_group(0, &view.globals_bind_group, &[]);
        if view.instance_count > 0 {
            render_pass.set_pipeline(&r.line_pipeline);
            render_pass.set_vertex_buffer(0, view.instances.buffer().slice(..));
            render_pass.draw(0..6, 0..view.instance_count);
        }
        if view.capsule_count > 0 {
            render_pass.set_pipeline(&r.capsule_pipeline);
            render_pass.set_vertex_buffer(0, view.capsules.buffer().slice(..));
            render_pass.draw(0..6, 0..view.capsule_count);
        }
    }
}

/// Sorts `capsules` far to near as seen from `eye` (shadows, flat, first).
pub fn sort_capsules_back_to_front(capsules: &mut [Capsule], eye: glam::Vec3) {
    let depth = |c: &Capsule| {
        let mid = (glam::Vec3::from_array(c.a) + glam::Vec3::from_array(c.b)) * 0.5;
        // Joints (points) over the bones that meet in them.
        let joint = if c.a == c.b { 1e-3 } else { 0.0 };
        let shadow = if c.shade == 0.0 { 1e9 } else { 0.0 };
        mid.distance_squared(eye) - joint + shadow
    };
    capsules.sort_by(|x, y| depth(y).total_cmp(&depth(x)));
}

/// Sorts `segments` far to near as seen from `eye` (so that blending is right without a depth
/// buffer, and markers are drawn over the bones behind them).
pub fn sort_back_to_front(segments: &mut [Segment], eye: glam::Vec3) {
    let depth = |s: &Segment| {
        let mid = (glam::Vec3::from_array(s.a) + glam::Vec3::from_array(s.b)) * 0.5;
        mid.distance_squared(eye) - s.depth_bias * 1e3
    };
    segments.sort_by(|x, y| depth(y).total_cmp(&depth(x)));
}
