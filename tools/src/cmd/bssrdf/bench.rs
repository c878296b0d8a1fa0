//! The evaluation benchmark of `lucent bssrdf --bench` (also the last section of `lucent
//! bench`): evaluations per second of both dipoles on the CPU and, when there is an adapter, on
//! the GPU.

use glam::Vec3;
use lucent_engine::bssrdf::{self, MaterialRaw};
use std::time::Instant;

/// CPU (and GPU, when there is one) evaluations per second of both models on random pairs of
/// points within a few scattering ranges on a plane.
pub fn run(raw: &MaterialRaw) -> anyhow::Result<()> {
    use crate::bench::speedup::{BARE_CASES, bare_cases, bare_rate};
    let n = BARE_CASES;
    let cases = bare_cases(raw, n);
    let n_ = Vec3::Z;
    let dd = |c: &(Vec3, Vec3)| bssrdf::sd_directional(raw, Vec3::ZERO, n_, c.1, c.0, n_);
    let sd = |c: &(Vec3, Vec3)| bssrdf::sd_standard(raw, Vec3::ZERO, c.0);
    let threads = rayon::current_num_threads();
    println!(
        "CPU: {n} evaluations per run, {threads} threads; build profile: {}",
        if cfg!(debug_assertions) {
            "dev (opt-level 1 for Lucent's crates)"
        } else {
            "release"
        }
    );
    for (label, f) in [
        (
            "directional",
            &dd as &(dyn Fn(&(Vec3, Vec3)) -> Vec3 + Sync),
        ),
        ("standard", &sd),
    ] {
        let (single, multi) = bare_rate(&cases, f);
        println!(
            "  {label:<12} {:>8.2} M evaluations/s (1 thread)  {:>8.2} M evaluations/s ({threads} threads)",
            single / 1e6,
            multi / 1e6
        );
    }
    match lucent_engine::gpu::context::GpuContext::new_headless() {
        Err(e) => println!("GPU: skipped ({e})"),
        Ok(ctx) => {
            use lucent_engine::gpu::twin::{
                EvalCaseRaw, GpuEvaluator, MODEL_DIRECTIONAL, MODEL_STANDARD,
            };
            println!("GPU: {}, {n} evaluations per dispatch", ctx.adapter_name());
            for (label, model) in [
                ("directional", MODEL_DIRECTIONAL),
                ("standard", MODEL_STANDARD),
            ] {
                let gpu_cases: Vec<EvalCaseRaw> = cases
                    .iter()
                    .map(|c| EvalCaseRaw {
                        xi: [0.0; 3],
                        material: 0,
                        ni: [0.0, 0.0, 1.0],
                        model,
                        wi: c.1.extend(0.0).to_array(),
                        xo: c.0.extend(0.0).to_array(),
                        no: [0.0, 0.0, 1.0, 0.0],
                    })
                    .collect();
                let ev = GpuEvaluator::new(&ctx, std::slice::from_ref(raw), &gpu_cases)?;
                ev.dispatch(&ctx, 1)?;
                let repeats = 8;
                let t = Instant::now();
                ev.dispatch(&ctx, repeats)?;
                let rate = (n as f64 * repeats as f64) / t.elapsed().as_secs_f64();
                println!(
                    "  {label:<12} {:>8.2} M evaluations/s (wall clock, {repeats} dispatches)",
                    rate / 1e6
                );
            }
        }
    }
    Ok(())
}
