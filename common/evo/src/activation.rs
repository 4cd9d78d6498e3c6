//! The activation and aggregation functions of CPPN nodes, with neat-python's exact formulas and
//! clamps (`neat/activations.py`, `neat/aggregations.py`) plus the paper's five custom functions,
//! and two periodic functions the paper names as future work, `cos` and `tan`
//! ([`Activation::PERIODIC`]; neat-python has neither).
//!
//! # Periodic activations: `cos` and `tan`
//!
//! The paper closes with "adding periodic activation functions, such as tangent and cosine, could
//! induce other patterns of more efficient upward bending movements". bha has both as CPPN node
//! functions, for NEAT's controllers and HyperNEAT's CPPNs alike. They are chosen the way every
//! other function is: name them in the NEAT config's `activation_options`, as neat-python
//! spells that key (space-separated names in an INI file; a string or an array of names in TOML),
//! for example `activation_options = sin cos tan sigmoid`, and point an experiment spec's
//! `[settings.neat]` or `[settings.hyperneat]` `neat_config` at the file.
//! `experiments/neat-periodic.ini` is the paper's NEAT config with `cos tan` appended. A config
//! that does not name them behaves bit for bit as before: nodes only ever draw their function
//! from `activation_options`, never from the whole set.
//!
//! Since neat-python has no `cos` or `tan`, their scaling is bha's choice, made to match
//! neat-python's `sin`, which steepens its argument five-fold and clamps it:
//! `sin(max(-60, min(60, 5z)))`.
//! - `cos` is `cos(clamp(5z, ±60))`: exactly `sin`'s scale and clamp, so `sin` and `cos` nodes
//!   fed the same input are a quarter-period apart (period 2π/5 in `z`), and a non-finite input
//!   gives what `sin` gives for it (NaN and +∞ act as +60, −∞ as −60, as in Python).
//! - `tan` is `clamp(tan(clamp(5z, ±60)), ±60)`: the same ×5 scale, so its poles sit where the
//!   `cos` node crosses zero (`z = π/10 + kπ/5`) and, below the output bound, it is `sin/cos` of
//!   those nodes (to rounding). Two clamps make it total. The input clamp maps ±∞ and NaN to finite arguments (`tan(±∞)` is
//!   NaN). The output clamp bounds the pole: no double is exactly an odd multiple of π/2, so
//!   `tan` of a finite double is always finite, but near a pole it reaches about 10¹⁶, and there
//!   its digits depend on the last bit of the argument and on the platform's libm. Clamping to
//!   ±60 keeps every output in a fixed interval and makes the near-pole value the same
//!   everywhere. 60 is the bound neat-python itself puts on the (steepened) arguments of its
//!   saturating functions (`sigmoid`, `tanh`, `sin`, `softplus`, `exp`): magnitudes it already
//!   treats as "saturated", reached by `tan` within 0.0033 of a pole in `z`.
//!
//! Clamps use Python's `max(lo, min(hi, z))` semantics, so a NaN argument behaves as it does in
//! neat-python (for example `min(60.0, nan)` is `60.0`). Where Python raises (`square`, `cube` on
//! overflow) Rust yields ±inf; the controller maps non-finite outputs to finite offsets.

use serde::{Deserialize, Serialize};

/// Python's `min(a, b)`: returns `a` unless `b < a` (so `min(60.0, nan)` is `60.0`).
#[inline]
fn py_min(a: f64, b: f64) -> f64 {
    if b < a {
        b
    } else {
        a
    }
}

/// Python's `max(a, b)`: returns `a` unless `b > a`.
#[inline]
fn py_max(a: f64, b: f64) -> f64 {
    if b > a {
        b
    } else {
        a
    }
}

/// `max(lo, min(hi, z))` as neat-python writes its clamps.
#[inline]
fn py_clamp(lo: f64, hi: f64, z: f64) -> f64 {
    py_max(lo, py_min(hi, z))
}

/// SELU's λ, as written in neat-python.
const SELU_LAMBDA: f64 = 1.050_700_987_355_480_5;
/// SELU's α, as written in neat-python.
const SELU_ALPHA: f64 = 1.673_263_242_354_377_3;
/// Slope of `lelu` for negative arguments.
const LELU_LEAK: f64 = 0.005;
/// Beyond this magnitude the paper's `neg_sin` evaluates `-sin(NEG_SIN_GUARD)` instead.
const NEG_SIN_GUARD: f64 = 1.137_771_610_352_3e307;
/// Beyond this magnitude the paper's `neg_square` returns `-z` instead of `-z²`.
const NEG_SQUARE_GUARD: f64 = 5e20;
/// `cos` and `tan` clamp their steepened argument `5z` to ±this, as neat-python's `sin` does.
const PERIODIC_ARG_BOUND: f64 = 60.0;
/// `tan` clamps its output to ±this (module docs: why 60).
const TAN_OUTPUT_BOUND: f64 = 60.0;

/// A node activation function. The names (serde and [`Activation::name`]) are neat-python's.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Activation {
    /// `1/(1+exp(-clamp(5z, ±60)))`.
    Sigmoid,
    /// `tanh(clamp(2.5z, ±60))`.
    Tanh,
    /// `sin(clamp(5z, ±60))`.
    Sin,
    /// `exp(-5·clamp(z, ±3.4)²)`.
    Gauss,
    /// `max(z, 0)`.
    Relu,
    /// `z` for `z > 0`, else `exp(z) − 1`.
    Elu,
    /// `z` for `z > 0`, else `0.005·z`.
    Lelu,
    /// `λz` for `z > 0`, else `λα(exp(z) − 1)`.
    Selu,
    /// `0.2·ln(1 + exp(clamp(5z, ±60)))`.
    Softplus,
    /// `z`.
    Identity,
    /// `clamp(z, ±1)`.
    Clamped,
    /// `1/z`, and 0 for `z == 0` (where Python raises and neat-python returns 0).
    Inv,
    /// `ln(max(z, 1e-7))`.
    Log,
    /// `exp(clamp(z, ±60))`.
    Exp,
    /// `|z|`.
    Abs,
    /// `max(0, 1 − |z|)`.
    Hat,
    /// `z²`.
    Square,
    /// `z³`.
    Cube,
    /// Paper: `-sin(z)`, unscaled, with a guard for huge `|z|`.
    NegSin,
    /// Paper: `-|z|`.
    NegAbs,
    /// Paper: `-z²`, or `-z` when `|z| > 5e20`.
    NegSquare,
    /// Paper: `sqrt(|z|)`.
    SqrtAbs,
    /// Paper: `-sqrt(|z|)`.
    NegSqrtAbs,
    /// bha (the paper's future work): `cos(clamp(5z, ±60))`, `sin`'s scale and clamp.
    Cos,
    /// bha (the paper's future work): `clamp(tan(clamp(5z, ±60)), ±60)`. The input clamp maps
    /// non-finite inputs to finite arguments; the output clamp bounds the poles, where `tan` of a
    /// double reaches about 10¹⁶ with libm-dependent digits (module docs).
    Tan,
}

impl Activation {
    /// The 23 functions of neat-python and the paper, in the order of the paper's
    /// `activation_options` (which is this list). [`Activation::PERIODIC`] holds the two more.
    pub const ALL: [Activation; 23] = [
        Activation::Sin,
        Activation::NegSin,
        Activation::Abs,
        Activation::NegAbs,
        Activation::Square,
        Activation::NegSquare,
        Activation::SqrtAbs,
        Activation::NegSqrtAbs,
        Activation::Sigmoid,
        Activation::Clamped,
        Activation::Cube,
        Activation::Exp,
        Activation::Gauss,
        Activation::Hat,
        Activation::Identity,
        Activation::Inv,
        Activation::Log,
        Activation::Relu,
        Activation::Selu,
        Activation::Elu,
        Activation::Lelu,
        Activation::Tanh,
        Activation::Softplus,
    ];

    /// The periodic functions the paper names as future work, beyond neat-python's set: `cos`
    /// and `tan`. Not in [`Activation::ALL`], so the paper's configuration is unchanged.
    pub const PERIODIC: [Activation; 2] = [Activation::Cos, Activation::Tan];

    /// Every function bha knows: [`Activation::ALL`] then [`Activation::PERIODIC`].
    pub fn every() -> impl Iterator<Item = Activation> {
        Activation::ALL.into_iter().chain(Activation::PERIODIC)
    }

    /// Evaluates the function at `z`.
    #[inline(always)]
    pub fn apply(self, z: f64) -> f64 {
        match self {
            Activation::Sigmoid => 1.0 / (1.0 + (-py_clamp(-60.0, 60.0, 5.0 * z)).exp()),
            Activation::Tanh => py_clamp(-60.0, 60.0, 2.5 * z).tanh(),
            Activation::Sin => py_clamp(-60.0, 60.0, 5.0 * z).sin(),
            Activation::Gauss => {
                let z = py_clamp(-3.4, 3.4, z);
                (-5.0 * (z * z)).exp()
            }
            Activation::Relu => {
                if z > 0.0 {
                    z
                } else {
                    0.0
                }
            }
            Activation::Elu => {
                if z > 0.0 {
                    z
                } else {
                    z.exp() - 1.0
                }
            }
            Activation::Lelu => {
                if z > 0.0 {
                    z
                } else {
                    LELU_LEAK * z
                }
            }
            Activation::Selu => {
                if z > 0.0 {
                    SELU_LAMBDA * z
                } else {
                    SELU_LAMBDA * SELU_ALPHA * (z.exp() - 1.0)
                }
            }
            Activation::Softplus => 0.2 * (1.0 + py_clamp(-60.0, 60.0, 5.0 * z).exp()).ln(),
            Activation::Identity => z,
            Activation::Clamped => py_clamp(-1.0, 1.0, z),
            Activation::Inv => {
                if z == 0.0 {
                    0.0
                } else {
                    1.0 / z
                }
            }
            Activation::Log => py_max(1e-7, z).ln(),
            Activation::Exp => py_clamp(-60.0, 60.0, z).exp(),
            Activation::Abs => z.abs(),
            Activation::Hat => py_max(0.0, 1.0 - z.abs()),
            Activation::Square => z * z,
            // Python's `z ** 3` is C `pow(z, 3.0)`: one rounding, unlike `z * z * z`.
            Activation::Cube => z.powf(3.0),
            Activation::NegSin => {
                if z.abs() > NEG_SIN_GUARD {
                    -NEG_SIN_GUARD.sin()
                } else {
                    -z.sin()
                }
            }
            Activation::NegAbs => -z.abs(),
            Activation::NegSquare => {
                if z.abs() > NEG_SQUARE_GUARD {
                    -z
                } else {
                    -(z * z)
                }
            }
            Activation::SqrtAbs => z.abs().sqrt(),
            Activation::NegSqrtAbs => -z.abs().sqrt(),
            Activation::Cos => py_clamp(-PERIODIC_ARG_BOUND, PERIODIC_ARG_BOUND, 5.0 * z).cos(),
            Activation::Tan => py_clamp(
                -TAN_OUTPUT_BOUND,
                TAN_OUTPUT_BOUND,
                py_clamp(-PERIODIC_ARG_BOUND, PERIODIC_ARG_BOUND, 5.0 * z).tan(),
            ),
        }
    }

    /// `out[i] = self.apply(bias + response · sums[i])` for every `i` (the lengths must match):
    /// the dispatch on the function is made once, so each arm is a plain loop over the queries.
    pub fn apply_affine(self, bias: f64, response: f64, sums: &[f64], out: &mut [f64]) {
        assert_eq!(sums.len(), out.len(), "one output per sum");
        macro_rules! each {
            ($($f:ident)*) => {
                match self {
                    $(Activation::$f => {
                        for (o, &s) in out.iter_mut().zip(sums) {
                            *o = Activation::$f.apply(bias + response * s);
                        }
                    })*
                }
            };
        }
        each!(
            Sigmoid Tanh Sin Gauss Relu Elu Lelu Selu Softplus Identity Clamped Inv Log Exp Abs
            Hat Square Cube NegSin NegAbs NegSquare SqrtAbs NegSqrtAbs Cos Tan
        );
    }

    /// neat-python's name of the function.
    pub fn name(self) -> &'static str {
        match self {
            Activation::Sigmoid => "sigmoid",
            Activation::Tanh => "tanh",
            Activation::Sin => "sin",
            Activation::Gauss => "gauss",
            Activation::Relu => "relu",
            Activation::Elu => "elu",
            Activation::Lelu => "lelu",
            Activation::Selu => "selu",
            Activation::Softplus => "softplus",
            Activation::Identity => "identity",
            Activation::Clamped => "clamped",
            Activation::Inv => "inv",
            Activation::Log => "log",
            Activation::Exp => "exp",
            Activation::Abs => "abs",
            Activation::Hat => "hat",
            Activation::Square => "square",
            Activation::Cube => "cube",
            Activation::NegSin => "neg_sin",
            Activation::NegAbs => "neg_abs",
            Activation::NegSquare => "neg_square",
            Activation::SqrtAbs => "sqrt_abs",
            Activation::NegSqrtAbs => "neg_sqrt_abs",
            Activation::Cos => "cos",
            Activation::Tan => "tan",
        }
    }

    /// The function called `name` in neat-python (or the paper's custom set, or `cos`, `tan`).
    pub fn from_name(name: &str) -> Option<Activation> {
        Activation::every().find(|a| a.name() == name)
    }
}

impl std::fmt::Display for Activation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// How a node combines its weighted inputs. The paper only uses `sum`; the others are
/// neat-python's built-ins. Over no inputs every aggregation gives 0 (neat-python 2.x; 0.93
/// raises for all but `sum` and `product`, and `product` gives 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Aggregation {
    /// Sum, in connection order.
    Sum,
    /// Product, in connection order (1 over no inputs, as in Python's `reduce(mul, x, 1.0)`).
    Product,
    /// Largest input.
    Max,
    /// Smallest input.
    Min,
    /// The input of largest magnitude (the first one on ties).
    MaxAbs,
    /// Median (mean of the middle two for an even count).
    Median,
    /// Arithmetic mean.
    Mean,
}

impl Aggregation {
    /// All aggregations.
    pub const ALL: [Aggregation; 7] = [
        Aggregation::Sum,
        Aggregation::Product,
        Aggregation::Max,
        Aggregation::Min,
        Aggregation::MaxAbs,
        Aggregation::Median,
        Aggregation::Mean,
    ];

    /// neat-python's name.
    pub fn name(self) -> &'static str {
        match self {
            Aggregation::Sum => "sum",
            Aggregation::Product => "product",
            Aggregation::Max => "max",
            Aggregation::Min => "min",
            Aggregation::MaxAbs => "maxabs",
            Aggregation::Median => "median",
            Aggregation::Mean => "mean",
        }
    }

    /// The aggregation called `name`.
    pub fn from_name(name: &str) -> Option<Aggregation> {
        Aggregation::ALL.into_iter().find(|a| a.name() == name)
    }

    /// Aggregates `values` (already multiplied by their weights). `scratch` is reused by
    /// `median` so the hot loop does not allocate.
    pub fn apply(self, values: impl Iterator<Item = f64>, scratch: &mut Vec<f64>) -> f64 {
        match self {
            Aggregation::Sum => values.fold(0.0, |acc, v| acc + v),
            Aggregation::Product => values.fold(1.0, |acc, v| acc * v),
            Aggregation::Max => values.reduce(py_max).unwrap_or(0.0),
            Aggregation::Min => values.reduce(py_min).unwrap_or(0.0),
            Aggregation::MaxAbs => values
                .reduce(|best, v| if v.abs() > best.abs() { v } else { best })
                .unwrap_or(0.0),
            Aggregation::Mean => {
                let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
                if n == 0 {
                    0.0
                } else {
                    sum / n as f64
                }
            }
            Aggregation::Median => {
                scratch.clear();
                scratch.extend(values);
                if scratch.is_empty() {
                    return 0.0;
                }
                scratch.sort_by(f64::total_cmp);
                let n = scratch.len();
                if n % 2 == 1 {
                    scratch[n / 2]
                } else {
                    (scratch[n / 2 - 1] + scratch[n / 2]) / 2.0
                }
            }
        }
    }
}

impl std::fmt::Display for Aggregation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn close(a: f64, b: f64) {
        assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{a} != {b}");
    }

    #[test]
    fn every_name_round_trips_and_there_are_23() {
        assert_eq!(Activation::ALL.len(), 23);
        for a in Activation::ALL {
            assert_eq!(Activation::from_name(a.name()), Some(a));
        }
        assert_eq!(Activation::from_name("sine"), None);
    }

    #[test]
    fn sigmoid_is_steepened_and_clamped() {
        assert_eq!(Activation::Sigmoid.apply(0.0), 0.5);
        close(
            Activation::Sigmoid.apply(0.2),
            1.0 / (1.0 + (-1.0f64).exp()),
        );
        // 5·100 is clamped to 60.
        close(
            Activation::Sigmoid.apply(100.0),
            1.0 / (1.0 + (-60.0f64).exp()),
        );
        close(
            Activation::Sigmoid.apply(-100.0),
            1.0 / (1.0 + 60.0f64.exp()),
        );
        // Python: min(60.0, nan) is 60.0.
        close(
            Activation::Sigmoid.apply(f64::NAN),
            1.0 / (1.0 + (-60.0f64).exp()),
        );
    }

    #[test]
    fn tanh_sin_softplus_scale_their_argument() {
        close(Activation::Tanh.apply(0.4), 1.0f64.tanh());
        close(Activation::Tanh.apply(-1000.0), -1.0);
        close(Activation::Sin.apply(PI / 10.0), 1.0);
        close(Activation::Sin.apply(20.0), 60.0f64.sin());
        close(Activation::Softplus.apply(0.0), 0.2 * 2.0f64.ln());
        close(
            Activation::Softplus.apply(100.0),
            0.2 * (1.0 + 60.0f64.exp()).ln(),
        );
    }

    #[test]
    fn neg_sin_is_not_scaled() {
        close(Activation::NegSin.apply(PI / 2.0), -1.0);
        close(Activation::NegSin.apply(1.0), -(1.0f64.sin()));
        close(Activation::NegSin.apply(f64::MAX), -(NEG_SIN_GUARD.sin()));
    }

    #[test]
    fn gauss_uses_five_z_squared_with_clamp() {
        assert_eq!(Activation::Gauss.apply(0.0), 1.0);
        close(Activation::Gauss.apply(1.0), (-5.0f64).exp());
        close(Activation::Gauss.apply(-10.0), (-5.0 * 3.4 * 3.4f64).exp());
    }

    #[test]
    fn rectifiers() {
        assert_eq!(Activation::Relu.apply(2.5), 2.5);
        assert_eq!(Activation::Relu.apply(-2.5), 0.0);
        assert_eq!(Activation::Elu.apply(3.0), 3.0);
        close(Activation::Elu.apply(-1.0), (-1.0f64).exp() - 1.0);
        assert_eq!(Activation::Lelu.apply(4.0), 4.0);
        close(Activation::Lelu.apply(-2.0), -0.01);
        close(Activation::Selu.apply(2.0), 2.101_401_974_710_961);
        close(
            Activation::Selu.apply(-1.0),
            1.050_700_987_355_480_5 * 1.673_263_242_354_377_3 * ((-1.0f64).exp() - 1.0),
        );
    }

    #[test]
    fn identity_clamped_inv_log_exp() {
        assert_eq!(Activation::Identity.apply(-7.25), -7.25);
        assert_eq!(Activation::Clamped.apply(3.0), 1.0);
        assert_eq!(Activation::Clamped.apply(-3.0), -1.0);
        assert_eq!(Activation::Clamped.apply(0.3), 0.3);
        assert_eq!(Activation::Inv.apply(4.0), 0.25);
        assert_eq!(Activation::Inv.apply(0.0), 0.0);
        assert_eq!(Activation::Inv.apply(-0.0), 0.0);
        assert_eq!(Activation::Inv.apply(5e-324), f64::INFINITY);
        close(Activation::Log.apply(std::f64::consts::E), 1.0);
        close(Activation::Log.apply(-3.0), 1e-7f64.ln());
        close(Activation::Log.apply(f64::NAN), 1e-7f64.ln());
        close(Activation::Exp.apply(1.0), std::f64::consts::E);
        close(Activation::Exp.apply(100.0), 60.0f64.exp());
        close(Activation::Exp.apply(-100.0), (-60.0f64).exp());
    }

    #[test]
    fn abs_hat_powers() {
        assert_eq!(Activation::Abs.apply(-2.0), 2.0);
        assert_eq!(Activation::Hat.apply(0.25), 0.75);
        assert_eq!(Activation::Hat.apply(-3.0), 0.0);
        assert_eq!(Activation::Square.apply(-3.0), 9.0);
        assert_eq!(Activation::Cube.apply(-2.0), -8.0);
        assert_eq!(Activation::Square.apply(1e200), f64::INFINITY);
        assert_eq!(Activation::Cube.apply(-1e200), f64::NEG_INFINITY);
    }

    #[test]
    fn paper_custom_functions() {
        assert_eq!(Activation::NegAbs.apply(3.0), -3.0);
        assert_eq!(Activation::NegSquare.apply(3.0), -9.0);
        assert_eq!(Activation::NegSquare.apply(1e21), -1e21);
        assert_eq!(Activation::NegSquare.apply(-1e21), 1e21);
        assert_eq!(Activation::SqrtAbs.apply(-16.0), 4.0);
        assert_eq!(Activation::NegSqrtAbs.apply(9.0), -3.0);
    }

    #[test]
    fn aggregations() {
        let mut scratch = Vec::new();
        let v = [3.0, -5.0, 1.0, 2.0];
        let agg = |a: Aggregation, s: &mut Vec<f64>| a.apply(v.iter().copied(), s);
        assert_eq!(agg(Aggregation::Sum, &mut scratch), 1.0);
        assert_eq!(agg(Aggregation::Product, &mut scratch), -30.0);
        assert_eq!(agg(Aggregation::Max, &mut scratch), 3.0);
        assert_eq!(agg(Aggregation::Min, &mut scratch), -5.0);
        assert_eq!(agg(Aggregation::MaxAbs, &mut scratch), -5.0);
        assert_eq!(agg(Aggregation::Median, &mut scratch), 1.5);
        assert_eq!(agg(Aggregation::Mean, &mut scratch), 0.25);
        for a in Aggregation::ALL {
            assert_eq!(Aggregation::from_name(a.name()), Some(a));
            let empty = a.apply(std::iter::empty(), &mut scratch);
            assert_eq!(empty, if a == Aggregation::Product { 1.0 } else { 0.0 });
        }
    }
}
