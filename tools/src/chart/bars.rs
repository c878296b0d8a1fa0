//! Stacked bar charts: one bar per measurement, its parts stacked bottom-up in a fixed order,
//! a label of one or more lines under each bar, a linear value axis and a legend that lists the
//! parts top-down, as they appear in the stack.

use super::{FONT, Figure, INK, LABEL_PX, Labels};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// One part of every bar: its name in the legend and its color.
pub struct Part {
    pub name: String,
    pub color: RGBColor,
}

pub struct Bar {
    /// Lines of text under the bar.
    pub label: Vec<String>,
    /// The height of each part, in [`Chart::parts`] order.
    pub values: Vec<f64>,
}

pub struct Chart {
    /// The title, what the bars are (under their labels) and the value axis.
    pub labels: Labels,
    pub parts: Vec<Part>,
    pub bars: Vec<Bar>,
}

/// Pixels per bar slot, and the legend's width.
const SLOT_PX: u32 = 64;
const LEGEND_PX: u32 = 240;
const HEIGHT_PX: u32 = 560;
/// The bar's share of its slot.
const BAR_WIDTH: f64 = 0.6;
const LABEL_LINE_PX: i32 = 20;

impl Chart {
    /// The top of the value axis: the tallest bar with some room above it.
    fn top(&self) -> f64 {
        let tallest = self
            .bars
            .iter()
            .map(|b| b.values.iter().filter(|v| v.is_finite()).sum::<f64>())
            .fold(0.0, f64::max);
        if tallest > 0.0 { 1.08 * tallest } else { 1.0 }
    }
}

impl Figure for Chart {
    fn size(&self) -> (u32, u32) {
        let plot = (self.bars.len() as u32 * SLOT_PX).max(320);
        (plot + 110 + LEGEND_PX, HEIGHT_PX)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let area = self.labels.titled(root)?;
        let (plot_area, legend_area) = area.split_horizontally(area.dim_in_pixel().0 - LEGEND_PX);
        let lines = self.bars.iter().map(|b| b.label.len()).max().unwrap_or(0) as u32;
        let n = self.bars.len().max(1) as f64;
        let mut chart = ChartBuilder::on(&plot_area)
            .margin(16)
            .x_label_area_size(36 + lines * LABEL_LINE_PX as u32)
            .y_label_area_size(72)
            .build_cartesian_2d(-0.5..n - 0.5, 0.0..self.top())?;
        let mut mesh = chart.configure_mesh();
        self.labels.style_mesh(&mut mesh, WHITE);
        mesh.disable_x_mesh()
            .x_labels(0)
            .x_label_formatter(&|_| String::new())
            .draw()?;
        for (i, bar) in self.bars.iter().enumerate() {
            let x = i as f64;
            let mut base = 0.0;
            for (part, &v) in self.parts.iter().zip(&bar.values) {
                let v = if v.is_finite() && v > 0.0 { v } else { 0.0 };
                chart.draw_series(std::iter::once(Rectangle::new(
                    [(x - BAR_WIDTH / 2.0, base), (x + BAR_WIDTH / 2.0, base + v)],
                    part.color.filled(),
                )))?;
                base += v;
            }
            let (px, py) = chart.backend_coord(&(x, 0.0));
            let style = (FONT, LABEL_PX)
                .into_font()
                .color(&INK)
                .pos(Pos::new(HPos::Center, VPos::Top));
            for (row, line) in bar.label.iter().enumerate() {
                root.draw(&Text::new(
                    line.as_str(),
                    (px, py + 8 + row as i32 * LABEL_LINE_PX),
                    style.clone(),
                ))?;
            }
        }
        let text = (FONT, LABEL_PX)
            .into_font()
            .color(&INK)
            .pos(Pos::new(HPos::Left, VPos::Center));
        for (row, part) in self.parts.iter().rev().enumerate() {
            let y = 40 + row as i32 * 30;
            legend_area.draw(&Rectangle::new([(8, y), (32, y + 16)], part.color.filled()))?;
            legend_area.draw(&Text::new(part.name.as_str(), (42, y + 8), text.clone()))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const COLORS: [RGBColor; 4] = [
        RGBColor(230, 140, 40),
        RGBColor(70, 170, 90),
        RGBColor(60, 110, 200),
        RGBColor(170, 80, 170),
    ];

    #[test]
    fn part_heights_are_proportional_to_their_values() {
        let chart = Chart {
            labels: Labels {
                title: vec!["t".into()],
                x: "x".into(),
                y: "ms".into(),
            },
            parts: COLORS
                .iter()
                .enumerate()
                .map(|(i, &color)| Part {
                    name: format!("p{i}"),
                    color,
                })
                .collect(),
            bars: vec![Bar {
                label: vec!["A".into(), "N = 1".into()],
                values: vec![1.0, 2.0, 3.0, 4.0],
            }],
        };
        let img = crate::chart::bitmap(&chart).unwrap();
        let rgb = |c: RGBColor| [c.0, c.1, c.2];
        // The bar's column: the one with the most pixels of the first part (the legend's
        // swatches are 16 pixels tall, the bar's first part far more).
        let count = |x: usize, c: RGBColor| {
            (0..img.height)
                .filter(|&y| img.pixels[y * img.width + x] == rgb(c))
                .count() as f64
        };
        let x = (0..img.width)
            .max_by(|&a, &b| count(a, COLORS[0]).total_cmp(&count(b, COLORS[0])))
            .unwrap();
        let unit = count(x, COLORS[0]);
        assert!(unit > 30.0, "{unit}");
        for (i, &c) in COLORS.iter().enumerate() {
            let ratio = count(x, c) / unit;
            assert!((ratio - (i + 1) as f64).abs() < 0.05, "part {i}: {ratio}");
        }
    }
}
