//! Runs `shaders/wgsl/bssrdf_eval.wgsl`: the WGSL dipoles evaluated on a list of cases, so tests
//! can check GPU = CPU and benchmarks can time the GPU evaluations.

use super::MaterialRaw;
use crate::gpu::context::{GpuContext, GpuError};
use wgpu::util::DeviceExt;

/// Which dipole a case evaluates (the shader's `model` field).
pub const MODEL_DIRECTIONAL: u32 = 0;
pub const MODEL_STANDARD: u32 = 1;

/// One evaluation, laid out as `struct EvalCase` in the shader (vec3 + u32 share 16 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct EvalCaseRaw {
    pub xi: [f32; 3],
    /// Index into the material list.
    pub material: u32,
    pub ni: [f32; 3],
    /// [`MODEL_DIRECTIONAL`] or [`MODEL_STANDARD`].
    pub model: u32,
    pub wi: [f32; 4],
    pub xo: [f32; 4],
    pub no: [f32; 4],
}

const WORKGROUP: u32 = 64;

/// The evaluation pass with its buffers, built once for a fixed list of cases.
pub struct GpuEvaluator {
    pipeline: wgpu::ComputePipeline,
    bind_group: wgpu::BindGroup,
    results: wgpu::Buffer,
    readback: wgpu::Buffer,
    count: u32,
}

impl GpuEvaluator {
    pub fn new(
        ctx: &GpuContext,
        materials: &[MaterialRaw],
        cases: &[EvalCaseRaw],
    ) -> Result<GpuEvaluator, GpuError> {
        let count = u32::try_from(cases.len())
            .ok()
            .filter(|&n| n > 0 && n.div_ceil(WORKGROUP) <= 65_535)
            .ok_or_else(|| {
                GpuError::Unsupported(format!(
                    "{} BSSRDF cases cannot be evaluated in one dispatch (expected 1 to {})",
                    cases.len(),
                    65_535 * WORKGROUP
                ))
            })?;
        if materials.is_empty() || cases.iter().any(|c| c.material as usize >= materials.len()) {
            return Err(GpuError::Unsupported(
                "a BSSRDF case names a material that is not in the list".into(),
            ));
        }
        let device = &ctx.device;
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("bssrdf_eval"),
            source: wgpu::ShaderSource::Wgsl(lucent_shaders::compose("bssrdf_eval.wgsl").into()),
        });
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("bssrdf_eval"),
            layout: None,
            module: &module,
            entry_point: Some("cs_main"),
            compilation_options: Default::default(),
            cache: None,
        });
        let materials = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("bssrdf_eval materials"),
            contents: bytemuck::cast_slice(materials),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let cases_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("bssrdf_eval cases"),
            contents: bytemuck::cast_slice(cases),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let size = (cases.len() * 16) as u64;
        let results = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("bssrdf_eval results"),
            size,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("bssrdf_eval readback"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("bssrdf_eval"),
            layout: &pipeline.get_bind_group_layout(0),
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: materials.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: cases_buf.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: results.as_entire_binding(),
                },
            ],
        });
        Ok(GpuEvaluator {
            pipeline,
            bind_group,
            results,
            readback,
            count,
        })
    }

    /// Evaluates every case `repeats` times in one submission and waits (for timing).
    pub fn dispatch(&self, ctx: &GpuContext, repeats: u32) -> Result<(), GpuError> {
        let mut encoder = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("bssrdf_eval"),
            });
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("bssrdf_eval"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &self.bind_group, &[]);
            for _ in 0..repeats {
                pass.dispatch_workgroups(self.count.div_ceil(WORKGROUP), 1, 1);
            }
        }
        ctx.queue.submit([encoder.finish()]);
        ctx.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| GpuError::Device(format!("waiting for the BSSRDF evaluation: {e}")))?;
        Ok(())
    }

    /// Evaluates every case once and reads the results back: `S_d` in xyz, w = 0.
    pub fn evaluate(&self, ctx: &GpuContext) -> Result<Vec<[f32; 4]>, GpuError> {
        self.dispatch(ctx, 1)?;
        let mut encoder = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("bssrdf_eval readback"),
            });
        encoder.copy_buffer_to_buffer(&self.results, 0, &self.readback, 0, self.results.size());
        ctx.queue.submit([encoder.finish()]);
        let slice = self.readback.slice(..);
        slice.map_async(wgpu::MapMode::Read, |_| {});
        ctx.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| GpuError::Device(format!("reading the BSSRDF results back: {e}")))?;
        let out = {
            let view = slice
                .get_mapped_range()
                .map_err(|e| GpuError::Device(format!("mapping the BSSRDF results: {e}")))?;
            bytemuck::cast_slice::<u8, [f32; 4]>(&view).to_vec()
        };
        self.readback.unmap();
        Ok(out)
    }
}
