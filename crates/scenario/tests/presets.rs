//! Presets: each validates, round-trips through TOML and JSON, and the embedded
//! files agree with the constructors.

use ris_uav_scenario::{
    DataSize, ScenarioConfig, ScenarioError, SweepParameter, SweepSetting, SweepSpec, preset_toml,
    scenario_presets, sweep_presets,
};

#[test]
fn every_scenario_preset_validates_and_round_trips() {
    for (name, _) in scenario_presets() {
        let config = ScenarioConfig::preset(name).unwrap();
        config.validate().unwrap();
        let toml = config.to_toml_string().unwrap();
        let back = ScenarioConfig::from_toml_str(&toml).unwrap();
        assert_eq!(back, config, "TOML round trip of `{name}`");
        assert_eq!(
            back.to_toml_string().unwrap(),
            toml,
            "TOML text of `{name}` is stable"
        );
        let json = config.to_json_string();
        assert_eq!(
            ScenarioConfig::from_json_str(&json).unwrap(),
            config,
            "JSON round trip of `{name}`"
        );
    }
}

#[test]
fn embedded_files_equal_the_constructors() {
    assert_eq!(
        ScenarioConfig::preset("paper").unwrap(),
        ScenarioConfig::paper()
    );
    assert_eq!(
        ScenarioConfig::preset("fig4").unwrap(),
        ScenarioConfig::fig4()
    );
    // `ris-regime` is the paper preset with exactly two channel values changed.
    let mut regime = ScenarioConfig::paper();
    regime.channel.beta_1 = 3.35;
    regime.channel.rho_db = 0.0;
    assert_eq!(ScenarioConfig::preset("ris-regime").unwrap(), regime);
    assert_eq!(
        ScenarioConfig::preset("multi-uav").unwrap(),
        ScenarioConfig::multi_uav()
    );
    // The paper file is complete: parsing it does not lean on defaults.
    let text = preset_toml("paper").unwrap();
    for section in [
        "[area]",
        "[time]",
        "[devices]",
        "[ris]",
        "[uav]",
        "[uav.propulsion]",
        "[radio]",
        "[channel]",
    ] {
        assert!(text.contains(section), "paper.toml lacks {section}");
    }
}

#[test]
fn paper_preset_has_the_papers_numbers() {
    let c = ScenarioConfig::paper();
    assert_eq!((c.area.size_x_m, c.area.size_y_m), (300.0, 300.0));
    assert_eq!(c.devices.count, 50);
    assert_eq!(c.devices.data_bits, DataSize::Fixed(50.0));
    assert_eq!((c.ris.elements, c.ris.bits), (100, 2));
    assert_eq!(
        (c.uav.altitude_m, c.ris.z_m, c.devices.height_m),
        (50.0, 1.0, 1.0)
    );
    assert_eq!(c.radio.channels, 3);
    assert_eq!(f64::from(c.devices.window_slots) * c.channel.slot_s, 10.0);
    assert_eq!(
        (c.channel.tx_power_dbm, c.channel.noise_dbm),
        (20.0, -110.0)
    );
    assert_eq!(
        (c.channel.eta_1, c.channel.eta_2, c.channel.alpha),
        (11.95, 0.136, 4.0)
    );
    assert_eq!(c.channel.bandwidth_hz * c.channel.slot_s, 1.0);
    let f = ScenarioConfig::fig4();
    assert_eq!((f.devices.count, f.ris.elements), (10, 50));
    assert_eq!(f.devices.data_bits, DataSize::Fixed(60.0));
}

#[test]
fn sweep_presets_vary_what_they_say() {
    let names: Vec<_> = sweep_presets().collect();
    assert_eq!(names, ["fig5", "fig6", "fig7", "fig8"]);
    for name in names {
        let spec = SweepSpec::preset(name).unwrap();
        let points = spec.points().unwrap();
        assert_eq!(points.len(), spec.values.len());
        for (value, config) in points {
            let got = match spec.parameter {
                SweepParameter::RisElements => f64::from(config.ris.elements),
                SweepParameter::DeviceCount => f64::from(config.devices.count),
                SweepParameter::DataBits => match config.devices.data_bits {
                    DataSize::Fixed(z) => z,
                    other => panic!("sweep made a size other than fixed: {other:?}"),
                },
                SweepParameter::FleetUavs => f64::from(config.fleet.uavs),
                SweepParameter::MinSeparation => config.fleet.min_separation_m,
                other => panic!("unknown sweep parameter {other:?}"),
            };
            assert_eq!(got, value, "{name}");
        }
    }
    assert_eq!(
        SweepSpec::preset("fig5").unwrap().values,
        [0.0, 25.0, 50.0, 75.0, 100.0]
    );
    assert_eq!(
        SweepSpec::preset("fig6").unwrap().parameter,
        SweepParameter::DeviceCount
    );
}

/// The settings apply before the swept parameter, at every point: a sweep
/// of `U` on `multi-uav` without the RIS keeps `M = 0` and the preset's
/// `d_min` everywhere, and its files omit an empty `set`.
#[test]
fn sweep_settings_hold_at_every_point() {
    let spec = SweepSpec {
        description: "U without the RIS".into(),
        base: "multi-uav".into(),
        parameter: SweepParameter::FleetUavs,
        values: vec![1.0, 2.0, 4.0],
        set: vec![SweepSetting {
            parameter: SweepParameter::RisElements,
            value: 0.0,
        }],
    };
    let multi = ScenarioConfig::preset("multi-uav").unwrap();
    for (value, config) in spec.points().unwrap() {
        assert_eq!(f64::from(config.fleet.uavs), value);
        assert_eq!(config.ris.elements, 0);
        assert_eq!(config.fleet.min_separation_m, multi.fleet.min_separation_m);
        assert_eq!(config.devices, multi.devices);
    }
    assert_eq!(spec.base_config().unwrap().ris.elements, 0);
    let plain = SweepSpec::preset("fig5").unwrap();
    let json = serde_json::to_string(&plain).unwrap();
    assert!(!json.contains("\"set\""), "{json}");
}

#[test]
fn sweeps_refuse_values_they_would_have_to_round() {
    let spec = SweepSpec::preset("fig5").unwrap();
    let err = spec.apply(&ScenarioConfig::paper(), 12.5).unwrap_err();
    assert_eq!(err.field_errors()[0].path, "ris.elements");
    let err = spec.apply(&ScenarioConfig::paper(), -1.0).unwrap_err();
    assert_eq!(err.field_errors()[0].path, "ris.elements");
}

#[test]
fn sweeps_refuse_repeated_values() {
    let mut spec = SweepSpec::preset("fig5").unwrap();
    spec.values.push(50.0);
    let err = spec.points().unwrap_err();
    assert_eq!(err.field_errors()[0].path, "values");
}

#[test]
fn unknown_presets_list_the_known_ones() {
    let err = ScenarioConfig::preset("fig9").unwrap_err();
    assert!(matches!(err, ScenarioError::UnknownPreset { .. }));
    let text = err.to_string();
    assert!(
        text.contains("fig9") && text.contains("paper") && !text.contains("fig8"),
        "{text}"
    );
    let err = SweepSpec::preset("fig9").unwrap_err().to_string();
    assert!(err.contains("fig8") && !err.contains("paper"), "{err}");
    assert!(
        preset_toml("fig9")
            .unwrap_err()
            .to_string()
            .contains("paper, fig4, ris-regime, multi-uav, fig5")
    );
    assert!(SweepSpec::preset("paper").is_err());
}

/// The default spread: one UAV at the configured start (the paper), several
/// evenly on a circle around it, inside the area and apart.
#[test]
fn the_fleet_starts_spread_and_keep_apart() {
    let paper = ScenarioConfig::paper();
    assert_eq!(paper.uav_starts(), vec![[150.0, 150.0]]);
    let multi = ScenarioConfig::multi_uav();
    let starts = multi.uav_starts();
    assert_eq!(starts.len(), 3);
    assert_eq!(starts[0], [225.0, 150.0]);
    for (a, p) in starts.iter().enumerate() {
        assert!((0.0..=300.0).contains(&p[0]) && (0.0..=300.0).contains(&p[1]));
        let r = (p[0] - 150.0).hypot(p[1] - 150.0);
        assert!((r - 75.0).abs() < 1e-9, "UAV {a} at {r} m from the centre");
        for q in &starts[a + 1..] {
            let d = (p[0] - q[0]).hypot(p[1] - q[1]);
            assert!((d - 75.0 * 3f64.sqrt()).abs() < 1e-9, "{d}");
        }
    }
}

/// A change to a config.
type Change = Box<dyn Fn(&mut ScenarioConfig)>;

/// Bad fleets: every problem named with its path and value.
#[test]
fn bad_fleets_are_refused_naming_the_field() {
    let cases: Vec<(Change, &str, &str)> = vec![
        (Box::new(|c| c.fleet.uavs = 0), "fleet.uavs", "0"),
        (Box::new(|c| c.fleet.uavs = 17), "fleet.uavs", "17"),
        (
            Box::new(|c| c.fleet.min_separation_m = -1.0),
            "fleet.min_separation_m",
            "-1",
        ),
        (
            Box::new(|c| c.fleet.min_separation_m = f64::NAN),
            "fleet.min_separation_m",
            "NaN",
        ),
        (
            Box::new(|c| c.fleet.starts = vec![[10.0, 10.0]]),
            "fleet.starts",
            "1 positions",
        ),
        (
            Box::new(|c| c.fleet.starts = vec![[10.0, 10.0], [400.0, 10.0], [50.0, 50.0]]),
            "fleet.starts[1].x",
            "400",
        ),
        (
            Box::new(|c| c.fleet.starts = vec![[10.0, 10.0], [15.0, 10.0], [50.0, 50.0]]),
            "fleet.starts",
            "UAVs 0 and 1 start 5 m apart",
        ),
        (
            Box::new(|c| c.fleet.min_separation_m = 200.0),
            "fleet.starts",
            "UAVs 0 and 1 start",
        ),
    ];
    for (change, path, value) in cases {
        let mut config = ScenarioConfig::multi_uav();
        change(&mut config);
        let Err(ScenarioError::Invalid(errors)) = config.validate() else {
            panic!("{path} = {value} accepted");
        };
        assert!(
            errors
                .0
                .iter()
                .any(|e| e.path == path && e.value.contains(value)),
            "{path} = {value}: {errors}"
        );
    }
}
