//! Records the commit, the dirty flag, the compiler and the profile for `bha-build-info`.
//! Never fails: what cannot be found is "unknown". `BHA_GIT_COMMIT` / `BHA_GIT_DIRTY` override
//! git (a build without `.git`, e.g. the container image, passes them in).

use std::path::{Path, PathBuf};
use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// Watch the files that change when the commit or the tree's state changes, and nothing else,
/// so that an ordinary build stays incremental.
fn watch_git() {
    let (Some(git_dir), Some(common_dir)) = (
        git(&["rev-parse", "--absolute-git-dir"]),
        git(&["rev-parse", "--git-common-dir"]).map(PathBuf::from),
    ) else {
        return;
    };
    let git_dir = PathBuf::from(git_dir);
    let common_dir = if common_dir.is_absolute() {
        common_dir
    } else {
        std::env::current_dir().unwrap_or_default().join(common_dir)
    };
    let watch = |p: &Path| {
        if p.exists() {
            println!("cargo:rerun-if-changed={}", p.display());
        }
    };
    watch(&git_dir.join("HEAD"));
    watch(&git_dir.join("index"));
    watch(&common_dir.join("packed-refs"));
    if let Some(reference) = git(&["symbolic-ref", "-q", "HEAD"]) {
        watch(&common_dir.join(reference));
    }
}

fn main() {
    println!("cargo:rerun-if-env-changed=BHA_GIT_COMMIT");
    println!("cargo:rerun-if-env-changed=BHA_GIT_DIRTY");
    println!("cargo:rerun-if-changed=build.rs");
    let env_commit = std::env::var("BHA_GIT_COMMIT")
        .ok()
        .filter(|c| !c.trim().is_empty());
    let commit = match &env_commit {
        Some(c) => c.trim().chars().take(12).collect(),
        None => {
            watch_git();
            git(&["rev-parse", "--short=8", "HEAD"]).unwrap_or_else(|| "unknown".into())
        }
    };
    let dirty = match std::env::var("BHA_GIT_DIRTY") {
        Ok(v) => match v.trim() {
            "1" | "true" | "yes" => "true",
            "0" | "false" | "no" => "false",
            _ => "unknown",
        },
        Err(_) if env_commit.is_some() => "unknown",
        Err(_) => match git(&["status", "--porcelain", "--untracked-files=no"]) {
            Some(s) if s.is_empty() => "false",
            Some(_) => "true",
            None => "unknown",
        },
    };
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let rustc_version = Command::new(rustc)
        .arg("-V")
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_else(|| "unknown".into());
    let profile = std::env::var("PROFILE").unwrap_or_else(|_| "unknown".into());
    println!("cargo:rustc-env=BHA_BUILD_COMMIT={commit}");
    println!("cargo:rustc-env=BHA_BUILD_DIRTY={dirty}");
    println!("cargo:rustc-env=BHA_BUILD_RUSTC={rustc_version}");
    println!("cargo:rustc-env=BHA_BUILD_PROFILE={profile}");
}
