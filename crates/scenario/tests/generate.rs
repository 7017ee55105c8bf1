//! Generation: determinism, the pinned golden scenario, and invariants.

use proptest::prelude::*;
use ris_uav_scenario::{DataSize, Device, Scenario, ScenarioConfig};

/// The whole paper-preset scenario for seed 0, pinned, so that an accidental
/// change of the generator (or of its RNG) shows. To re-pin after a deliberate
/// change: `UPDATE_GOLDEN=1 cargo test -p ris-uav-scenario --test generate`.
#[test]
fn golden_paper_seed_0() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/paper_seed0.json");
    let scenario = Scenario::generate(&ScenarioConfig::paper(), 0).unwrap();
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        let text = serde_json::to_string_pretty(&scenario.devices).unwrap();
        std::fs::write(path, text + "\n").unwrap();
    }
    let pinned: Vec<Device> =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    assert_eq!(scenario.devices, pinned);
}

#[test]
fn same_seed_same_world_other_seed_other_world() {
    let c = ScenarioConfig::paper();
    let a = Scenario::generate(&c, 42).unwrap();
    assert_eq!(a, Scenario::generate(&c, 42).unwrap());
    let b = Scenario::generate(&c, 43).unwrap();
    assert_ne!(a.devices, b.devices);
    assert_eq!(a.seed, Some(42));
}

#[test]
fn windows_start_uniformly() {
    // Over many devices every start 0..=N-L appears, with about equal counts.
    let mut c = ScenarioConfig::paper();
    c.devices.count = 9_100;
    let s = Scenario::generate(&c, 5).unwrap();
    let mut counts = [0u32; 91];
    for d in &s.devices {
        counts[d.window_start as usize] += 1;
    }
    assert!(
        counts.iter().all(|&k| (60..=145).contains(&k)),
        "{counts:?}"
    );
}

#[test]
fn uniform_data_sizes_stay_in_range() {
    let mut c = ScenarioConfig::paper();
    c.devices.data_bits = DataSize::Uniform {
        min: 40.0,
        max: 60.0,
    };
    let s = Scenario::generate(&c, 1).unwrap();
    assert!(
        s.devices
            .iter()
            .all(|d| (40.0..60.0).contains(&d.data_bits))
    );
    let mean = s.devices.iter().map(|d| d.data_bits).sum::<f64>() / 50.0;
    assert!((45.0..55.0).contains(&mean), "{mean}");
}

#[test]
fn invalid_configs_do_not_generate() {
    let mut c = ScenarioConfig::paper();
    c.devices.count = 0;
    let err = Scenario::generate(&c, 0).unwrap_err();
    assert_eq!(err.field_errors()[0].path, "devices.count");
}

fn config_strategy() -> impl Strategy<Value = ScenarioConfig> {
    (
        1.0..2_000.0f64,
        1.0..2_000.0f64,
        1u32..300,
        1u32..200,
        1u32..400,
        0.0..1.0f64,
        0.0..1.0f64,
    )
        .prop_map(|(x, y, n, l, count, rx, ry)| {
            let mut c = ScenarioConfig::paper();
            c.area.size_x_m = x;
            c.area.size_y_m = y;
            c.time.horizon_slots = n;
            c.devices.window_slots = l.min(n);
            c.devices.count = count;
            c.ris.x_m = rx * x;
            c.ris.y_m = ry * y;
            c.uav.start_x_m = x / 2.0;
            c.uav.start_y_m = y / 2.0;
            c
        })
}

proptest! {
    #[test]
    fn windows_fit_and_positions_lie_in_the_area(c in config_strategy(), seed in any::<u64>()) {
        let s = Scenario::generate(&c, seed).unwrap();
        prop_assert_eq!(s.devices.len(), c.devices.count as usize);
        for d in &s.devices {
            prop_assert!(d.window_start < d.deadline);
            prop_assert!(d.deadline <= c.time.horizon_slots);
            prop_assert_eq!(d.deadline - d.window_start, c.devices.window_slots);
            prop_assert!((0.0..=c.area.size_x_m).contains(&d.position.x));
            prop_assert!((0.0..=c.area.size_y_m).contains(&d.position.y));
            prop_assert_eq!(d.position.z, c.devices.height_m);
            prop_assert!(d.is_active(d.deadline) && !d.is_active(d.window_start));
        }
    }
}
