//! Loading what the user points at: a morphology spec (`builtin:NAME`, a paper JSON file or a
//! .vxa file) and phase-offset files. This is the one place where a path becomes a validated
//! domain value; every error names the file (or the spec) and what is wrong with it.

use std::path::{Path, PathBuf};

use bha_evo::{EvoError, NeatConfig};
use bha_sim::builtin::{self, UnknownBuiltin, SPEC_PREFIX};
use bha_sim::formats::offsets::{parse_offsets, OffsetsError};
use bha_sim::formats::paper_json;
use bha_sim::formats::vxa::{import_vxa, VxaError, VxaSettings};
use bha_sim::{FormatError, Morphology, MorphologyError};
use thiserror::Error;

use crate::files::FileError;

/// An input that cannot be loaded; every variant names the file (or the spec).
#[derive(Debug, Error)]
pub enum InputError {
    /// The file cannot be read.
    #[error(transparent)]
    File(#[from] FileError),
    /// A file of the paper's data is missing; `hint` says where that data comes from.
    #[error("{}: cannot read: {source}; {hint}", path.display())]
    PaperData {
        /// The missing file.
        path: PathBuf,
        /// The system's reason.
        source: std::io::Error,
        /// Where the paper's data comes from.
        hint: String,
    },
    /// A morphology file whose format neither its extension nor its first character tells.
    #[error(
        "{}: cannot tell the morphology format: expected a paper JSON file (.json), a .vxa \
         file, or builtin:NAME (built-in: {})",
        path.display(),
        builtin::builtin_list()
    )]
    UnknownFormat {
        /// The file.
        path: PathBuf,
    },
    /// `builtin:NAME` names no built-in morphology.
    #[error(transparent)]
    Builtin(#[from] UnknownBuiltin),
    /// A paper JSON morphology that does not parse or validate.
    #[error("{}", path.display())]
    PaperJson {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        #[source]
        source: FormatError,
    },
    /// A .vxa file that does not import.
    #[error("{}", path.display())]
    Vxa {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        #[source]
        source: VxaError,
    },
    /// A phase-offset file that does not parse.
    #[error("{}: phase offsets for morphology {morphology:?}", path.display())]
    Offsets {
        /// The file.
        path: PathBuf,
        /// The morphology's name.
        morphology: String,
        /// What is wrong.
        #[source]
        source: OffsetsError,
    },
    /// Phase offsets that do not fit the morphology.
    #[error("{}", path.display())]
    OffsetsInvalid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        #[source]
        source: MorphologyError,
    },
    /// A NEAT config that does not parse or validate.
    #[error("{}", path.display())]
    NeatConfig {
        /// The file.
        path: PathBuf,
        /// The key at fault and what is wrong.
        #[source]
        source: EvoError,
    },
}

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
    pub fn parse(spec: &str) -> Result<Self, InputError> {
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
            _ => Err(InputError::UnknownFormat { path }),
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
pub fn load_morphology(spec: &str) -> Result<LoadedMorphology, InputError> {
    let loaded = |morphology, phase_offsets, vxa_settings| LoadedMorphology {
        morphology,
        phase_offsets,
        vxa_settings,
    };
    match MorphologySource::parse(spec)? {
        MorphologySource::Builtin(name) => {
            let morphology = builtin::builtin(&name)?;
            Ok(loaded(morphology, None, None))
        }
        MorphologySource::PaperJson(path) => {
            let text = read_text(&path)?;
            let morphology = paper_json::parse(&text)
                .map_err(|source| InputError::PaperJson { path, source })?;
            Ok(loaded(morphology, None, None))
        }
        MorphologySource::Vxa(path) => {
            let text = read_text(&path)?;
            let name = path
                .file_stem()
                .map_or_else(|| spec.to_owned(), |s| s.to_string_lossy().into_owned());
            let world =
                import_vxa(&text, &name).map_err(|source| InputError::Vxa { path, source })?;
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
pub fn load_offsets(path: &Path, morphology: &Morphology) -> Result<Vec<f64>, InputError> {
    let text = read_text(path)?;
    let offsets = parse_offsets(&text, morphology.dims).map_err(|source| InputError::Offsets {
        path: path.to_path_buf(),
        morphology: morphology.name.clone(),
        source,
    })?;
    morphology
        .validate_phase_offsets(&offsets)
        .map_err(|source| InputError::OffsetsInvalid {
            path: path.to_path_buf(),
            source,
        })?;
    Ok(offsets)
}

/// Reads a UTF-8 text file, naming it in the error. A missing file of the paper's data (one of
/// its file names, or a path through `shared/`) also says where that data comes from.
pub fn read_text(path: &Path) -> Result<String, InputError> {
    match std::fs::read_to_string(path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            match bha_paper_data::hint_for_missing(path) {
                Some(hint) => Err(InputError::PaperData {
                    path: path.to_path_buf(),
                    source: e,
                    hint: hint.to_string(),
                }),
                None => Err(FileError::new(path, "cannot read", e).into()),
            }
        }
        read => Ok(read.map_err(FileError::at(path, "cannot read"))?),
    }
}

/// Loads a NEAT config: TOML for `.toml` files, a neat-python INI file otherwise. The error
/// names the file and the key at fault.
pub fn load_neat_config(path: &Path) -> Result<NeatConfig, InputError> {
    let text = read_text(path)?;
    let config = if path.extension().is_some_and(|e| e == "toml") {
        NeatConfig::from_toml(&text)
    } else {
        NeatConfig::from_neat_python_ini(&text)
    };
    config.map_err(|source| InputError::NeatConfig {
        path: path.to_path_buf(),
        source,
    })
}
