//! Helpers of the figure tests: synthetic study data, PNG decoding, SVG parsing, pixel counts.
#![allow(dead_code)]

use bha_lab::experiment::CellId;
use bha_lab::figures::{CurvePoint, RobustnessRow};
use bha_lab::run::designer::AlgorithmKind;
use plotters::style::RGBColor;

/// A decoded 8-bit RGB(A) image.
pub struct Image {
    pub width: u32,
    pub height: u32,
    /// RGB triples row by row.
    pub rgb: Vec<[u8; 3]>,
}

impl Image {
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        self.rgb[(y * self.width + x) as usize]
    }

    /// Pixels exactly of `colour` whose x lies in `x0..x1`.
    pub fn count(&self, colour: RGBColor, x0: u32, x1: u32) -> usize {
        let want = [colour.0, colour.1, colour.2];
        (0..self.height)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .filter(|&(x, y)| self.pixel(x, y) == want)
            .count()
    }

    /// Mean x of the pixels exactly of `colour` in `x0..x1` (None if there are none).
    pub fn mean_x(&self, colour: RGBColor, x0: u32, x1: u32) -> Option<f64> {
        let want = [colour.0, colour.1, colour.2];
        let xs: Vec<u32> = (0..self.height)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .filter(|&(x, y)| self.pixel(x, y) == want)
            .map(|(x, _)| x)
            .collect();
        (!xs.is_empty()).then(|| xs.iter().map(|&x| f64::from(x)).sum::<f64>() / xs.len() as f64)
    }

    /// Pixels that are not white.
    pub fn inked(&self) -> usize {
        self.rgb.iter().filter(|p| **p != [255, 255, 255]).count()
    }
}

/// Decodes a PNG (checks its signature and header through the `png` crate).
pub fn decode_png(bytes: &[u8]) -> Image {
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().expect("a PNG header");
    let mut buf = vec![0; reader.output_buffer_size().expect("a buffer size")];
    let info = reader.next_frame(&mut buf).expect("PNG image data");
    let channels = match info.color_type {
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        other => panic!("unexpected colour type {other:?}"),
    };
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    let rgb = buf[..info.buffer_size()]
        .chunks(channels)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    Image {
        width: info.width,
        height: info.height,
        rgb,
    }
}

/// What an SVG holds: its size, its texts, and the stroke/fill colours used.
pub struct Svg {
    pub width: String,
    pub height: String,
    pub texts: Vec<String>,
    pub colours: Vec<String>,
    pub elements: usize,
}

/// Parses an SVG document with quick-xml; panics on malformed XML.
pub fn parse_svg(text: &str) -> Svg {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(text);
    let mut svg = Svg {
        width: String::new(),
        height: String::new(),
        texts: Vec::new(),
        colours: Vec::new(),
        elements: 0,
    };
    let mut in_text = false;
    let mut depth = 0i32;
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Start(e) | Event::Empty(e) => {
                svg.elements += 1;
                let name = e.name().as_ref().to_string();
                if name == "text" {
                    in_text = true;
                }
                if name == "svg" {
                    depth += 1;
                }
                for a in e.attributes() {
                    let a = a.expect("a well-formed attribute");
                    let key = a.key.as_ref().to_string();
                    let value = a
                        .normalized_value(quick_xml::XmlVersion::Implicit1_0)
                        .expect("an attribute value")
                        .to_string();
                    match (name.as_str(), key.as_str()) {
                        ("svg", "width") => svg.width = value,
                        ("svg", "height") => svg.height = value,
                        (_, "stroke") | (_, "fill") => svg.colours.push(value.to_uppercase()),
                        _ => {}
                    }
                }
            }
            Event::Text(t) if in_text => {
                svg.texts.push(t.into_inner().trim().to_string());
            }
            Event::End(e) if e.name().as_ref() == "text" => in_text = false,
            Event::Eof => break,
            _ => {}
        }
    }
    assert_eq!(depth, 1, "one <svg> root");
    svg
}

/// `#RRGGBB` of a colour, as plotters writes it in SVG.
pub fn hex(c: RGBColor) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

pub const ALGORITHMS: [AlgorithmKind; 3] = [
    AlgorithmKind::Ga,
    AlgorithmKind::Neat,
    AlgorithmKind::HyperNeat,
];
pub const SCENARIOS: [&str; 4] = ["bha1", "bha2", "bha3", "set9"];

/// Curves that rise like the paper's (SGA lowest), 30 generations, 20 trials.
pub fn synthetic_curves() -> Vec<CurvePoint> {
    let mut rows = Vec::new();
    for (s, scenario) in SCENARIOS.iter().enumerate() {
        for (a, algorithm) in ALGORITHMS.iter().enumerate() {
            let top =
                0.09 + 0.01 * a.min(1) as f64 + 0.02 * (s.min(2)) as f64 - 0.002 * (a / 2) as f64;
            for g in 0..30u32 {
                let mean = top * (1.0 - (-(f64::from(g) + 1.0) / (6.0 + a as f64)).exp());
                let half = 0.004 + 0.003 * (-(f64::from(g)) / 10.0).exp();
                rows.push(CurvePoint {
                    cell: CellId::new(*algorithm, *scenario),
                    generation: g,
                    n: 20,
                    mean,
                    ci_low: mean - half,
                    ci_high: mean + half,
                });
            }
        }
    }
    rows
}

/// Robustness rows: 20 trials × 9 morphologies per algorithm, SGA much more spread out.
pub fn synthetic_robustness() -> Vec<RobustnessRow> {
    let mut rows = Vec::new();
    for (a, algorithm) in ALGORITHMS.iter().enumerate() {
        for trial in 0..20u32 {
            let mut values = Vec::new();
            for m in 0..9u32 {
                // A deterministic spread: a fixed pseudo-random walk per (algorithm, trial, m).
                let u = ((trial * 31 + m * 17 + a as u32 * 7) % 23) as f64 / 22.0 - 0.5;
                let (centre, spread) = if a == 0 { (0.09, 0.06) } else { (0.118, 0.01) };
                values.push(centre + spread * u + 0.001 * f64::from(m));
            }
            let aptitude = values.iter().sum::<f64>() / values.len() as f64;
            for (m, v) in values.into_iter().enumerate() {
                rows.push(RobustnessRow {
                    trial: CellId::new(*algorithm, "set9").trial(trial),
                    seed: 1000 + u64::from(trial),
                    morphology: format!("catheter_{}", m + 1),
                    tip_dz_voxels: v,
                    aptitude,
                });
            }
        }
    }
    rows
}
