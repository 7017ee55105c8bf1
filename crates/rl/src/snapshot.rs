//! A byte form for episode states
//! ([`Environment::snapshot_state`](crate::Environment::snapshot_state)), the
//! one the built-in environments use and any environment may: JSON with a tag
//! naming the environment, so that a state is never put back into another
//! kind of environment, and random streams written as their exact ChaCha
//! position. Floats round-trip exactly (serde_json's `float_roundtrip`).
//!
//! ```
//! use ris_uav_rl::snapshot::{RngState, from_bytes, to_bytes};
//! use rand::{RngCore, SeedableRng};
//! use rand_chacha::ChaCha8Rng;
//!
//! let mut rng = ChaCha8Rng::seed_from_u64(7);
//! rng.next_u64();
//! let bytes = to_bytes("my-task", (3u32, RngState::of(&rng)))?;
//! let (step, stream): (u32, RngState) = from_bytes("my-task", &bytes)?;
//! assert_eq!(step, 3);
//! assert_eq!(stream.rng()?.next_u64(), rng.next_u64());
//! assert!(from_bytes::<(u32, RngState)>("cartpole", &bytes).is_err());
//! # Ok::<(), ris_uav_rl::RlError>(())
//! ```

use rand_chacha::ChaCha8Rng;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::RlError;

/// The exact position of a ChaCha8 stream: seed (hex), stream and word
/// position (decimal, a `u128`).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RngState {
    seed: String,
    stream: u64,
    word_pos: String,
}

impl RngState {
    /// The position of `rng`.
    pub fn of(rng: &ChaCha8Rng) -> Self {
        RngState {
            seed: rng.get_seed().iter().map(|b| format!("{b:02x}")).collect(),
            stream: rng.get_stream(),
            word_pos: rng.get_word_pos().to_string(),
        }
    }

    /// The generator at this position.
    pub fn rng(&self) -> Result<ChaCha8Rng, RlError> {
        use rand::SeedableRng;
        let bad = |what: &str| bad_state(format!("random stream {what}"));
        if self.seed.len() != 64 || !self.seed.is_ascii() {
            return Err(bad("seed is not 64 hex digits"));
        }
        let mut seed = [0u8; 32];
        for (i, b) in seed.iter_mut().enumerate() {
            *b = u8::from_str_radix(&self.seed[2 * i..2 * i + 2], 16)
                .map_err(|_| bad("seed is not 64 hex digits"))?;
        }
        let mut rng = ChaCha8Rng::from_seed(seed);
        rng.set_stream(self.stream);
        rng.set_word_pos(
            self.word_pos
                .parse()
                .map_err(|_| bad("word position is not a number"))?,
        );
        Ok(rng)
    }
}

/// A state tagged with the environment that wrote it.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Tagged<T> {
    environment: String,
    state: T,
}

/// `state` as the bytes of an environment of kind `kind` (the tag that
/// [`from_bytes`] checks).
pub fn to_bytes<T: Serialize>(kind: &str, state: T) -> Result<Vec<u8>, RlError> {
    serde_json::to_vec(&Tagged {
        environment: kind.to_string(),
        state,
    })
    .map_err(|e| bad_state(format!("cannot be written: {e}")))
}

/// The state of an environment of kind `kind` in `bytes`:
/// [`RlError::BadSnapshot`] if they are not one, or are another kind's.
pub fn from_bytes<T: DeserializeOwned>(kind: &str, bytes: &[u8]) -> Result<T, RlError> {
    #[derive(Deserialize)]
    struct Tag {
        environment: String,
    }
    let tag: Tag = serde_json::from_slice(bytes)
        .map_err(|e| bad_state(format!("not an environment's episode state ({e})")))?;
    if tag.environment != kind {
        return Err(bad_state(format!(
            "written by a `{}` environment, restored into a `{kind}`",
            tag.environment
        )));
    }
    let tagged: Tagged<T> = serde_json::from_slice(bytes)
        .map_err(|e| bad_state(format!("unreadable `{kind}` state ({e})")))?;
    Ok(tagged.state)
}

/// [`RlError::BadSnapshot`] with `reason`, for an environment's own checks
/// of a state it reads.
pub fn bad_state(reason: impl Into<String>) -> RlError {
    RlError::BadSnapshot {
        reason: reason.into(),
    }
}
