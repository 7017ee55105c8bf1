//! Device layouts: the bytes through the CSV layout parser (and the TOML one),
//! then a parsed layout against a config whose `devices.count` matches it, as
//! `Scenario::from_devices` checks it. Contract: `Ok` or a typed error, never
//! a panic.

#![no_main]

use libfuzzer_sys::fuzz_target;
use ris_uav_scenario::{DeviceLayout, ScenarioConfig};

fn check(layout: &DeviceLayout) {
    let mut config = ScenarioConfig::paper();
    let Ok(count) = u32::try_from(layout.devices.len()) else {
        return;
    };
    config.devices.count = count;
    if let Ok(scenario) = layout.scenario(&config) {
        assert_eq!(scenario.devices.len(), layout.devices.len());
    }
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(layout) = DeviceLayout::from_csv_str(text) {
        check(&layout);
    }
    if let Ok(layout) = DeviceLayout::from_toml_str(text) {
        check(&layout);
    }
});
