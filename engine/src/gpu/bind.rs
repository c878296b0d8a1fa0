//! Small helpers for the passes: shader modules from the composed WGSL, bind-group-layout
//! entries, and the shared "draw" bind group (a view and an object, both by dynamic offset) that
//! every rasterising pass uses at group 0.

use super::buffers::SceneBuffers;
use super::mesh::GpuMesh;
use super::plan::Plan;
use super::raw::SLOT;
use super::scene::SceneRaw;
use super::targets::Targets;
use super::timing::Profiler;
use crate::extract::FrameData;
use lucent_shaders::Shader;
use std::num::NonZeroU64;

/// A shader module from a pass file of `shaders/wgsl/` with its includes expanded.
pub fn shader(device: &wgpu::Device, shader: Shader) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(shader.file()),
        source: wgpu::ShaderSource::Wgsl(lucent_shaders::compose(shader).into()),
    })
}

pub fn uniform(
    binding: u32,
    visibility: wgpu::ShaderStages,
    dynamic: Option<u64>,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: dynamic.is_some(),
            min_binding_size: dynamic.and_then(NonZeroU64::new),
        },
        count: None,
    }
}

pub fn storage(
    binding: u32,
    visibility: wgpu::ShaderStages,
    read_only: bool,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

pub fn texture(
    binding: u32,
    visibility: wgpu::ShaderStages,
    sample_type: wgpu::TextureSampleType,
    view_dimension: wgpu::TextureViewDimension,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Texture {
            sample_type,
            view_dimension,
            multisampled: false,
        },
        count: None,
    }
}

pub const FLOAT: wgpu::TextureSampleType = wgpu::TextureSampleType::Float { filterable: false };
pub const UINT: wgpu::TextureSampleType = wgpu::TextureSampleType::Uint;
pub const ARRAY: wgpu::TextureViewDimension = wgpu::TextureViewDimension::D2Array;
pub const PLAIN: wgpu::TextureViewDimension = wgpu::TextureViewDimension::D2;

/// Layout of group 0 of the rasterising passes: `view` and `object`, one 256-byte slot each.
pub fn draw_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    let vf = wgpu::ShaderStages::VERTEX_FRAGMENT;
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("draw"),
        entries: &[uniform(0, vf, Some(SLOT)), uniform(1, vf, Some(SLOT))],
    })
}

pub fn draw_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    views: &wgpu::Buffer,
    objects: &wgpu::Buffer,
) -> wgpu::BindGroup {
    fn slot(b: &wgpu::Buffer, binding: u32) -> wgpu::BindGroupEntry<'_> {
        wgpu::BindGroupEntry {
            binding,
            resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                buffer: b,
                offset: 0,
                size: NonZeroU64::new(SLOT),
            }),
        }
    }
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("draw"),
        layout,
        entries: &[slot(views, 0), slot(objects, 1)],
    })
}

/// Dynamic offsets selecting view `v` and object `o` in the draw group.
pub fn slots(v: u32, o: u32) -> [u32; 2] {
    [v * SLOT as u32, o * SLOT as u32]
}

/// A buffer bound whole.
pub fn whole(binding: u32, b: &wgpu::Buffer) -> wgpu::BindGroupEntry<'_> {
    wgpu::BindGroupEntry {
        binding,
        resource: b.as_entire_binding(),
    }
}

pub fn view(binding: u32, v: &wgpu::TextureView) -> wgpu::BindGroupEntry<'_> {
    wgpu::BindGroupEntry {
        binding,
        resource: wgpu::BindingResource::TextureView(v),
    }
}

/// A compute pipeline for entry point `cs_main` of a shader, with one bind group.
pub fn compute_pipeline(
    device: &wgpu::Device,
    source: Shader,
    layout: &wgpu::BindGroupLayout,
) -> wgpu::ComputePipeline {
    let module = shader(device, source);
    let name = source.file();
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(name),
        bind_group_layouts: &[Some(layout)],
        immediate_size: 0,
    });
    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(name),
        layout: Some(&pipeline_layout),
        module: &module,
        entry_point: Some("cs_main"),
        compilation_options: Default::default(),
        cache: None,
    })
}

/// A rasterising pipeline over the mesh vertex layout with depth testing.
pub fn mesh_pipeline(
    device: &wgpu::Device,
    label: &str,
    module: &wgpu::ShaderModule,
    layout: &wgpu::PipelineLayout,
    fragment: &str,
    targets: &[Option<wgpu::ColorTargetState>],
) -> wgpu::RenderPipeline {
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[Some(super::mesh::vertex_layout())],
        },
        // No culling: open meshes show their back faces, and the maps need the nearest surface.
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: Some(depth_state(true)),
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some(fragment),
            compilation_options: Default::default(),
            targets,
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// A pipeline without vertex buffers, whose vertex entry point draws one triangle over the
/// viewport: the combination's background, the accumulation of a tile, the presentation.
pub fn triangle_pipeline(
    device: &wgpu::Device,
    label: &str,
    module: &wgpu::ShaderModule,
    layout: &wgpu::PipelineLayout,
    (vertex, fragment): (&str, &str),
    targets: &[Option<wgpu::ColorTargetState>],
    depth_stencil: Option<wgpu::DepthStencilState>,
) -> wgpu::RenderPipeline {
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some(vertex),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil,
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some(fragment),
            compilation_options: Default::default(),
            targets,
        }),
        multiview_mask: None,
        cache: None,
    })
}

pub fn depth_state(write: bool) -> wgpu::DepthStencilState {
    wgpu::DepthStencilState {
        format: super::targets::DEPTH,
        depth_write_enabled: Some(write),
        depth_compare: Some(wgpu::CompareFunction::Less),
        stencil: Default::default(),
        bias: Default::default(),
    }
}

pub fn target(format: wgpu::TextureFormat) -> Option<wgpu::ColorTargetState> {
    Some(wgpu::ColorTargetState {
        format,
        blend: None,
        write_mask: wgpu::ColorWrites::ALL,
    })
}

pub fn clear_depth(view: &wgpu::TextureView) -> wgpu::RenderPassDepthStencilAttachment<'_> {
    wgpu::RenderPassDepthStencilAttachment {
        view,
        depth_ops: Some(wgpu::Operations {
            load: wgpu::LoadOp::Clear(1.0),
            store: wgpu::StoreOp::Discard,
        }),
        stencil_ops: None,
    }
}

pub fn clear_colour(
    view: &wgpu::TextureView,
    c: wgpu::Color,
) -> Option<wgpu::RenderPassColorAttachment<'_>> {
    Some(wgpu::RenderPassColorAttachment {
        view,
        depth_slice: None,
        resolve_target: None,
        ops: wgpu::Operations {
            load: wgpu::LoadOp::Clear(c),
            store: wgpu::StoreOp::Store,
        },
    })
}

/// What every pass reads while one frame is encoded, the same for each, so that every pass
/// records with the one shape `encode(&self, encoder, &Inputs)`.
pub struct Inputs<'a> {
    pub targets: &'a Targets,
    pub buffers: &'a SceneBuffers,
    pub groups: &'a Groups,
    pub meshes: &'a [GpuMesh],
    pub scene: &'a SceneRaw,
    pub frame: &'a FrameData,
    /// What this frame redoes: which maps and layers each pass covers.
    pub plan: &'a Plan,
    /// Where the combination draws: a colour and a depth target of the frame's output size.
    pub colour: &'a wgpu::TextureView,
    pub depth: &'a wgpu::TextureView,
    pub timing: Option<&'a Profiler>,
}

/// The passes' bind groups over one set of targets and buffers, made again with them.
pub struct Groups {
    /// Group 0 of the rasterising passes over the view and object tables ([`draw_group`]).
    pub draw: wgpu::BindGroup,
    /// Group 1 of the light-map pass: the scene's textures.
    pub lightmap: wgpu::BindGroup,
    pub accumulate: wgpu::BindGroup,
    pub combine: wgpu::BindGroup,
    /// Over the camera's coverage target: made again when the camera targets are.
    pub coverage: wgpu::BindGroup,
}
