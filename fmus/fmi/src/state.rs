//! Model state as bytes without pointers: postcard encoding of a serde type. A saved state
//! restores bit-identically, also in a fresh instance of the same FMU.

use crate::model::{Error, Result};

/// Encode a model's state (`Model::save_state`).
pub fn encode<T: serde::Serialize>(state: &T) -> Result<Vec<u8>> {
    postcard::to_stdvec(state)
        .map_err(|e| Error::new(format!("cannot serialize the FMU state: {e}")))
}

/// Decode bytes from [`encode`] (`Model::load_state`).
pub fn decode<T: serde::de::DeserializeOwned>(bytes: &[u8]) -> Result<T> {
    postcard::from_bytes(bytes).map_err(|e| {
        Error::new(format!(
            "FMU state bytes are corrupt or come from another FMU or version: {e}"
        ))
    })
}
