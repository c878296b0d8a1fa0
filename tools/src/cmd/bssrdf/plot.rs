//! A small line plot with a logarithmic or linear y axis, drawn pixel by pixel into an [`LdrImage`] (no
//! plotting dependency): axes, decade grid, tick labels in a built-in 5x7 font, solid and dashed
//! curves, markers with error bars, and a legend.

use lucent_formats::image::LdrImage;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    Solid,
    Dashed,
    /// A square marker per point, with a vertical error bar when errors are given.
    Markers,
}

pub struct Series {
    pub color: [u8; 3],
    pub style: Style,
    /// (x, y) in data units; points with y <= 0 are skipped (log axis).
    pub points: Vec<(f64, f64)>,
    /// One standard error per point (Markers only).
    pub errors: Option<Vec<f64>>,
}

pub struct Plot<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub series: Vec<Series>,
    pub legend: Vec<(String, Style, [u8; 3])>,
    /// Logarithmic y axis (whole decades) when true, linear otherwise.
    pub log_y: bool,
}

const W: usize = 960;
const H: usize = 600;
const LEFT: usize = 96;
const RIGHT: usize = 24;
const TOP: usize = 48;
const BOTTOM: usize = 72;
/// Glyphs are drawn at twice their 5x7 size.
const SCALE: usize = 2;
/// The lowest decade shown below the largest value.
const MAX_DECADES: f64 = 6.0;

struct Canvas {
    img: LdrImage,
}

impl Canvas {
    fn put(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as usize) < W && (y as usize) < H {
            self.img.pixels[y as usize * W + x as usize] = c;
        }
    }

    fn rect(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, c: [u8; 3]) {
        for y in y0..=y1 {
            for x in x0..=x1 {
                self.put(x, y, c);
            }
        }
    }

    /// A 2-pixel line; `dash` = Some(phase) draws 8 on, 6 off along the curve's running length.
    fn line(&mut self, a: (f64, f64), b: (f64, f64), c: [u8; 3], dash: Option<&mut f64>) {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len = (dx * dx + dy * dy).sqrt();
        let steps = len.ceil().max(1.0) as usize;
        let mut dash = dash;
        for i in 0..=steps {
            let t = i as f64 / steps as f64;
            let on = match dash.as_deref_mut() {
                Some(phase) => {
                    let p = *phase + t * len;
                    p.rem_euclid(14.0) < 8.0
                }
                None => true,
            };
            if on {
                let (x, y) = ((a.0 + t * dx).round() as i64, (a.1 + t * dy).round() as i64);
                self.rect(x, y, x + 1, y + 1, c);
            }
        }
        if let Some(phase) = dash {
            *phase += len;
        }
    }

    fn text(&mut self, x: i64, y: i64, s: &str, c: [u8; 3]) {
        for (k, ch) in s.chars().enumerate() {
            let glyph = glyph(ch.to_ascii_uppercase());
            let ox = x + (k * 6 * SCALE) as i64;
            for (row, bits) in glyph.iter().enumerate() {
                for (col, b) in bits.bytes().enumerate() {
                    if b == b'#' {
                        let (px, py) = (ox + (col * SCALE) as i64, y + (row * SCALE) as i64);
                        self.rect(px, py, px + SCALE as i64 - 1, py + SCALE as i64 - 1, c);
                    }
                }
            }
        }
    }

    fn text_width(s: &str) -> i64 {
        (s.chars().count() * 6 * SCALE) as i64
    }

    /// Text rotated a quarter turn anticlockwise (for the y label), reading bottom to top.
    fn text_vertical(&mut self, x: i64, y_bottom: i64, s: &str, c: [u8; 3]) {
        for (k, ch) in s.chars().enumerate() {
            let glyph = glyph(ch.to_ascii_uppercase());
            let oy = y_bottom - (k * 6 * SCALE) as i64;
            for (row, bits) in glyph.iter().enumerate() {
                for (col, b) in bits.bytes().enumerate() {
                    if b == b'#' {
                        let (px, py) = (x + (row * SCALE) as i64, oy - (col * SCALE) as i64);
                        self.rect(px, py - SCALE as i64 + 1, px + SCALE as i64 - 1, py, c);
                    }
                }
            }
        }
    }
}

/// Renders the plot. The x range covers every point; the y range spans whole decades from the
/// largest value down to at most six decades below it.
pub fn render(plot: &Plot) -> LdrImage {
    let mut cv = Canvas {
        img: LdrImage {
            width: W,
            height: H,
            pixels: vec![[255, 255, 255]; W * H],
        },
    };
    let pts = || {
        plot.series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|p| p.1.is_finite() && (!plot.log_y || p.1 > 0.0))
    };
    let (mut x0, mut x1) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut ymin, mut ymax) = (f64::INFINITY, f64::NEG_INFINITY);
    for &(x, y) in pts() {
        x0 = x0.min(x);
        x1 = x1.max(x);
        ymin = ymin.min(y);
        ymax = ymax.max(y);
    }
    if !x0.is_finite() || !x1.is_finite() || x0 >= x1 {
        (x0, x1) = (x0.min(0.0) - 1.0, x1.max(0.0) + 1.0);
    }
    let grid = [225, 225, 225];
    let ink = [30, 30, 30];
    let (px0, px1) = (LEFT as f64, (W - RIGHT) as f64);
    let (py0, py1) = (TOP as f64, (H - BOTTOM) as f64);
    // The y axis maps `axis(y)` linearly from [a0, a1] onto the plot's height.
    let (a0, a1, axis): (f64, f64, fn(f64) -> f64) = if plot.log_y {
        if !(ymin > 0.0 && ymax.is_finite()) {
            (ymin, ymax) = (1e-6, 1.0);
        }
        let d1 = ymax.log10().ceil();
        let d0 = ymin.log10().floor().max(d1 - MAX_DECADES).min(d1 - 1.0);
        (d0, d1, f64::log10)
    } else {
        if !ymin.is_finite() || !ymax.is_finite() || ymin >= ymax {
            (ymin, ymax) = (ymin.min(0.0) - 1.0, ymax.max(0.0) + 1.0);
        }
        let step = nice_step((ymax - ymin) / 6.0);
        (
            (ymin / step).floor() * step,
            (ymax / step).ceil() * step,
            |y| y,
        )
    };
    let sx = |x: f64| px0 + (x - x0) / (x1 - x0) * (px1 - px0);
    let sy = |y: f64| py1 - (axis(y) - a0) / (a1 - a0) * (py1 - py0);
    if plot.log_y {
        // Decade grid and labels.
        let mut d = a0;
        while d <= a1 + 1e-9 {
            let y = sy(10f64.powf(d)).round() as i64;
            cv.rect(px0 as i64, y, px1 as i64, y, grid);
            let label = format!("1E{}", d as i64);
            cv.text(
                px0 as i64 - 8 - Canvas::text_width(&label),
                y - 7,
                &label,
                ink,
            );
            d += 1.0;
        }
    } else {
        let step = nice_step((a1 - a0) / 6.0);
        let mut t = a0;
        while t <= a1 + 1e-9 * step {
            let y = sy(t).round() as i64;
            let colour = if t.abs() < 1e-9 * step {
                [150, 150, 150]
            } else {
                grid
            };
            cv.rect(px0 as i64, y, px1 as i64, y, colour);
            let label = format_tick(t);
            cv.text(
                px0 as i64 - 8 - Canvas::text_width(&label),
                y - 7,
                &label,
                ink,
            );
            t += step;
        }
    }
    // x ticks at a round step.
    let step = nice_step((x1 - x0) / 8.0);
    let mut t = (x0 / step).ceil() * step;
    while t <= x1 + 1e-9 * step {
        let x = sx(t).round() as i64;
        cv.rect(x, py0 as i64, x, py1 as i64, grid);
        let label = format_tick(t);
        cv.text(
            x - Canvas::text_width(&label) / 2,
            py1 as i64 + 10,
            &label,
            ink,
        );
        t += step;
    }
    if x0 < 0.0 && x1 > 0.0 {
        let x = sx(0.0).round() as i64;
        cv.rect(x, py0 as i64, x, py1 as i64, [170, 170, 170]);
    }
    // Frame.
    let (l, r, tp, b) = (px0 as i64, px1 as i64, py0 as i64, py1 as i64);
    cv.rect(l, tp, r, tp, ink);
    cv.rect(l, b, r, b, ink);
    cv.rect(l, tp, l, b, ink);
    cv.rect(r, tp, r, b, ink);
    // Curves, clipped to the plot area.
    let clip = |y: f64| y.clamp(py0, py1);
    for s in &plot.series {
        let visible: Vec<(f64, f64, usize)> = s
            .points
            .iter()
            .enumerate()
            .filter(|(_, p)| p.1.is_finite() && (!plot.log_y || p.1 > 0.0))
            .map(|(i, p)| (sx(p.0), sy(p.1), i))
            .collect();
        match s.style {
            Style::Solid | Style::Dashed => {
                let mut phase = 0.0;
                for w in visible.windows(2) {
                    // Below the lowest decade on both ends: nothing to draw.
                    if w[0].1 > py1 && w[1].1 > py1 {
                        continue;
                    }
                    let (a, b) = ((w[0].0, clip(w[0].1)), (w[1].0, clip(w[1].1)));
                    let dash = (s.style == Style::Dashed).then_some(&mut phase);
                    cv.line(a, b, s.color, dash);
                }
            }
            Style::Markers => {
                for &(x, y, i) in &visible {
                    if let Some(err) = &s.errors {
                        let (v, e) = (s.points[i].1, err[i]);
                        let top = clip(sy(v + e));
                        let bottom = if v - e > 0.0 || !plot.log_y {
                            clip(sy(v - e))
                        } else {
                            py1
                        };
                        cv.rect(x as i64, top as i64, x as i64 + 1, bottom as i64, s.color);
                    }
                    let (xi, yi) = (x as i64, clip(y) as i64);
                    cv.rect(xi - 3, yi - 3, xi + 4, yi + 4, s.color);
                }
            }
        }
    }
    // Titles.
    cv.text(l, 14, plot.title, ink);
    let xw = Canvas::text_width(plot.x_label);
    cv.text((l + r) / 2 - xw / 2, b + 40, plot.x_label, ink);
    let yw = Canvas::text_width(plot.y_label);
    cv.text_vertical(12, (tp + b) / 2 + yw / 2, plot.y_label, ink);
    // Legend box in the top-right corner.
    let lw = plot
        .legend
        .iter()
        .map(|(s, _, _)| Canvas::text_width(s))
        .max()
        .unwrap_or(0)
        + 60;
    let (lx, mut ly) = (r - lw - 10, tp + 10);
    cv.rect(
        lx - 6,
        ly - 6,
        r - 10,
        ly + plot.legend.len() as i64 * 24 - 4,
        [248, 248, 248],
    );
    for (label, style, color) in &plot.legend {
        let mid = (ly + 6) as f64;
        match style {
            Style::Markers => cv.rect(lx + 16, ly + 2, lx + 23, ly + 9, *color),
            _ => {
                let mut phase = 0.0;
                let dash = (*style == Style::Dashed).then_some(&mut phase);
                cv.line((lx as f64, mid), (lx as f64 + 40.0, mid), *color, dash);
            }
        }
        cv.text(lx + 50, ly, label, ink);
        ly += 24;
    }
    cv.img
}

fn nice_step(raw: f64) -> f64 {
    let p = 10f64.powf(raw.log10().floor());
    let m = raw / p;
    let nice = if m <= 1.0 {
        1.0
    } else if m <= 2.0 {
        2.0
    } else if m <= 5.0 {
        5.0
    } else {
        10.0
    };
    nice * p
}

fn format_tick(t: f64) -> String {
    let t = if t.abs() < 1e-9 { 0.0 } else { t };
    let s = format!("{t:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// The 5x7 glyph of `c` (upper case); unknown characters draw as a blank.
fn glyph(c: char) -> [&'static str; 7] {
    match c {
        '0' => [
            " ### ", "#   #", "#  ##", "# # #", "##  #", "#   #", " ### ",
        ],
        '1' => [
            "  #  ", " ##  ", "  #  ", "  #  ", "  #  ", "  #  ", " ### ",
        ],
        '2' => [
            " ### ", "#   #", "    #", "   # ", "  #  ", " #   ", "#####",
        ],
        '3' => [
            "#####", "   # ", "  #  ", "   # ", "    #", "#   #", " ### ",
        ],
        '4' => [
            "   # ", "  ## ", " # # ", "#  # ", "#####", "   # ", "   # ",
        ],
        '5' => [
            "#####", "#    ", "#### ", "    #", "    #", "#   #", " ### ",
        ],
        '6' => [
            "  ## ", " #   ", "#    ", "#### ", "#   #", "#   #", " ### ",
        ],
        '7' => [
            "#####", "    #", "   # ", "  #  ", " #   ", " #   ", " #   ",
        ],
        '8' => [
            " ### ", "#   #", "#   #", " ### ", "#   #", "#   #", " ### ",
        ],
        '9' => [
            " ### ", "#   #", "#   #", " ####", "    #", "   # ", " ##  ",
        ],
        'A' => [
            " ### ", "#   #", "#   #", "#####", "#   #", "#   #", "#   #",
        ],
        'B' => [
            "#### ", "#   #", "#   #", "#### ", "#   #", "#   #", "#### ",
        ],
        'C' => [
            " ### ", "#   #", "#    ", "#    ", "#    ", "#   #", " ### ",
        ],
        'D' => [
            "#### ", "#   #", "#   #", "#   #", "#   #", "#   #", "#### ",
        ],
        'E' => [
            "#####", "#    ", "#    ", "#### ", "#    ", "#    ", "#####",
        ],
        'F' => [
            "#####", "#    ", "#    ", "#### ", "#    ", "#    ", "#    ",
        ],
        'G' => [
            " ### ", "#   #", "#    ", "# ###", "#   #", "#   #", " ####",
        ],
        'H' => [
            "#   #", "#   #", "#   #", "#####", "#   #", "#   #", "#   #",
        ],
        'I' => [
            " ### ", "  #  ", "  #  ", "  #  ", "  #  ", "  #  ", " ### ",
        ],
        'J' => [
            "  ###", "   # ", "   # ", "   # ", "   # ", "#  # ", " ##  ",
        ],
        'K' => [
            "#   #", "#  # ", "# #  ", "##   ", "# #  ", "#  # ", "#   #",
        ],
        'L' => [
            "#    ", "#    ", "#    ", "#    ", "#    ", "#    ", "#####",
        ],
        'M' => [
            "#   #", "## ##", "# # #", "# # #", "#   #", "#   #", "#   #",
        ],
        'N' => [
            "#   #", "#   #", "##  #", "# # #", "#  ##", "#   #", "#   #",
        ],
        'O' => [
            " ### ", "#   #", "#   #", "#   #", "#   #", "#   #", " ### ",
        ],
        'P' => [
            "#### ", "#   #", "#   #", "#### ", "#    ", "#    ", "#    ",
        ],
        'Q' => [
            " ### ", "#   #", "#   #", "#   #", "# # #", "#  # ", " ## #",
        ],
        'R' => [
            "#### ", "#   #", "#   #", "#### ", "# #  ", "#  # ", "#   #",
        ],
        'S' => [
            " ####", "#    ", "#    ", " ### ", "    #", "    #", "#### ",
        ],
        'T' => [
            "#####", "  #  ", "  #  ", "  #  ", "  #  ", "  #  ", "  #  ",
        ],
        'U' => [
            "#   #", "#   #", "#   #", "#   #", "#   #", "#   #", " ### ",
        ],
        'V' => [
            "#   #", "#   #", "#   #", "#   #", "#   #", " # # ", "  #  ",
        ],
        'W' => [
            "#   #", "#   #", "#   #", "# # #", "# # #", "# # #", " # # ",
        ],
        'X' => [
            "#   #", "#   #", " # # ", "  #  ", " # # ", "#   #", "#   #",
        ],
        'Y' => [
            "#   #", "#   #", " # # ", "  #  ", "  #  ", "  #  ", "  #  ",
        ],
        'Z' => [
            "#####", "    #", "   # ", "  #  ", " #   ", "#    ", "#####",
        ],
        '-' => [
            "     ", "     ", "     ", "#####", "     ", "     ", "     ",
        ],
        '.' => [
            "     ", "     ", "     ", "     ", "     ", " ##  ", " ##  ",
        ],
        '+' => [
            "     ", "  #  ", "  #  ", "#####", "  #  ", "  #  ", "     ",
        ],
        '=' => [
            "     ", "     ", "#####", "     ", "#####", "     ", "     ",
        ],
        '(' => [
            "   # ", "  #  ", " #   ", " #   ", " #   ", "  #  ", "   # ",
        ],
        ')' => [
            " #   ", "  #  ", "   # ", "   # ", "   # ", "  #  ", " #   ",
        ],
        '/' => [
            "     ", "    #", "   # ", "  #  ", " #   ", "#    ", "     ",
        ],
        '^' => [
            "  #  ", " # # ", "#   #", "     ", "     ", "     ", "     ",
        ],
        ',' => [
            "     ", "     ", "     ", "     ", " ##  ", "  #  ", " #   ",
        ],
        ':' => [
            "     ", " ##  ", " ##  ", "     ", " ##  ", " ##  ", "     ",
        ],
        '%' => [
            "##  #", "##  #", "   # ", "  #  ", " #   ", "#  ##", "#  ##",
        ],
        '_' => [
            "     ", "     ", "     ", "     ", "     ", "     ", "#####",
        ],
        _ => ["     "; 7],
    }
}
