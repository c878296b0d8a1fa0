//! The pass-split chart of `lucent bench --plot`: one stacked bar per measurement (light maps,
//! radiance geometry, accumulation, combination), drawn pixel by pixel with a built-in 5x7 font
//! so that the PNG explains itself without a plotting or font dependency.

use lucent_engine::gpu::timing::{Pass, PerPass};
use lucent_formats::image::LdrImage;

/// The colour of each pass's part of a bar.
fn colour(pass: Pass) -> [u8; 3] {
    match pass {
        Pass::LightMaps => [230, 140, 40],
        Pass::RadianceGeometry => [70, 170, 90],
        Pass::Accumulate => [60, 110, 200],
        Pass::Combine => [170, 80, 170],
    }
}

/// One bar: a label of up to two lines (`\n`) under it and the pass times in ms.
pub struct Bar {
    pub label: String,
    pub ms: PerPass<f64>,
}

const SCALE: i64 = 2;
const GLYPH_W: i64 = 6 * SCALE;
const LINE_H: i64 = 9 * SCALE;

struct Canvas {
    w: i64,
    h: i64,
    pixels: Vec<[u8; 3]>,
}

impl Canvas {
    fn rect(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, c: [u8; 3]) {
        for y in y0.max(0)..y1.min(self.h) {
            for x in x0.max(0)..x1.min(self.w) {
                self.pixels[(y * self.w + x) as usize] = c;
            }
        }
    }

    fn text(&mut self, x: i64, y: i64, s: &str, c: [u8; 3]) {
        for (i, ch) in s.chars().enumerate() {
            let rows = glyph(ch);
            for (r, bits) in rows.iter().enumerate() {
                for col in 0..5 {
                    if bits & (0x10 >> col) != 0 {
                        let px = x + i as i64 * GLYPH_W + col * SCALE;
                        let py = y + r as i64 * SCALE;
                        self.rect(px, py, px + SCALE, py + SCALE, c);
                    }
                }
            }
        }
    }
}

fn text_width(s: &str) -> i64 {
    s.chars().count() as i64 * GLYPH_W
}

/// A round tick step near `span / 5`.
fn tick_step(span: f64) -> f64 {
    let raw = (span / 5.0).max(1e-9);
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * p)
}

/// Draws the chart: a title (lines split at `\n`), bars left to right, a millisecond axis and a
/// legend of the passes.
pub fn render(title: &str, bars: &[Bar]) -> LdrImage {
    let (left, right, top, bottom) = (110i64, 30i64, 100i64, 60i64);
    // Slots wide enough for a five-character label ("N=100") under each bar.
    let bar_w = 30i64;
    let gap = 36i64;
    let plot_w = (bars.len() as i64 * (bar_w + gap)).max(300);
    let w = left + plot_w + right + 260;
    let h = 520i64;
    let mut c = Canvas {
        w,
        h,
        pixels: vec![[255, 255, 255]; (w * h) as usize],
    };
    let black = [0, 0, 0];
    let grey = [210, 210, 210];
    let plot_h = h - top - bottom;
    let max = bars
        .iter()
        .map(|b| b.ms.values().sum::<f64>())
        .fold(0.0f64, f64::max)
        .max(1e-6);
    let step = tick_step(max);
    let top_value = (max / step).ceil() * step;
    let y_of = |v: f64| top + plot_h - (v / top_value * plot_h as f64).round() as i64;

    for (i, line) in title.to_uppercase().lines().enumerate() {
        c.text(10, 10 + i as i64 * LINE_H, line, black);
    }
    // Grid and tick labels.
    let mut t = 0.0;
    while t <= top_value + 1e-9 {
        let y = y_of(t);
        c.rect(left, y, left + plot_w, y + 1, grey);
        let label = if step < 1.0 {
            format!("{t:.1}")
        } else {
            format!("{t:.0}")
        };
        c.text(left - 8 - text_width(&label), y - 7, &label, black);
        t += step;
    }
    c.text(10, top - 28, "GPU MS PER FRAME", black);
    // Bars, stacked bottom-up in pass order.
    for (i, bar) in bars.iter().enumerate() {
        let x = left + gap / 2 + i as i64 * (bar_w + gap);
        let mut base = 0.0;
        for (pass, &ms) in bar.ms.iter() {
            let (y0, y1) = (y_of(base + ms), y_of(base));
            c.rect(x, y0, x + bar_w, y1, colour(pass));
            base += ms;
        }
        for (line, s) in bar.label.to_uppercase().lines().enumerate() {
            let tx = x + bar_w / 2 - text_width(s) / 2;
            c.text(tx, top + plot_h + 8 + line as i64 * LINE_H, s, black);
        }
    }
    // Axes.
    c.rect(left, top, left + 2, top + plot_h + 1, black);
    c.rect(left, top + plot_h, left + plot_w, top + plot_h + 2, black);
    // Legend, top pass first so it reads like the stack.
    let lx = left + plot_w + right;
    for (row, pass) in Pass::iter().rev().enumerate() {
        let y = top + row as i64 * 2 * LINE_H;
        c.rect(lx, y, lx + 24, y + 16, colour(pass));
        c.text(lx + 32, y + 1, &pass.name().to_uppercase(), black);
    }
    LdrImage {
        width: w as usize,
        height: h as usize,
        pixels: c.pixels,
    }
}

/// The 5x7 glyph of an upper-case letter, digit or punctuation mark: 7 rows, bit 4 = left.
/// Characters without a glyph draw as a blank.
fn glyph(c: char) -> [u8; 7] {
    match c {
        '0' => [0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E],
        '1' => [0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E],
        '2' => [0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F],
        '3' => [0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E],
        '4' => [0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02],
        '5' => [0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E],
        '6' => [0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E],
        '7' => [0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08],
        '8' => [0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E],
        '9' => [0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C],
        'A' => [0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11],
        'B' => [0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E],
        'C' => [0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E],
        'D' => [0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C],
        'E' => [0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F],
        'F' => [0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10],
        'G' => [0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F],
        'H' => [0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11],
        'I' => [0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E],
        'J' => [0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C],
        'K' => [0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11],
        'L' => [0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F],
        'M' => [0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11],
        'N' => [0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11],
        'O' => [0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E],
        'P' => [0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10],
        'Q' => [0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D],
        'R' => [0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11],
        'S' => [0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E],
        'T' => [0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04],
        'U' => [0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E],
        'V' => [0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04],
        'W' => [0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A],
        'X' => [0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11],
        'Y' => [0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04],
        'Z' => [0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F],
        '.' => [0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C],
        ',' => [0x00, 0x00, 0x00, 0x00, 0x0C, 0x04, 0x08],
        ':' => [0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00],
        '=' => [0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00],
        '-' => [0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00],
        '_' => [0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1F],
        '^' => [0x04, 0x0A, 0x11, 0x00, 0x00, 0x00, 0x00],
        '(' => [0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02],
        ')' => [0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08],
        '/' => [0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00],
        _ => [0; 7],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bar_heights_are_proportional_to_the_pass_times() {
        let img = render(
            "t",
            &[Bar {
                label: "A".into(),
                ms: PerPass::from_fn(|p| (p as usize + 1) as f64),
            }],
        );
        // Count each pass colour's pixels in the bar's column (the legend is right of it).
        let x = 110 + 18 + 15;
        let count = |c: [u8; 3]| {
            (0..img.height)
                .filter(|&y| img.pixels[y * img.width + x] == c)
                .count() as f64
        };
        let unit = count(colour(Pass::LightMaps));
        assert!(unit > 10.0);
        for (g, pass) in Pass::iter().enumerate() {
            let ratio = count(colour(pass)) / unit;
            assert!((ratio - (g + 1) as f64).abs() < 0.1, "{pass:?}: {ratio}");
        }
    }

    #[test]
    fn tick_steps_are_round() {
        assert_eq!(tick_step(10.0), 2.0);
        assert_eq!(tick_step(38.2), 10.0);
        assert!((tick_step(0.7) - 0.2).abs() < 1e-12);
    }
}
