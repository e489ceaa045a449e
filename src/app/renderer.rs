//! The viewport's own wgpu pipeline (an egui_wgpu paint callback): stick figures and the grid
//! drawn as screen-space quads into an offscreen colour + depth target, then copied into egui's
//! pass. Pipelines are built once and kept in the callback resources; each frame's callback
//! carries only plain data (the segments and the camera).

use eframe::egui_wgpu::{self, wgpu};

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

/// Matches `Globals` in `shaders/lines.wgsl`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Globals {
    pub view_proj: [[f32; 4]; 4],
    pub viewport: [f32; 4],
}

const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

struct Target {
    size: [u32; 2],
    /// Owned here so the view stays valid (and for screenshots).
    _color: wgpu::Texture,
    color_view: wgpu::TextureView,
    depth_view: wgpu::TextureView,
    blit_bind_group: wgpu::BindGroup,
}

/// What one view (the main viewport, the PA-10 view) keeps between frames.
struct View {
    globals: wgpu::Buffer,
    globals_bind_group: wgpu::BindGroup,
    instances: wgpu::Buffer,
    instance_capacity: usize,
    instance_count: u32,
    target: Option<Target>,
}

/// GPU resources of the viewports, stored in egui_wgpu's callback resources: the pipelines
/// once, and per view its buffers and offscreen target.
pub struct ViewportResources {
    line_pipeline: wgpu::RenderPipeline,
    blit_pipeline: wgpu::RenderPipeline,
    blit_layout: wgpu::BindGroupLayout,
    globals_layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    format: wgpu::TextureFormat,
    views: Vec<View>,
}

/// Most views the resources keep (the main viewport and the PA-10 view).
pub const MAX_VIEWS: usize = 4;

impl ViewportResources {
    /// Builds the pipelines for egui's target format and stores them in the render state.
    pub fn install(render_state: &egui_wgpu::RenderState) {
        let device = &render_state.device;
        let format = render_state.target_format;
        let lines = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("hstmm lines"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/lines.wgsl").into()),
        });
        let blit = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("hstmm blit"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/blit.wgsl").into()),
        });
        let globals_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("hstmm globals"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let line_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("hstmm lines"),
            bind_group_layouts: &[Some(&globals_layout)],
            immediate_size: 0,
        });
        let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32, 2 => Float32x3, 3 => Float32, 4 => Float32x4];
        let line_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("hstmm lines"),
            layout: Some(&line_layout),
            vertex: wgpu::VertexState {
                module: &lines,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<Segment>() as u64,
                    step_mode: wgpu::VertexStepMode::Instance,
                    attributes: &attributes,
                })],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::LessEqual),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &lines,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let blit_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("hstmm blit"),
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
        let blit_pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("hstmm blit"),
            bind_group_layouts: &[Some(&blit_layout)],
            immediate_size: 0,
        });
        let blit_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("hstmm blit"),
            layout: Some(&blit_pipeline_layout),
            vertex: wgpu::VertexState {
                module: &blit,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &blit,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("hstmm blit"),
            mag_filter: wgpu::FilterMode::Nearest,
            min_filter: wgpu::FilterMode::Nearest,
            ..Default::default()
        });
        render_state
            .renderer
            .write()
            .callback_resources
            .insert(ViewportResources {
                line_pipeline,
                blit_pipeline,
                blit_layout,
                globals_layout,
                sampler,
                format,
                views: Vec::new(),
            });
    }
}

/// View `id`'s buffers, made on first use.
fn view_mut<'a>(
    views: &'a mut Vec<View>,
    globals_layout: &wgpu::BindGroupLayout,
    device: &wgpu::Device,
    id: usize,
) -> &'a mut View {
    while views.len() <= id {
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("hstmm globals"),
            size: std::mem::size_of::<Globals>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let globals_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("hstmm globals"),
            layout: globals_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: globals.as_entire_binding(),
            }],
        });
        let instance_capacity = 4096;
        let instances = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("hstmm segments"),
            size: (instance_capacity * std::mem::size_of::<Segment>()) as u64,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        views.push(View {
            globals,
            globals_bind_group,
            instances,
            instance_capacity,
            instance_count: 0,
            target: None,
        });
    }
    &mut views[id]
}

impl ViewportResources {
    /// An offscreen colour + depth target of `size` for a view.
    fn make_target(&self, device: &wgpu::Device, size: [u32; 2]) -> Target {
        let extent = wgpu::Extent3d {
            width: size[0],
            height: size[1],
            depth_or_array_layers: 1,
        };
        let color = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("hstmm viewport colour"),
            size: extent,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: self.format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let depth = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("hstmm viewport depth"),
            size: extent,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        });
        let color_view = color.create_view(&Default::default());
        let depth_view = depth.create_view(&Default::default());
        let blit_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("hstmm blit"),
            layout: &self.blit_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&color_view),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Sampler(&self.sampler),
                },
            ],
        });
        Target {
            size,
            _color: color,
            color_view,
            depth_view,
            blit_bind_group,
        }
    }
}

/// What one frame of the viewport draws: plain data.
pub struct ViewportCallback {
    /// Which view (0: the main viewport) below [`MAX_VIEWS`].
    pub view_id: usize,
    pub segments: Vec<Segment>,
    pub globals: Globals,
    pub size_px: [u32; 2],
    pub clear: [f64; 4],
}

impl egui_wgpu::CallbackTrait for ViewportCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen: &egui_wgpu::ScreenDescriptor,
        encoder: &mut wgpu::CommandEncoder,
        resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let Some(r) = resources.get_mut::<ViewportResources>() else {
            return Vec::new();
        };
        if self.view_id >= MAX_VIEWS {
            return Vec::new();
        }
        let size = [self.size_px[0].max(1), self.size_px[1].max(1)];
        let needs_target = r
            .views
            .get(self.view_id)
            .and_then(|v| v.target.as_ref())
            .is_none_or(|t| t.size != size);
        let target = needs_target.then(|| r.make_target(device, size));
        let ViewportResources {
            line_pipeline,
            globals_layout,
            views,
            ..
        } = r;
        let view = view_mut(views, globals_layout, device, self.view_id);
        if let Some(t) = target {
            view.target = Some(t);
        }
        if self.segments.len() > view.instance_capacity {
            view.instance_capacity = self.segments.len().next_power_of_two();
            view.instances = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("hstmm segments"),
                size: (view.instance_capacity * std::mem::size_of::<Segment>()) as u64,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
        }
        queue.write_buffer(&view.globals, 0, bytemuck::bytes_of(&self.globals));
        queue.write_buffer(&view.instances, 0, bytemuck::cast_slice(&self.segments));
        view.instance_count = self.segments.len() as u32;
        let Some(target) = view.target.as_ref() else {
            return Vec::new();
        };
        let [red, green, blue, alpha] = self.clear;
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("hstmm viewport"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &target.color_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color {
                        r: red,
                        g: green,
                        b: blue,
                        a: alpha,
                    }),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &target.depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        if view.instance_count > 0 {
            pass.set_pipeline(line_pipeline);
            pass.set_bind_group(0, &view.globals_bind_group, &[]);
            pass.set_vertex_buffer(0, view.instances.slice(..));
            pass.draw(0..6, 0..view.instance_count);
        }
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
        let Some(target) = r.views.get(self.view_id).and_then(|v| v.target.as_ref()) else {
            return;
        };
        render_pass.set_pipeline(&r.blit_pipeline);
        render_pass.set_bind_group(0, &target.blit_bind_group, &[]);
        render_pass.draw(0..3, 0..1);
    }
}
