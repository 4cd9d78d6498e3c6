//! Figure 4: violins of the robustness data ([`figure4`]).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::canvas::{impl_drawing, Figure};
use super::chart::{padded, titled, Fonts};
use super::curves::{first_appearance, FITNESS_AXIS};
use super::data::RobustnessRow;
use super::error::{draw_err, FigureError};
use super::kde::Kde;
use super::palette::{algorithm_colour, algorithm_label, scenario_label};
use super::Style;
use crate::run::designer::AlgorithmKind;

/// How far a violin extends past its extreme values, in bandwidths (seaborn's `cut = 2`).
const CUT_BANDWIDTHS: f64 = 2.0;
/// Points along a violin's outline.
const OUTLINE_POINTS: usize = 160;
/// Half the widest violin's width, in category slots.
const HALF_WIDTH: f64 = 0.4;
/// The algorithms of the paper's close-up panel.
const CLOSE_UP: [AlgorithmKind; 2] = [AlgorithmKind::Neat, AlgorithmKind::HyperNeat];

/// One violin: an algorithm's sample.
#[derive(Clone, Debug)]
pub(crate) struct Group {
    label: String,
    colour: RGBColor,
    values: Vec<f64>,
}

/// One chart of violins.
#[derive(Clone, Debug)]
pub(crate) struct ViolinPanel {
    caption: String,
    groups: Vec<Group>,
}

/// The violin panels of Figure 4.
#[derive(Clone, Debug)]
pub(crate) struct Violins {
    title: String,
    fonts: Fonts,
    panels: Vec<ViolinPanel>,
}

/// Figure 4: for each algorithm (in order of first appearance) a violin of the displacements
/// of its trials' fittest controllers on the robustness morphologies (`tip_dz_voxels` of every
/// row), with the median (white dot) and the minimum and maximum (bars) marked; the density is
/// a Gaussian KDE with Scott's bandwidth ([`Kde::scott`]), every violin scaled to the same
/// width. When NEAT or HyperNEAT is shown beside another algorithm, a second panel repeats
/// NEAT and HyperNEAT alone on their own y range (the paper's close-up).
///
/// `rows` are those of `report/robustness.csv` ([`super::parse_robustness`]); pass the rows of
/// one scenario (the title names every scenario present).
pub fn figure4(rows: &[RobustnessRow], style: &Style) -> Result<Figure, FigureError> {
    let algorithms = first_appearance(rows.iter().map(|r| r.trial.cell.algorithm));
    if algorithms.is_empty() {
        return Err(FigureError::NoData("robustness.csv has no rows".into()));
    }
    let group = |(i, &algorithm): (usize, &AlgorithmKind)| Group {
        label: algorithm_label(algorithm).to_string(),
        colour: algorithm_colour(algorithm, i),
        values: rows
            .iter()
            .filter(|r| r.trial.cell.algorithm == algorithm)
            .map(|r| r.tip_dz_voxels)
            .collect(),
    };
    let all: Vec<Group> = algorithms.iter().enumerate().map(group).collect();
    let mut panels = vec![ViolinPanel {
        caption: "all algorithms".into(),
        groups: all,
    }];
    let close: Vec<Group> = algorithms
        .iter()
        .enumerate()
        .filter(|(_, a)| CLOSE_UP.contains(a))
        .map(group)
        .collect();
    if !close.is_empty() && close.len() < algorithms.len() {
        panels.push(ViolinPanel {
            caption: "close-up: NEAT and HyperNEAT".into(),
            groups: close,
        });
    }
    let scenarios: Vec<String> =
        first_appearance(rows.iter().map(|r| r.trial.cell.scenario.as_str()))
            .into_iter()
            .map(scenario_label)
            .collect();
    let morphologies = first_appearance(rows.iter().map(|r| r.morphology.as_str())).len();
    let fonts = Fonts {
        base: style.font_px,
    };
    let scene = Violins {
        title: format!(
            "Robustness: fittest controllers of {} on {morphologies} morphologies",
            scenarios.join(", ")
        ),
        fonts,
        panels,
    };
    let height = fonts.title_px() + style.panel_height_px + (fonts.base * 2.0) as u32;
    Ok(Figure::new(style.width_px, height, scene))
}

/// A violin's outline: (y, half-width in slots), or `None` when the sample has no spread.
fn outline(values: &[f64]) -> Option<Vec<(f64, f64)>> {
    let kde = Kde::scott(values)?;
    let (lo, hi) = extent(values);
    let (lo, hi) = (
        lo - CUT_BANDWIDTHS * kde.bandwidth(),
        hi + CUT_BANDWIDTHS * kde.bandwidth(),
    );
    let ys: Vec<f64> = (0..OUTLINE_POINTS)
        .map(|i| lo + (hi - lo) * i as f64 / (OUTLINE_POINTS - 1) as f64)
        .collect();
    let density: Vec<f64> = ys.iter().map(|&y| kde.density(y)).collect();
    let peak = density.iter().cloned().fold(0.0, f64::max);
    Some(
        ys.into_iter()
            .zip(density)
            .map(|(y, d)| (y, HALF_WIDTH * d / peak))
            .collect(),
    )
}

fn extent(values: &[f64]) -> (f64, f64) {
    values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        })
}

/// The median of a non-empty sample (the mean of the middle two for an even count).
pub(crate) fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

impl_drawing!(Violins);

impl Violins {
    pub(crate) fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), FigureError> {
        let body = titled(root, &self.title, self.fonts)?;
        let (w, _) = body.dim_in_pixel();
        let areas = if self.panels.len() == 2 {
            let (a, b) = body.split_horizontally(w * 55 / 100);
            vec![a, b]
        } else {
            vec![body]
        };
        for (panel, area) in self.panels.iter().zip(&areas) {
            panel.draw(area, self.fonts)?;
        }
        Ok(())
    }
}

impl ViolinPanel {
    fn y_range(&self) -> (f64, f64) {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for g in self.groups.iter().filter(|g| !g.values.is_empty()) {
            let (a, b) = match outline(&g.values) {
                Some(o) => (o[0].0, o[o.len() - 1].0),
                None => extent(&g.values),
            };
            lo = lo.min(a);
            hi = hi.max(b);
        }
        padded(lo, hi, 0.04)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        fonts: Fonts,
    ) -> Result<(), FigureError> {
        let k = self.groups.len();
        let (y0, y1) = self.y_range();
        let mut chart = ChartBuilder::on(area)
            .margin((fonts.base * 1.0) as u32)
            .caption(&self.caption, fonts.caption())
            .x_label_area_size((fonts.base * 3.2) as u32)
            .y_label_area_size((fonts.base * 5.0) as u32)
            .build_cartesian_2d(-0.5..(k as f64 - 0.5), y0..y1)
            .map_err(draw_err)?;
        let labels: Vec<String> = self
            .groups
            .iter()
            .map(|g| format!("{} (n = {})", g.label, g.values.len()))
            .collect();
        let x_label = |x: &f64| {
            let i = x.round();
            if (x - i).abs() < 1e-9 && i >= 0.0 && (i as usize) < labels.len() {
                labels[i as usize].clone()
            } else {
                String::new()
            }
        };
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(k + 1)
            .x_label_formatter(&x_label)
            .x_desc("algorithm (dot: median; bars: minimum and maximum)")
            .y_desc(FITNESS_AXIS)
            .label_style(fonts.label())
            .axis_desc_style(fonts.axis())
            .y_label_formatter(&|y| format!("{y:.3}"))
            .light_line_style(WHITE.mix(0.0))
            .bold_line_style(BLACK.mix(0.12))
            .draw()
            .map_err(draw_err)?;
        let stroke = (fonts.base / 8.0).max(2.0) as u32;
        for (i, g) in self.groups.iter().enumerate() {
            if g.values.is_empty() {
                continue;
            }
            let x = i as f64;
            if let Some(o) = outline(&g.values) {
                let mut shape: Vec<(f64, f64)> = o.iter().map(|&(y, w)| (x - w, y)).collect();
                shape.extend(o.iter().rev().map(|&(y, w)| (x + w, y)));
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        shape.clone(),
                        g.colour.mix(0.55).filled(),
                    )))
                    .map_err(draw_err)?;
                shape.push(shape[0]);
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        shape,
                        g.colour.stroke_width(stroke),
                    )))
                    .map_err(draw_err)?;
            }
            let (lo, hi) = extent(&g.values);
            let cap = 0.12;
            let bars = [
                vec![(x, lo), (x, hi)],
                vec![(x - cap, lo), (x + cap, lo)],
                vec![(x - cap, hi), (x + cap, hi)],
            ];
            chart
                .draw_series(
                    bars.into_iter()
                        .map(|b| PathElement::new(b, BLACK.stroke_width(stroke))),
                )
                .map_err(draw_err)?;
            let radius = (fonts.base * 0.4) as i32;
            let m = median(&g.values);
            chart
                .draw_series([
                    Circle::new((x, m), radius, WHITE.filled()),
                    Circle::new((x, m), radius, BLACK.stroke_width(stroke)),
                ])
                .map_err(draw_err)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_odd_and_even_samples() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), 2.5);
    }

    #[test]
    fn outline_spans_the_sample_and_peaks_at_the_half_width() {
        let values = [0.1, 0.12, 0.13, 0.2];
        let o = outline(&values).unwrap();
        assert!(o[0].0 < 0.1 && o[o.len() - 1].0 > 0.2);
        let peak = o.iter().map(|p| p.1).fold(0.0, f64::max);
        assert!((peak - HALF_WIDTH).abs() < 1e-12);
        assert_eq!(outline(&[0.1, 0.1]), None);
    }
}
