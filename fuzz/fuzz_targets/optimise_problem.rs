//! `ris-uav optimise` requests: the bytes through the CLI's own request path
//! (`Optimiser::answer`, what `--input` and every `--jsonl` line use), once as
//! they are and once per solver with the request's `method` replaced, so every
//! solver sees every problem. Contract: an answer or a typed error, never a
//! panic.
//!
//! Differential check of the fast request reader: a request that is answered
//! must get the same answer when its keys are written with escapes, which the
//! fast reader declines, so serde_json reads the whole request.

#![no_main]

use libfuzzer_sys::fuzz_target;
use ris_uav_cli::optimise::Optimiser;
use serde_json::Value;

/// The solvers `optimise` dispatches to, by their request names.
const METHODS: [&str; 5] = ["bcd", "exhaustive", "exact", "random", "quantised"];

/// Largest `Q^M` the target hands to the exhaustive solver (the CLI allows
/// 2^24, seconds per request; the bound keeps each input fast).
const MAX_EXHAUSTIVE: f64 = 4096.0;

/// Whether `request` is an exhaustive search too big for one fuzz input.
fn too_big(request: &Value) -> bool {
    if request.get("method").and_then(Value::as_str) != Some("exhaustive") {
        return false;
    }
    let len = |field: &str| {
        request
            .pointer(&format!("/problem/{field}"))
            .and_then(Value::as_array)
            .map_or(0, Vec::len)
    };
    let elements = len("cascaded") / len("direct").max(1);
    let bits = request.get("bits").and_then(Value::as_u64).unwrap_or(0);
    (bits.min(64) as f64 * elements as f64).exp2() > MAX_EXHAUSTIVE
}

/// `request` as JSON text with the keys of the problem written with an
/// escape (`"\u0070roblem"`), the form only serde_json reads.
fn serde_path(request: &Value) -> String {
    let mut text = request.to_string();
    for (key, escaped) in [
        ("\"problem\":", "\"\\u0070roblem\":"),
        ("\"direct\":", "\"\\u0064irect\":"),
        ("\"cascaded\":", "\"\\u0063ascaded\":"),
        ("\"snr_scale\":", "\"\\u0073nr_scale\":"),
    ] {
        text = text.replace(key, escaped);
    }
    text
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let mut optimiser = Optimiser::default();
    let Ok(mut request) = serde_json::from_str::<Value>(text) else {
        // Not JSON: the request path must say so.
        assert!(optimiser.answer(text).is_err());
        return;
    };
    if !too_big(&request) {
        if let Ok(answer) = optimiser.answer(text) {
            let slow = serde_path(&request);
            assert_eq!(
                optimiser.answer(&slow).ok().as_deref(),
                Some(answer.as_str()),
                "the fast reader and serde_json disagree on {text:?}"
            );
        }
    }
    if !request.is_object() {
        return;
    }
    for method in METHODS {
        request["method"] = Value::from(method);
        if too_big(&request) {
            continue;
        }
        if let Ok(answer) = optimiser.answer(&request.to_string()) {
            let answer: Value = serde_json::from_str(&answer).expect("answers are JSON");
            assert_eq!(answer["method"], method);
        }
    }
});
