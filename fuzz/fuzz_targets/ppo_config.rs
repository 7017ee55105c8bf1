//! PPO and learned-controller configs: the bytes as JSON and as TOML into
//! `PpoConfig` and `ControllerConfig` (what `ris-uav train --ppo-config` and
//! `--controller-config` read), then `validate`. Contract: `Ok` or a typed
//! error, never a panic.

#![no_main]

use libfuzzer_sys::fuzz_target;
use ris_uav_ppo::PpoConfig;
use ris_uav_agents::ControllerConfig;

fn ppo(config: &PpoConfig) {
    if config.validate().is_ok() {
        assert!(config.batch_size() >= 1);
        assert!(config.num_iterations() >= 1);
    }
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(config) = serde_json::from_str::<PpoConfig>(text) {
        ppo(&config);
    }
    if let Ok(config) = toml::from_str::<PpoConfig>(text) {
        ppo(&config);
    }
    if let Ok(config) = serde_json::from_str::<ControllerConfig>(text) {
        let _ = config.validate();
    }
    if let Ok(config) = toml::from_str::<ControllerConfig>(text) {
        let _ = config.validate();
    }
});
