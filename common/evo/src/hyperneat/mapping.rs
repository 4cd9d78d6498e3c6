//! How a raw CPPN output becomes a substrate link weight or bias.

use serde::{Deserialize, Serialize};

use crate::EvoError;

use super::Point;

/// Which mapping formulas apply.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MappingStyle {
    /// The project's mapping (design §14): continuous weights, clamped biases, bias query
    /// `(x_dst, y_dst, 0, 0)`.
    #[default]
    Continuous,
    /// The paper's code (design §12), to measure its defects, never the default: weight
    /// `max_weight·w` for `link_threshold < |w| ≤ 1` and ±max_weight beyond (a jump from 0 to
    /// ±0.6 at the threshold); bias `max_bias·b` for `|b| ≤ max_bias` and ±max_bias beyond (so
    /// biases reach ±9); bias query `(x_dst, x_dst, 0, 0)` (x passed twice).
    PaperCode,
}

/// How CPPN outputs become substrate link weights and biases. With the default
/// [`MappingStyle::Continuous`] (design §14, as in pureples): a CPPN output `w` with
/// `|w| ≤ link_threshold` expresses no link; otherwise the link weight is
/// `sign(w)·(|w| − link_threshold)/(1 − link_threshold)·max_weight`, clamped to ±max_weight.
/// A bias is the CPPN output clamped to ±max_bias. Non-finite outputs never become NaN weights:
/// NaN expresses no link and a zero bias, ±∞ saturates at the bound.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WeightMapping {
    /// CPPN outputs of at most this magnitude express no link. Paper: 0.2.
    pub link_threshold: f64,
    /// The largest link weight magnitude. Paper: 3.
    pub max_weight: f64,
    /// The largest bias magnitude. Paper: 3.
    pub max_bias: f64,
    /// The formulas. Default: [`MappingStyle::Continuous`].
    pub style: MappingStyle,
}

impl WeightMapping {
    /// The paper's threshold and bounds (0.2, 3, 3) with the continuous mapping.
    pub fn paper() -> Self {
        WeightMapping {
            link_threshold: 0.2,
            max_weight: 3.0,
            max_bias: 3.0,
            style: MappingStyle::Continuous,
        }
    }

    /// The paper's code's mapping and bias query ([`MappingStyle::PaperCode`]).
    pub fn paper_code() -> Self {
        WeightMapping {
            style: MappingStyle::PaperCode,
            ..WeightMapping::paper()
        }
    }

    /// Checks every field; the error names the field.
    pub fn validate(&self) -> Result<(), EvoError> {
        let bad = |field: &str, problem: String| {
            Err(EvoError::Config {
                field: format!("hyperneat.mapping.{field}"),
                problem,
            })
        };
        if !(0.0..1.0).contains(&self.link_threshold) {
            return bad(
                "link_threshold",
                format!("must be in [0, 1), got {}", self.link_threshold),
            );
        }
        for (field, v) in [("max_weight", self.max_weight), ("max_bias", self.max_bias)] {
            if !(v.is_finite() && v > 0.0) {
                return bad(field, format!("must be finite and > 0, got {v}"));
            }
        }
        Ok(())
    }

    /// The CPPN query for the bias of the neuron at `dst`.
    pub fn bias_query(&self, dst: Point) -> [f64; 4] {
        match self.style {
            MappingStyle::Continuous => [dst.x, dst.y, 0.0, 0.0],
            MappingStyle::PaperCode => [dst.x, dst.x, 0.0, 0.0],
        }
    }

    /// The link weight a CPPN output expresses, or `None` for no link.
    pub fn weight(&self, w: f64) -> Option<f64> {
        if w.is_nan() || w.abs() <= self.link_threshold {
            return None;
        }
        let magnitude = match self.style {
            MappingStyle::Continuous => {
                (w.abs() - self.link_threshold) / (1.0 - self.link_threshold)
            }
            MappingStyle::PaperCode => w.abs(),
        };
        Some(
            (magnitude * self.max_weight)
                .min(self.max_weight)
                .copysign(w),
        )
    }

    /// The bias a CPPN output expresses.
    pub fn bias(&self, b: f64) -> f64 {
        if b.is_nan() {
            return 0.0;
        }
        match self.style {
            MappingStyle::Continuous => b.clamp(-self.max_bias, self.max_bias),
            MappingStyle::PaperCode if b.abs() > self.max_bias => self.max_bias.copysign(b),
            MappingStyle::PaperCode => b * self.max_bias,
        }
    }
}

impl Default for WeightMapping {
    /// The paper's values, [`WeightMapping::paper`].
    fn default() -> Self {
        WeightMapping::paper()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn threshold_and_scaling() {
        let m = WeightMapping::paper();
        assert_eq!(m.weight(0.0), None);
        assert_eq!(m.weight(0.2), None);
        assert_eq!(m.weight(-0.2), None);
        let close = |w: f64, expected: f64| {
            let got = m.weight(w).unwrap();
            assert!(
                (got - expected).abs() < 1e-12,
                "{w} → {got}, expected {expected}"
            );
        };
        close(0.6, 1.5);
        close(-0.6, -1.5);
        close(0.3, 0.375);
        assert_eq!(m.weight(1.0), Some(3.0));
        assert_eq!(m.weight(-1.0), Some(-3.0));
        assert_eq!(m.weight(7.0), Some(3.0));
        assert_eq!(m.weight(-7.0), Some(-3.0));
        let just_above = m.weight(0.2 + 1e-12).unwrap();
        assert!(
            just_above > 0.0 && just_above < 1e-10,
            "continuous at the threshold"
        );
    }

    #[test]
    fn the_paper_codes_step_mapping() {
        let m = WeightMapping::paper_code();
        assert_eq!(m.weight(0.2), None);
        let jump = m.weight(0.2 + 1e-12).unwrap();
        assert!(
            (jump - 0.6).abs() < 1e-9,
            "jumps to 0.6 at the threshold, got {jump}"
        );
        assert_eq!(m.weight(0.5), Some(1.5));
        assert_eq!(m.weight(-1.0), Some(-3.0));
        assert_eq!(m.weight(1.5), Some(3.0));
        assert_eq!(m.weight(f64::NEG_INFINITY), Some(-3.0));
        assert_eq!(m.bias(2.0), 6.0, "biases reach ±9");
        assert_eq!(m.bias(-3.0), -9.0);
        assert_eq!(m.bias(3.5), 3.0);
        assert_eq!(m.bias(-4.0), -3.0);
        assert_eq!(m.bias(f64::NAN), 0.0);
        let p = Point::new(2.0, 1.0);
        assert_eq!(m.bias_query(p), [2.0, 2.0, 0.0, 0.0]);
        assert_eq!(WeightMapping::paper().bias_query(p), [2.0, 1.0, 0.0, 0.0]);
    }

    #[test]
    fn non_finite_outputs_never_become_nan() {
        let m = WeightMapping::paper();
        assert_eq!(m.weight(f64::NAN), None);
        assert_eq!(m.weight(f64::INFINITY), Some(3.0));
        assert_eq!(m.weight(f64::NEG_INFINITY), Some(-3.0));
        assert_eq!(m.bias(f64::NAN), 0.0);
        assert_eq!(m.bias(f64::INFINITY), 3.0);
        assert_eq!(m.bias(f64::NEG_INFINITY), -3.0);
        assert_eq!(m.bias(0.5), 0.5);
        assert_eq!(m.bias(-4.0), -3.0);
    }

    #[test]
    fn validation_names_the_field() {
        for (m, field) in [
            (
                WeightMapping {
                    link_threshold: 1.0,
                    ..WeightMapping::paper()
                },
                "link_threshold",
            ),
            (
                WeightMapping {
                    max_weight: 0.0,
                    ..WeightMapping::paper()
                },
                "max_weight",
            ),
            (
                WeightMapping {
                    max_bias: f64::INFINITY,
                    ..WeightMapping::paper()
                },
                "max_bias",
            ),
        ] {
            let message = m.validate().unwrap_err().to_string();
            assert!(message.contains(field), "{message}");
        }
        WeightMapping::paper().validate().unwrap();
    }
}
