//! The machinery behind the one key table (`table.rs`): the [`config_structs!`] macro that turns
//! each declared key (section, name, type, default, rule, paper value, doc) into the struct field
//! and its part of the reader, the validator, the writers and the Markdown key table. Every
//! error names `[Section] key`.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::rule::Rule;
use super::values::{KeyValue, Value};
use super::NeatConfig;
use crate::error::EvoError;

/// Raw sections: section name → key (lower case) → value text.
pub(crate) type Sections = BTreeMap<String, BTreeMap<String, String>>;

pub(crate) const NEAT: &str = "NEAT";
pub(crate) const GENOME: &str = "DefaultGenome";
pub(crate) const SPECIES: &str = "DefaultSpeciesSet";
pub(crate) const STAGNATION: &str = "DefaultStagnation";
pub(crate) const REPRODUCTION: &str = "DefaultReproduction";
/// The sections, in the order they are written.
const SECTIONS: [&str; 5] = [NEAT, GENOME, SPECIES, STAGNATION, REPRODUCTION];

pub(crate) fn err(section: &str, key: &str, problem: impl Into<String>) -> EvoError {
    EvoError::Config {
        field: format!("[{section}] {key}"),
        problem: problem.into(),
    }
}

/// Where a group of keys lives: its section, the prefix of its key names (`bias_` for the bias
/// attribute) and the words its key docs start with.
pub(crate) struct At {
    pub(crate) section: &'static str,
    prefix: String,
    doc: String,
}

impl At {
    /// The top of a section.
    pub(crate) fn section(section: &'static str) -> At {
        At {
            section,
            prefix: String::new(),
            doc: String::new(),
        }
    }

    /// The keys of the attribute `name` (`name_...`) in the same section.
    pub(crate) fn prefixed(&self, name: &str, doc: &str) -> At {
        At {
            section: self.section,
            prefix: format!("{}{name}_", self.prefix),
            doc: format!("{}{} ", self.doc, doc.trim()),
        }
    }

    /// The full name of the key `name`.
    pub(crate) fn key(&self, name: &str) -> String {
        format!("{}{name}", self.prefix)
    }
}

/// The raw sections of a file, consumed key by key so leftovers can be reported as unknown.
pub(crate) struct Reader(Sections);

impl Reader {
    /// The value of the key `name` at `at`: parsed, else `default`, else an error.
    pub(crate) fn take<T: KeyValue>(
        &mut self,
        at: &At,
        name: &str,
        default: Option<T>,
    ) -> Result<T, EvoError> {
        let key = at.key(name);
        match self.0.get_mut(at.section).and_then(|s| s.remove(&key)) {
            Some(text) => T::parse(&text).map_err(|p| err(at.section, &key, p)),
            None => default.ok_or_else(|| err(at.section, &key, "missing (required)")),
        }
    }
}

/// The written keys, section by section in table order.
#[derive(Default)]
pub(crate) struct Writer(Vec<(&'static str, Vec<(String, Value)>)>);

impl Writer {
    pub(crate) fn put(&mut self, at: &At, name: &str, value: Value) {
        let key = at.key(name);
        match self.0.iter_mut().find(|(s, _)| *s == at.section) {
            Some((_, items)) => items.push((key, value)),
            None => self.0.push((at.section, vec![(key, value)])),
        }
    }

    fn text(self, spell: impl Fn(&Value) -> String) -> String {
        let mut out = String::new();
        for section in SECTIONS {
            let Some((_, items)) = self.0.iter().find(|(s, _)| *s == section) else {
                continue;
            };
            let _ = writeln!(out, "[{section}]");
            for (key, value) in items {
                let _ = writeln!(out, "{key} = {}", spell(value));
            }
            out.push('\n');
        }
        out
    }
}

/// One declared key, as the key table describes it.
pub(crate) struct KeyDoc {
    pub(crate) section: &'static str,
    pub(crate) key: String,
    pub(crate) form: String,
    /// neat-python's default when omitted, INI-spelled; `None` when the key is required.
    pub(crate) default: Option<String>,
    pub(crate) rule: &'static str,
    /// The rule's out-of-range text and two valid texts, for the key tests.
    #[cfg_attr(not(test), allow(dead_code))]
    pub(crate) bad: Option<&'static str>,
    #[cfg_attr(not(test), allow(dead_code))]
    pub(crate) samples: [String; 2],
    pub(crate) doc: String,
}

impl KeyDoc {
    pub(crate) fn new<T: KeyValue>(
        at: &At,
        name: &str,
        default: Option<T>,
        rule: Rule<T>,
        doc: &str,
    ) -> KeyDoc {
        let doc = format!("{}{}", at.doc, doc.trim());
        KeyDoc {
            section: at.section,
            key: at.key(name),
            form: T::form(),
            default: default.map(|d| d.value().ini()),
            rule: rule.doc,
            bad: rule.bad,
            samples: T::samples(),
            doc: doc.split_whitespace().collect::<Vec<_>>().join(" "),
        }
    }
}

/// A struct of the table: its keys read, validated, written and described in declaration order.
pub(crate) trait Group: Sized {
    fn read(r: &mut Reader, at: &At) -> Result<Self, EvoError>;
    fn validate(&self, at: &At) -> Result<(), EvoError>;
    fn write(&self, w: &mut Writer, at: &At);
    fn describe(at: &At, out: &mut Vec<KeyDoc>);
}

/// Applies a key's rule, naming the key in the error.
pub(crate) fn check<T>(at: &At, name: &str, value: &T, rule: Rule<T>) -> Result<(), EvoError> {
    (rule.test)(value).map_err(|p| err(at.section, &at.key(name), p))
}

/// Declares the config structs of the key table. Each field is one of
/// * `name: Type = paper => key(required | default(value), rule)`: the key `name` (prefixed by
///   the enclosing attribute's name) of the enclosing section;
/// * `name: Group = paper => section(SECTION)`: a struct whose keys live in `[SECTION]`;
/// * `name: Group = paper => attribute()`: a struct whose keys are `name_<its key>`.
///
/// `= paper` is the value of `NeatConfig::paper()`; a struct marked `: paper` must give it for
/// every field (it gets `paper_values()`), a struct without (an attribute used several times)
/// leaves it to each use. `, relate f` adds a check across the struct's keys.
macro_rules! config_structs {
    ($(
        $(#[$attr:meta])*
        pub struct $name:ident $(<$g:ident: $bound:path>)? $(: $preset:ident)? $(, relate $relate:path)? {
            $(
                $(#[doc = $doc:literal])*
                $field:ident: $ty:ty $(= $paper:expr)? => $kind:ident $opts:tt,
            )*
        }
    )*) => {$(
        $(#[$attr])*
        pub struct $name $(<$g>)? {
            $( $(#[doc = $doc])* pub $field: $ty, )*
        }

        impl $(<$g: $bound>)? $crate::config::keys::Group for $name $(<$g>)? {
            fn read(
                r: &mut $crate::config::keys::Reader,
                at: &$crate::config::keys::At,
            ) -> Result<Self, $crate::error::EvoError> {
                Ok($name {
                    $( $field: $crate::config::keys::field!(
                        read $kind $opts, r, at, stringify!($field), $ty, concat!($($doc),*)
                    ), )*
                })
            }

            fn validate(&self, at: &$crate::config::keys::At) -> Result<(), $crate::error::EvoError> {
                $( $crate::config::keys::field!(
                    validate $kind $opts, &self.$field, at, stringify!($field), $ty, concat!($($doc),*)
                ); )*
                $( $relate(self, at)?; )?
                Ok(())
            }

            fn write(&self, w: &mut $crate::config::keys::Writer, at: &$crate::config::keys::At) {
                $( $crate::config::keys::field!(
                    write $kind $opts, &self.$field, w, at, stringify!($field), $ty, concat!($($doc),*)
                ); )*
            }

            fn describe(
                at: &$crate::config::keys::At,
                out: &mut Vec<$crate::config::keys::KeyDoc>,
            ) {
                $( $crate::config::keys::field!(
                    describe $kind $opts, out, at, stringify!($field), $ty, concat!($($doc),*)
                ); )*
            }
        }

        $crate::config::keys::paper_values!($($preset)?; $name { $($field $(= $paper)?),* });
    )*};
}

/// One field's part of a [`Group`] method, by kind (see [`config_structs!`]).
macro_rules! field {
    (read key ($def:ident $(($v:expr))?, $rule:expr), $r:ident, $at:ident, $name:expr, $ty:ty, $doc:expr) => {
        $r.take::<$ty>($at, $name, $crate::config::keys::default!($def $(($v))?))?
    };
    (read section ($sec:expr), $r:ident, $at:ident, $name:expr, $ty:ty, $doc:expr) => {
        <$ty as $crate::config::keys::Group>::read($r, &$crate::config::keys::At::section($sec))?
    };
    (read attribute (), $r:ident, $at:ident, $name:expr, $ty:ty, $doc:expr) => {
        <$ty as $crate::config::keys::Group>::read($r, &$at.prefixed($name, $doc))?
    };
    (validate key ($def:ident $(($v:expr))?, $rule:expr), $value:expr, $at:ident, $name:expr, $ty:ty, $doc:expr) => {
        $crate::config::keys::check::<$ty>($at, $name, $value, $rule)?
    };
    (validate section ($sec:expr), $value:expr, $at:ident, $name:expr, $ty:ty, $doc:expr) => {
        $crate::config::keys::Group::validate($value, &$crate::config::keys::At::section($sec))?
    };
    (validate attribute (), $value:expr, $at:ident, $name:expr, $ty:ty, $doc:expr) => {
        $crate::config::keys::Group::validate($value, &$at.prefixed($name, $doc))?
    };
    (write key $opts:tt, $value:expr, $w:ident, $at:ident, $name:expr, $ty:ty, $doc:expr) => {
        $w.put($at, $name, $crate::config::values::KeyValue::value($value))
    };
    (write section ($sec:expr), $value:expr, $w:ident, $at:ident, $name:expr, $ty:ty, $doc:expr) => {
        $crate::config::keys::Group::write($value, $w, &$crate::config::keys::At::section($sec))
    };
    (write attribute (), $value:expr, $w:ident, $at:ident, $name:expr, $ty:ty, $doc:expr) => {
        $crate::config::keys::Group::write($value, $w, &$at.prefixed($name, $doc))
    };
    (describe key ($def:ident $(($v:expr))?, $rule:expr), $out:ident, $at:ident, $name:expr, $ty:ty, $doc:expr) => {
        $out.push($crate::config::keys::KeyDoc::new::<$ty>(
            $at, $name, $crate::config::keys::default!($def $(($v))?), $rule, $doc,
        ))
    };
    (describe section ($sec:expr), $out:ident, $at:ident, $name:expr, $ty:ty, $doc:expr) => {
        <$ty as $crate::config::keys::Group>::describe(&$crate::config::keys::At::section($sec), $out)
    };
    (describe attribute (), $out:ident, $at:ident, $name:expr, $ty:ty, $doc:expr) => {
        <$ty as $crate::config::keys::Group>::describe(&$at.prefixed($name, $doc), $out)
    };
}

/// A key's default: `required` (none) or `default(value)`.
macro_rules! default {
    (required) => {
        None
    };
    (default($v:expr)) => {
        Some($v)
    };
}

/// `paper_values()` for a struct marked `: paper`, from each field's `= paper`.
macro_rules! paper_values {
    (; $($ignored:tt)*) => {};
    (paper; $name:ident { $($field:ident = $paper:expr),* }) => {
        impl $name {
            /// The paper's values (`NeatConfig::paper()`), from the key table.
            pub(crate) fn paper_values() -> $name {
                $name { $($field: $paper),* }
            }
        }
    };
}

pub(crate) use {config_structs, default, field, paper_values};

/// Builds and validates a config from raw sections.
pub(crate) fn from_sections(raw: Sections) -> Result<NeatConfig, EvoError> {
    if let Some(name) = raw.keys().find(|n| !SECTIONS.contains(&n.as_str())) {
        return Err(EvoError::Config {
            field: format!("[{name}]"),
            problem: format!("unknown section (expected one of {})", SECTIONS.join(", ")),
        });
    }
    let mut reader = Reader(raw);
    let config = NeatConfig::read(&mut reader, &At::section(NEAT))?;
    for section in SECTIONS {
        if let Some(key) = reader.0.get(section).and_then(|s| s.keys().next()) {
            return Err(err(section, key, "unknown key"));
        }
    }
    config.validate()?;
    Ok(config)
}

/// Validates a typed config (every key's rule, then the checks across keys).
pub(crate) fn validate(c: &NeatConfig) -> Result<(), EvoError> {
    Group::validate(c, &At::section(NEAT))
}

fn written(c: &NeatConfig) -> Writer {
    let mut w = Writer::default();
    c.write(&mut w, &At::section(NEAT));
    w
}

/// Writes the config as TOML (the layout [`NeatConfig::from_toml`] reads).
pub(crate) fn to_toml(c: &NeatConfig) -> String {
    written(c).text(Value::toml)
}

/// Writes the config as a neat-python INI file.
pub(crate) fn to_ini(c: &NeatConfig) -> String {
    written(c).text(Value::ini)
}

/// Every declared key, in table order.
pub(crate) fn key_docs() -> Vec<KeyDoc> {
    let mut out = Vec::new();
    NeatConfig::describe(&At::section(NEAT), &mut out);
    out
}

/// The key table as Markdown (`docs/guide/neat-config-keys.md`).
pub(crate) fn markdown() -> String {
    let paper: Vec<(&'static str, String, String)> = written(&NeatConfig::paper())
        .0
        .into_iter()
        .flat_map(|(s, items)| items.into_iter().map(move |(k, v)| (s, k, v.ini())))
        .collect();
    let cell = |t: &str| t.replace('|', "\\|");
    let mut out = String::from(
        "# NEAT config keys\n\n\
         Every key a NEAT config file may hold, in neat-python's INI form or as TOML with the \
         same sections and keys. This page is generated from the key table \
         (`common/evo/src/config/table.rs`) by `bha_evo::config::keys_markdown()`; a test \
         (`cargo test -p bha-evo --test config_keys`) checks that it is current, and \
         `BHA_WRITE_KEYS_DOC=1` makes that test rewrite it.\n\n\
         *Default* is neat-python 0.93's value when the key is omitted (*required*: it must be \
         given). *Paper* is `NeatConfig::paper()`, the paper's settings (with \
         `feed_forward = True`). *Check* is what the validator requires beyond the value's \
         form; every error names `[Section] key`.\n",
    );
    for section in SECTIONS {
        let _ = write!(
            out,
            "\n## [{section}]\n\n| Key | Value | Default | Paper | Check | Meaning |\n\
             |---|---|---|---|---|---|\n"
        );
        for k in key_docs().iter().filter(|k| k.section == section) {
            let paper = paper
                .iter()
                .find(|(s, key, _)| *s == section && *key == k.key)
                .map_or("", |(_, _, v)| v.as_str());
            let _ = writeln!(
                out,
                "| `{}` | {} | {} | {} | {} | {} |",
                k.key,
                cell(&k.form),
                k.default
                    .as_deref()
                    .map_or("*required*".into(), |d| format!("`{}`", cell(d))),
                format_args!("`{}`", cell(paper)),
                cell(k.rule),
                cell(&k.doc),
            );
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper's config as INI text with the line of `key` in `section` set to `text`.
    fn ini_with(section: &str, key: &str, text: &str) -> String {
        let mut current = "";
        let mut found = false;
        let lines: Vec<String> = to_ini(&NeatConfig::paper())
            .lines()
            .map(|l| {
                if let Some(name) = l.strip_prefix('[').and_then(|r| r.strip_suffix(']')) {
                    current = SECTIONS.iter().find(|s| **s == name).copied().unwrap_or("");
                }
                if current == section && l.split('=').next().is_some_and(|k| k.trim() == key) {
                    found = true;
                    format!("{key} = {text}")
                } else {
                    l.to_owned()
                }
            })
            .collect();
        assert!(found, "[{section}] {key} is not written");
        lines.join("\n")
    }

    /// The written INI text of `key` in `section`.
    fn written_value(c: &NeatConfig, section: &str, key: &str) -> String {
        written(c)
            .0
            .into_iter()
            .find(|(s, _)| *s == section)
            .and_then(|(_, items)| items.into_iter().find(|(k, _)| k == key))
            .map(|(_, v)| v.ini())
            .unwrap_or_else(|| panic!("[{section}] {key} is not written"))
    }

    /// Bit-exact identity of two configs: serde_json writes each f64 in its shortest exact form.
    fn bits(c: &NeatConfig) -> String {
        serde_json::to_string(c).unwrap()
    }

    #[test]
    fn every_key_is_written_once_and_the_table_has_no_duplicates() {
        let docs = key_docs();
        let written: Vec<(&str, String)> = written(&NeatConfig::paper())
            .0
            .into_iter()
            .flat_map(|(s, items)| items.into_iter().map(move |(k, _)| (s, k)))
            .collect();
        let declared: Vec<(&str, String)> =
            docs.iter().map(|k| (k.section, k.key.clone())).collect();
        let mut sorted = declared.clone();
        sorted.sort();
        sorted.dedup();
        assert_eq!(sorted.len(), declared.len(), "a key is declared twice");
        let mut w = written.clone();
        w.sort();
        assert_eq!(w, sorted);
        assert_eq!(declared.len(), 59);
    }

    #[test]
    fn every_key_round_trips_bit_for_bit_through_both_formats() {
        let paper = NeatConfig::paper();
        for k in key_docs() {
            let before = written_value(&paper, k.section, &k.key);
            // A sample whose value differs from the paper's, so the key must reach its field.
            let sample = k
                .samples
                .iter()
                .find(|s| {
                    let c = from_sections(
                        super::super::ini::parse(&ini_with(k.section, &k.key, s)).unwrap(),
                    )
                    .unwrap_or_else(|e| panic!("[{}] {} = {s}: {e}", k.section, k.key));
                    written_value(&c, k.section, &k.key) != before
                })
                .unwrap_or_else(|| {
                    panic!(
                        "[{}] {}: no sample differs from the paper",
                        k.section, k.key
                    )
                });
            let c = NeatConfig::from_neat_python_ini(&ini_with(k.section, &k.key, sample)).unwrap();
            assert_ne!(c, paper, "[{}] {} reaches no field", k.section, k.key);
            let from_ini = NeatConfig::from_neat_python_ini(&to_ini(&c)).unwrap();
            let from_toml = NeatConfig::from_toml(&to_toml(&c)).unwrap();
            assert_eq!(
                bits(&from_ini),
                bits(&c),
                "[{}] {} via INI",
                k.section,
                k.key
            );
            assert_eq!(
                bits(&from_toml),
                bits(&c),
                "[{}] {} via TOML",
                k.section,
                k.key
            );
        }
    }

    #[test]
    fn every_keys_rule_and_form_reject_bad_values_naming_section_and_key() {
        let mut ruled = 0;
        for k in key_docs() {
            let field = format!("[{}] {}", k.section, k.key);
            let mut bad = vec!["§"];
            if let Some(b) = k.bad {
                bad.push(b);
                ruled += 1;
            }
            for text in bad {
                let e = NeatConfig::from_neat_python_ini(&ini_with(k.section, &k.key, text))
                    .map(|_| ())
                    .unwrap_err()
                    .to_string();
                assert!(e.contains(&field), "{field} = {text}: {e}");
            }
            // Omitting a key gives its default, or names it as required.
            let text = ini_with(k.section, &k.key, "").replace(&format!("\n{} = \n", k.key), "\n");
            match (NeatConfig::from_neat_python_ini(&text), &k.default) {
                (Err(e), None) => {
                    assert!(e.to_string().contains(&field) && e.to_string().contains("required"))
                }
                (Ok(c), Some(d)) => assert_eq!(&written_value(&c, k.section, &k.key), d, "{field}"),
                (r, d) => panic!("{field} omitted: {r:?}, default {d:?}"),
            }
        }
        assert_eq!(
            ruled, 42,
            "keys with a range rule (as many as the validator had lines)"
        );
    }

    #[test]
    fn typed_rules_reject_what_the_readers_cannot_produce() {
        let mut c = NeatConfig::paper();
        c.fitness_threshold = f64::NAN;
        assert!(validate(&c)
            .unwrap_err()
            .to_string()
            .contains("[NEAT] fitness_threshold"));
        let mut c = NeatConfig::paper();
        c.genome.weight.init_mean = f64::INFINITY;
        let e = validate(&c).unwrap_err().to_string();
        assert!(e.contains("[DefaultGenome] weight_init_mean"), "{e}");
        let mut c = NeatConfig::paper();
        c.genome.aggregation.options.clear();
        let e = validate(&c).unwrap_err().to_string();
        assert!(e.contains("[DefaultGenome] aggregation_options"), "{e}");
        let mut c = NeatConfig::paper();
        c.reproduction.min_species_size = 0;
        c.reproduction.elitism = 0;
        let e = validate(&c).unwrap_err().to_string();
        assert!(e.contains("[DefaultReproduction] min_species_size"), "{e}");
        c.reproduction.min_species_size = 51;
        let e = validate(&c).unwrap_err().to_string();
        assert!(e.contains("exceeds [NEAT] pop_size 50"), "{e}");
    }
}
