//! Scenario documents: the bytes as TOML and as JSON through the scenario
//! crate's parser and `validate`, then, for a valid config, generation with a
//! seed and (for small worlds) the channel model of the generated world; the
//! bytes as a sweep spec through `SweepSpec::points`. Contract: `Ok` or a
//! typed error, never a panic.

#![no_main]

use libfuzzer_sys::fuzz_target;
use ris_uav_channel::{Channel, DeviceRisChannels};
use ris_uav_scenario::{Scenario, ScenarioConfig, SweepSpec};

/// Largest `devices x elements` whose device-RIS channels the target builds
/// (the channel model is linear in it; the bound keeps each input fast).
const MAX_CHANNEL_ENTRIES: usize = 1 << 16;

fn check(config: &ScenarioConfig) {
    if config.validate().is_err() {
        return;
    }
    let scenario = Scenario::generate(config, 7).expect("a valid config generates");
    assert_eq!(scenario.devices.len(), config.devices.count as usize);
    // What the generator promises of every device.
    for d in &scenario.devices {
        assert!(d.window_start < d.deadline && d.deadline <= config.time.horizon_slots);
    }
    // The config round-trips through both formats.
    let text = config
        .to_toml_string()
        .expect("a config serialises to TOML");
    let again = ScenarioConfig::from_toml_str(&text).expect("its own TOML parses");
    again.validate().expect("its own TOML validates");
    let json = config.to_json_string();
    ScenarioConfig::from_json_str(&json)
        .expect("its own JSON parses")
        .validate()
        .expect("its own JSON validates");

    let elements = config.ris.elements as usize;
    if scenario.devices.len() * elements.max(1) <= MAX_CHANNEL_ENTRIES {
        let channel = Channel::new(config.channel.clone()).expect("a valid config's channel");
        let _ = DeviceRisChannels::new(
            &channel,
            scenario.ris_position(),
            &scenario.device_positions(),
            elements,
        )
        .expect("a valid world's channels");
    }
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(config) = ScenarioConfig::from_toml_str(text) {
        check(&config);
    }
    if let Ok(config) = ScenarioConfig::from_json_str(text) {
        check(&config);
    }
    if let Ok(spec) = toml::from_str::<SweepSpec>(text) {
        let _ = spec.points();
    }
});
