//! Configs from Python: a preset or a TOML/JSON file, overlaid by a dict.

use std::path::Path;

use ris_uav_env::{EnvConfig, PhaseMethod};
use ris_uav_scenario::ScenarioConfig;
use serde_json::Value;

use crate::error::{Failure, invalid};

/// The scenario config of a preset (`"paper"` when neither a preset nor a
/// file is given) or of a `.toml`/`.json` file, with `overlay` (a JSON object
/// in the config's shape) laid over it, validated.
///
/// The overlay merges section by section: `{"devices": {"count": 10}}` changes
/// one field and keeps the others. A value whose keys do not all exist in the
/// base (a different variant of an enum, such as `data_bits = {uniform =
/// ...}` over `{fixed = 50}`, or a propulsion of another `model`) replaces the
/// base value whole; unknown fields are then reported by the parser.
pub(crate) fn scenario_config(
    preset: Option<&str>,
    path: Option<&str>,
    overlay: Option<&str>,
) -> Result<ScenarioConfig, Failure> {
    let base = match (preset, path) {
        (Some(_), Some(_)) => {
            return Err(Failure::Invalid(
                "give either `preset` or `toml_path`, not both".into(),
            ));
        }
        (_, Some(path)) => ScenarioConfig::load(Path::new(path)).map_err(invalid)?,
        (preset, None) => ScenarioConfig::preset(preset.unwrap_or("paper")).map_err(invalid)?,
    };
    let Some(overlay) = overlay else {
        return Ok(base);
    };
    let overlay: Value = serde_json::from_str(overlay)
        .map_err(|e| Failure::Invalid(format!("`config` is not a JSON document: {e}")))?;
    if !overlay.is_object() {
        return Err(Failure::Invalid(format!(
            "`config` must be a dict of config sections, got {overlay}"
        )));
    }
    let mut merged = serde_json::to_value(&base).map_err(invalid)?;
    merge(&mut merged, overlay);
    let config: ScenarioConfig = typed("config", merged)?;
    config.validate().map_err(invalid)?;
    Ok(config)
}

/// `value` as a `T`, or an error naming the argument and the dotted path of
/// the field that does not fit.
fn typed<T: serde::de::DeserializeOwned>(argument: &str, value: Value) -> Result<T, Failure> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        let message = e.into_inner();
        if path == "." {
            Failure::Invalid(format!("`{argument}`: {message}"))
        } else {
            Failure::Invalid(format!("`{argument}`: `{path}`: {message}"))
        }
    })
}

/// Lays `overlay` over `base` (see [`scenario_config`]).
fn merge(base: &mut Value, overlay: Value) {
    match (base, overlay) {
        (Value::Object(b), Value::Object(o))
            if o.keys().all(|k| b.contains_key(k))
                && o.get("model").is_none_or(|m| b.get("model") == Some(m)) =>
        {
            for (k, v) in o {
                if let Some(slot) = b.get_mut(&k) {
                    merge(slot, v);
                }
            }
        }
        (b, o) => *b = o,
    }
}

/// The environment settings: `env_config` (a JSON object of
/// [`EnvConfig`]'s fields, `{}` for the defaults) with `phase`, when given,
/// replacing its `phases`.
pub(crate) fn env_config(env_config: &str, phase: Option<&str>) -> Result<EnvConfig, Failure> {
    let value: Value = serde_json::from_str(env_config)
        .map_err(|e| Failure::Invalid(format!("`env_config` is not a JSON document: {e}")))?;
    let mut config: EnvConfig = typed("env_config", value)?;
    if let Some(phase) = phase {
        config.phases = phase_method(phase)?;
    }
    config.validate().map_err(invalid)?;
    Ok(config)
}

/// The phase method of `name`, as the config files spell it.
pub(crate) fn phase_method(name: &str) -> Result<PhaseMethod, Failure> {
    serde_json::from_value(Value::String(name.to_string())).map_err(|_| {
        Failure::Invalid(format!(
            "`phase` = {name:?}: expected one of \"bcd\", \"exact_single_user\", \
             \"quantised_alignment\", \"random\", \"no_ris\""
        ))
    })
}
