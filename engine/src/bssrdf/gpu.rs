//! Runs `shaders/wgsl/bssrdf_eval.wgsl`: the WGSL dipoles evaluated on a list of cases, so tests
//! can check GPU = CPU and benchmarks can time the GPU evaluations.

use super::MaterialRaw;
use crate::gpu::context::{GpuContext, GpuError};
use crate::gpu::twin::EvalPass;

/// Which dipole a case evaluates (the shader's `model` field; `gpu::raw::model_code`).
pub use lucent_shaders::constants::{MODEL_DIRECTIONAL, MODEL_STANDARD};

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
        let pass = EvalPass::new(
            ctx,
            lucent_shaders::Shader::BssrdfEval,
            &[bytemuck::cast_slice(materials), bytemuck::cast_slice(cases)],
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
