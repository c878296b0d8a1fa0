//! `lucent`: the command line over Lucent's formats and engine. Each subcommand lives in its own
//! module under `cmd/`; this file only parses arguments and reports errors.

/// `println!` unless `--quiet`: for informational lines (what a command is about to do, what it
/// wrote, how long it took), as opposed to the results a command exists to print.
macro_rules! info {
    ($($arg:tt)*) => {
        if !$crate::quiet() {
            println!($($arg)*);
        }
    };
}

mod bench;
mod chart;
mod cmd;
mod player;

use clap::{Parser, Subcommand};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

/// Set by `--quiet`: progress bars and informational messages are not drawn.
static QUIET: AtomicBool = AtomicBool::new(false);

/// Whether `--quiet` was given: commands then print only their results, warnings and errors.
pub fn quiet() -> bool {
    QUIET.load(Ordering::Relaxed)
}

/// Lucent: real-time rendering of translucent materials with the directional dipole BSSRDF.
///
/// Exit status: 0 success; 1 the command ran but its verdict is negative (`diff` over a
/// threshold, `check` found problems); 2 usage error or a file that cannot be read or written.
/// `RUST_LOG` (for example `RUST_LOG=wgpu=warn`) turns on the libraries' logs on stderr.
#[derive(Parser)]
#[command(name = "lucent", version, about, propagate_version = true)]
struct Cli {
    /// Print only results, warnings and errors: no progress bars or informational lines.
    #[arg(short, long, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print or plot a material's diffusion profile S_d (directional and standard dipole), compare
    /// with Monte Carlo (--monte-carlo) or benchmark the evaluations (--bench).
    Bssrdf(cmd::bssrdf::Args),
    /// Load and validate scenes and everything they reference, and print a summary.
    Check(cmd::check::Args),
    /// List the measured material presets with their coefficients.
    Materials(cmd::materials::Args),
    /// Compare two images: FLIP for PNG; RMSE, relative MSE, PSNR and tone-mapped FLIP for EXR.
    Diff(cmd::diff::Args),
    /// Regenerate docs/QUALITY.md: real-time renders at N = 10, 100, 1000 and converged, directional
    /// and standard dipole, against the reference EXRs in tests/reference/, with FLIP and RMSE.
    Quality(cmd::quality::Args),
    /// Turn an equirectangular EXR environment map into directional lights (RON) for scenes.
    ImportEnv(cmd::import_env::Args),
    /// Write the RON scene of a glTF or GLB file (objects, materials, lights, camera).
    ImportGltf(cmd::import_gltf::Args),
    /// Render a scene headless with the real-time renderer to a PNG or EXR, accumulating frames.
    Render(cmd::render::Args),
    /// Open the scene in a window: orbit camera, controls, progressive refinement, live reload.
    Play(cmd::play::Args),
    /// Render a scene offline on the CPU (exact visibility, BSSRDF over whole surfaces) to an EXR.
    Reference(cmd::reference::Args),
    /// Render a scene with the volumetric path tracer (media with their full coefficients) to an EXR.
    Truth(cmd::truth::Args),
    /// Benchmark frame time (by N, W_s, K, split by pass), GPU memory, BSSRDF throughput and
    /// the speed-up over the CPU reference, beside the seed's figures.
    Bench(cmd::bench::Args),
}

fn main() -> ExitCode {
    // Die quietly on a closed pipe (`lucent materials | head`) like other command-line tools,
    // instead of panicking on the failed print.
    // SAFETY: called first, before any thread exists; SIG_DFL is always a valid disposition.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    // Library logs (wgpu, naga) go to stderr when RUST_LOG asks for them; errors always do.
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("error")).init();
    let cli = Cli::parse();
    QUIET.store(cli.quiet, Ordering::Relaxed);
    if !matches!(cli.command, Command::Play(_)) && std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        // Mesa's Vulkan device-select layer asks the Wayland compositor which GPU drives the
        // display; with no XDG_RUNTIME_DIR libwayland prints an error for each instance. A
        // headless command has no display to match, so the layer is skipped.
        // SAFETY: still single-threaded here (no GPU instance, no rayon pool yet).
        unsafe { std::env::set_var("NODEVICE_SELECT", "1") };
    }
    let result = match cli.command {
        Command::Bssrdf(args) => cmd::bssrdf::run(args),
        Command::Check(args) => cmd::check::run(args),
        Command::Materials(args) => cmd::materials::run(args),
        Command::Diff(args) => cmd::diff::run(args),
        Command::Quality(args) => cmd::quality::run(args),
        Command::ImportEnv(args) => cmd::import_env::run(args),
        Command::ImportGltf(args) => cmd::import_gltf::run(args),
        Command::Render(args) => cmd::render::run(args),
        Command::Play(args) => cmd::play::run(args),
        Command::Reference(args) => cmd::reference::run(args),
        Command::Truth(args) => cmd::truth::run(args),
        Command::Bench(args) => cmd::bench::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // One line per cause, no backtrace: these are user errors.
            eprintln!("error: {e}");
            for cause in e.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            if e.downcast_ref::<cmd::Verdict>().is_some() {
                ExitCode::from(1)
            } else {
                ExitCode::from(2)
            }
        }
    }
}
