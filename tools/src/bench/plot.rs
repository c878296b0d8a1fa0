//! The pass-split chart of `lucent bench --plot`: one stacked bar per measurement of the N
//! table, the GPU time of each pass of its first (full) frame (light maps, radiance geometry,
//! accumulation, combination).

use super::measure::{Measurement, Sweep};
use crate::chart::Labels;
use crate::chart::bars::{Bar, Chart, Part};
use lucent_engine::gpu::timing::Pass;
use plotters::style::RGBColor;

/// The color of each pass's part of a bar.
pub fn color(pass: Pass) -> RGBColor {
    match pass {
        Pass::LightMaps => RGBColor(230, 140, 40),
        Pass::RadianceGeometry => RGBColor(70, 170, 90),
        Pass::Accumulate => RGBColor(60, 110, 200),
        Pass::Combine => RGBColor(170, 80, 170),
    }
}

/// The chart of the N table's measurements on `adapter`; passes without a GPU time count zero.
pub fn pass_split(measurements: &[Measurement], adapter: &str) -> Chart {
    let ms: Vec<&Measurement> = measurements
        .iter()
        .filter(|m| m.sweep == Sweep::N)
        .collect();
    let settings = ms.first().map_or(String::new(), |m| {
        let s = &m.setup;
        format!(
            ", K = {}, W_s = {}, W_l = {}, {}x{} image",
            s.k, s.ws, s.wl, s.size.0, s.size.1
        )
    });
    Chart {
        labels: Labels {
            title: vec![
                format!("First frame by pass: {}{settings}", Sweep::N.material()),
                adapter.to_string(),
            ],
            x: "model (triangles) and N, samples per texel".into(),
            y: "GPU time of the first frame (ms)".into(),
        },
        parts: Pass::iter()
            .map(|pass| Part {
                name: pass.name().to_string(),
                color: color(pass),
            })
            .collect(),
        bars: ms
            .iter()
            .map(|m| Bar {
                label: vec![m.class.to_string(), format!("N = {}", m.setup.n)],
                values: m.first_passes.values().map(|v| v.unwrap_or(0.0)).collect(),
            })
            .collect(),
    }
}
