//! Worker authentication: the shared token, compared in constant time.

use sha2::{Digest, Sha256};
use subtle::ConstantTimeEq;
use tonic::{Request, Status};

use super::error::ServiceError;
use super::hub::Hub;

/// Compares two byte strings in time that depends on neither their content nor their lengths:
/// both are hashed to 32 bytes first, and the digests are compared by `subtle`'s constant-time
/// equality.
pub fn constant_time_eq(a: &[u8], b: &[u8]) -> bool {
    let (da, db) = (Sha256::digest(a), Sha256::digest(b));
    bool::from(da.as_slice().ct_eq(db.as_slice()))
}

/// The gRPC interceptor that admits only callers presenting `authorization: Bearer <token>`.
/// Every refusal is logged with the peer address.
#[derive(Clone)]
pub struct TokenCheck {
    expected: Option<std::sync::Arc<str>>,
    /// Refusals are also recorded here (the dashboard's event log).
    hub: Option<std::sync::Arc<Hub>>,
}

impl TokenCheck {
    /// A check for this token; `None` admits everyone (loopback-only servers).
    pub fn new(token: Option<&str>) -> Self {
        TokenCheck {
            expected: token.map(std::sync::Arc::from),
            hub: None,
        }
    }

    /// The same check, recording every refusal in the hub's telemetry.
    pub(crate) fn reporting_to(mut self, hub: std::sync::Arc<Hub>) -> Self {
        self.hub = Some(hub);
        self
    }

    fn verify(&self, presented: Option<&str>) -> Result<(), &'static str> {
        let Some(expected) = &self.expected else {
            return Ok(());
        };
        let Some(header) = presented else {
            return Err("no token presented");
        };
        let Some(token) = header.strip_prefix("Bearer ") else {
            return Err("the authorization header is not a bearer token");
        };
        if constant_time_eq(token.as_bytes(), expected.as_bytes()) {
            Ok(())
        } else {
            Err("wrong token")
        }
    }
}

impl tonic::service::Interceptor for TokenCheck {
    fn call(&mut self, request: Request<()>) -> Result<Request<()>, Status> {
        let presented = request
            .metadata()
            .get("authorization")
            .map(|v| v.to_str().unwrap_or(""));
        match self.verify(presented) {
            Ok(()) => Ok(request),
            Err(why) => {
                let addr = request.remote_addr();
                let peer = addr.map_or_else(|| "unknown".to_string(), |a| a.to_string());
                tracing::warn!(%peer, "refused a worker: {why}");
                if let Some(hub) = &self.hub {
                    hub.lock().telemetry.refused(addr, why);
                }
                Err(ServiceError::Unauthenticated(why).into())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_and_unequal_strings() {
        assert!(constant_time_eq(b"secret", b"secret"));
        assert!(!constant_time_eq(b"secret", b"secreT"));
        assert!(!constant_time_eq(b"secret", b"secret2"));
        assert!(!constant_time_eq(b"", b"x"));
        assert!(constant_time_eq(b"", b""));
    }

    #[test]
    fn token_check_verdicts() {
        let check = TokenCheck::new(Some("s3cret"));
        assert_eq!(check.verify(Some("Bearer s3cret")), Ok(()));
        assert_eq!(check.verify(None), Err("no token presented"));
        assert_eq!(check.verify(Some("Bearer nope")), Err("wrong token"));
        assert_eq!(
            check.verify(Some("s3cret")),
            Err("the authorization header is not a bearer token")
        );
        assert_eq!(TokenCheck::new(None).verify(None), Ok(()));
    }
}
