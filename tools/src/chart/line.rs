//! Line plots: curves (solid or dashed) and markers with error bars over a linear x axis and a
//! logarithmic or linear y axis, with axis descriptions, a grid and a legend.

use super::{FONT, Figure, INK, LABEL_PX, Labels};
use plotters::coord::Shift;
use plotters::coord::ranged1d::{Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    Solid,
    Dashed,
    /// A square marker per point, with a vertical error bar when errors are given.
    Markers,
}

pub struct Series {
    pub color: RGBColor,
    pub style: Style,
    /// (x, y) in data units; on a logarithmic axis points with y <= 0 are left out.
    pub points: Vec<(f64, f64)>,
    /// One standard error per point (markers only).
    pub errors: Option<Vec<f64>>,
}

/// One row of the legend: a sample of a style in a color, and its meaning.
pub struct Entry {
    pub label: String,
    pub style: Style,
    pub color: RGBColor,
}

pub struct Plot {
    pub labels: Labels,
    pub series: Vec<Series>,
    pub legend: Vec<Entry>,
    /// Logarithmic y axis (whole decades) when true, linear otherwise.
    pub log_y: bool,
}

const SIZE: (u32, u32) = (960, 600);
/// The lowest decade shown below the largest value on a logarithmic axis: S_d falls by many
/// orders of magnitude within a few scattering ranges, and the tail below this says nothing.
const MAX_DECADES: f64 = 6.0;
const LINE_PX: u32 = 2;

impl Plot {
    fn shown(&self, y: f64) -> bool {
        y.is_finite() && (!self.log_y || y > 0.0)
    }

    fn x_range(&self) -> (f64, f64) {
        let xs = self.series.iter().flat_map(|s| &s.points);
        let (lo, hi) = xs
            .filter(|p| p.0.is_finite() && self.shown(p.1))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p.0), hi.max(p.0))
            });
        // Markers on the first and last value stay whole.
        let markers = self.series.iter().any(|s| s.style == Style::Markers);
        if lo < hi {
            let pad = if markers { 0.02 * (hi - lo) } else { 0.0 };
            (lo - pad, hi + pad)
        } else if lo.is_finite() {
            (lo - 1.0, lo + 1.0)
        } else {
            (-1.0, 1.0)
        }
    }

    /// The y range: whole decades from the largest value down to at most [`MAX_DECADES`] below
    /// it on a logarithmic axis; every value with a 5 % margin on a linear one.
    fn y_range(&self) -> (f64, f64) {
        let (lo, hi) = self
            .series
            .iter()
            .flat_map(|s| &s.points)
            .filter(|p| self.shown(p.1))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p.1), hi.max(p.1))
            });
        if self.log_y {
            if !hi.is_finite() {
                return (1e-6, 1.0);
            }
            let d1 = hi.log10().ceil();
            let d0 = lo.log10().floor().max(d1 - MAX_DECADES).min(d1 - 1.0);
            (10f64.powf(d0), 10f64.powf(d1))
        } else if lo < hi {
            let pad = 0.05 * (hi - lo);
            (lo - pad, hi + pad)
        } else {
            let mid = if lo.is_finite() { lo } else { 0.0 };
            (mid - 1.0, mid + 1.0)
        }
    }
}

/// The polylines of a curve inside [lo, hi]: values beyond the range are drawn on its edge,
/// and a segment with both ends below the range is left out (the curve leaves the plot there).
fn runs(points: &[(f64, f64)], lo: f64, hi: f64) -> Vec<Vec<(f64, f64)>> {
    let clamp = |p: (f64, f64)| (p.0, p.1.clamp(lo, hi));
    let mut runs = Vec::new();
    let mut run: Vec<(f64, f64)> = Vec::new();
    for w in points.windows(2) {
        if w[0].1 < lo && w[1].1 < lo {
            if run.len() > 1 {
                runs.push(std::mem::take(&mut run));
            }
            run.clear();
            continue;
        }
        if run.is_empty() {
            run.push(clamp(w[0]));
        }
        run.push(clamp(w[1]));
    }
    if run.len() > 1 {
        runs.push(run);
    }
    runs
}

/// The tick label of a decade: `1e-3`.
fn decade_label(v: &f64) -> String {
    format!("1e{}", v.log10().round())
}

fn tick_label(v: &f64) -> String {
    let v = if v.abs() < 1e-12 { 0.0 } else { *v };
    let s = format!("{v:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

impl Figure for Plot {
    fn size(&self) -> (u32, u32) {
        SIZE
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let area = self.labels.titled(root)?;
        let (x0, x1) = self.x_range();
        let (y0, y1) = self.y_range();
        let mut builder = ChartBuilder::on(&area);
        builder
            .margin(16)
            .x_label_area_size(56)
            .y_label_area_size(84);
        if self.log_y {
            let chart = builder.build_cartesian_2d(x0..x1, (y0..y1).log_scale())?;
            self.draw_on(chart, y0, y1, &decade_label)
        } else {
            let chart = builder.build_cartesian_2d(x0..x1, y0..y1)?;
            self.draw_on(chart, y0, y1, &tick_label)
        }
    }
}

impl Plot {
    fn draw_on<'a, DB, Y>(
        &self,
        mut chart: ChartContext<'a, DB, Cartesian2d<RangedCoordf64, Y>>,
        y0: f64,
        y1: f64,
        y_ticks: &dyn Fn(&f64) -> String,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
    where
        DB: DrawingBackend + 'a,
        Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
    {
        let mut mesh = chart.configure_mesh();
        self.labels.style_mesh(&mut mesh, RGBColor(240, 240, 240));
        mesh.x_label_formatter(&tick_label)
            .y_label_formatter(y_ticks)
            .draw()?;
        let (x0, x1) = (chart.x_range().start, chart.x_range().end);
        let zero = RGBColor(150, 150, 150);
        if x0 < 0.0 && x1 > 0.0 {
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(0.0, y0), (0.0, y1)],
                zero,
            )))?;
        }
        if !self.log_y && y0 < 0.0 && y1 > 0.0 {
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(x0, 0.0), (x1, 0.0)],
                zero,
            )))?;
        }
        for s in &self.series {
            let line = s.color.stroke_width(LINE_PX);
            let visible: Vec<(f64, f64)> = s
                .points
                .iter()
                .copied()
                .filter(|p| self.shown(p.1))
                .collect();
            match s.style {
                Style::Solid => {
                    for run in runs(&visible, y0, y1) {
                        chart.draw_series(LineSeries::new(run, line))?;
                    }
                }
                Style::Dashed => {
                    for run in runs(&visible, y0, y1) {
                        chart.draw_series(DashedLineSeries::new(run, 8, 6, line))?;
                    }
                }
                Style::Markers => {
                    for (i, p) in s.points.iter().enumerate() {
                        if !self.shown(p.1) {
                            continue;
                        }
                        if let Some(e) = s.errors.as_ref().map(|e| e[i]) {
                            // The lower end of a bar reaching zero on a log axis: the axis edge.
                            let low = if self.log_y && p.1 - e <= 0.0 {
                                y0
                            } else {
                                (p.1 - e).clamp(y0, y1)
                            };
                            chart.draw_series(std::iter::once(PathElement::new(
                                vec![(p.0, low), (p.0, (p.1 + e).clamp(y0, y1))],
                                line,
                            )))?;
                        }
                        let at = (p.0, p.1.clamp(y0, y1));
                        chart.draw_series(std::iter::once(
                            EmptyElement::at(at)
                                + Rectangle::new([(-4, -4), (4, 4)], s.color.filled()),
                        ))?;
                    }
                }
            }
        }
        for entry in &self.legend {
            let (color, style) = (entry.color, entry.style);
            let anno = chart
                .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())?
                .label(entry.label.as_str());
            let stroke = color.stroke_width(LINE_PX);
            match style {
                Style::Solid => anno
                    .legend(move |(x, y)| PathElement::new(vec![(x - 4, y), (x + 26, y)], stroke)),
                Style::Dashed => anno.legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(-4, 0), (6, 0)], stroke)
                        + PathElement::new(vec![(12, 0), (26, 0)], stroke)
                }),
                Style::Markers => anno.legend(move |(x, y)| {
                    EmptyElement::at((x + 11, y))
                        + Rectangle::new([(-4, -4), (4, 4)], color.filled())
                }),
            };
        }
        if !self.legend.is_empty() {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .legend_area_size(36)
                .label_font((FONT, LABEL_PX).into_font().color(&INK))
                .background_style(WHITE.mix(0.9))
                .border_style(RGBColor(180, 180, 180))
                .draw()?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curves_below_the_axis_break_and_are_clamped_to_its_edges() {
        let pts = [(0.0, 5.0), (1.0, 0.5), (2.0, 0.1), (3.0, 0.2), (4.0, 20.0)];
        let r = runs(&pts, 1.0, 10.0);
        assert_eq!(r.len(), 2, "{r:?}");
        assert_eq!(r[0], vec![(0.0, 5.0), (1.0, 1.0)]);
        assert_eq!(r[1], vec![(3.0, 1.0), (4.0, 10.0)]);
    }

    fn plot(log_y: bool, points: Vec<(f64, f64)>) -> Plot {
        Plot {
            labels: Labels {
                title: vec!["t".into()],
                x: "x (mm)".into(),
                y: "y".into(),
            },
            series: vec![Series {
                color: RGBColor(200, 30, 30),
                style: Style::Solid,
                points,
                errors: None,
            }],
            legend: vec![],
            log_y,
        }
    }

    #[test]
    fn a_log_axis_spans_whole_decades_and_at_most_six() {
        let p = plot(true, vec![(0.0, 3e-12), (1.0, 0.0), (2.0, 40.0)]);
        let (lo, hi) = p.y_range();
        assert!(
            (hi - 100.0).abs() < 1e-9 && (lo - 1e-4).abs() < 1e-15,
            "{lo} {hi}"
        );
        let p = plot(true, vec![(0.0, 0.02), (1.0, 0.05)]);
        let (lo, hi) = p.y_range();
        assert!(
            (lo - 0.01).abs() < 1e-12 && (hi - 0.1).abs() < 1e-12,
            "{lo} {hi}"
        );
        assert_eq!(decade_label(&1e-3), "1e-3");
        assert_eq!(tick_label(&2.5000), "2.5");
    }

    #[test]
    fn a_curve_is_drawn_where_its_values_lie() {
        // y = x on a linear axis: the curve's red pixels run from the lower left of the plot to
        // its upper right, so the mean row of its left half lies below that of its right half.
        let img = super::super::bitmap(&plot(false, vec![(0.0, 0.0), (1.0, 1.0)])).unwrap();
        let red: Vec<(usize, usize)> = (0..img.height)
            .flat_map(|y| (0..img.width).map(move |x| (x, y)))
            .filter(|&(x, y)| img.pixels[y * img.width + x] == [200, 30, 30])
            .collect();
        assert!(red.len() > 500, "{} curve pixels", red.len());
        let mid = red.iter().map(|p| p.0).sum::<usize>() / red.len();
        let mean_row = |left: bool| {
            let half: Vec<_> = red.iter().filter(|p| (p.0 < mid) == left).collect();
            half.iter().map(|p| p.1 as f64).sum::<f64>() / half.len() as f64
        };
        assert!(mean_row(true) > mean_row(false) + 100.0);
    }
}
