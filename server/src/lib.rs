//! `bha-server` as a library: the coordinator that farms evaluations out to embedded and remote
//! workers ([`coordinator`]), which is also the [`bha_lab::Evaluator`] of the runs the command
//! line starts. The command line lives in the binary (`src/main.rs`); runs, experiments and
//! reports are `bha-lab`, the evaluation itself `bha-eval`.

pub mod coordinator;
pub mod dashboard;
