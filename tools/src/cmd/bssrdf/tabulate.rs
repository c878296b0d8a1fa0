//! `lucent bssrdf --tabulate OUT`: regenerates the tabulated model's table
//! (`engine/src/bssrdf/tabulated/shipped.sdtable`, docs/BSSRDF.md "The tabulated model") from the
//! half-space photon simulation.

use lucent_engine::bssrdf::tabulated::{self, BuildOptions};
use lucent_formats::atomic::{self, Kind};
use std::path::Path;
use std::time::Instant;

/// Simulates every slice with `photons` photons (checked by the flag's parser) and writes the
/// table to `out`.
pub fn run(out: &Path, photons: u64, seed: u64) -> anyhow::Result<()> {
    atomic::check_output(out, &[Kind::SdTable], &[])?;
    let opts = BuildOptions {
        seed,
        ..BuildOptions::shipped(photons)
    };
    let start = Instant::now();
    let bar = super::super::progress_bar(0);
    let table = tabulated::build(&opts, &|done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    });
    bar.finish_and_clear();
    let bytes = tabulated::encode(&table);
    atomic::write_bytes(out, Kind::SdTable, &bytes)?;
    println!(
        "{}: {} slices of {} x {} bins, {} photons each, {} bytes, {:.0} s on {} threads",
        out.display(),
        table.nodes().len(),
        opts.radial,
        opts.azimuth,
        photons,
        bytes.len(),
        start.elapsed().as_secs_f64(),
        rayon::current_num_threads()
    );
    Ok(())
}
