//! Loading what the user points at: a morphology spec (`builtin:NAME`, a paper JSON file or a
//! .vxa file) and phase-offset files. This is the one place where a path becomes a validated
//! domain value; every error names the file (or the spec) and what is wrong with it.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use bha_evo::NeatConfig;
use bha_sim::builtin::{self, SPEC_PREFIX};
use bha_sim::formats::offsets::parse_offsets;
use bha_sim::formats::paper_json;
use bha_sim::formats::vxa::{import_vxa, VxaSettings};
use bha_sim::Morphology;

/// Where a morphology comes from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum MorphologySource {
    /// One of the project's built-in morphologies (`builtin:NAME`).
    Builtin(String),
    /// A file in the paper's JSON format.
    PaperJson(PathBuf),
    /// A VoxCAD/Voxelyze .vxa file.
    Vxa(PathBuf),
}

impl MorphologySource {
    /// Resolves a command-line spec: `builtin:NAME`, or a path whose extension (`.json`, `.vxa`)
    /// or, failing that, whose first character (`{` or `<`) tells the format.
    pub fn parse(spec: &str) -> anyhow::Result<Self> {
        if let Some(name) = spec.strip_prefix(SPEC_PREFIX) {
            return Ok(Self::Builtin(name.to_owned()));
        }
        let path = PathBuf::from(spec);
        let extension = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match extension.as_deref() {
            Some("json") => return Ok(Self::PaperJson(path)),
            Some("vxa") => return Ok(Self::Vxa(path)),
            _ => {}
        }
        let text = read_text(&path)?;
        match text.trim_start().chars().next() {
            Some('{') => Ok(Self::PaperJson(path)),
            Some('<') => Ok(Self::Vxa(path)),
            _ => bail!(
                "{}: cannot tell the morphology format: expected a paper JSON file (.json), a .vxa \
                 file, or builtin:NAME (built-in: {})",
                path.display(),
                builtin::builtin_list()
            ),
        }
    }
}

/// A morphology loaded from a spec, with what its file carried besides the structure.
#[derive(Clone, Debug)]
pub struct LoadedMorphology {
    /// The morphology, validated.
    pub morphology: Morphology,
    /// The file's own phase offsets (a .vxa `PhaseOffset` section), one per lattice cell.
    pub phase_offsets: Option<Vec<f64>>,
    /// The simulator settings of a .vxa file.
    pub vxa_settings: Option<VxaSettings>,
}

/// The name a user knows a morphology by, from its spec: `builtin:NAME` as it is, a file by its
/// file name (`catheter_2.json`). Pictures use it in titles: the authors' files carry internal
/// names (`"HyperNEAT"`: the algorithm that designed the morphology) that would read as a label of
/// the controller.
pub fn spec_label(spec: &str) -> String {
    if spec.starts_with(builtin::SPEC_PREFIX) {
        return spec.to_string();
    }
    Path::new(spec)
        .file_name()
        .map_or_else(|| spec.to_string(), |n| n.to_string_lossy().into_owned())
}

/// Loads and validates the morphology named by `spec` (see [`MorphologySource::parse`]).
pub fn load_morphology(spec: &str) -> anyhow::Result<LoadedMorphology> {
    let loaded = |morphology, phase_offsets, vxa_settings| LoadedMorphology {
        morphology,
        phase_offsets,
        vxa_settings,
    };
    match MorphologySource::parse(spec)? {
        MorphologySource::Builtin(name) => {
            let morphology =
                builtin::builtin(&name).with_context(|| format!("--morphology {spec}"))?;
            Ok(loaded(morphology, None, None))
        }
        MorphologySource::PaperJson(path) => {
            let text = read_text(&path)?;
            let morphology =
                paper_json::parse(&text).with_context(|| format!("{}", path.display()))?;
            Ok(loaded(morphology, None, None))
        }
        MorphologySource::Vxa(path) => {
            let text = read_text(&path)?;
            let name = path
                .file_stem()
                .map_or_else(|| spec.to_owned(), |s| s.to_string_lossy().into_owned());
            let world = import_vxa(&text, &name).with_context(|| format!("{}", path.display()))?;
            Ok(loaded(
                world.morphology,
                world.phase_offsets,
                Some(world.settings),
            ))
        }
    }
}

/// Loads a phase-offset file for `morphology`: one number per lattice cell (z, y, x order, x
/// fastest), whitespace/comma separated or a JSON array.
pub fn load_offsets(path: &Path, morphology: &Morphology) -> anyhow::Result<Vec<f64>> {
    let text = read_text(path)?;
    let offsets = parse_offsets(&text, morphology.dims).with_context(|| {
        format!(
            "{}: phase offsets for morphology {:?}",
            path.display(),
            morphology.name
        )
    })?;
    morphology
        .validate_phase_offsets(&offsets)
        .with_context(|| format!("{}", path.display()))?;
    Ok(offsets)
}

/// Reads a UTF-8 text file, naming it in the error. A missing file of the paper's data (one of
/// its file names, or a path through `shared/`) also says where that data comes from.
pub fn read_text(path: &Path) -> anyhow::Result<String> {
    let context = || format!("{}: cannot read", path.display());
    match std::fs::read_to_string(path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            match bha_paper_data::hint_for_missing(path) {
                Some(hint) => bail!("{}: {e}; {hint}", context()),
                None => Err(e).with_context(context),
            }
        }
        read => read.with_context(context),
    }
}

/// Loads a NEAT config: TOML for `.toml` files, a neat-python INI file otherwise. The error
/// names the file and the key at fault.
pub fn load_neat_config(path: &Path) -> anyhow::Result<NeatConfig> {
    let text = read_text(path)?;
    let config = if path.extension().is_some_and(|e| e == "toml") {
        NeatConfig::from_toml(&text)
    } else {
        NeatConfig::from_neat_python_ini(&text)
    };
    config.with_context(|| format!("{}", path.display()))
}
