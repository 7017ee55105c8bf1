//! The byte form of the built-in environments' episode states
//! ([`Environment::snapshot_state`](crate::Environment::snapshot_state)):
//! JSON with a tag naming the environment, so that a state is never put back
//! into another kind of environment, and random streams written as their exact
//! ChaCha position. Floats round-trip exactly (serde_json's `float_roundtrip`).

use rand_chacha::ChaCha8Rng;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::EnvError;

/// A ChaCha8 stream: seed (hex), stream and word position (decimal, a `u128`).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RngState {
    seed: String,
    stream: u64,
    word_pos: String,
}

impl RngState {
    /// The position of `rng`.
    pub(crate) fn of(rng: &ChaCha8Rng) -> Self {
        RngState {
            seed: rng.get_seed().iter().map(|b| format!("{b:02x}")).collect(),
            stream: rng.get_stream(),
            word_pos: rng.get_word_pos().to_string(),
        }
    }

    /// The generator at this position.
    pub(crate) fn rng(&self) -> Result<ChaCha8Rng, EnvError> {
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

/// `state` as the bytes of environment `kind`.
pub(crate) fn to_bytes<T: Serialize>(kind: &str, state: T) -> Result<Vec<u8>, EnvError> {
    serde_json::to_vec(&Tagged {
        environment: kind.to_string(),
        state,
    })
    .map_err(|e| bad_state(format!("cannot be written: {e}")))
}

/// The state of environment `kind` in `bytes`: an error if they are not one,
/// or are another environment's.
pub(crate) fn from_bytes<T: DeserializeOwned>(kind: &str, bytes: &[u8]) -> Result<T, EnvError> {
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

/// [`EnvError::BadSnapshot`] with `reason`.
pub(crate) fn bad_state(reason: impl Into<String>) -> EnvError {
    EnvError::BadSnapshot {
        reason: reason.into(),
    }
}
