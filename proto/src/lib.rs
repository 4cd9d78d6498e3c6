//! Generated gRPC code for the `bha.v1` package (see `bha/v1/coordinator.proto`), compiled at
//! build time by protox: no system `protoc` is needed.

#[allow(clippy::all, clippy::pedantic, missing_docs)]
pub mod v1 {
    tonic::include_proto!("bha.v1");

    /// The protocol revision this build speaks (`Hello.protocol`).
    pub const PROTOCOL: u32 = 1;
}
