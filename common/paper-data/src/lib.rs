//! Where the paper's published data is: its three morphologies and the reference results. They
//! are not in this repository (the authors publish them without a licence), so every test, bench,
//! example and command that reads them finds them here, in this order:
//!
//! 1. [`ENV`] (`BHA_PAPER_DATA`): a folder holding `morphologies/` and `reference/` (the layout
//!    of `../shared`, [`Layout::Folder`]), or a checkout of the authors' repository
//!    ([`AUTHORS_REPOSITORY`]), whose `client/catheters/` holds the three morphologies and which
//!    has none of the `reference/` files ([`Layout::AuthorsCheckout`]).
//! 2. `../shared` beside the checkout: for tests, benches and examples ([`for_workspace`]) beside
//!    the workspace this crate was compiled in; for the command line ([`for_cli`]) beside the
//!    current directory (`../shared`), then beside the workspace whose `target/` holds the
//!    running executable.
//!
//! The paper's files are named as in the folder layout ([`FILES`]: `morphologies/catheter_1.json`,
//! `reference/conformance.json`, …) whatever the layout found.
//!
//! A test that reads the data starts with [`test_files`], which returns the paths or, when the
//! data is absent, skips the test outside CI and fails it with `CI` set. The build script of
//! `bha-paper-data-check` counts those calls ([`census`]) and reports once per
//! `cargo test --workspace` how many tests did not run.

pub mod census;

use std::ffi::OsString;
use std::fmt;
use std::path::{Path, PathBuf};

/// The environment variable that points at the paper's data.
pub const ENV: &str = "BHA_PAPER_DATA";

/// Where the user reads how to get the data.
pub const SEE: &str = "see README, The paper's data";

/// The authors' repository, which publishes the paper's code and morphologies.
pub const AUTHORS_REPOSITORY: &str = "oguh1-61803/biomeld-catheter-controller";

/// The paper's three morphologies, named as in the folder layout.
pub const MORPHOLOGIES: [&str; 3] = [
    "morphologies/catheter_1.json",
    "morphologies/catheter_2.json",
    "morphologies/catheter_3.json",
];

/// The reference results and config files, named as in the folder layout. A checkout of the
/// authors' repository has none of them.
pub const REFERENCE: [&str; 5] = [
    "reference/base_controller.vxa",
    "reference/conformance.json",
    "reference/paper_controller_HyperNEAT.cfg",
    "reference/paper_controller_NEAT.cfg",
    "reference/xor_neat_python.cfg",
];

/// Every file of the paper's data the project reads: [`MORPHOLOGIES`] then [`REFERENCE`].
pub const FILES: [&str; 8] = [
    MORPHOLOGIES[0],
    MORPHOLOGIES[1],
    MORPHOLOGIES[2],
    REFERENCE[0],
    REFERENCE[1],
    REFERENCE[2],
    REFERENCE[3],
    REFERENCE[4],
];

/// The folder of the morphologies in a checkout of the authors' repository.
const CHECKOUT_MORPHOLOGIES: &str = "client/catheters";

/// How a folder of the paper's data is laid out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// `morphologies/` and `reference/` (the layout of `../shared`).
    Folder,
    /// A checkout of the authors' repository: `client/catheters/catheter_{1,2,3}.json`, no
    /// reference files.
    AuthorsCheckout,
}

/// A folder of the paper's data, found with its layout.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PaperData {
    root: PathBuf,
    layout: Layout,
}

impl PaperData {
    /// The data at `root`, if `root` has one of the two layouts: `morphologies/` (a folder of the
    /// paper's data) or `client/catheters/` (the authors' repository).
    pub fn at(root: &Path) -> Option<Self> {
        let layout = if root.join("morphologies").is_dir() {
            Layout::Folder
        } else if root.join(CHECKOUT_MORPHOLOGIES).is_dir() {
            Layout::AuthorsCheckout
        } else {
            return None;
        };
        Some(Self {
            root: root.to_path_buf(),
            layout,
        })
    }

    /// The folder the data was found in.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// Its layout.
    pub fn layout(&self) -> Layout {
        self.layout
    }

    /// Where `file` (one of [`FILES`]) belongs in this layout, whether or not it is there.
    ///
    /// # Errors
    /// [`Missing::Unknown`] if `file` is not one of [`FILES`]; [`Missing::NotInLayout`] if the
    /// layout has no such file (the authors' repository has no `reference/` files).
    pub fn place(&self, file: &str) -> Result<PathBuf, Missing> {
        if !FILES.contains(&file) {
            return Err(Missing::Unknown {
                file: file.to_owned(),
            });
        }
        match (self.layout, file.strip_prefix("morphologies/")) {
            (Layout::Folder, _) => Ok(self.root.join(file)),
            (Layout::AuthorsCheckout, Some(name)) => {
                Ok(self.root.join(CHECKOUT_MORPHOLOGIES).join(name))
            }
            (Layout::AuthorsCheckout, None) => Err(Missing::NotInLayout {
                root: self.root.clone(),
                file: file.to_owned(),
            }),
        }
    }

    /// The path of `file` (one of [`FILES`]) if it is there.
    ///
    /// # Errors
    /// As [`PaperData::place`], and [`Missing::File`] if the file is not there.
    pub fn path(&self, file: &str) -> Result<PathBuf, Missing> {
        let path = self.place(file)?;
        if path.is_file() {
            Ok(path)
        } else {
            Err(Missing::File {
                root: self.root.clone(),
                path,
            })
        }
    }
}

/// Why a file of the paper's data cannot be read.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Missing {
    /// [`ENV`] names a folder with neither layout.
    BadEnv {
        /// The folder it names.
        path: PathBuf,
    },
    /// [`ENV`] is not set and none of the default places holds the data.
    NotFound {
        /// The places looked at (`../shared` folders).
        looked_at: Vec<PathBuf>,
    },
    /// The data was found, but its layout has no such file.
    NotInLayout {
        /// The folder of the data.
        root: PathBuf,
        /// The file, named as in the folder layout.
        file: String,
    },
    /// The data was found, but the file is not in it.
    File {
        /// The folder of the data.
        root: PathBuf,
        /// The file's path.
        path: PathBuf,
    },
    /// A name that is not one of [`FILES`] (a mistake in the calling code).
    Unknown {
        /// The name asked for.
        file: String,
    },
}

impl Missing {
    /// The places whose appearance or change could make the data readable: the folders looked
    /// at, or the folder of the data (a build script watches them).
    pub fn places(&self) -> Vec<PathBuf> {
        match self {
            Self::BadEnv { path } => vec![path.clone()],
            Self::NotFound { looked_at } => looked_at.clone(),
            Self::NotInLayout { root, .. } | Self::File { root, .. } => vec![root.clone()],
            Self::Unknown { .. } => Vec::new(),
        }
    }
}

impl fmt::Display for Missing {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BadEnv { path } => write!(
                f,
                "{ENV}={} holds neither morphologies/ (a folder of the paper's data) nor \
                 {CHECKOUT_MORPHOLOGIES}/ (a checkout of {AUTHORS_REPOSITORY})",
                path.display()
            ),
            Self::NotFound { looked_at } => {
                write!(f, "{ENV} is not set and there is no ")?;
                for (i, place) in looked_at.iter().enumerate() {
                    let sep = if i == 0 { "" } else { " nor " };
                    write!(f, "{sep}{}", place.join("morphologies").display())?;
                }
                Ok(())
            }
            Self::NotInLayout { root, file } => write!(
                f,
                "{file} is not in {} (a checkout of {AUTHORS_REPOSITORY} has only the \
                 morphologies): set {ENV} to a folder holding morphologies/ and reference/",
                root.display()
            ),
            Self::File { root, path } => write!(
                f,
                "{} is missing from the paper's data at {}",
                path.display(),
                root.display()
            ),
            Self::Unknown { file } => write!(
                f,
                "{file:?} is not one of the paper's files ({})",
                FILES.join(", ")
            ),
        }
    }
}

impl std::error::Error for Missing {}

/// The root of the workspace this crate was compiled in (two levels above its manifest).
pub fn workspace_root() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    manifest
        .parent()
        .and_then(Path::parent)
        .unwrap_or(manifest)
        .to_path_buf()
}

/// `shared` beside `dir` (`dir/../shared`, written without the `..`).
fn shared_beside(dir: &Path) -> PathBuf {
    dir.parent().unwrap_or(dir).join("shared")
}

/// Finds the data: [`ENV`]'s value `env` (relative to `base`), else the first of `defaults`
/// that holds either layout.
pub fn locate(
    env: Option<OsString>,
    base: &Path,
    defaults: &[PathBuf],
) -> Result<PaperData, Missing> {
    if let Some(value) = env.filter(|v| !v.is_empty()) {
        let path = base.join(value);
        return PaperData::at(&path).ok_or(Missing::BadEnv { path });
    }
    defaults
        .iter()
        .find_map(|d| PaperData::at(d))
        .ok_or_else(|| Missing::NotFound {
            looked_at: defaults.to_vec(),
        })
}

/// The data for tests, benches and examples: [`ENV`] (a relative value is taken from the
/// workspace root, since cargo runs each test in its crate's folder), else `../shared` beside the
/// workspace.
pub fn for_workspace() -> Result<PaperData, Missing> {
    let root = workspace_root();
    locate(std::env::var_os(ENV), &root, &[shared_beside(&root)])
}

/// The data for the command line: [`ENV`] (relative to the current directory), else `../shared`
/// from the current directory, else `../shared` beside the workspace whose `target/` holds the
/// running executable (`cargo run` and `target/release/bha-server` from anywhere).
pub fn for_cli() -> Result<PaperData, Missing> {
    let cwd = std::env::current_dir().unwrap_or_default();
    let mut defaults = vec![cwd.join("..").join("shared")];
    if let Some(workspace) = std::env::current_exe()
        .ok()
        .as_deref()
        .and_then(workspace_of_executable)
    {
        let beside = shared_beside(&workspace);
        if !defaults.contains(&beside) {
            defaults.push(beside);
        }
    }
    locate(std::env::var_os(ENV), &cwd, &defaults)
}

/// The workspace of an executable built by cargo: the parent of the nearest `target` folder
/// above it (`WS/target/release/bha-server`, `WS/target/x86_64-unknown-linux-gnu/debug/…`).
fn workspace_of_executable(exe: &Path) -> Option<PathBuf> {
    exe.ancestors()
        .skip(1)
        .find(|a| a.file_name().is_some_and(|n| n == "target"))
        .and_then(Path::parent)
        .map(Path::to_path_buf)
}

/// For a command-line error about `path`, which cannot be read: if it names one of the paper's
/// files (`catheter_2.json`, `base_controller.vxa`, …) or lies in a `shared` folder, where the
/// paper's data comes from, and where [`for_cli`] finds that file if it does.
pub fn hint_for_missing(path: &Path) -> Option<String> {
    let name = path.file_name()?.to_str()?;
    let file = FILES.iter().find(|f| f.rsplit('/').next() == Some(name));
    let in_shared = path.components().any(|c| c.as_os_str() == "shared");
    if file.is_none() && !in_shared {
        return None;
    }
    let found = file
        .and_then(|f| for_cli().ok()?.path(f).ok())
        .map(|p| format!(" (the paper's data here has it at {})", p.display()))
        .unwrap_or_default();
    Some(format!(
        "the paper's data is not in this repository: it comes from the authors' repository \
         {AUTHORS_REPOSITORY} (morphologies in {CHECKOUT_MORPHOLOGIES}/); set {ENV} to its \
         folder or put it at ../shared beside the checkout; {SEE}{found}"
    ))
}

/// Whether this runs under CI (`CI` set to anything but empty, `0` or `false`, as CI services
/// set `CI=true`): there, missing data is a failure, never a skip.
pub fn in_ci() -> bool {
    std::env::var("CI")
        .is_ok_and(|v| !(v.is_empty() || v == "0" || v.eq_ignore_ascii_case("false")))
}

/// The paths of `files` (named as in [`FILES`]) for a test that reads the paper's data. Call it
/// once, first, in every such test, with the files as string literals (the census of
/// `bha-paper-data-check` counts the calls):
///
/// ```no_run
/// let Some([vxa]) = bha_paper_data::test_files(["reference/base_controller.vxa"]) else {
///     return;
/// };
/// ```
///
/// Returns `None` when a file is missing and `CI` is not set: the test then returns, and says so
/// on stderr (shown with `--nocapture`); the build reports the count once.
///
/// # Panics
/// When a file is missing and `CI` is set ([`in_ci`]), with the reason; and when a name is not
/// one of [`FILES`].
pub fn test_files<const N: usize>(files: [&str; N]) -> Option<[PathBuf; N]> {
    let found = for_workspace().and_then(|data| {
        files.iter().try_for_each(|f| data.path(f).map(drop))?;
        Ok(data)
    });
    match found {
        Ok(data) => Some(files.map(|f| data.place(f).expect("checked above"))),
        Err(missing @ Missing::Unknown { .. }) => panic!("{missing}"),
        Err(missing) => {
            let thread = std::thread::current();
            let test = thread.name().unwrap_or("this test");
            assert!(
                !in_ci(),
                "{test} needs the paper's data: {missing}; {SEE} (CI is set: missing data is a \
                 failure, not a skip)"
            );
            eprintln!("{test}: not run: it needs the paper's data: {missing}; {SEE}");
            None
        }
    }
}

/// The path of `file` (one of [`FILES`]) for a helper of a test that already called
/// [`test_files`].
///
/// # Panics
/// If the file is missing, with the reason and what to do.
pub fn path(file: &str) -> PathBuf {
    for_workspace()
        .and_then(|data| data.path(file))
        .unwrap_or_else(|missing| {
            panic!(
                "the paper's data is needed: {missing}; {SEE} (a test that reads it starts with \
                 bha_paper_data::test_files)"
            )
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn folder(files: &[&str]) -> tempfile::TempDir {
        let dir = tempfile::tempdir().unwrap();
        for f in files {
            let path = dir.path().join(f);
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(path, "{}").unwrap();
        }
        dir
    }

    #[test]
    fn a_folder_of_the_data_holds_every_file() {
        let dir = folder(&FILES);
        let data = PaperData::at(dir.path()).unwrap();
        assert_eq!(data.layout(), Layout::Folder);
        for f in FILES {
            assert_eq!(data.path(f).unwrap(), dir.path().join(f));
        }
    }

    #[test]
    fn the_authors_checkout_holds_only_the_morphologies() {
        let dir = folder(&[
            "client/catheters/catheter_1.json",
            "client/catheters/catheter_2.json",
            "client/catheters/catheter_3.json",
        ]);
        let data = PaperData::at(dir.path()).unwrap();
        assert_eq!(data.layout(), Layout::AuthorsCheckout);
        assert_eq!(
            data.path("morphologies/catheter_2.json").unwrap(),
            dir.path().join("client/catheters/catheter_2.json")
        );
        let err = data.path("reference/conformance.json").unwrap_err();
        assert!(matches!(err, Missing::NotInLayout { .. }));
        let text = err.to_string();
        assert!(text.contains("reference/conformance.json"), "{text}");
        assert!(text.contains(ENV), "{text}");
    }

    #[test]
    fn a_missing_file_and_an_unknown_name_are_named() {
        let dir = folder(&["morphologies/catheter_1.json"]);
        let data = PaperData::at(dir.path()).unwrap();
        let err = data.path("morphologies/catheter_3.json").unwrap_err();
        assert_eq!(
            err,
            Missing::File {
                root: dir.path().to_path_buf(),
                path: dir.path().join("morphologies/catheter_3.json"),
            }
        );
        assert!(err.to_string().contains("catheter_3.json"));
        let err = data.path("morphologies/catheter_4.json").unwrap_err();
        assert!(matches!(err, Missing::Unknown { .. }));
        assert!(err.to_string().contains("catheter_4.json"));
    }

    #[test]
    fn the_variable_wins_over_the_defaults_and_is_taken_from_the_base() {
        let data = folder(&FILES);
        let other = folder(&FILES);
        let name = data.path().file_name().unwrap().to_owned();
        let base = data.path().parent().unwrap();
        let found = locate(Some(name), base, &[other.path().to_path_buf()]).unwrap();
        assert_eq!(found.root(), data.path());
        let found = locate(None, base, &[other.path().to_path_buf()]).unwrap();
        assert_eq!(found.root(), other.path());
        let found = locate(Some(OsString::new()), base, &[other.path().to_path_buf()]).unwrap();
        assert_eq!(found.root(), other.path(), "an empty value counts as unset");
    }

    #[test]
    fn absent_data_says_where_it_looked() {
        let empty = tempfile::tempdir().unwrap();
        let nowhere = empty.path().join("shared");
        let err = locate(None, empty.path(), std::slice::from_ref(&nowhere)).unwrap_err();
        assert_eq!(err.places(), vec![nowhere.clone()]);
        let text = err.to_string();
        assert!(text.contains(ENV), "{text}");
        assert!(
            text.contains(&nowhere.join("morphologies").display().to_string()),
            "{text}"
        );
        let err = locate(Some(empty.path().into()), empty.path(), &[]).unwrap_err();
        assert_eq!(
            err,
            Missing::BadEnv {
                path: empty.path().to_path_buf()
            }
        );
        assert!(err.to_string().contains("client/catheters/"));
    }

    #[test]
    fn an_executable_under_target_belongs_to_the_folder_above_it() {
        assert_eq!(
            workspace_of_executable(Path::new("/w/bha/target/release/bha-server")),
            Some(PathBuf::from("/w/bha"))
        );
        assert_eq!(
            workspace_of_executable(Path::new("/w/bha/target/x86_64-unknown-linux-gnu/debug/x")),
            Some(PathBuf::from("/w/bha"))
        );
        assert_eq!(
            workspace_of_executable(Path::new("/usr/bin/bha-server")),
            None
        );
        assert_eq!(
            shared_beside(Path::new("/w/bha")),
            PathBuf::from("/w/shared")
        );
    }
}
