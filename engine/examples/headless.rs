//! Lucent as a library, without a window: a scene built in code (`demo`: an icosphere of marble
//! on an opaque floor, a directional light, a camera) rendered on the default adapter and
//! written as a PNG.
//!
//! ```sh
//! cargo run --release -p lucent-engine --example headless -- out.png
//! ```

mod demo;

use lucent_engine::gpu::{context::GpuContext, render_headless};
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out: PathBuf = std::env::args_os()
        .nth(1)
        .ok_or("usage: headless OUT.png")?
        .into();
    let scene = demo::scene((256, 192), 8)?;
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
    let ctx = GpuContext::new_headless()?;
    let s = &scene.settings;
    let hdr = render_headless(&ctx, &scene, s.frames, &mut |_| {})?;
    let png = lucent_engine::tonemap::tonemap_image(&hdr, s.exposure, s.tone_map);
    lucent_formats::image::write_png(&out, &png)?;
    println!(
        "{}: {} x {}, {} frames on {}",
        out.display(),
        png.width,
        png.height,
        s.frames,
        ctx.adapter_name()
    );
    Ok(())
}
