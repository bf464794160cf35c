//! Draws a [`DrawList`] with wgpu: lit meshes by instancing, then translucent flats and lines.
//! The target is a canvas (WebGPU or WebGL2) or, for WebGPU without a canvas, an offscreen
//! texture whose pixels can be read back.

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec3};
use wgpu::util::DeviceExt;

use crate::mesh::TriMesh;
use crate::scene::{DrawList, FlatVertex};

/// Background above the ground (light blue-grey: the dark robot stands out on it).
pub const SKY: [f64; 4] = [0.86, 0.89, 0.93, 1.0];
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Globals {
    view_proj: [[f32; 4]; 4],
    light: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct MeshVertex {
    pos: [f32; 3],
    normal: [f32; 3],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct InstanceData {
    model: [[f32; 4]; 4],
    colour: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct FlatData {
    pos: [f32; 3],
    colour: [f32; 4],
}

struct GpuMesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    count: u32,
}

/// Where frames go.
pub enum Target {
    /// A canvas on the page.
    Surface {
        /// The canvas's surface.
        surface: wgpu::Surface<'static>,
        /// Its configuration.
        config: wgpu::SurfaceConfiguration,
    },
    /// A texture (WebGPU without presenting), read back with [`Renderer::read_pixels`].
    Offscreen {
        /// The colour texture.
        texture: wgpu::Texture,
    },
}

/// A buffer that grows to fit what is written to it.
struct GrowingBuffer {
    buffer: wgpu::Buffer,
    usage: wgpu::BufferUsages,
}

impl GrowingBuffer {
    fn new(device: &wgpu::Device, usage: wgpu::BufferUsages) -> GrowingBuffer {
        let usage = usage | wgpu::BufferUsages::COPY_DST;
        GrowingBuffer {
            buffer: device.create_buffer(&wgpu::BufferDescriptor {
                label: None,
                size: 4096,
                usage,
                mapped_at_creation: false,
            }),
            usage,
        }
    }

    fn write(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, data: &[u8]) {
        if data.len() as u64 > self.buffer.size() {
            let size = (data.len() as u64).next_power_of_two();
            self.buffer = device.create_buffer(&wgpu::BufferDescriptor {
                label: None,
                size,
                usage: self.usage,
                mapped_at_creation: false,
            });
        }
        if !data.is_empty() {
            queue.write_buffer(&self.buffer, 0, data);
        }
    }
}

/// The GPU side of the viewer.
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    target: Target,
    format: wgpu::TextureFormat,
    depth: wgpu::TextureView,
    width: u32,
    height: u32,
    globals: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    lit: wgpu::RenderPipeline,
    flat_triangles: wgpu::RenderPipeline,
    flat_lines: wgpu::RenderPipeline,
    meshes: Vec<GpuMesh>,
    instances: GrowingBuffer,
    flats: GrowingBuffer,
    lines: GrowingBuffer,
    /// `"webgpu"` or `"webgl2"`.
    pub backend: &'static str,
}

fn depth_view(device: &wgpu::Device, width: u32, height: u32) -> wgpu::TextureView {
    device
        .create_texture(&wgpu::TextureDescriptor {
            label: Some("depth"),
            size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        })
        .create_view(&wgpu::TextureViewDescriptor::default())
}

fn offscreen_texture(device: &wgpu::Device, format: wgpu::TextureFormat, width: u32, height: u32) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some("offscreen"),
        size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    })
}

impl Renderer {
    /// Set up on `canvas` (WebGPU if the browser offers an adapter and `allow_webgpu`, else
    /// WebGL2), or offscreen with WebGPU when `canvas` is `None`.
    pub async fn new(
        canvas: Option<web_sys::HtmlCanvasElement>,
        width: u32,
        height: u32,
        allow_webgpu: bool,
        allow_webgl: bool,
    ) -> Result<Renderer, String> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = wgpu::Backends::empty();
        if allow_webgpu {
            desc.backends |= wgpu::Backends::BROWSER_WEBGPU;
        }
        if allow_webgl && canvas.is_some() {
            desc.backends |= wgpu::Backends::GL;
        }
        let instance = wgpu::util::new_instance_with_webgpu_detection(desc).await;
        let surface = match &canvas {
            Some(canvas) => Some(
                instance
                    .create_surface(wgpu::SurfaceTarget::Canvas(canvas.clone()))
                    .map_err(|e| format!("cannot draw on the canvas: {e}"))?,
            ),
            None => None,
        };
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::LowPower,
                force_fallback_adapter: false,
                compatible_surface: surface.as_ref(),
                apply_limit_buckets: false,
            })
            .await
            .map_err(|e| format!("no graphics adapter (WebGPU or WebGL2): {e}"))?;
        let backend = if adapter.get_info().backend == wgpu::Backend::BrowserWebGpu { "webgpu" } else { "webgl2" };
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("pawlink-viz"),
                required_features: wgpu::Features::empty(),
                required_limits: wgpu::Limits::downlevel_webgl2_defaults().using_resolution(adapter.limits()),
                ..Default::default()
            })
            .await
            .map_err(|e| format!("cannot open the graphics device: {e}"))?;
        let (width, height) = (width.max(1), height.max(1));
        let (target, format) = match surface {
            Some(surface) => {
                let mut config = surface
                    .get_default_config(&adapter, width, height)
                    .ok_or("the canvas cannot be drawn on by this adapter")?;
                // A plain (not sRGB) format: colours reach the screen as written.
                let caps = surface.get_capabilities(&adapter);
                if let Some(plain) = caps.formats.iter().find(|f| !f.is_srgb()) {
                    config.format = *plain;
                }
                surface.configure(&device, &config);
                let format = config.format;
                (Target::Surface { surface, config }, format)
            }
            None => {
                let format = wgpu::TextureFormat::Rgba8Unorm;
                (Target::Offscreen { texture: offscreen_texture(&device, format, width, height) }, format)
            }
        };
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("viewer"),
            source: wgpu::ShaderSource::Wgsl(include_str!("shader.wgsl").into()),
        });
        let globals = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("globals"),
            contents: bytemuck::bytes_of(&Globals {
                view_proj: Mat4::IDENTITY.to_cols_array_2d(),
                light: [0.0, 0.0, 1.0, 0.0],
            }),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: None,
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &layout,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: globals.as_entire_binding() }],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: None,
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline =
            |label: &str, vs: &str, fs: &str, buffers: &[Option<wgpu::VertexBufferLayout>], topology, blend: bool| {
                device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                    label: Some(label),
                    layout: Some(&pipeline_layout),
                    vertex: wgpu::VertexState {
                        module: &shader,
                        entry_point: Some(vs),
                        buffers,
                        compilation_options: Default::default(),
                    },
                    primitive: wgpu::PrimitiveState { topology, cull_mode: None, ..Default::default() },
                    depth_stencil: Some(wgpu::DepthStencilState {
                        format: DEPTH_FORMAT,
                        depth_write_enabled: Some(!blend),
                        depth_compare: Some(wgpu::CompareFunction::LessEqual),
                        stencil: Default::default(),
                        bias: Default::default(),
                    }),
                    multisample: Default::default(),
                    fragment: Some(wgpu::FragmentState {
                        module: &shader,
                        entry_point: Some(fs),
                        targets: &[Some(wgpu::ColorTargetState {
                            format,
                            blend: blend.then_some(wgpu::BlendState::ALPHA_BLENDING),
                            write_mask: wgpu::ColorWrites::ALL,
                        })],
                        compilation_options: Default::default(),
                    }),
                    multiview_mask: None,
                    cache: None,
                })
            };
        let mesh_layout = wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<MeshVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3],
        };
        let instance_layout = wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<InstanceData>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &wgpu::vertex_attr_array![2 => Float32x4, 3 => Float32x4, 4 => Float32x4, 5 => Float32x4, 6 => Float32x4],
        };
        let flat_layout = wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<FlatData>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4],
        };
        let lit = pipeline(
            "lit",
            "vs_lit",
            "fs_lit",
            &[Some(mesh_layout), Some(instance_layout)],
            wgpu::PrimitiveTopology::TriangleList,
            false,
        );
        let flat_triangles = pipeline(
            "flats",
            "vs_flat",
            "fs_flat",
            &[Some(flat_layout.clone())],
            wgpu::PrimitiveTopology::TriangleList,
            true,
        );
        let flat_lines =
            pipeline("lines", "vs_flat", "fs_flat", &[Some(flat_layout)], wgpu::PrimitiveTopology::LineList, true);
        let depth = depth_view(&device, width, height);
        let instances = GrowingBuffer::new(&device, wgpu::BufferUsages::VERTEX);
        let flats = GrowingBuffer::new(&device, wgpu::BufferUsages::VERTEX);
        let lines = GrowingBuffer::new(&device, wgpu::BufferUsages::VERTEX);
        Ok(Renderer {
            device,
            queue,
            target,
            format,
            depth,
            width,
            height,
            globals,
            bind_group,
            lit,
            flat_triangles,
            flat_lines,
            meshes: Vec::new(),
            instances,
            flats,
            lines,
            backend,
        })
    }

    /// Drawing size, pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// Follow a new canvas size.
    pub fn resize(&mut self, width: u32, height: u32) {
        let (width, height) = (width.max(1), height.max(1));
        if (width, height) == (self.width, self.height) {
            return;
        }
        self.width = width;
        self.height = height;
        match &mut self.target {
            Target::Surface { surface, config } => {
                config.width = width;
                config.height = height;
                surface.configure(&self.device, config);
            }
            Target::Offscreen { texture } => *texture = offscreen_texture(&self.device, self.format, width, height),
        }
        self.depth = depth_view(&self.device, width, height);
    }

    /// Upload the meshes of `meshes` not uploaded yet (the set only grows).
    pub fn sync_meshes(&mut self, meshes: &[TriMesh]) {
        for mesh in &meshes[self.meshes.len().min(meshes.len())..] {
            let vertices: Vec<MeshVertex> = mesh
                .positions
                .iter()
                .zip(&mesh.normals)
                .map(|(p, n)| MeshVertex { pos: p.to_array(), normal: n.to_array() })
                .collect();
            let vertices = self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("mesh vertices"),
                contents: bytemuck::cast_slice(&vertices),
                usage: wgpu::BufferUsages::VERTEX,
            });
            let indices = self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("mesh indices"),
                contents: bytemuck::cast_slice(&mesh.indices),
                usage: wgpu::BufferUsages::INDEX,
            });
            self.meshes.push(GpuMesh { vertices, indices, count: mesh.indices.len() as u32 });
        }
    }

    /// Draw one frame seen through `view_proj`.
    pub fn render(&mut self, list: &DrawList, view_proj: Mat4) -> Result<(), String> {
        let light = Vec3::new(0.4, 0.25, 0.88).normalize();
        self.queue.write_buffer(
            &self.globals,
            0,
            bytemuck::bytes_of(&Globals {
                view_proj: view_proj.to_cols_array_2d(),
                light: light.extend(0.0).to_array(),
            }),
        );
        let mut solids = list.solids.clone();
        solids.sort_by_key(|s| s.mesh);
        let data: Vec<InstanceData> =
            solids.iter().map(|s| InstanceData { model: s.transform.to_cols_array_2d(), colour: s.colour }).collect();
        self.instances.write(&self.device, &self.queue, bytemuck::cast_slice(&data));
        let flat = |v: &[FlatVertex]| {
            v.iter().map(|v| FlatData { pos: v.pos.to_array(), colour: v.colour }).collect::<Vec<_>>()
        };
        self.flats.write(&self.device, &self.queue, bytemuck::cast_slice(&flat(&list.flats)));
        self.lines.write(&self.device, &self.queue, bytemuck::cast_slice(&flat(&list.lines)));

        let frame = match &self.target {
            Target::Surface { surface, .. } => match surface.get_current_texture() {
                wgpu::CurrentSurfaceTexture::Success(frame) | wgpu::CurrentSurfaceTexture::Suboptimal(frame) => {
                    Some(frame)
                }
                wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                    if let Target::Surface { surface, config } = &self.target {
                        surface.configure(&self.device, config);
                    }
                    return Ok(());
                }
                other => return Err(format!("no canvas texture this frame: {other:?}")),
            },
            Target::Offscreen { .. } => None,
        };
        let view = match (&frame, &self.target) {
            (Some(frame), _) => frame.texture.create_view(&wgpu::TextureViewDescriptor::default()),
            (None, Target::Offscreen { texture }) => texture.create_view(&wgpu::TextureViewDescriptor::default()),
            (None, Target::Surface { .. }) => return Ok(()),
        };
        let mut encoder = self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("scene"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color { r: SKY[0], g: SKY[1], b: SKY[2], a: SKY[3] }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.depth,
                    depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(1.0), store: wgpu::StoreOp::Store }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &self.bind_group, &[]);
            pass.set_pipeline(&self.lit);
            pass.set_vertex_buffer(1, self.instances.buffer.slice(..));
            let mut start = 0;
            while start < solids.len() {
                let id = solids[start].mesh;
                let end = start + solids[start..].iter().take_while(|s| s.mesh == id).count();
                if let Some(mesh) = self.meshes.get(id) {
                    pass.set_vertex_buffer(0, mesh.vertices.slice(..));
                    pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
                    pass.draw_indexed(0..mesh.count, 0, start as u32..end as u32);
                }
                start = end;
            }
            if !list.flats.is_empty() {
                pass.set_pipeline(&self.flat_triangles);
                pass.set_vertex_buffer(0, self.flats.buffer.slice(..));
                pass.draw(0..list.flats.len() as u32, 0..1);
            }
            if !list.lines.is_empty() {
                pass.set_pipeline(&self.flat_lines);
                pass.set_vertex_buffer(0, self.lines.buffer.slice(..));
                pass.draw(0..list.lines.len() as u32, 0..1);
            }
        }
        self.queue.submit([encoder.finish()]);
        if let Some(frame) = frame {
            self.queue.present(frame);
        }
        Ok(())
    }

    /// The offscreen target's pixels, RGBA rows top to bottom; `None` when drawing to a canvas.
    pub async fn read_pixels(&self) -> Option<Result<Vec<u8>, String>> {
        let Target::Offscreen { texture } = &self.target else { return None };
        let row = self.width * 4;
        let padded = row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let buffer = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("read back"),
            size: u64::from(padded * self.height),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let mut encoder =
            self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("read back") });
        encoder.copy_texture_to_buffer(
            texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded),
                    rows_per_image: Some(self.height),
                },
            },
            wgpu::Extent3d { width: self.width, height: self.height, depth_or_array_layers: 1 },
        );
        self.queue.submit([encoder.finish()]);
        let (sender, receiver) = futures_channel::oneshot::channel();
        buffer.slice(..).map_async(wgpu::MapMode::Read, move |result| {
            let _ = sender.send(result);
        });
        let mapped = match receiver.await {
            Ok(Ok(())) => match buffer.slice(..).get_mapped_range() {
                Ok(view) => view.to_vec(),
                Err(e) => return Some(Err(format!("cannot read the frame back: {e}"))),
            },
            Ok(Err(e)) => return Some(Err(format!("cannot read the frame back: {e}"))),
            Err(_) => return Some(Err("the read-back was cancelled".to_owned())),
        };
        let mut pixels = Vec::with_capacity((row * self.height) as usize);
        for y in 0..self.height as usize {
            pixels.extend_from_slice(&mapped[y * padded as usize..y * padded as usize + row as usize]);
        }
        Some(Ok(pixels))
    }
}
