//! `lucent materials`: the measured presets, with derived transport coefficients.

use lucent_formats::material::PRESETS;

#[derive(clap::Args)]
pub struct Args {
    /// Print only this preset.
    pub name: Option<String>,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let selected: Vec<_> = match &args.name {
        Some(n) => vec![lucent_formats::material::preset(n).ok_or_else(|| {
            anyhow::anyhow!(
                "unknown preset \"{n}\"; known presets: {}",
                lucent_formats::material::preset_names()
            )
        })?],
        None => PRESETS.iter().collect(),
    };
    println!("All coefficients in mm^-1 (R, G, B). 1/sigma_tr is the scattering range in mm.");
    println!(
        "{:<11} {:<26} {:<26} {:<20} {:<5} {:<24} {:<10}",
        "name", "sigma_a", "sigma_s", "g", "eta", "sigma_tr", "source"
    );
    let f = |v: [f32; 3]| format!("{:.4}, {:.4}, {:.4}", v[0], v[1], v[2]);
    for p in selected {
        let m = &p.medium;
        println!(
            "{:<11} {:<26} {:<26} {:<20} {:<5} {:<24} {:<10}",
            p.name,
            f(m.sigma_a),
            f(m.sigma_s),
            format!("{:.3}, {:.3}, {:.3}", m.g[0], m.g[1], m.g[2]),
            m.eta,
            f(m.sigma_tr()),
            p.source
        );
    }
    Ok(())
}
