//! The `bha.v1` protocol: the generated gRPC code ([`v1`], from `bha/v1/coordinator.proto`,
//! compiled at build time by protox: no system `protoc` is needed) and the conversions between
//! its messages and the domain types of `bha-eval` ([`convert`]), with the validation of
//! everything that arrives.

#[allow(clippy::all, clippy::pedantic, missing_docs)]
pub mod v1 {
    tonic::include_proto!("bha.v1");

    /// The protocol revision this build speaks (`Hello.protocol`).
    pub const PROTOCOL: u32 = 1;

    /// The encoded `FileDescriptorSet` of `bha/v1/*.proto` (what gRPC reflection serves).
    pub const FILE_DESCRIPTOR_SET: &[u8] =
        include_bytes!(concat!(env!("OUT_DIR"), "/bha_v1_descriptor.bin"));
}

pub mod convert;

pub use convert::{WireError, WireLimits};

/// The protocol revision this build speaks: one home for it ([`v1::PROTOCOL`]).
pub const PROTOCOL_VERSION: u32 = v1::PROTOCOL;
