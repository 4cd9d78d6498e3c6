//! `bha-lab`: what a researcher does with the evolution — runs, experiments, statistics, figures
//! and reports. Reads and writes files; no networking and no async (evaluations come through an
//! evaluator that the server implements).

pub mod figures;
