//! Checkpoints: the bytes split into a sidecar (`checkpoint.json`) and a
//! weights file, written to a scratch directory and read back with
//! `Checkpoint::read` (sidecar JSON, config validation, length and FNV-1a
//! check, safetensors parse); for a checkpoint that reads, the agent built
//! from it (`Checkpoint::agent`: a sidecar describing more network
//! parameters than the weights hold is refused before anything is built,
//! then variable names and shapes are checked against the weights; so the
//! agent has at most as many parameters as the input has bytes).
//!
//! Input layout: byte 0 holds flags (bit 0: set the sidecar's
//! `weights_bytes` and `weights_fnv1a` to the weights part's, so the fuzzer
//! reaches the safetensors parser without forging a hash; bit 1: build the
//! agent), bytes 1-2 the sidecar's length `n` (u16, little-endian), then `n`
//! bytes of sidecar and the weights. Contract: `Ok` or a typed error, never
//! a panic.

#![no_main]

use std::path::PathBuf;
use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;
use ris_uav_env::UavAction;
use ris_uav_rl::ActionSpace;
use ris_uav_ppo::{Checkpoint, SIDECAR};
use serde_json::Value;

/// Name of the weights file the target writes (the seeds' sidecars name it).
const WEIGHTS: &str = "weights.safetensors";

/// The scratch directory of this process.
fn scratch() -> &'static PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir =
            std::env::temp_dir().join(format!("ris-uav-fuzz-checkpoint-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("scratch directory");
        dir
    })
}

/// FNV-1a 64 of `bytes`, as the checkpoint writer hashes the weights.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fuzz_target!(|data: &[u8]| {
    if data.len() < 3 {
        return;
    }
    let (flags, n) = (data[0], usize::from(u16::from_le_bytes([data[1], data[2]])));
    let rest = &data[3..];
    let (sidecar, weights) = rest.split_at(n.min(rest.len()));
    let mut sidecar = sidecar.to_vec();
    if flags & 1 == 1 {
        if let Ok(Value::Object(mut meta)) = serde_json::from_slice::<Value>(&sidecar) {
            meta.insert("weights_bytes".into(), Value::from(weights.len() as u64));
            meta.insert(
                "weights_fnv1a".into(),
                Value::from(format!("{:016x}", fnv1a(weights))),
            );
            sidecar = serde_json::to_vec(&meta).expect("a JSON object serialises");
        }
    }
    let dir = scratch();
    std::fs::write(dir.join(SIDECAR), &sidecar).expect("write the sidecar");
    std::fs::write(dir.join(WEIGHTS), weights).expect("write the weights");
    let Ok(ckpt) = Checkpoint::read(dir) else {
        return;
    };
    if flags & 2 == 0 {
        return;
    }
    let _ = match ckpt.meta.action_space {
        ActionSpace::Discrete { .. } => ckpt.agent::<usize>().map(drop),
        ActionSpace::ChoiceAndSubset { .. } => ckpt.agent::<UavAction>().map(drop),
    };
});
