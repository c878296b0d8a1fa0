//! Evaluation passes for the WGSL-vs-CPU twin tests (`twin_tests`) and the BSSRDF benchmark: a
//! compute shader reads case lists from storage buffers and writes one result block per case,
//! which is read back. [`EvalPass`] is the shared mechanism; [`GpuEvaluator`] runs
//! `shaders/wgsl/bssrdf_eval.wgsl`, the WGSL dipoles and tabulated model, on a list of cases
//! (twins of [`crate::bssrdf`]); [`eval_shading`] runs `shaders/wgsl/shading_eval.wgsl`, the WGSL
//! shading functions (specular, GGX, Smith, Lambert, light incidence), twins of
//! [`crate::shading`]; [`eval_disk`] runs `shaders/wgsl/disk_eval.wgsl`, the accumulation pass's
//! disk sampler, twin of [`crate::sampling::disk::Disk`].

use super::context::{GpuContext, GpuError};
use super::raw::LightRaw;
use crate::bssrdf::MaterialRaw;
use crate::bssrdf::tabulated::shipped_gpu_slabs;
use wgpu::util::DeviceExt;

/// Which model a case evaluates (the shader's `model` field; `gpu::raw::model_code`).
pub use lucent_shaders::constants::{MODEL_DIRECTIONAL, MODEL_STANDARD, MODEL_TABULATED};

/// Threads per workgroup of every evaluation shader (`@workgroup_size(64)`).
const WORKGROUP: u32 = 64;

/// A compute pass over `count` cases, built once: inputs bound at 0, 1, ... in order, the
/// results buffer bound after them ([`EvalPass::new`]), or each at its own binding
/// ([`EvalPass::with_bindings`]).
pub struct EvalPass {
    pipeline: wgpu::ComputePipeline,
    bind_group: wgpu::BindGroup,
    results: wgpu::Buffer,
    readback: wgpu::Buffer,
    count: u32,
}

impl EvalPass {
    /// `shader` has entry point `cs_main`; `result_bytes` is the size of one case's results.
    pub fn new(
        ctx: &GpuContext,
        shader: lucent_shaders::Shader,
        inputs: &[&[u8]],
        count: usize,
        result_bytes: u64,
    ) -> Result<EvalPass, GpuError> {
        let bound: Vec<(u32, &[u8])> = inputs
            .iter()
            .enumerate()
            .map(|(i, bytes)| (i as u32, *bytes))
            .collect();
        EvalPass::with_bindings(
            ctx,
            shader,
            &bound,
            &[],
            inputs.len() as u32,
            count,
            result_bytes,
        )
    }

    /// [`EvalPass::new`] with each input at its own binding, the `textures` at theirs and the
    /// results at `results_at` (for a shader whose shared include fixes a binding, such as
    /// `inc/tabulated.wgsl`'s texture).
    pub fn with_bindings(
        ctx: &GpuContext,
        shader: lucent_shaders::Shader,
        inputs: &[(u32, &[u8])],
        textures: &[(u32, &wgpu::TextureView)],
        results_at: u32,
        count: usize,
        result_bytes: u64,
    ) -> Result<EvalPass, GpuError> {
        let count = u32::try_from(count)
            .ok()
            .filter(|&n| n > 0 && n.div_ceil(WORKGROUP) <= 65_535)
            .ok_or_else(|| {
                GpuError::Unsupported(format!(
                    "{count} cases cannot be evaluated in one dispatch (expected 1 to {})",
                    65_535 * WORKGROUP
                ))
            })?;
        let device = &ctx.device;
        let module = super::bind::shader(device, shader);
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(shader.file()),
            layout: None,
            module: &module,
            entry_point: Some("cs_main"),
            compilation_options: Default::default(),
            cache: None,
        });
        let buffers: Vec<(u32, wgpu::Buffer)> = inputs
            .iter()
            .map(|(binding, bytes)| {
                let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some(shader.file()),
                    contents: bytes,
                    usage: wgpu::BufferUsages::STORAGE,
                });
                (*binding, buffer)
            })
            .collect();
        let size = count as u64 * result_bytes;
        let results = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(shader.file()),
            size,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(shader.file()),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let entries: Vec<wgpu::BindGroupEntry> = buffers
            .iter()
            .map(|(binding, b)| super::bind::whole(*binding, b))
            .chain(
                textures
                    .iter()
                    .map(|(binding, v)| super::bind::view(*binding, v)),
            )
            .chain(std::iter::once(super::bind::whole(results_at, &results)))
            .collect();
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(shader.file()),
            layout: &pipeline.get_bind_group_layout(0),
            entries: &entries,
        });
        Ok(EvalPass {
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
            .create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &self.bind_group, &[]);
            for _ in 0..repeats {
                pass.dispatch_workgroups(self.count.div_ceil(WORKGROUP), 1, 1);
            }
        }
        ctx.queue.submit([encoder.finish()]);
        ctx.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| GpuError::Device(format!("waiting for the evaluation pass: {e}")))?;
        Ok(())
    }

    /// Evaluates every case once and returns the results buffer's bytes.
    pub fn evaluate(&self, ctx: &GpuContext) -> Result<Vec<u8>, GpuError> {
        self.dispatch(ctx, 1)?;
        let mut encoder = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
        encoder.copy_buffer_to_buffer(&self.results, 0, &self.readback, 0, self.results.size());
        ctx.queue.submit([encoder.finish()]);
        let slice = self.readback.slice(..);
        slice.map_async(wgpu::MapMode::Read, |_| {});
        ctx.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| GpuError::Device(format!("reading the evaluation results back: {e}")))?;
        let out = slice
            .get_mapped_range()
            .map_err(|e| GpuError::Device(format!("mapping the evaluation results: {e}")))?
            .to_vec();
        self.readback.unmap();
        Ok(out)
    }
}

/// One evaluation, laid out as `struct EvalCase` in the shader (vec3 + u32 share 16 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct EvalCaseRaw {
    pub xi: [f32; 3],
    /// Index into the material list.
    pub material: u32,
    pub ni: [f32; 3],
    /// [`MODEL_DIRECTIONAL`], [`MODEL_STANDARD`] or [`MODEL_TABULATED`].
    pub model: u32,
    pub wi: [f32; 4],
    pub xo: [f32; 4],
    pub no: [f32; 4],
}

/// The evaluation pass with its buffers, built once for a fixed list of cases.
pub struct GpuEvaluator {
    pass: EvalPass,
}

impl GpuEvaluator {
    pub fn new(
        ctx: &GpuContext,
        materials: &[MaterialRaw],
        cases: &[EvalCaseRaw],
    ) -> Result<GpuEvaluator, GpuError> {
        if materials.is_empty() || cases.iter().any(|c| c.material as usize >= materials.len()) {
            return Err(GpuError::Unsupported(
                "a BSSRDF case names a material that is not in the list".into(),
            ));
        }
        let mut materials = materials.to_vec();
        let slabs = shipped_gpu_slabs(&mut materials);
        let (texture, view) = super::buffers::slab_texture(
            &ctx.device,
            &mut super::memory::MemoryReport::default(),
            slabs.materials,
        );
        super::buffers::write_slabs(&ctx.queue, &texture, &slabs);
        let pass = EvalPass::with_bindings(
            ctx,
            lucent_shaders::Shader::BssrdfEval,
            &[
                (0, bytemuck::cast_slice(&materials)),
                (1, bytemuck::cast_slice(cases)),
            ],
            &[(3, &view)],
            2,
            cases.len(),
            16,
        )?;
        Ok(GpuEvaluator { pass })
    }

    /// Evaluates every case `repeats` times in one submission and waits (for timing).
    pub fn dispatch(&self, ctx: &GpuContext, repeats: u32) -> Result<(), GpuError> {
        self.pass.dispatch(ctx, repeats)
    }

    /// Evaluates every case once and reads the results back: `S_d` in xyz, w = 0.
    pub fn evaluate(&self, ctx: &GpuContext) -> Result<Vec<[f32; 4]>, GpuError> {
        Ok(bytemuck::pod_collect_to_vec(&self.pass.evaluate(ctx)?))
    }
}

/// One case, laid out as `struct ShadingCase` in the shader.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ShadingCaseRaw {
    /// (normal, roughness)
    pub n: [f32; 4],
    /// (view direction, eta)
    pub wo: [f32; 4],
    /// (light direction, 0)
    pub wl: [f32; 4],
    /// (shading point, 0)
    pub x: [f32; 4],
    pub light: LightRaw,
}

/// Per case: `[specular, ggx_d(n . h), smith_g1(n . wo), lambert(1)]`, `[incident wl, dist]`,
/// `[incident E, 0]`.
pub fn eval_shading(
    ctx: &GpuContext,
    cases: &[ShadingCaseRaw],
) -> Result<Vec<[[f32; 4]; 3]>, GpuError> {
    let pass = EvalPass::new(
        ctx,
        lucent_shaders::Shader::ShadingEval,
        &[bytemuck::cast_slice(cases)],
        cases.len(),
        48,
    )?;
    Ok(bytemuck::pod_collect_to_vec(&pass.evaluate(ctx)?))
}

/// One case of `shaders/wgsl/disk_eval.wgsl`: a disk sampler and a point to warp.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct DiskCaseRaw {
    /// The components' rates and weights.
    pub sigma: [f32; 4],
    pub mix: [f32; 4],
    /// (u1, u2, disk radius R, 0)
    pub u_radius: [f32; 4],
    /// (the bounding circle's offset b, its radius B, pattern size M, window size N)
    pub bound: [f32; 4],
    /// (the material whose rates and weights to give, 1 where `x_o` is lit, the digital shift's
    /// two masks, the first also the window start's hash)
    pub material: [u32; 4],
}

/// Per case: `[r, phi, weight, start]` of the WGSL disk sampler (`inc/disk.wgsl`) at the
/// digitally shifted point and its window start, the twins of `crate::sampling::disk::Disk::warp`,
/// `digital_shift` and `window_start`, then `disk_rates` and `disk_mix` of the case's material
/// (twins of `crate::sampling::disk::disk_rates` and `disk_mix`).
pub fn eval_disk(
    ctx: &GpuContext,
    materials: &[MaterialRaw],
    cases: &[DiskCaseRaw],
) -> Result<Vec<[[f32; 4]; 3]>, GpuError> {
    let pass = EvalPass::new(
        ctx,
        lucent_shaders::Shader::DiskEval,
        &[bytemuck::cast_slice(materials), bytemuck::cast_slice(cases)],
        cases.len(),
        48,
    )?;
    Ok(bytemuck::pod_collect_to_vec(&pass.evaluate(ctx)?))
}
