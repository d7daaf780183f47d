//! The snapshot of an instance that an FMU state holds (fmi2GetFMUstate, fmi3GetFMUState) and
//! its serialized form: a magic tag with the layout's version, then postcard bytes without
//! pointers, so that bytes of another layout or another program are refused, never misread.
//! Which description made a snapshot (GUID, instantiationToken) travels with it.

use crate::model::Values;
use crate::state_machine::State;

/// A snapshot of an instance (fmi2GetFMUstate, fmi3GetFMUState); serialized as postcard bytes
/// without pointers.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub struct Snapshot {
    /// The GUID (FMI 2.0) or instantiationToken (FMI 3.0) of the instance that made it.
    pub guid: String,
    pub state: State,
    pub time: f64,
    /// The experiment's start time and stop time (fmi2SetupExperiment, which FMI 2.0 calls in
    /// the instantiated state, or fmi3EnterInitializationMode): a state saved before
    /// initialization carries them to the model a restored instance builds, a fresh instance
    /// included.
    pub start_time: f64,
    pub stop: Option<f64>,
    pub needs_init: bool,
    pub values: Values,
    /// The model's state; None where no model was built yet (before initialization).
    pub model: Option<Vec<u8>>,
}

/// Serialized bytes of a snapshot: a magic tag, then postcard. The tag's third byte is the
/// layout's version (3: the experiment's start and stop time are part of it), so bytes of an
/// earlier layout are refused as not a marths FMU state rather than misread.
pub const STATE_MAGIC: &[u8; 8] = b"MARTHS\x03\x00";

/// Encode a snapshot for fmi2SerializeFMUstate.
pub fn encode_snapshot(s: &Snapshot) -> std::result::Result<Vec<u8>, String> {
    let mut out = STATE_MAGIC.to_vec();
    out.extend(postcard::to_stdvec(s).map_err(|e| e.to_string())?);
    Ok(out)
}

/// Decode bytes of [`encode_snapshot`]; anything else is refused with the reason.
pub fn decode_snapshot(bytes: &[u8]) -> std::result::Result<Snapshot, String> {
    let body = bytes
        .strip_prefix(STATE_MAGIC.as_slice())
        .ok_or("the bytes are not a serialized marths FMU state")?;
    postcard::from_bytes(body).map_err(|e| format!("the serialized FMU state is corrupt: {e}"))
}
