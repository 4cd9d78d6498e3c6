//! The value types of NEAT config keys: how each is read from text (neat-python's spelling),
//! written back, and described in the key table. A new key of one of these types needs nothing
//! here; a new type needs one [`KeyValue`] impl.

use super::*;
use crate::activation::Aggregation;

/// A written value: the INI and TOML writers spell each kind their own way.
pub(crate) enum Value {
    Int(u64),
    Float(f64),
    Bool(bool),
    Str(String),
}

impl Value {
    /// neat-python's spelling (`True`, bare words).
    pub(crate) fn ini(&self) -> String {
        match self {
            Value::Int(i) => i.to_string(),
            Value::Float(f) => format!("{f:?}"),
            Value::Bool(true) => "True".into(),
            Value::Bool(false) => "False".into(),
            Value::Str(s) => s.clone(),
        }
    }

    /// TOML's spelling (`true`, quoted strings).
    pub(crate) fn toml(&self) -> String {
        match self {
            Value::Int(i) => i.to_string(),
            Value::Float(f) => format!("{f:?}"),
            Value::Bool(b) => b.to_string(),
            Value::Str(s) => format!("{s:?}"),
        }
    }
}

/// A type a config key can hold.
pub(crate) trait KeyValue: Sized {
    /// What the text looks like, for the key table.
    fn form() -> String;
    /// Two texts of distinct valid values (the round-trip test writes each key with one).
    fn samples() -> [String; 2];
    /// Reads the text of a value; the problem, if any, without the key (the caller adds it).
    fn parse(text: &str) -> Result<Self, String>;
    /// The value to write.
    fn value(&self) -> Value;
}

/// Implements [`KeyValue`] for an enum spelled as one word per variant.
macro_rules! word_enum {
    ($ty:ty, $what:literal, $case:ident, $($variant:path => $word:literal $(| $alias:literal)*),+ $(,)?) => {
        impl KeyValue for $ty {
            fn form() -> String {
                $what.into()
            }
            fn samples() -> [String; 2] {
                let words = [$($word),+];
                [words[0].into(), words[1].into()]
            }
            fn parse(text: &str) -> Result<Self, String> {
                match word_case!($case, text.trim()).as_str() {
                    $($word $(| $alias)* => Ok($variant),)+
                    _ => Err(format!("{text:?} is not {}", $what)),
                }
            }
            fn value(&self) -> Value {
                Value::Str(match self { $($variant => $word,)+ }.into())
            }
        }
    };
}

/// The text a word enum matches: lowercased (neat-python reads these case-insensitively) or as
/// written (the fitness functions, which neat-python looks up by exact name).
macro_rules! word_case {
    (any_case, $text:expr) => {
        $text.to_lowercase()
    };
    (exact, $text:expr) => {
        $text.to_string()
    };
}

word_enum!(BoolDefault, "True, False or random", any_case,
    BoolDefault::True => "true" | "1" | "on" | "yes",
    BoolDefault::False => "false" | "0" | "off" | "no",
    BoolDefault::Random => "random" | "none");
word_enum!(StructuralMutationSurer, "True, False or default", any_case,
    StructuralMutationSurer::Default => "default",
    StructuralMutationSurer::True => "true" | "1" | "yes" | "on",
    StructuralMutationSurer::False => "false" | "0" | "no" | "off");
word_enum!(FitnessCriterion, "max, min or mean", exact,
    FitnessCriterion::Max => "max",
    FitnessCriterion::Min => "min",
    FitnessCriterion::Mean => "mean");
word_enum!(SpeciesFitnessFunction, "max, min, mean or median", exact,
    SpeciesFitnessFunction::Max => "max",
    SpeciesFitnessFunction::Min => "min",
    SpeciesFitnessFunction::Mean => "mean",
    SpeciesFitnessFunction::Median => "median");

fn parse_f64(text: &str) -> Result<f64, String> {
    let v: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("{text:?} is not a number"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("{text:?} is not a finite number"))
    }
}

impl KeyValue for f64 {
    fn form() -> String {
        "number".into()
    }
    fn samples() -> [String; 2] {
        // Both lie in (0, 1], so they pass every rule a number key has.
        ["0.3141592653589793".into(), "0.2718281828459045".into()]
    }
    fn parse(text: &str) -> Result<Self, String> {
        parse_f64(text)
    }
    fn value(&self) -> Value {
        Value::Float(*self)
    }
}

/// Implements [`KeyValue`] for an unsigned integer type.
macro_rules! unsigned {
    ($($ty:ty),+) => {$(
        impl KeyValue for $ty {
            fn form() -> String {
                "integer ≥ 0".into()
            }
            fn samples() -> [String; 2] {
                ["7".into(), "3".into()]
            }
            fn parse(text: &str) -> Result<Self, String> {
                text.trim()
                    .parse()
                    .map_err(|_| format!("{text:?} is not a non-negative integer"))
            }
            fn value(&self) -> Value {
                Value::Int(*self as u64)
            }
        }
    )+};
}

unsigned!(usize, u32);

impl KeyValue for bool {
    fn form() -> String {
        "True or False".into()
    }
    fn samples() -> [String; 2] {
        ["True".into(), "False".into()]
    }
    fn parse(text: &str) -> Result<Self, String> {
        match text.trim().to_lowercase().as_str() {
            "true" | "1" | "yes" | "on" => Ok(true),
            "false" | "0" | "no" | "off" => Ok(false),
            _ => Err(format!("{text:?} is not True or False")),
        }
    }
    fn value(&self) -> Value {
        Value::Bool(*self)
    }
}

impl KeyValue for InitType {
    fn form() -> String {
        "gaussian (or normal) or uniform".into()
    }
    fn samples() -> [String; 2] {
        ["gaussian".into(), "uniform".into()]
    }
    fn parse(text: &str) -> Result<Self, String> {
        let t = text.trim().to_lowercase();
        if t.contains("gauss") || t.contains("normal") {
            Ok(InitType::Gaussian)
        } else if t.contains("uniform") {
            Ok(InitType::Uniform)
        } else {
            Err(format!("{text:?} is not gaussian, normal or uniform"))
        }
    }
    fn value(&self) -> Value {
        Value::Str(
            match self {
                InitType::Gaussian => "gaussian",
                InitType::Uniform => "uniform",
            }
            .into(),
        )
    }
}

impl KeyValue for InitialConnection {
    fn form() -> String {
        "unconnected, fs_neat_nohidden, fs_neat_hidden, full_nodirect, full_direct, \
         partial_nodirect F or partial_direct F"
            .into()
    }
    fn samples() -> [String; 2] {
        [
            "full_direct".into(),
            "partial_direct 0.3141592653589793".into(),
        ]
    }
    fn parse(text: &str) -> Result<Self, String> {
        let words: Vec<&str> = text.split_whitespace().collect();
        let fraction = |w: Option<&&str>| -> Result<f64, String> {
            let w = w.ok_or_else(|| format!("{text:?} needs a connection fraction"))?;
            parse_f64(w)
        };
        let ic = match words.first().copied() {
            Some("unconnected") => InitialConnection::Unconnected,
            Some("fs_neat_nohidden" | "fs_neat") => InitialConnection::FsNeatNoHidden,
            Some("fs_neat_hidden") => InitialConnection::FsNeatHidden,
            Some("full_nodirect" | "full") => InitialConnection::FullNoDirect,
            Some("full_direct") => InitialConnection::FullDirect,
            Some("partial_nodirect" | "partial") => {
                InitialConnection::PartialNoDirect(fraction(words.get(1))?)
            }
            Some("partial_direct") => InitialConnection::PartialDirect(fraction(words.get(1))?),
            _ => return Err(format!("unknown initial_connection {text:?}")),
        };
        let expected = if ic.fraction().is_some() { 2 } else { 1 };
        if words.len() != expected {
            return Err(format!("unexpected extra words in {text:?}"));
        }
        Ok(ic)
    }
    fn value(&self) -> Value {
        Value::Str(match self {
            InitialConnection::Unconnected => "unconnected".into(),
            InitialConnection::FsNeatNoHidden => "fs_neat_nohidden".into(),
            InitialConnection::FsNeatHidden => "fs_neat_hidden".into(),
            InitialConnection::FullNoDirect => "full_nodirect".into(),
            InitialConnection::FullDirect => "full_direct".into(),
            InitialConnection::PartialNoDirect(p) => format!("partial_nodirect {p}"),
            InitialConnection::PartialDirect(p) => format!("partial_direct {p}"),
        })
    }
}

impl InitialConnection {
    /// The fraction of a partial connection scheme.
    pub(crate) fn fraction(&self) -> Option<f64> {
        match *self {
            InitialConnection::PartialNoDirect(p) | InitialConnection::PartialDirect(p) => Some(p),
            _ => None,
        }
    }
}

/// A named function a choice attribute draws from (activation, aggregation).
pub(crate) trait Choice: Copy {
    /// What the names are, for the key table ("activation function").
    const WHAT: &'static str;
    /// Two valid names.
    const SAMPLES: [&'static str; 2];
    fn from_name(name: &str) -> Option<Self>;
    fn name(self) -> &'static str;
}

impl Choice for Activation {
    const WHAT: &'static str = "activation function";
    const SAMPLES: [&'static str; 2] = ["sigmoid", "tanh"];
    fn from_name(name: &str) -> Option<Self> {
        Activation::from_name(name)
    }
    fn name(self) -> &'static str {
        Activation::name(self)
    }
}

impl Choice for Aggregation {
    const WHAT: &'static str = "aggregation function";
    const SAMPLES: [&'static str; 2] = ["sum", "max"];
    fn from_name(name: &str) -> Option<Self> {
        Aggregation::from_name(name)
    }
    fn name(self) -> &'static str {
        Aggregation::name(self)
    }
}

fn one_choice<T: Choice>(name: &str) -> Result<T, String> {
    T::from_name(name).ok_or_else(|| format!("unknown {} {name:?}", T::WHAT))
}

/// A choice attribute's default: a name, or `random` (or `none`) for a uniform draw.
impl<T: Choice> KeyValue for Option<T> {
    fn form() -> String {
        format!("{} name, or random", T::WHAT)
    }
    fn samples() -> [String; 2] {
        ["random".into(), T::SAMPLES[0].into()]
    }
    fn parse(text: &str) -> Result<Self, String> {
        match text.trim().to_lowercase().as_str() {
            "random" | "none" => Ok(None),
            _ => one_choice(text.trim()).map(Some),
        }
    }
    fn value(&self) -> Value {
        Value::Str(self.map_or("random", T::name).into())
    }
}

/// A choice attribute's options: space-separated names (in TOML also an array of names).
impl<T: Choice> KeyValue for Vec<T> {
    fn form() -> String {
        format!("{} names, space-separated", T::WHAT)
    }
    fn samples() -> [String; 2] {
        [T::SAMPLES[0].into(), T::SAMPLES.join(" ")]
    }
    fn parse(text: &str) -> Result<Self, String> {
        let words: Vec<&str> = text.split_whitespace().collect();
        if words.is_empty() {
            return Err("needs at least one option".into());
        }
        words.into_iter().map(one_choice).collect()
    }
    fn value(&self) -> Value {
        Value::Str(self.iter().map(|&t| t.name()).collect::<Vec<_>>().join(" "))
    }
}
