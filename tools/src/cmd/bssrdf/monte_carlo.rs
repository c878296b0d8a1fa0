//! `lucent bssrdf --monte-carlo`: both dipoles against the photon simulation, binned by
//! distance either side of the point of incidence, as Markdown tables (docs/BSSRDF.md).

use super::Args;
use lucent_engine::bssrdf::montecarlo;
use lucent_formats::material::Medium;
use std::time::Instant;

/// Runs the comparison with `photons` per channel (checked by the flag's parser).
pub fn run(args: &Args, name: &str, medium: &Medium, photons: u64) -> anyhow::Result<()> {
    let bar = indicatif::ProgressBar::new(3);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} channels {elapsed}")
            .expect("a valid progress template")
            .progress_chars("=> "),
    );
    bar.set_message(format!("Monte Carlo, {photons} photons per channel"));
    let start = Instant::now();
    let cmp = montecarlo::compare(medium, args.incidence as f64, photons, args.seed, &|done| {
        bar.set_position(done as u64)
    })
    .map_err(|e| anyhow::anyhow!("{name}: {e}"))?;
    bar.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    println!(
        "### {name}, {} deg incidence: {photons} photons per channel, seed {}, {seconds:.1} s",
        args.incidence, args.seed
    );
    println!();
    println!(
        "S_d in mm^-2 sr^-1 averaged over annular sectors of +-{} deg around +x (forward, away \
         from the light) and -x (backward); MC +- one standard error; dipole columns give the \
         relative error against MC.",
        montecarlo::SECTOR_DEG
    );
    println!();
    println!("| channel | r (mm) | r sigma_tr | side | MC | directional | standard |");
    println!("|---|---|---|---|---|---|---|");
    let label = ["R", "G", "B"];
    for ch in &cmp.channels {
        let str_ = medium.sigma_tr()[ch.channel] as f64;
        for (side, (mc, err), dd, sd) in [
            (
                "fwd",
                (&ch.mc.forward, &ch.mc.forward_err),
                &ch.directional[0],
                &ch.standard[0],
            ),
            (
                "bwd",
                (&ch.mc.backward, &ch.mc.backward_err),
                &ch.directional[1],
                &ch.standard[1],
            ),
        ] {
            for k in 0..mc.len() {
                let (r0, r1) = (ch.edges[k], ch.edges[k + 1]);
                println!(
                    "| {} | {:.2}-{:.2} | {:.2}-{:.2} | {side} | {:.4e} +- {:.1}% | {:+.1}% | {:+.1}% |",
                    label[ch.channel],
                    r0,
                    r1,
                    r0 * str_,
                    r1 * str_,
                    mc[k],
                    100.0 * err[k] / mc[k],
                    100.0 * (dd[k] / mc[k] - 1.0),
                    100.0 * (sd[k] / mc[k] - 1.0)
                );
            }
        }
    }
    println!();
    println!(
        "| channel | RMS rel. error directional | RMS rel. error standard | scattering events |"
    );
    println!("|---|---|---|---|");
    for ch in &cmp.channels {
        println!(
            "| {} | {:.4} | {:.4} | {} |",
            label[ch.channel], ch.rms_directional, ch.rms_standard, ch.mc.events
        );
    }
    println!(
        "| all | {:.4} | {:.4} | |",
        cmp.rms_directional, cmp.rms_standard
    );
    if let Some(path) = &args.plot {
        let (profiles, errors) = super::plot::comparison(name, args.incidence, &cmp);
        super::plot::write(path, &profiles)?;
        super::plot::write(&super::plot::error_path(path), &errors)?;
    }
    Ok(())
}
