//! `bha-worker`: dials a bha-server, pulls tasks, simulates, returns results.

fn main() -> std::process::ExitCode {
    eprintln!("bha-worker: the distributed evaluation lands with issue 5");
    std::process::ExitCode::FAILURE
}
