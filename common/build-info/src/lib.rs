//! What built this binary and where it runs, so that every result can name the code and the
//! machine that made it: the commit and whether the tree had uncommitted changes, the compiler
//! and the build profile ([`BUILD`], recorded by the build script; "unknown" where a build had
//! no git), and the machine's CPU model and core count ([`Machine::detect`]).
//!
//! The dirty flag is taken when the build script runs, which is when `HEAD`, the ref it names
//! or the index change (a commit, a checkout, a `git add`): an edit not yet staged is not seen.
//! Builds without `.git` pass `BHA_GIT_COMMIT` (and `BHA_GIT_DIRTY`) in the environment.

use serde::{Deserialize, Serialize};

/// The value of a field that could not be found.
pub const UNKNOWN: &str = "unknown";

/// What the build recorded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BuildInfo {
    /// Short commit hash, or "unknown".
    pub commit: &'static str,
    /// "true" if the tree had uncommitted changes to tracked files, "false", or "unknown".
    pub dirty: &'static str,
    /// `rustc -V` of the compiler.
    pub rustc: &'static str,
    /// Cargo's build profile: "release" or "debug" (tests build as "debug").
    pub profile: &'static str,
}

/// This binary's build.
pub const BUILD: BuildInfo = BuildInfo {
    commit: env!("BHA_BUILD_COMMIT"),
    dirty: env!("BHA_BUILD_DIRTY"),
    rustc: env!("BHA_BUILD_RUSTC"),
    profile: env!("BHA_BUILD_PROFILE"),
};

impl BuildInfo {
    /// The commit with `-dirty` appended when the tree was modified: `763e7215`, `763e7215-dirty`.
    pub fn commit_label(&self) -> String {
        if self.dirty == "true" {
            format!("{}-dirty", self.commit)
        } else {
            self.commit.to_string()
        }
    }

    /// `dirty` as a boolean, `None` when unknown.
    pub fn is_dirty(&self) -> Option<bool> {
        match self.dirty {
            "true" => Some(true),
            "false" => Some(false),
            _ => None,
        }
    }
}

/// The machine a process runs on.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Machine {
    /// CPU model (`model name` of /proc/cpuinfo), or "unknown".
    pub cpu_model: String,
    /// Logical cores the process may use.
    pub cores: usize,
}

impl Machine {
    /// This machine.
    pub fn detect() -> Machine {
        let cpu_model = std::fs::read_to_string("/proc/cpuinfo")
            .ok()
            .and_then(|text| cpu_model(&text))
            .unwrap_or_else(|| UNKNOWN.into());
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        Machine { cpu_model, cores }
    }
}

/// The first `model name` (x86) or `Model`/`cpu model` line of a /proc/cpuinfo text.
pub fn cpu_model(cpuinfo: &str) -> Option<String> {
    cpuinfo.lines().find_map(|line| {
        let (key, value) = line.split_once(':')?;
        let key = key.trim();
        let value = value.trim();
        (matches!(key, "model name" | "Model" | "cpu model") && !value.is_empty())
            .then(|| value.to_string())
    })
}

/// What a result records about the code and the machine that made it. Every field has a
/// default, so records written before these fields existed still read ("unknown", 0).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default)]
pub struct Provenance {
    /// Short commit hash of the build.
    pub commit: String,
    /// Whether the tree had uncommitted changes: "true", "false" or "unknown".
    pub dirty: String,
    /// The compiler (`rustc -V`).
    pub rustc: String,
    /// The build profile.
    pub profile: String,
    /// The simulation engine's version (`bha_sim::ENGINE_VERSION`; 0: not recorded).
    pub engine_version: u32,
    /// The instruction-set path the engine's batch lanes took on this CPU.
    pub engine_isa: String,
    /// CPU model of the machine.
    pub cpu_model: String,
    /// Logical cores the process could use.
    pub cores: usize,
}

impl Default for Provenance {
    fn default() -> Self {
        Provenance {
            commit: UNKNOWN.into(),
            dirty: UNKNOWN.into(),
            rustc: UNKNOWN.into(),
            profile: UNKNOWN.into(),
            engine_version: 0,
            engine_isa: UNKNOWN.into(),
            cpu_model: UNKNOWN.into(),
            cores: 0,
        }
    }
}

impl Provenance {
    /// This build on this machine, with the engine's version and instruction-set path (the
    /// caller knows the engine; this crate does not).
    pub fn current(engine_version: u32, engine_isa: &str) -> Provenance {
        let machine = Machine::detect();
        Provenance {
            commit: BUILD.commit.into(),
            dirty: BUILD.dirty.into(),
            rustc: BUILD.rustc.into(),
            profile: BUILD.profile.into(),
            engine_version,
            engine_isa: engine_isa.into(),
            cpu_model: machine.cpu_model,
            cores: machine.cores,
        }
    }

    /// The commit with `-dirty` appended when the tree was modified.
    pub fn commit_label(&self) -> String {
        if self.dirty == "true" {
            format!("{}-dirty", self.commit)
        } else {
            self.commit.clone()
        }
    }
}

/// The short `-V` text: the package version and the commit (`0.1.0 (763e7215-dirty)`).
pub fn short_version(package_version: &str) -> String {
    format!("{package_version} ({})", BUILD.commit_label())
}

/// The long `--version` text of a binary: its name and package version, then one line each for
/// the commit, the compiler and profile, the engine, and the machine.
pub fn version_text(
    package_version: &str,
    engine_version: u32,
    engine_isa: &str,
    protocol_version: u32,
) -> String {
    let machine = Machine::detect();
    format!(
        "{package_version}\ncommit: {} (dirty: {})\nrustc: {}\nprofile: {}\n\
         engine: version {engine_version}, instruction set {engine_isa}\nprotocol: version \
         {protocol_version}\nmachine: {} ({} cores)",
        BUILD.commit, BUILD.dirty, BUILD.rustc, BUILD.profile, machine.cpu_model, machine.cores
    )
}

/// A binary's `-V` text ([`short_version`]) and `--version` text ([`version_text`]), kept for
/// the life of the process: a command-line parser takes them as `&'static str`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct VersionTexts {
    /// `-V`: the package version and the commit.
    pub short: &'static str,
    /// `--version`: the whole build.
    pub long: &'static str,
}

/// The version texts of a binary of package version `package_version` that runs engine
/// `engine_version` on instruction set `engine_isa` and speaks protocol `protocol_version`.
/// Made once per process (each call leaks the two strings).
pub fn version_texts(
    package_version: &str,
    engine_version: u32,
    engine_isa: &str,
    protocol_version: u32,
) -> VersionTexts {
    VersionTexts {
        short: short_version(package_version).leak(),
        long: version_text(
            package_version,
            engine_version,
            engine_isa,
            protocol_version,
        )
        .leak(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_version_texts_name_the_package_the_commit_and_the_engine() {
        let texts = version_texts("1.2.3", 7, "avx2", 9);
        assert_eq!(texts.short, short_version("1.2.3"));
        assert!(
            texts.short.contains(&BUILD.commit_label()),
            "{}",
            texts.short
        );
        assert!(texts.long.starts_with("1.2.3\ncommit: "), "{}", texts.long);
        assert!(
            texts
                .long
                .contains("engine: version 7, instruction set avx2\nprotocol: version 9"),
            "{}",
            texts.long
        );
    }

    #[test]
    fn the_cpu_model_is_the_first_model_name_line() {
        let text = "processor\t: 0\nvendor_id\t: GenuineIntel\nmodel\t\t: 85\n\
                    model name\t: Intel(R) Xeon(R) CPU @ 2.00GHz\nprocessor\t: 1\n\
                    model name\t: other\n";
        assert_eq!(
            cpu_model(text).as_deref(),
            Some("Intel(R) Xeon(R) CPU @ 2.00GHz")
        );
        assert_eq!(cpu_model("processor : 0\n"), None);
    }

    #[test]
    fn the_build_recorded_a_commit_and_a_profile() {
        assert!(!BUILD.commit.is_empty());
        assert!(["true", "false", UNKNOWN].contains(&BUILD.dirty));
        assert!(BUILD.rustc.starts_with("rustc ") || BUILD.rustc == UNKNOWN);
        assert_eq!(BUILD.profile, "debug", "tests build with the debug profile");
    }

    #[test]
    fn records_without_provenance_fields_read_as_unknown() {
        let p: Provenance = serde_json::from_str(r#"{"commit": "abc"}"#).unwrap();
        assert_eq!(p.commit, "abc");
        assert_eq!(p.dirty, UNKNOWN);
        assert_eq!(p.engine_version, 0);
        assert_eq!(p.commit_label(), "abc");
    }
}
