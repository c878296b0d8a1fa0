//! Charts of the command line (`lucent bssrdf --plot`, `lucent bench --plot`), drawn with
//! plotters: line plots with a logarithmic or linear y axis ([`line`]) and stacked bars
//! ([`bars`]). The file name decides the format: `.png` (bitmap, written by the output rule of
//! `lucent_formats::atomic`) or `.svg`.
//!
//! Text uses one typeface compiled into the binary (Ubuntu Light from egui's font crate, under
//! the Ubuntu Font Licence shipped with that crate), registered with plotters' `ab_glyph` font
//! backend, so a chart looks the same on every machine and needs no system font library.

pub mod bars;
pub mod line;

use anyhow::{Context, anyhow, bail};
use lucent_formats::atomic::{self, Kind};
use lucent_formats::image::LdrImage;
use plotters::chart::MeshStyle;
use plotters::coord::Shift;
use plotters::coord::ranged1d::Ranged;
use plotters::prelude::*;
use std::path::Path;
use std::sync::OnceLock;

/// The font family every chart names; [`write`] registers the embedded font under it.
pub const FONT: &str = "sans-serif";
/// Text sizes in pixels: titles, axis descriptions, tick labels and legends.
pub const TITLE_PX: u32 = 22;
pub const AXIS_PX: u32 = 18;
pub const LABEL_PX: u32 = 16;

/// Ink of axes, text and the legend's style samples.
pub const INK: RGBColor = RGBColor(30, 30, 30);

/// What a chart file holds, from its extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Png,
    Svg,
}

impl Format {
    /// The format a file name asks for (`.png` or `.svg`, any case).
    pub fn of(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_string_lossy().to_ascii_lowercase();
        match ext.as_str() {
            "png" => Some(Format::Png),
            "svg" => Some(Format::Svg),
            _ => None,
        }
    }
}

/// Refuses a chart path before any work: a name that is neither `.png` nor `.svg`, or one the
/// output rule of `lucent_formats::atomic` refuses (a missing folder, a link, a folder or a file
/// of another kind in its place). `flag` names the option in the message.
pub fn check_path(path: &Path, flag: &str) -> anyhow::Result<()> {
    let kind = match Format::of(path) {
        Some(Format::Png) => Kind::Png,
        Some(Format::Svg) => Kind::Text,
        None => bail!(
            "{flag} {}: expected a .png or .svg file name",
            path.display()
        ),
    };
    atomic::check_output(path, &[kind], &[])
        .with_context(|| format!("{flag} {}", path.display()))?;
    Ok(())
}

/// A chart that can draw itself on any plotters backend.
pub trait Figure {
    /// Width and height in pixels.
    fn size(&self) -> (u32, u32);
    /// Draws onto `root`, already filled white.
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>;
}

/// Registers the embedded font with plotters once per process.
fn register_font() -> anyhow::Result<()> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, epaint_default_fonts::UBUNTU_LIGHT)
            .is_ok()
    });
    if !ok {
        bail!("the chart font compiled into lucent could not be read");
    }
    Ok(())
}

fn paint<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    figure: &impl Figure,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    figure.draw(&root)?;
    root.present()
}

/// The figure as an RGB image.
pub fn bitmap(figure: &impl Figure) -> anyhow::Result<LdrImage> {
    register_font()?;
    let (w, h) = figure.size();
    let mut rgb = vec![0u8; w as usize * h as usize * 3];
    paint(
        BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area(),
        figure,
    )
    .map_err(|e| anyhow!("drawing the chart: {e}"))?;
    Ok(LdrImage {
        width: w as usize,
        height: h as usize,
        pixels: rgb.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect(),
    })
}

/// The figure as an SVG document.
pub fn svg(figure: &impl Figure) -> anyhow::Result<String> {
    register_font()?;
    let mut text = String::new();
    paint(
        SVGBackend::with_string(&mut text, figure.size()).into_drawing_area(),
        figure,
    )
    .map_err(|e| anyhow!("drawing the chart: {e}"))?;
    Ok(text)
}

/// Writes the figure to `path` as PNG or SVG, by its extension.
pub fn write(path: &Path, figure: &impl Figure) -> anyhow::Result<()> {
    let written = match Format::of(path) {
        Some(Format::Png) => lucent_formats::image::write_png(path, &bitmap(figure)?),
        Some(Format::Svg) => atomic::write_bytes(path, Kind::Text, svg(figure)?.as_bytes()),
        None => bail!("{}: expected a .png or .svg file name", path.display()),
    };
    written.with_context(|| format!("writing the chart {}", path.display()))
}

/// The text of a chart: its title and the descriptions of its axes.
pub struct Labels {
    /// The title; lines after the first are drawn smaller.
    pub title: Vec<String>,
    /// What the axes show, with units.
    pub x: String,
    pub y: String,
}

impl Labels {
    /// Draws the title centred at the top of `area` and returns the area below it.
    pub fn titled<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<DrawingArea<DB, Shift>, DrawingAreaErrorKind<DB::ErrorType>> {
        let mut rest = area.clone();
        for (i, line) in self.title.iter().enumerate() {
            let size = if i == 0 { TITLE_PX } else { LABEL_PX };
            rest = rest.titled(line, (FONT, size).into_font().color(&INK))?;
        }
        Ok(rest)
    }

    /// The axis descriptions, fonts, axes and grid every chart shares; `light` is the color of
    /// the minor grid lines.
    pub fn style_mesh<X: Ranged, Y: Ranged, DB: DrawingBackend>(
        &self,
        mesh: &mut MeshStyle<'_, '_, X, Y, DB>,
        light: RGBColor,
    ) {
        mesh.x_desc(&self.x)
            .y_desc(&self.y)
            .label_style((FONT, LABEL_PX).into_font().color(&INK))
            .axis_desc_style((FONT, AXIS_PX).into_font().color(&INK))
            .axis_style(INK)
            .bold_line_style(RGBColor(215, 215, 215))
            .light_line_style(light);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_extension_decides_the_format() {
        assert_eq!(Format::of(Path::new("a/b.PNG")), Some(Format::Png));
        assert_eq!(Format::of(Path::new("b.svg")), Some(Format::Svg));
        assert_eq!(Format::of(Path::new("b.jpg")), None);
        assert_eq!(Format::of(Path::new("b")), None);
        let err = check_path(Path::new("plot.jpg"), "--plot").unwrap_err();
        assert!(
            err.to_string()
                .contains("--plot plot.jpg: expected a .png or .svg")
        );
        let err = check_path(Path::new("/nonexistent-lucent/p.png"), "--plot").unwrap_err();
        assert!(format!("{err:#}").contains("output folder /nonexistent-lucent does not exist"));
    }
}
