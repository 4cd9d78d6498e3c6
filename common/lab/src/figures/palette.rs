//! Colours: the Okabe–Ito colour-blind-safe palette for series, the paper's material colours,
//! a cyclic map for phase offsets, and the display names of algorithms and scenarios.

use plotters::style::RGBColor;

use crate::run::designer::AlgorithmKind;

/// Okabe & Ito (2008), "Color Universal Design": eight colours distinguishable with every
/// common colour-vision deficiency.
pub mod okabe_ito {
    use plotters::style::RGBColor;
    /// Orange.
    pub const ORANGE: RGBColor = RGBColor(230, 159, 0);
    /// Sky blue.
    pub const SKY_BLUE: RGBColor = RGBColor(86, 180, 233);
    /// Bluish green.
    pub const BLUISH_GREEN: RGBColor = RGBColor(0, 158, 115);
    /// Yellow.
    pub const YELLOW: RGBColor = RGBColor(240, 228, 66);
    /// Blue.
    pub const BLUE: RGBColor = RGBColor(0, 114, 178);
    /// Vermillion.
    pub const VERMILLION: RGBColor = RGBColor(213, 94, 0);
    /// Reddish purple.
    pub const REDDISH_PURPLE: RGBColor = RGBColor(204, 121, 167);
    /// Black.
    pub const BLACK: RGBColor = RGBColor(0, 0, 0);
}

/// The series colours in order of use.
pub const SERIES: [RGBColor; 7] = [
    okabe_ito::BLUE,
    okabe_ito::VERMILLION,
    okabe_ito::BLUISH_GREEN,
    okabe_ito::REDDISH_PURPLE,
    okabe_ito::ORANGE,
    okabe_ito::SKY_BLUE,
    okabe_ito::BLACK,
];

/// The paper's passive voxels: blue.
pub const PASSIVE: RGBColor = RGBColor(40, 90, 220);
/// The paper's contractile voxels: red.
pub const CONTRACTILE: RGBColor = RGBColor(215, 40, 40);
/// Voxels of any other material.
pub const OTHER_MATERIAL: RGBColor = RGBColor(150, 150, 150);
/// The rest outline behind a deformed actuator.
pub const REST_OUTLINE: RGBColor = RGBColor(150, 150, 150);
/// The fixed wall at x = 0.
pub const WALL: RGBColor = RGBColor(90, 90, 90);

/// The colour of an algorithm: fixed for the paper's three (SGA, NEAT, HyperNEAT, in the
/// Okabe–Ito blue, vermillion and bluish green), else by its position among the algorithms.
pub fn algorithm_colour(algorithm: AlgorithmKind, position: usize) -> RGBColor {
    match algorithm {
        AlgorithmKind::Ga => SERIES[0],
        AlgorithmKind::Neat => SERIES[1],
        AlgorithmKind::HyperNeat => SERIES[2],
        _ => SERIES[3 + position % (SERIES.len() - 3)],
    }
}

/// The display name of an algorithm (`ga` → "SGA", `neat-cmaes` → "NEAT → CMA-ES"): the
/// designer table's ([`AlgorithmKind::label`]).
pub fn algorithm_label(algorithm: AlgorithmKind) -> &'static str {
    algorithm.label()
}

/// The display name of a scenario (`bha1` → "BHA 1", `set9` → "set of 9"); other names as they are.
pub fn scenario_label(name: &str) -> String {
    if let Some(n) = name
        .strip_prefix("bha")
        .filter(|n| n.parse::<u32>().is_ok())
    {
        return format!("BHA {n}");
    }
    if let Some(n) = name
        .strip_prefix("set")
        .filter(|n| n.parse::<u32>().is_ok())
    {
        return format!("set of {n}");
    }
    name.into()
}

/// Anchors of the cyclic phase map, evenly spaced over one period and closing on the first:
/// Okabe–Ito orange, yellow, bluish green, reddish purple (no blue or red, which mark the
/// materials).
const CYCLIC: [RGBColor; 4] = [
    okabe_ito::ORANGE,
    okabe_ito::YELLOW,
    okabe_ito::BLUISH_GREEN,
    okabe_ito::REDDISH_PURPLE,
];

/// The cyclic colour of a phase given as a fraction of a period (any real; taken modulo 1):
/// a linear blend between the anchors, so 0 and 1 give the same colour.
pub fn cyclic(fraction: f64) -> RGBColor {
    let f = fraction.rem_euclid(1.0) * CYCLIC.len() as f64;
    let i = (f.floor() as usize).min(CYCLIC.len() - 1);
    let t = f - i as f64;
    let (a, b) = (CYCLIC[i], CYCLIC[(i + 1) % CYCLIC.len()]);
    let mix = |x: u8, y: u8| (f64::from(x) + (f64::from(y) - f64::from(x)) * t).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// `colour` scaled by a brightness factor (0 black, 1 unchanged, clamped).
pub fn shade(colour: RGBColor, factor: f64) -> RGBColor {
    let s = |c: u8| (f64::from(c) * factor).round().clamp(0.0, 255.0) as u8;
    RGBColor(s(colour.0), s(colour.1), s(colour.2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cyclic_map_closes_on_itself() {
        assert_eq!(cyclic(0.0), cyclic(1.0));
        assert_eq!(cyclic(0.25), okabe_ito::YELLOW);
        assert_eq!(cyclic(-0.75), okabe_ito::YELLOW);
        assert_ne!(cyclic(0.1), cyclic(0.6));
    }

    #[test]
    fn labels_follow_the_formats_note() {
        assert_eq!(algorithm_label(AlgorithmKind::Ga), "SGA");
        assert_eq!(algorithm_label(AlgorithmKind::HyperNeat), "HyperNEAT");
        assert_eq!(scenario_label("bha2"), "BHA 2");
        assert_eq!(scenario_label("set9"), "set of 9");
        assert_eq!(scenario_label("custom"), "custom");
    }
}
