//! Says once, as a build warning of `cargo test --workspace`, how many tests need the paper's
//! data and will not run; with `CI` set, missing data fails the build instead. The count comes
//! from the census of the `bha_paper_data::test_files` gates in the workspace's sources.

use std::path::Path;
use std::process::ExitCode;

use bha_paper_data::{census, for_workspace, in_ci, Missing, AUTHORS_REPOSITORY, ENV, SEE};

fn main() -> ExitCode {
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rerun-if-env-changed={ENV}");
    println!("cargo::rerun-if-env-changed=CI");
    let manifest = std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default();
    let root = Path::new(&manifest).join("../..");
    let census = match census::take(&root) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("the census of the tests that need the paper's data failed: {e}");
            return ExitCode::FAILURE;
        }
    };
    for folder in &census.folders {
        println!("cargo::rerun-if-changed={}", folder.display());
    }
    let data = for_workspace();
    // The data's folder, or the places it was looked for: a place that does not exist makes
    // cargo rerun this script on every build, so the data is noticed as soon as it appears.
    let watched = match &data {
        Ok(d) => vec![d.root().to_path_buf()],
        Err(missing) => missing.places(),
    };
    for place in watched {
        println!("cargo::rerun-if-changed={}", place.display());
    }
    // Why tests cannot run, each said once; the files a checkout of the authors' repository
    // lacks are listed together.
    let mut reasons: Vec<String> = Vec::new();
    let mut lacking: Vec<&str> = Vec::new();
    let mut not_run = 0;
    for u in &census.uses {
        let why = match &data {
            Ok(d) => u.files.iter().find_map(|f| d.path(f).err()),
            Err(missing) => Some(missing.clone()),
        };
        match why {
            None => {}
            Some(Missing::NotInLayout { .. }) => {
                not_run += 1;
                for f in &u.files {
                    let absent = data.as_ref().is_ok_and(|d| d.place(f).is_err());
                    if absent && !lacking.contains(&f.as_str()) {
                        lacking.push(f);
                    }
                }
            }
            Some(why) => {
                not_run += 1;
                let why = why.to_string();
                if !reasons.contains(&why) {
                    reasons.push(why);
                }
            }
        }
    }
    if let (Ok(d), false) = (&data, lacking.is_empty()) {
        lacking.sort_unstable();
        reasons.push(format!(
            "{} is a checkout of {AUTHORS_REPOSITORY}, which has only the morphologies, not {}: \
             set {ENV} to a folder holding morphologies/ and reference/",
            d.root().display(),
            lacking.join(", ")
        ));
    }
    if not_run == 0 {
        return ExitCode::SUCCESS;
    }
    let total = census.uses.len();
    let counted = if not_run == total {
        format!("{total} tests need the paper's data")
    } else {
        format!("{not_run} of the {total} tests that need the paper's data need files it lacks")
    };
    let reasons = reasons.join("; ");
    if in_ci() {
        eprintln!(
            "error: {counted}, and CI is set, so they must run: {reasons}; {SEE} (set {ENV} to \
             the data's folder)"
        );
        return ExitCode::FAILURE;
    }
    println!("cargo::warning={counted}: not run; {SEE} ({reasons})");
    ExitCode::SUCCESS
}
