//! Runs `shaders/wgsl/shading_eval.wgsl`: the WGSL shading functions (specular, GGX, Smith,
//! Lambert, light incidence) on a list of cases, so a test can check them against their CPU
//! twins in [`crate::shading`].

use super::context::{GpuContext, GpuError};
use super::raw::LightRaw;
use wgpu::util::DeviceExt;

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
    let count = u32::try_from(cases.len())
        .ok()
        .filter(|&n| n > 0 && n.div_ceil(64) <= 65_535)
        .ok_or_else(|| {
            GpuError::Unsupported(format!(
                "{} shading cases do not fit one dispatch",
                cases.len()
            ))
        })?;
    let device = &ctx.device;
    let module = super::bind::shader(device, "shading_eval.wgsl");
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("shading eval"),
        layout: None,
        module: &module,
        entry_point: Some("cs_main"),
        compilation_options: Default::default(),
        cache: None,
    });
    let input = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("shading cases"),
        contents: bytemuck::cast_slice(cases),
        usage: wgpu::BufferUsages::STORAGE,
    });
    let bytes = count as u64 * 48;
    let output = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("shading results"),
        size: bytes,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let readback = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("shading readback"),
        size: bytes,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("shading eval"),
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[
            super::bind::whole(0, &input),
            super::bind::whole(1, &output),
        ],
    });
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("shading eval"),
    });
    {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &group, &[]);
        pass.dispatch_workgroups(count.div_ceil(64), 1, 1);
    }
    encoder.copy_buffer_to_buffer(&output, 0, &readback, 0, bytes);
    ctx.queue.submit([encoder.finish()]);
    let slice = readback.slice(..);
    slice.map_async(wgpu::MapMode::Read, |r| {
        r.expect("the shading readback buffer maps")
    });
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| GpuError::Device(format!("the GPU stopped while evaluating shading: {e}")))?;
    let data = slice
        .get_mapped_range()
        .expect("the mapped shading readback covers the buffer");
    let out = bytemuck::cast_slice::<u8, [[f32; 4]; 3]>(&data).to_vec();
    drop(data);
    readback.unmap();
    Ok(out)
}
