//! The one table of neat-python keys shared by the INI and TOML readers and writers: which
//! section holds which key, its type, its neat-python 0.93 default (or that it is required), and
//! the validation of the typed values. Every error names `[Section] key`.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::*;

/// Raw sections: section name → key (lower case) → value text.
pub(crate) type Sections = BTreeMap<String, BTreeMap<String, String>>;

const NEAT: &str = "NEAT";
const GENOME: &str = "DefaultGenome";
const SPECIES: &str = "DefaultSpeciesSet";
const STAGNATION: &str = "DefaultStagnation";
const REPRODUCTION: &str = "DefaultReproduction";
const SECTIONS: [&str; 5] = [NEAT, GENOME, SPECIES, STAGNATION, REPRODUCTION];

fn err(section: &str, key: &str, problem: impl Into<String>) -> EvoError {
    EvoError::Config {
        field: format!("[{section}] {key}"),
        problem: problem.into(),
    }
}

/// One section's entries, consumed key by key so leftovers can be reported as unknown.
struct Section {
    name: &'static str,
    entries: BTreeMap<String, String>,
}

impl Section {
    fn take<T>(
        &mut self,
        key: &str,
        default: Option<T>,
        parse: impl Fn(&str) -> Result<T, String>,
    ) -> Result<T, EvoError> {
        match self.entries.remove(key) {
            Some(text) => parse(&text).map_err(|p| err(self.name, key, p)),
            None => default.ok_or_else(|| err(self.name, key, "missing (required)")),
        }
    }

    fn finish(self) -> Result<(), EvoError> {
        match self.entries.keys().next() {
            Some(key) => Err(err(self.name, key, "unknown key")),
            None => Ok(()),
        }
    }
}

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

fn parse_usize(text: &str) -> Result<usize, String> {
    text.trim()
        .parse()
        .map_err(|_| format!("{text:?} is not a non-negative integer"))
}

fn parse_bool(text: &str) -> Result<bool, String> {
    match text.trim().to_lowercase().as_str() {
        "true" | "1" | "yes" | "on" => Ok(true),
        "false" | "0" | "no" | "off" => Ok(false),
        _ => Err(format!("{text:?} is not True or False")),
    }
}

fn parse_words(text: &str) -> Vec<&str> {
    text.split_whitespace().collect()
}

fn parse_activation(name: &str) -> Result<Activation, String> {
    Activation::from_name(name).ok_or_else(|| format!("unknown activation function {name:?}"))
}

fn parse_aggregation(name: &str) -> Result<Aggregation, String> {
    Aggregation::from_name(name).ok_or_else(|| format!("unknown aggregation function {name:?}"))
}

fn parse_choice_default<T>(
    text: &str,
    one: impl Fn(&str) -> Result<T, String>,
) -> Result<Option<T>, String> {
    match text.trim().to_lowercase().as_str() {
        "random" | "none" => Ok(None),
        _ => one(text.trim()).map(Some),
    }
}

fn parse_options<T>(text: &str, one: impl Fn(&str) -> Result<T, String>) -> Result<Vec<T>, String> {
    let words = parse_words(text);
    if words.is_empty() {
        return Err("needs at least one option".into());
    }
    words.into_iter().map(one).collect()
}

fn parse_init_type(text: &str) -> Result<InitType, String> {
    let t = text.trim().to_lowercase();
    if t.contains("gauss") || t.contains("normal") {
        Ok(InitType::Gaussian)
    } else if t.contains("uniform") {
        Ok(InitType::Uniform)
    } else {
        Err(format!("{text:?} is not gaussian, normal or uniform"))
    }
}

fn parse_bool_default(text: &str) -> Result<BoolDefault, String> {
    match text.trim().to_lowercase().as_str() {
        "1" | "on" | "yes" | "true" => Ok(BoolDefault::True),
        "0" | "off" | "no" | "false" => Ok(BoolDefault::False),
        "random" | "none" => Ok(BoolDefault::Random),
        _ => Err(format!("{text:?} is not True, False or random")),
    }
}

fn parse_initial_connection(text: &str) -> Result<InitialConnection, String> {
    let words = parse_words(text);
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
    let expected = if matches!(
        ic,
        InitialConnection::PartialNoDirect(_) | InitialConnection::PartialDirect(_)
    ) {
        2
    } else {
        1
    };
    if words.len() != expected {
        return Err(format!("unexpected extra words in {text:?}"));
    }
    Ok(ic)
}

fn parse_surer(text: &str) -> Result<StructuralMutationSurer, String> {
    match text.trim().to_lowercase().as_str() {
        "default" => Ok(StructuralMutationSurer::Default),
        "true" | "1" | "yes" | "on" => Ok(StructuralMutationSurer::True),
        "false" | "0" | "no" | "off" => Ok(StructuralMutationSurer::False),
        _ => Err(format!("{text:?} is not True, False or default")),
    }
}

fn parse_criterion(text: &str) -> Result<FitnessCriterion, String> {
    match text.trim() {
        "max" => Ok(FitnessCriterion::Max),
        "min" => Ok(FitnessCriterion::Min),
        "mean" => Ok(FitnessCriterion::Mean),
        _ => Err(format!("{text:?} is not max, min or mean")),
    }
}

fn parse_species_fitness(text: &str) -> Result<SpeciesFitnessFunction, String> {
    match text.trim() {
        "max" => Ok(SpeciesFitnessFunction::Max),
        "min" => Ok(SpeciesFitnessFunction::Min),
        "mean" => Ok(SpeciesFitnessFunction::Mean),
        "median" => Ok(SpeciesFitnessFunction::Median),
        _ => Err(format!("{text:?} is not max, min, mean or median")),
    }
}

fn float_attribute(s: &mut Section, name: &str) -> Result<FloatAttributeConfig, EvoError> {
    let k = |suffix: &str| format!("{name}_{suffix}");
    Ok(FloatAttributeConfig {
        init_mean: s.take(&k("init_mean"), None, parse_f64)?,
        init_stdev: s.take(&k("init_stdev"), None, parse_f64)?,
        init_type: s.take(&k("init_type"), Some(InitType::Gaussian), parse_init_type)?,
        replace_rate: s.take(&k("replace_rate"), None, parse_f64)?,
        mutate_rate: s.take(&k("mutate_rate"), None, parse_f64)?,
        mutate_power: s.take(&k("mutate_power"), None, parse_f64)?,
        max_value: s.take(&k("max_value"), None, parse_f64)?,
        min_value: s.take(&k("min_value"), None, parse_f64)?,
    })
}

fn choice_attribute<T>(
    s: &mut Section,
    name: &str,
    one: impl Fn(&str) -> Result<T, String> + Copy,
) -> Result<ChoiceAttributeConfig<T>, EvoError> {
    Ok(ChoiceAttributeConfig {
        default: s.take(&format!("{name}_default"), Some(None), |t| {
            parse_choice_default(t, one)
        })?,
        options: s.take(&format!("{name}_options"), None, |t| parse_options(t, one))?,
        mutate_rate: s.take(&format!("{name}_mutate_rate"), None, parse_f64)?,
    })
}

/// Builds and validates a config from raw sections.
pub(crate) fn from_sections(mut raw: Sections) -> Result<NeatConfig, EvoError> {
    if let Some(name) = raw.keys().find(|n| !SECTIONS.contains(&n.as_str())) {
        return Err(EvoError::Config {
            field: format!("[{name}]"),
            problem: format!("unknown section (expected one of {})", SECTIONS.join(", ")),
        });
    }
    let mut section = |name: &'static str| Section {
        name,
        entries: raw.remove(name).unwrap_or_default(),
    };
    let mut neat = section(NEAT);
    let mut g = section(GENOME);
    let mut sp = section(SPECIES);
    let mut st = section(STAGNATION);
    let mut rp = section(REPRODUCTION);

    let genome = GenomeConfig {
        num_inputs: g.take("num_inputs", None, parse_usize)?,
        num_outputs: g.take("num_outputs", None, parse_usize)?,
        num_hidden: g.take("num_hidden", None, parse_usize)?,
        feed_forward: g.take("feed_forward", None, parse_bool)?,
        initial_connection: g.take(
            "initial_connection",
            Some(InitialConnection::Unconnected),
            parse_initial_connection,
        )?,
        compatibility_disjoint_coefficient: g.take(
            "compatibility_disjoint_coefficient",
            None,
            parse_f64,
        )?,
        compatibility_weight_coefficient: g.take(
            "compatibility_weight_coefficient",
            None,
            parse_f64,
        )?,
        conn_add_prob: g.take("conn_add_prob", None, parse_f64)?,
        conn_delete_prob: g.take("conn_delete_prob", None, parse_f64)?,
        node_add_prob: g.take("node_add_prob", None, parse_f64)?,
        node_delete_prob: g.take("node_delete_prob", None, parse_f64)?,
        single_structural_mutation: g.take(
            "single_structural_mutation",
            Some(false),
            parse_bool,
        )?,
        structural_mutation_surer: g.take(
            "structural_mutation_surer",
            Some(StructuralMutationSurer::Default),
            parse_surer,
        )?,
        bias: float_attribute(&mut g, "bias")?,
        response: float_attribute(&mut g, "response")?,
        weight: float_attribute(&mut g, "weight")?,
        enabled: BoolAttributeConfig {
            default: g.take("enabled_default", None, parse_bool_default)?,
            mutate_rate: g.take("enabled_mutate_rate", None, parse_f64)?,
            rate_to_true_add: g.take("enabled_rate_to_true_add", Some(0.0), parse_f64)?,
            rate_to_false_add: g.take("enabled_rate_to_false_add", Some(0.0), parse_f64)?,
        },
        activation: choice_attribute(&mut g, "activation", parse_activation)?,
        aggregation: choice_attribute(&mut g, "aggregation", parse_aggregation)?,
    };
    let config = NeatConfig {
        pop_size: neat.take("pop_size", None, parse_usize)?,
        fitness_criterion: neat.take("fitness_criterion", None, parse_criterion)?,
        fitness_threshold: neat.take("fitness_threshold", None, parse_f64)?,
        no_fitness_termination: neat.take("no_fitness_termination", Some(false), parse_bool)?,
        reset_on_extinction: neat.take("reset_on_extinction", None, parse_bool)?,
        genome,
        species_set: SpeciesSetConfig {
            compatibility_threshold: sp.take("compatibility_threshold", None, parse_f64)?,
        },
        stagnation: StagnationConfig {
            species_fitness_func: st.take(
                "species_fitness_func",
                Some(SpeciesFitnessFunction::Mean),
                parse_species_fitness,
            )?,
            max_stagnation: st.take("max_stagnation", Some(15), |t| {
                t.trim()
                    .parse()
                    .map_err(|_| format!("{t:?} is not a non-negative integer"))
            })?,
            species_elitism: st.take("species_elitism", Some(0), parse_usize)?,
        },
        reproduction: ReproductionConfig {
            elitism: rp.take("elitism", Some(0), parse_usize)?,
            survival_threshold: rp.take("survival_threshold", Some(0.2), parse_f64)?,
            min_species_size: rp.take("min_species_size", Some(1), parse_usize)?,
        },
    };
    for s in [neat, g, sp, st, rp] {
        s.finish()?;
    }
    config.validate()?;
    Ok(config)
}

fn check(
    ok: bool,
    section: &str,
    key: &str,
    problem: impl FnOnce() -> String,
) -> Result<(), EvoError> {
    if ok {
        Ok(())
    } else {
        Err(err(section, key, problem()))
    }
}

fn probability(section: &str, key: &str, v: f64) -> Result<(), EvoError> {
    check((0.0..=1.0).contains(&v), section, key, || {
        format!("{v} is outside [0, 1]")
    })
}

fn non_negative(section: &str, key: &str, v: f64) -> Result<(), EvoError> {
    check(v >= 0.0 && v.is_finite(), section, key, || {
        format!("{v} must be finite and ≥ 0")
    })
}

fn validate_float(name: &str, a: &FloatAttributeConfig) -> Result<(), EvoError> {
    let k = |suffix: &str| format!("{name}_{suffix}");
    for (key, v) in [
        (k("init_mean"), a.init_mean),
        (k("min_value"), a.min_value),
        (k("max_value"), a.max_value),
    ] {
        check(v.is_finite(), GENOME, &key, || format!("{v} is not finite"))?;
    }
    non_negative(GENOME, &k("init_stdev"), a.init_stdev)?;
    non_negative(GENOME, &k("mutate_power"), a.mutate_power)?;
    probability(GENOME, &k("mutate_rate"), a.mutate_rate)?;
    probability(GENOME, &k("replace_rate"), a.replace_rate)?;
    check(a.min_value <= a.max_value, GENOME, &k("min_value"), || {
        format!("{} exceeds {name}_max_value {}", a.min_value, a.max_value)
    })
}

/// Validates a typed config (ranges, counts, consistency).
pub(crate) fn validate(c: &NeatConfig) -> Result<(), EvoError> {
    let g = &c.genome;
    check(c.pop_size >= 1, NEAT, "pop_size", || {
        "must be at least 1".into()
    })?;
    check(
        c.fitness_threshold.is_finite(),
        NEAT,
        "fitness_threshold",
        || "must be finite".into(),
    )?;
    check(g.num_inputs >= 1, GENOME, "num_inputs", || {
        "must be at least 1".into()
    })?;
    check(g.num_outputs >= 1, GENOME, "num_outputs", || {
        "must be at least 1".into()
    })?;
    for (key, v) in [
        ("conn_add_prob", g.conn_add_prob),
        ("conn_delete_prob", g.conn_delete_prob),
        ("node_add_prob", g.node_add_prob),
        ("node_delete_prob", g.node_delete_prob),
        ("enabled_mutate_rate", g.enabled.mutate_rate),
        ("enabled_rate_to_true_add", g.enabled.rate_to_true_add),
        ("enabled_rate_to_false_add", g.enabled.rate_to_false_add),
        ("activation_mutate_rate", g.activation.mutate_rate),
        ("aggregation_mutate_rate", g.aggregation.mutate_rate),
    ] {
        probability(GENOME, key, v)?;
    }
    if let InitialConnection::PartialNoDirect(p) | InitialConnection::PartialDirect(p) =
        g.initial_connection
    {
        probability(GENOME, "initial_connection", p)?;
    }
    non_negative(
        GENOME,
        "compatibility_disjoint_coefficient",
        g.compatibility_disjoint_coefficient,
    )?;
    non_negative(
        GENOME,
        "compatibility_weight_coefficient",
        g.compatibility_weight_coefficient,
    )?;
    validate_float("bias", &g.bias)?;
    validate_float("response", &g.response)?;
    validate_float("weight", &g.weight)?;
    check(
        !g.activation.options.is_empty(),
        GENOME,
        "activation_options",
        || "needs at least one option".into(),
    )?;
    check(
        !g.aggregation.options.is_empty(),
        GENOME,
        "aggregation_options",
        || "needs at least one option".into(),
    )?;
    let t = c.species_set.compatibility_threshold;
    check(
        t > 0.0 && t.is_finite(),
        SPECIES,
        "compatibility_threshold",
        || format!("{t} must be finite and > 0"),
    )?;
    check(
        c.stagnation.max_stagnation >= 1,
        STAGNATION,
        "max_stagnation",
        || "must be at least 1".into(),
    )?;
    let s = c.reproduction.survival_threshold;
    check(
        s > 0.0 && s <= 1.0,
        REPRODUCTION,
        "survival_threshold",
        || format!("{s} is outside (0, 1]"),
    )?;
    let min_size = c.reproduction.min_species_size.max(c.reproduction.elitism);
    check(min_size >= 1, REPRODUCTION, "min_species_size", || {
        "min_species_size and elitism are both 0: a species could get no offspring".into()
    })?;
    check(
        min_size <= c.pop_size,
        REPRODUCTION,
        "min_species_size",
        || {
            format!(
                "max(min_species_size, elitism) = {min_size} exceeds [NEAT] pop_size {}",
                c.pop_size
            )
        },
    )
}

/// A typed value for the writers.
enum Value {
    Int(usize),
    Float(f64),
    Bool(bool),
    Str(String),
}

fn words<T>(items: &[T], name: impl Fn(&T) -> &'static str) -> String {
    items.iter().map(name).collect::<Vec<_>>().join(" ")
}

/// The three keys of a string attribute `name`: default ("random" for none), options, rate.
fn choice_entries<T: Copy>(
    name: &str,
    c: &ChoiceAttributeConfig<T>,
    label: impl Fn(T) -> &'static str,
) -> [(String, Value); 3] {
    use Value::*;
    [
        (
            format!("{name}_default"),
            Str(c.default.map_or("random", &label).into()),
        ),
        (
            format!("{name}_options"),
            Str(words(&c.options, |&t| label(t))),
        ),
        (format!("{name}_mutate_rate"), Float(c.mutate_rate)),
    ]
}

fn entries(c: &NeatConfig) -> Vec<(&'static str, Vec<(String, Value)>)> {
    use Value::*;
    let g = &c.genome;
    let mut genome: Vec<(String, Value)> = vec![
        ("num_inputs".into(), Int(g.num_inputs)),
        ("num_outputs".into(), Int(g.num_outputs)),
        ("num_hidden".into(), Int(g.num_hidden)),
        ("feed_forward".into(), Bool(g.feed_forward)),
        (
            "initial_connection".into(),
            Str(match g.initial_connection {
                InitialConnection::Unconnected => "unconnected".into(),
                InitialConnection::FsNeatNoHidden => "fs_neat_nohidden".into(),
                InitialConnection::FsNeatHidden => "fs_neat_hidden".into(),
                InitialConnection::FullNoDirect => "full_nodirect".into(),
                InitialConnection::FullDirect => "full_direct".into(),
                InitialConnection::PartialNoDirect(p) => format!("partial_nodirect {p}"),
                InitialConnection::PartialDirect(p) => format!("partial_direct {p}"),
            }),
        ),
        (
            "compatibility_disjoint_coefficient".into(),
            Float(g.compatibility_disjoint_coefficient),
        ),
        (
            "compatibility_weight_coefficient".into(),
            Float(g.compatibility_weight_coefficient),
        ),
        ("conn_add_prob".into(), Float(g.conn_add_prob)),
        ("conn_delete_prob".into(), Float(g.conn_delete_prob)),
        ("node_add_prob".into(), Float(g.node_add_prob)),
        ("node_delete_prob".into(), Float(g.node_delete_prob)),
        (
            "single_structural_mutation".into(),
            Bool(g.single_structural_mutation),
        ),
        (
            "structural_mutation_surer".into(),
            Str(match g.structural_mutation_surer {
                StructuralMutationSurer::Default => "default".into(),
                StructuralMutationSurer::True => "true".into(),
                StructuralMutationSurer::False => "false".into(),
            }),
        ),
    ];
    for (name, a) in [
        ("bias", &g.bias),
        ("response", &g.response),
        ("weight", &g.weight),
    ] {
        genome.extend([
            (format!("{name}_init_mean"), Float(a.init_mean)),
            (format!("{name}_init_stdev"), Float(a.init_stdev)),
            (
                format!("{name}_init_type"),
                Str(match a.init_type {
                    InitType::Gaussian => "gaussian".into(),
                    InitType::Uniform => "uniform".into(),
                }),
            ),
            (format!("{name}_max_value"), Float(a.max_value)),
            (format!("{name}_min_value"), Float(a.min_value)),
            (format!("{name}_mutate_power"), Float(a.mutate_power)),
            (format!("{name}_mutate_rate"), Float(a.mutate_rate)),
            (format!("{name}_replace_rate"), Float(a.replace_rate)),
        ]);
    }
    genome.extend([
        (
            "enabled_default".into(),
            Str(match g.enabled.default {
                BoolDefault::True => "true".into(),
                BoolDefault::False => "false".into(),
                BoolDefault::Random => "random".into(),
            }),
        ),
        ("enabled_mutate_rate".into(), Float(g.enabled.mutate_rate)),
        (
            "enabled_rate_to_true_add".into(),
            Float(g.enabled.rate_to_true_add),
        ),
        (
            "enabled_rate_to_false_add".into(),
            Float(g.enabled.rate_to_false_add),
        ),
    ]);
    genome.extend(choice_entries("activation", &g.activation, |a| a.name()));
    genome.extend(choice_entries("aggregation", &g.aggregation, |a| a.name()));
    let criterion = match c.fitness_criterion {
        FitnessCriterion::Max => "max",
        FitnessCriterion::Min => "min",
        FitnessCriterion::Mean => "mean",
    };
    let species_fitness = match c.stagnation.species_fitness_func {
        SpeciesFitnessFunction::Max => "max",
        SpeciesFitnessFunction::Min => "min",
        SpeciesFitnessFunction::Mean => "mean",
        SpeciesFitnessFunction::Median => "median",
    };
    vec![
        (
            NEAT,
            vec![
                ("fitness_criterion".into(), Str(criterion.into())),
                ("fitness_threshold".into(), Float(c.fitness_threshold)),
                ("pop_size".into(), Int(c.pop_size)),
                ("reset_on_extinction".into(), Bool(c.reset_on_extinction)),
                (
                    "no_fitness_termination".into(),
                    Bool(c.no_fitness_termination),
                ),
            ],
        ),
        (GENOME, genome),
        (
            SPECIES,
            vec![(
                "compatibility_threshold".into(),
                Float(c.species_set.compatibility_threshold),
            )],
        ),
        (
            STAGNATION,
            vec![
                ("species_fitness_func".into(), Str(species_fitness.into())),
                (
                    "max_stagnation".into(),
                    Int(c.stagnation.max_stagnation as usize),
                ),
                ("species_elitism".into(), Int(c.stagnation.species_elitism)),
            ],
        ),
        (
            REPRODUCTION,
            vec![
                ("elitism".into(), Int(c.reproduction.elitism)),
                (
                    "survival_threshold".into(),
                    Float(c.reproduction.survival_threshold),
                ),
                (
                    "min_species_size".into(),
                    Int(c.reproduction.min_species_size),
                ),
            ],
        ),
    ]
}

/// Writes the config as TOML (the layout [`NeatConfig::from_toml`] reads).
pub(crate) fn to_toml(c: &NeatConfig) -> String {
    let mut out = String::new();
    for (section, items) in entries(c) {
        let _ = writeln!(out, "[{section}]");
        for (key, value) in items {
            let text = match value {
                Value::Int(i) => i.to_string(),
                Value::Float(f) => format!("{f:?}"),
                Value::Bool(b) => b.to_string(),
                Value::Str(s) => format!("{s:?}"),
            };
            let _ = writeln!(out, "{key} = {text}");
        }
        out.push('\n');
    }
    out
}

/// Writes the config as a neat-python INI file.
pub(crate) fn to_ini(c: &NeatConfig) -> String {
    let mut out = String::new();
    for (section, items) in entries(c) {
        let _ = writeln!(out, "[{section}]");
        for (key, value) in items {
            let text = match value {
                Value::Int(i) => i.to_string(),
                Value::Float(f) => format!("{f:?}"),
                Value::Bool(true) => "True".into(),
                Value::Bool(false) => "False".into(),
                Value::Str(s) => s,
            };
            let _ = writeln!(out, "{key} = {text}");
        }
        out.push('\n');
    }
    out
}
