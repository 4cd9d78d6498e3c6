//! Generated gRPC code for the `bha.v1` package.

#[allow(clippy::all, clippy::pedantic, missing_docs)]
pub mod v1 {
    tonic::include_proto!("bha.v1");
}
