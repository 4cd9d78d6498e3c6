//! Fitness curves: Figure 3 of a study ([`figure3`]) and the curve of one run ([`fitness`]).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::canvas::{impl_drawing, Figure};
use super::chart::{padded, segments, titled, Fonts};
use super::data::{CurvePoint, FitnessPoint};
use super::error::{draw_err, FigureError};
use super::palette::{algorithm_colour, algorithm_label, okabe_ito, scenario_label};
use super::Style;

/// The y axis of every fitness figure.
pub const FITNESS_AXIS: &str = "tip displacement (voxel lengths)";
/// The x axis of every fitness figure.
pub const GENERATION_AXIS: &str = "generation";

/// One line of a panel, with an optional shaded band.
#[derive(Clone, Debug)]
pub(crate) struct Series {
    label: String,
    colour: RGBColor,
    dashed: bool,
    /// (x, y); a missing y breaks the line.
    line: Vec<(f64, Option<f64>)>,
    /// (x, low, high) of the band (empty: no band).
    band: Vec<(f64, f64, f64)>,
}

/// One chart of a grid.
#[derive(Clone, Debug)]
pub(crate) struct Panel {
    caption: String,
    series: Vec<Series>,
}

/// A grid of line charts sharing axis labels.
#[derive(Clone, Debug)]
pub(crate) struct Panels {
    title: String,
    columns: usize,
    fonts: Fonts,
    panels: Vec<Panel>,
}

/// Figure 3: for each scenario (in order of first appearance) a panel with, for each algorithm,
/// the mean best-so-far fitness per generation over the trials and its 95 % CI as a shaded band.
///
/// `rows` are those of `report/curves.csv` ([`super::parse_curves`]), in any order.
pub fn figure3(rows: &[CurvePoint], style: &Style) -> Result<Figure, FigureError> {
    let scenarios = first_appearance(rows.iter().map(|r| r.cell.scenario.as_str()));
    let algorithms = first_appearance(rows.iter().map(|r| r.cell.algorithm));
    if scenarios.is_empty() {
        return Err(FigureError::NoData("curves.csv has no rows".into()));
    }
    let panels = scenarios
        .iter()
        .map(|&scenario| {
            let series = algorithms
                .iter()
                .enumerate()
                .filter_map(|(i, &algorithm)| {
                    let mut mine: Vec<&CurvePoint> = rows
                        .iter()
                        .filter(|r| r.cell.scenario == *scenario && r.cell.algorithm == algorithm)
                        .collect();
                    if mine.is_empty() {
                        return None;
                    }
                    mine.sort_by_key(|r| r.generation);
                    let n = mine.iter().map(|r| r.n).max().unwrap_or(0);
                    Some(Series {
                        label: format!("{} (n = {n})", algorithm_label(algorithm)),
                        colour: algorithm_colour(algorithm, i),
                        dashed: false,
                        line: mine
                            .iter()
                            .map(|r| (f64::from(r.generation), Some(r.mean)))
                            .collect(),
                        band: mine
                            .iter()
                            .map(|r| (f64::from(r.generation), r.ci_low, r.ci_high))
                            .collect(),
                    })
                })
                .collect();
            Panel {
                caption: scenario_label(scenario),
                series,
            }
        })
        .collect::<Vec<_>>();
    let columns = style.columns.clamp(1, panels.len());
    let grid_rows = panels.len().div_ceil(columns) as u32;
    let fonts = Fonts {
        base: style.font_px,
    };
    let scene = Panels {
        title: "Best-so-far fitness per generation (mean of trials, 95 % CI shaded)".into(),
        columns,
        fonts,
        panels,
    };
    let height = fonts.title_px() + grid_rows * style.panel_height_px;
    Ok(Figure::new(style.width_px, height, scene))
}

/// The fitness figure of one run (`fitness.png`): best, mean and best-so-far fitness per
/// generation, from the rows of its `generations.csv` ([`super::parse_generations`]).
/// `title` names the run (e.g. its directory).
pub fn fitness(points: &[FitnessPoint], title: &str, style: &Style) -> Result<Figure, FigureError> {
    if points.is_empty() {
        return Err(FigureError::NoData("generations.csv has no rows".into()));
    }
    let mut points = points.to_vec();
    points.sort_by_key(|p| p.generation);
    let line = |f: fn(&FitnessPoint) -> Option<f64>| {
        points
            .iter()
            .map(|p| (f64::from(p.generation), f(p)))
            .collect::<Vec<_>>()
    };
    let series = vec![
        Series {
            label: "best of generation".into(),
            colour: okabe_ito::VERMILLION,
            dashed: false,
            line: line(|p| p.best),
            band: Vec::new(),
        },
        Series {
            label: "best so far".into(),
            colour: okabe_ito::BLACK,
            dashed: true,
            line: line(|p| p.best_so_far),
            band: Vec::new(),
        },
        Series {
            label: "mean of generation".into(),
            colour: okabe_ito::BLUE,
            dashed: false,
            line: line(|p| p.mean),
            band: Vec::new(),
        },
    ];
    let fonts = Fonts {
        base: style.font_px,
    };
    let scene = Panels {
        title: format!("Fitness per generation: {title}"),
        columns: 1,
        fonts,
        panels: vec![Panel {
            caption: String::new(),
            series,
        }],
    };
    let height = fonts.title_px() + style.panel_height_px.max(style.width_px / 2);
    Ok(Figure::new(style.width_px, height, scene))
}

/// The distinct values of `names` in order of first appearance.
pub(crate) fn first_appearance<T: PartialEq>(names: impl Iterator<Item = T>) -> Vec<T> {
    let mut out: Vec<T> = Vec::new();
    for name in names {
        if !out.contains(&name) {
            out.push(name);
        }
    }
    out
}

impl_drawing!(Panels);

impl Panels {
    pub(crate) fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), FigureError> {
        let body = titled(root, &self.title, self.fonts)?;
        let rows = self.panels.len().div_ceil(self.columns);
        let areas = body.split_evenly((rows, self.columns));
        for (panel, area) in self.panels.iter().zip(&areas) {
            panel.draw(area, self.fonts)?;
        }
        Ok(())
    }
}

/// How many x labels to ask for between generations `x0` and `x1`: at most one per whole
/// generation (a short run would otherwise get ticks at fractions of a generation, all printed
/// as the same integer), and at most ten.
fn whole_generation_ticks(x0: f64, x1: f64) -> usize {
    ((x1 - x0).floor() as usize + 1).clamp(2, 10)
}

/// An x tick's label: the generation when the tick sits on a whole one, else nothing.
fn whole_generation(x: &f64) -> String {
    if (x - x.round()).abs() < 1e-9 {
        format!("{x:.0}")
    } else {
        String::new()
    }
}

impl Panel {
    fn x_range(&self) -> (f64, f64) {
        let xs = self.series.iter().flat_map(|s| s.line.iter().map(|p| p.0));
        let (lo, hi) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
        if lo.is_finite() && hi > lo {
            (lo, hi)
        } else {
            padded(lo, hi, 0.0)
        }
    }

    fn y_range(&self) -> (f64, f64) {
        let ys = self.series.iter().flat_map(|s| {
            s.line
                .iter()
                .filter_map(|p| p.1)
                .chain(s.band.iter().flat_map(|b| [b.1, b.2]))
        });
        let (lo, hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
            (a.min(y), b.max(y))
        });
        padded(lo, hi, 0.06)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        fonts: Fonts,
    ) -> Result<(), FigureError> {
        let (x0, x1) = self.x_range();
        let (y0, y1) = self.y_range();
        let mut builder = ChartBuilder::on(area);
        builder
            .margin((fonts.base * 1.0) as u32)
            .x_label_area_size((fonts.base * 3.2) as u32)
            .y_label_area_size((fonts.base * 5.0) as u32);
        if !self.caption.is_empty() {
            builder.caption(&self.caption, fonts.caption());
        }
        let mut chart = builder
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .x_desc(GENERATION_AXIS)
            .y_desc(FITNESS_AXIS)
            .label_style(fonts.label())
            .axis_desc_style(fonts.axis())
            .x_labels(whole_generation_ticks(x0, x1))
            .x_label_formatter(&whole_generation)
            .y_label_formatter(&|y| format!("{y:.3}"))
            .light_line_style(WHITE.mix(0.0))
            .bold_line_style(BLACK.mix(0.12))
            .draw()
            .map_err(draw_err)?;
        for s in &self.series {
            if !s.band.is_empty() {
                let mut outline: Vec<(f64, f64)> = s.band.iter().map(|b| (b.0, b.2)).collect();
                outline.extend(s.band.iter().rev().map(|b| (b.0, b.1)));
                chart
                    .draw_series(std::iter::once(Polygon::new(outline, s.colour.mix(0.22))))
                    .map_err(draw_err)?;
            }
        }
        let stroke = (fonts.base / 6.0).max(2.0) as u32;
        for s in &self.series {
            let style = s.colour.stroke_width(stroke);
            let mut labelled = false;
            for seg in segments(&s.line) {
                let anno = if s.dashed {
                    chart
                        .draw_series(DashedLineSeries::new(seg, 10, 6, style))
                        .map_err(draw_err)?
                } else {
                    chart
                        .draw_series(LineSeries::new(seg, style))
                        .map_err(draw_err)?
                };
                if !labelled {
                    let (colour, legend_w) = (s.colour, fonts.base * 1.6);
                    anno.label(&s.label).legend(move |(x, y)| {
                        PathElement::new(
                            vec![(x, y), (x + legend_w as i32, y)],
                            colour.stroke_width(stroke),
                        )
                    });
                    labelled = true;
                }
            }
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .label_font(fonts.label())
            .legend_area_size((fonts.base * 2.4) as u32)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .margin((fonts.base * 0.6) as i32)
            .draw()
            .map_err(draw_err)?;
        Ok(())
    }
}
