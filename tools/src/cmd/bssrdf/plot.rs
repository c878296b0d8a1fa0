//! The figures of `lucent bssrdf --plot`: both dipoles' profiles along the plane of incidence,
//! and with `--monte-carlo` the bin-averaged comparison with the photon simulation and the
//! dipoles' relative errors against it (docs/BSSRDF.md).

use crate::chart::Labels;
use crate::chart::line::{Entry, Plot, Series, Style};
use glam::Vec3;
use lucent_engine::bssrdf::montecarlo;
use plotters::style::RGBColor;
use std::path::{Path, PathBuf};

/// Colors of the R, G, B channels.
const CHANNEL: [RGBColor; 3] = [
    RGBColor(200, 30, 30),
    RGBColor(20, 140, 40),
    RGBColor(30, 60, 210),
];
const LEGEND_INK: RGBColor = RGBColor(60, 60, 60);
const CHANNEL_NAMES: [&str; 3] = ["red channel", "green channel", "blue channel"];

/// Samples along the profile plot's x axis.
const PROFILE_SAMPLES: usize = 801;

/// The legend: the line styles of the two dipoles, the simulation's markers where it has
/// `simulation` (their meaning), then the colors of the channels.
fn legend(simulation: Option<&str>) -> Vec<Entry> {
    let entry = |label: &str, style, color| Entry {
        label: label.to_string(),
        style,
        color,
    };
    let mut entries = vec![
        entry("directional dipole", Style::Solid, LEGEND_INK),
        entry("standard dipole", Style::Dashed, LEGEND_INK),
    ];
    entries.extend(simulation.map(|label| entry(label, Style::Markers, LEGEND_INK)));
    for (&color, label) in CHANNEL.iter().zip(CHANNEL_NAMES) {
        entries.push(entry(label, Style::Solid, color));
    }
    entries
}

/// S_d of both dipoles along the plane of incidence from `-extent` to `extent` mm, every
/// channel, on a logarithmic axis; `directional` and `standard` give S_d at a distance in mm.
pub fn profile(
    name: &str,
    incidence: f32,
    extent: f32,
    directional: &dyn Fn(f32) -> Vec3,
    standard: &dyn Fn(f32) -> Vec3,
) -> Plot {
    let xs: Vec<f32> = (0..PROFILE_SAMPLES)
        .map(|i| -extent + 2.0 * extent * i as f32 / (PROFILE_SAMPLES - 1) as f32)
        .collect();
    let mut series = Vec::new();
    for (c, &color) in CHANNEL.iter().enumerate() {
        for (model, style) in [(directional, Style::Solid), (standard, Style::Dashed)] {
            series.push(Series {
                color,
                style,
                points: xs.iter().map(|&x| (x as f64, model(x)[c] as f64)).collect(),
                errors: None,
            });
        }
    }
    Plot {
        labels: Labels {
            title: vec![
                format!("{name}: diffusion profile S_d along the plane of incidence"),
                format!(
                    "light at {incidence} deg from the normal, coming from the left; Fresnel \
                     factors excluded"
                ),
            ],
            x: "distance from the point of incidence (mm)".into(),
            y: "S_d (mm^-2 sr^-1)".into(),
        },
        series,
        legend: legend(None),
        log_y: true,
    }
}

/// The two figures of a Monte Carlo comparison: bin-averaged profiles (logarithmic), and the
/// dipoles' relative errors against the simulation by distance in scattering ranges. Each side
/// of the point of incidence is its own curve (backward bins at negative distances).
pub fn comparison(name: &str, incidence: f32, cmp: &montecarlo::Comparison) -> (Plot, Plot) {
    let mut profiles = Vec::new();
    let mut errors = Vec::new();
    for ch in &cmp.channels {
        let color = CHANNEL[ch.channel];
        // The first edge is RANGE_EDGES[0] / sigma_tr.
        let sigma_tr = montecarlo::RANGE_EDGES[0] / ch.edges[0];
        let centres: Vec<f64> = ch.edges.windows(2).map(|e| 0.5 * (e[0] + e[1])).collect();
        let sides = [
            (1.0, &ch.mc.forward, &ch.mc.forward_err, 0),
            (-1.0, &ch.mc.backward, &ch.mc.backward_err, 1),
        ];
        for (sign, mc, mc_err, side) in sides {
            let at = |v: &[f64]| -> Vec<(f64, f64)> {
                centres.iter().zip(v).map(|(r, s)| (sign * r, *s)).collect()
            };
            let rel = |model: &[f64]| -> Vec<(f64, f64)> {
                centres
                    .iter()
                    .zip(model.iter().zip(mc))
                    .map(|(r, (m, t))| (sign * r * sigma_tr, 100.0 * (m / t - 1.0)))
                    .collect()
            };
            for (model, style) in [
                (&ch.directional[side], Style::Solid),
                (&ch.standard[side], Style::Dashed),
            ] {
                profiles.push(Series {
                    color,
                    style,
                    points: at(model),
                    errors: None,
                });
                errors.push(Series {
                    color,
                    style,
                    points: rel(model),
                    errors: None,
                });
            }
            profiles.push(Series {
                color,
                style: Style::Markers,
                points: at(mc),
                errors: Some(mc_err.clone()),
            });
            // The simulation's own standard error, as bars around zero.
            errors.push(Series {
                color,
                style: Style::Markers,
                points: centres.iter().map(|r| (sign * r * sigma_tr, 0.0)).collect(),
                errors: Some(mc_err.iter().zip(mc).map(|(e, t)| 100.0 * e / t).collect()),
            });
        }
    }
    let subtitle = format!(
        "light at {incidence} deg from the normal; bins within {} deg of the plane of incidence, \
         backward bins at negative distances",
        montecarlo::SECTOR_DEG
    );
    let profile = Plot {
        labels: Labels {
            title: vec![
                format!("{name}: Monte Carlo simulation and the dipoles"),
                subtitle.clone(),
            ],
            x: "bin centre along the plane of incidence (mm)".into(),
            y: "bin-averaged S_d (mm^-2 sr^-1)".into(),
        },
        series: profiles,
        legend: legend(Some("Monte Carlo, 1 standard error")),
        log_y: true,
    };
    let error = Plot {
        labels: Labels {
            title: vec![
                format!("{name}: the dipoles' error against the Monte Carlo simulation"),
                subtitle,
            ],
            x: "bin centre in scattering ranges (r sigma_tr)".into(),
            y: "relative error (%)".into(),
        },
        series: errors,
        legend: legend(Some("Monte Carlo standard error")),
        log_y: false,
    };
    (profile, error)
}

/// Where the error figure of a comparison plotted at `path` goes: `<stem>_error.<extension>`.
pub fn error_path(path: &Path) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ext = path
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    path.with_file_name(format!("{stem}_error{ext}"))
}

/// Writes a figure and says so on stderr.
pub fn write(path: &Path, plot: &Plot) -> anyhow::Result<()> {
    crate::chart::write(path, plot)?;
    eprintln!("wrote {}", path.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_error_figure_keeps_the_format() {
        assert_eq!(
            error_path(Path::new("out/mc.svg")),
            PathBuf::from("out/mc_error.svg")
        );
        assert_eq!(
            error_path(Path::new("mc.png")),
            PathBuf::from("mc_error.png")
        );
    }
}
