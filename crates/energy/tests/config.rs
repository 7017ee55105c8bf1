//! Selecting a model from configuration.

use approx::assert_relative_eq;
use ris_uav_energy::{
    DeliveredBits, EnergyError, PaperEq13, PaperEq13Params, Propulsion, PropulsionConfig,
    PropulsionModel, RotaryWing, RotaryWingParams,
};

#[test]
fn toml_selects_the_rotary_wing_model() {
    let text = r#"
model = "rotary_wing"
weight_n = 20.0
air_density_kg_m3 = 1.225
rotor_radius_m = 0.4
disc_area_m2 = 0.503
blade_angular_velocity_rad_s = 300.0
rotor_solidity = 0.05
fuselage_drag_ratio = 0.6
profile_drag_coefficient = 0.012
induced_power_correction = 0.1
"#;
    let config: PropulsionConfig = toml::from_str(text).unwrap();
    assert_eq!(config, PropulsionConfig::default());
    config.validate().unwrap();
    let model = config.build().unwrap();
    assert_eq!(model, Propulsion::RotaryWing(RotaryWing::zeng2019()));
    assert_eq!(model, Propulsion::default());
    assert_relative_eq!(model.hover_power(), 168.49, max_relative = 1e-3);
}

#[test]
fn json_round_trips_both_models() {
    let zeng = RotaryWing::zeng2019();
    for config in [
        PropulsionConfig::RotaryWing(RotaryWingParams::zeng2019()),
        PropulsionConfig::PaperEq13(PaperEq13Params::from_rotary_wing(&zeng)),
    ] {
        let json = serde_json::to_string(&config).unwrap();
        let back: PropulsionConfig = serde_json::from_str(&json).unwrap();
        assert_eq!(back, config);
        let toml_text = toml::to_string(&config).unwrap();
        assert_eq!(
            toml::from_str::<PropulsionConfig>(&toml_text).unwrap(),
            config
        );
    }
    let paper = PropulsionConfig::PaperEq13(PaperEq13Params::default())
        .build()
        .unwrap();
    assert_eq!(
        paper,
        Propulsion::PaperEq13(PaperEq13::consistent_with(&zeng))
    );
    let json =
        serde_json::to_value(PropulsionConfig::PaperEq13(PaperEq13Params::default())).unwrap();
    assert_eq!(json["model"], "paper_eq13");
}

#[test]
fn unknown_fields_and_models_are_rejected() {
    let mut value = serde_json::to_value(PropulsionConfig::default()).unwrap();
    value["rotor_radius"] = serde_json::json!(0.4);
    assert!(serde_json::from_value::<PropulsionConfig>(value).is_err());
    let mut value = serde_json::to_value(PropulsionConfig::default()).unwrap();
    value["model"] = serde_json::json!("fixed_wing");
    assert!(serde_json::from_value::<PropulsionConfig>(value).is_err());
    let mut value = serde_json::to_value(PropulsionConfig::default()).unwrap();
    value.as_object_mut().unwrap().remove("weight_n");
    assert!(serde_json::from_value::<PropulsionConfig>(value).is_err());
}

#[test]
fn validate_reports_the_bad_field() {
    let config = PropulsionConfig::PaperEq13(PaperEq13Params {
        mass_kg: 0.0,
        ..PaperEq13Params::default()
    });
    assert!(matches!(
        config.validate(),
        Err(EnergyError::InvalidParameter {
            field: "mass_kg",
            ..
        })
    ));
    assert_eq!(config.validate(), config.build().map(|_| ()));
}

#[test]
fn delivered_bits_mode_is_configurable() {
    assert_eq!(
        serde_json::to_string(&DeliveredBits::AllReceived).unwrap(),
        "\"all_received\""
    );
    assert_eq!(
        serde_json::from_str::<DeliveredBits>("\"served_devices\"").unwrap(),
        DeliveredBits::ServedDevices
    );
    assert!(serde_json::from_str::<DeliveredBits>("\"everything\"").is_err());
}

#[test]
fn the_enum_boxes_and_refs_are_models() {
    let zeng = RotaryWing::zeng2019();
    let boxed: Box<dyn PropulsionModel> = Box::new(PaperEq13::consistent_with(&zeng));
    let by_ref = &zeng;
    assert!(boxed.power(10.0).unwrap() < by_ref.power(10.0).unwrap());
}
