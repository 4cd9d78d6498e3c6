//! `bha-server` as a library: the coordinator that farms evaluations out to embedded and remote
//! workers ([`coordinator`]). The command line lives in the binary (`src/main.rs`).

pub mod coordinator;
