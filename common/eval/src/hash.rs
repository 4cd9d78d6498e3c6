//! Content hashes: how contexts, substrates and run files are identified.

use bha_evo::hyperneat::Substrate;
use sha2::{Digest, Sha256};

use crate::EvalError;

/// Lower-case hex SHA-256 of some bytes.
pub fn sha256_hex(bytes: &[u8]) -> String {
    hex::encode(Sha256::digest(bytes))
}

/// The id of a HyperNEAT substrate: the lower-case hex SHA-256 of its JSON form. A HyperNEAT
/// genome names the substrate it paints by this id.
pub fn substrate_id(substrate: &Substrate) -> Result<String, EvalError> {
    let json = serde_json::to_string(substrate).map_err(|e| EvalError::Serialise {
        what: "the substrate",
        problem: e.to_string(),
    })?;
    Ok(sha256_hex(json.as_bytes()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sha256_of_a_known_message() {
        // FIPS 180-2, appendix B.1.
        assert_eq!(
            sha256_hex(b"abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }
}
