//! What a result records about the code and the machine that made it: the commit and dirty
//! flag, the compiler and profile, the engine's version and instruction-set path, the CPU model
//! and cores ([`Provenance`], from `bha-build-info`). `config.toml`, `summary.json`, an
//! experiment's `experiment.toml` and its ledger lines carry one.

pub use bha_build_info::Provenance;

/// This build, this engine, this machine.
pub fn current() -> Provenance {
    Provenance::current(bha_sim::ENGINE_VERSION, bha_sim::engine_isa())
}

/// Work that another engine version made, refused: its results could differ in their bits.
/// The remedy this layer knows is the commit that made it; a caller that can allow the change
/// (`allow_engine_change`) names its own way to do so.
#[derive(Debug, thiserror::Error)]
#[error(
    "{what} was made by engine version {was} (commit {was_commit}), this bha-server runs engine \
     version {now} (commit {now_commit}): its results could differ in their bits; continue it \
     with the commit that made it"
)]
pub struct EngineChangeError {
    /// The work (`the run in runs/neat-seed0`).
    pub what: String,
    /// The engine version that made it.
    pub was: u32,
    /// The commit that made it.
    pub was_commit: String,
    /// This build's engine version.
    pub now: u32,
    /// This build's commit.
    pub now_commit: String,
}

/// Refuses to continue, on this engine, work that `stored` says another engine version made
/// (its bits could differ), unless `allow` (the `allow_engine_change` setting). Work recorded
/// without an engine version (written before it was recorded) is continued. `what` names the
/// work.
pub fn check_engine(stored: &Provenance, allow: bool, what: &str) -> Result<(), EngineChangeError> {
    let (was, now) = (stored.engine_version, bha_sim::ENGINE_VERSION);
    if allow || was == 0 || was == now {
        return Ok(());
    }
    Err(EngineChangeError {
        what: what.to_owned(),
        was,
        was_commit: stored.commit_label(),
        now,
        now_commit: bha_build_info::BUILD.commit_label(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn another_engine_version_is_refused_unless_allowed() {
        let mut stored = current();
        assert!(check_engine(&stored, false, "the run").is_ok());
        stored.engine_version = bha_sim::ENGINE_VERSION + 1;
        let err = check_engine(&stored, false, "the run")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains(&format!("engine version {}", bha_sim::ENGINE_VERSION + 1))
                && err.contains(&format!("engine version {}", bha_sim::ENGINE_VERSION)),
            "{err}"
        );
        assert!(check_engine(&stored, true, "the run").is_ok());
        stored.engine_version = 0;
        assert!(check_engine(&stored, false, "the run").is_ok());
    }
}
