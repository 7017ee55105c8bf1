//! The census of bad inputs of the propulsion model: every bad value below is
//! refused with a typed [`EnergyError`] naming the field and the value, and
//! none panics. The speed search's grid is tested at its maximum and just
//! past it.

use ris_uav_energy::{
    DeliveredBits, DeviceBits, EnergyError, EnergyMeter, MeterReading, PaperEq13, PaperEq13Params,
    PropulsionConfig, RotaryWing, RotaryWingParams, Speed, SpeedSearch, constant_speed_energy,
    energy_efficiency_bits_per_kj, hover_energy, speeds_energy, trajectory_energy,
};

/// Asserts `result` is `InvalidParameter` for `field` carrying `value`.
fn assert_invalid<T: std::fmt::Debug>(result: Result<T, EnergyError>, field: &str, value: f64) {
    match result {
        Err(EnergyError::InvalidParameter {
            field: got,
            value: v,
            ..
        }) => {
            assert_eq!(got, field);
            assert_eq!(v.to_bits(), value.to_bits(), "{v} against {value}");
        }
        other => panic!("expected InvalidParameter for {field}, got {other:?}"),
    }
}

/// Breaks one rotary-wing parameter and checks both the model and the
/// config (as a scenario would hold it) refuse it by name.
macro_rules! bad_rotary {
    ($test:ident, $field:ident = $value:expr) => {
        #[test]
        fn $test() {
            let mut p = RotaryWingParams::zeng2019();
            p.$field = $value;
            assert_invalid(RotaryWing::new(p), stringify!($field), $value);
            assert_invalid(
                PropulsionConfig::RotaryWing(p).validate(),
                stringify!($field),
                $value,
            );
        }
    };
}

bad_rotary!(zero_weight, weight_n = 0.0);
bad_rotary!(nan_air_density, air_density_kg_m3 = f64::NAN);
bad_rotary!(negative_rotor_radius, rotor_radius_m = -0.4);
bad_rotary!(infinite_disc_area, disc_area_m2 = f64::INFINITY);
bad_rotary!(
    zero_blade_angular_velocity,
    blade_angular_velocity_rad_s = 0.0
);
bad_rotary!(negative_rotor_solidity, rotor_solidity = -0.05);
bad_rotary!(nan_fuselage_drag_ratio, fuselage_drag_ratio = f64::NAN);
bad_rotary!(
    zero_profile_drag_coefficient,
    profile_drag_coefficient = 0.0
);
bad_rotary!(
    negative_induced_power_correction,
    induced_power_correction = -0.1
);

/// Breaks one parameter of the paper's eq. 13 model.
macro_rules! bad_eq13 {
    ($test:ident, $field:ident = $value:expr) => {
        #[test]
        fn $test() {
            let mut p = PaperEq13Params::default();
            p.$field = $value;
            assert_invalid(PaperEq13::new(p), stringify!($field), $value);
            assert_invalid(
                PropulsionConfig::PaperEq13(p).validate(),
                stringify!($field),
                $value,
            );
        }
    };
}

bad_eq13!(nan_blade_profile_power, blade_profile_power_w = f64::NAN);
bad_eq13!(zero_tip_speed, tip_speed_m_s = 0.0);
bad_eq13!(negative_eq13_air_density, air_density_kg_m3 = -1.2);
bad_eq13!(infinite_parasite_area, parasite_area_m2 = f64::INFINITY);
bad_eq13!(zero_mass, mass_kg = 0.0);
bad_eq13!(negative_gravity, gravity_m_s2 = -9.81);
bad_eq13!(nan_eq13_disc_area, disc_area_m2 = f64::NAN);

#[test]
fn a_speed_at_the_maximum_is_accepted() {
    assert_eq!(Speed::new(Speed::MAX_M_S).unwrap().get(), Speed::MAX_M_S);
}

#[test]
fn a_speed_past_the_maximum_is_refused() {
    let value = Speed::MAX_M_S * 1.000_001;
    assert_eq!(Speed::new(value), Err(EnergyError::InvalidSpeed { value }));
}

#[test]
fn a_negative_speed_is_refused() {
    assert_eq!(
        Speed::new(-1.0),
        Err(EnergyError::InvalidSpeed { value: -1.0 })
    );
}

#[test]
fn a_nan_speed_is_refused() {
    assert!(
        matches!(Speed::new(f64::NAN), Err(EnergyError::InvalidSpeed { value }) if value.is_nan())
    );
}

#[test]
fn a_zero_slot_length_is_refused() {
    assert_invalid(EnergyMeter::new(RotaryWing::zeng2019(), 0.0), "tau_s", 0.0);
}

#[test]
fn a_nan_slot_length_for_hover_is_refused() {
    assert_invalid(
        hover_energy(&RotaryWing::zeng2019(), 10, f64::NAN),
        "tau_s",
        f64::NAN,
    );
}

#[test]
fn a_negative_distance_is_refused() {
    let mut meter = EnergyMeter::new(RotaryWing::zeng2019(), 1.0).unwrap();
    assert_invalid(meter.add_distance(-3.0), "distance_m", -3.0);
}

#[test]
fn an_infinite_constant_speed_distance_is_refused() {
    assert_invalid(
        constant_speed_energy(&RotaryWing::zeng2019(), f64::INFINITY, 10.0),
        "distance_m",
        f64::INFINITY,
    );
}

#[test]
fn a_slot_speed_past_the_maximum_is_refused_with_its_slot() {
    assert_eq!(
        speeds_energy(&RotaryWing::zeng2019(), &[10.0, 2.0e4], 1.0),
        Err(EnergyError::InvalidSlotSpeed {
            slot: 1,
            value: 2.0e4
        })
    );
}

#[test]
fn a_trajectory_position_with_nan_is_refused_with_its_axis() {
    let positions = [[0.0, 0.0, 50.0], [1.0, f64::NAN, 50.0]];
    assert!(matches!(
        trajectory_energy(&RotaryWing::zeng2019(), &positions, 1.0),
        Err(EnergyError::InvalidPosition { index: 1, axis: 1, value }) if value.is_nan()
    ));
}

#[test]
fn a_trajectory_jump_faster_than_the_maximum_is_refused() {
    let positions = [[0.0, 0.0], [2.0e4, 0.0]];
    assert_eq!(
        trajectory_energy(&RotaryWing::zeng2019(), &positions, 1.0),
        Err(EnergyError::InvalidSlotSpeed {
            slot: 0,
            value: 2.0e4
        })
    );
}

#[test]
fn negative_delivered_bits_are_refused() {
    assert_invalid(
        energy_efficiency_bits_per_kj(-1.0, 10.0),
        "delivered_bits",
        -1.0,
    );
}

#[test]
fn zero_energy_is_refused() {
    assert_invalid(energy_efficiency_bits_per_kj(10.0, 0.0), "energy_j", 0.0);
}

#[test]
fn negative_received_bits_of_a_device_are_refused() {
    let devices = [
        DeviceBits {
            required_bits: 50.0,
            received_bits: 50.0,
            served: true,
        },
        DeviceBits {
            required_bits: 50.0,
            received_bits: -1.0,
            served: false,
        },
    ];
    assert_eq!(
        DeliveredBits::AllReceived.count(&devices),
        Err(EnergyError::InvalidDeviceBits {
            index: 1,
            field: "received_bits",
            value: -1.0
        })
    );
}

#[test]
fn nan_required_bits_of_a_device_are_refused() {
    let devices = [DeviceBits {
        required_bits: f64::NAN,
        received_bits: 1.0,
        served: false,
    }];
    assert!(matches!(
        DeliveredBits::ServedDevices.count(&devices),
        Err(EnergyError::InvalidDeviceBits {
            index: 0,
            field: "required_bits",
            ..
        })
    ));
}

#[test]
fn a_search_grid_at_the_maximum_is_accepted() {
    let search = SpeedSearch {
        grid_points: SpeedSearch::MAX_GRID_POINTS,
        ..SpeedSearch::default()
    };
    search.validate().unwrap();
}

#[test]
fn a_search_grid_past_the_maximum_is_refused() {
    let search = SpeedSearch {
        grid_points: SpeedSearch::MAX_GRID_POINTS + 1,
        ..SpeedSearch::default()
    };
    assert_invalid(search.validate(), "grid_points", 10_000_001.0);
}

#[test]
fn a_search_grid_of_two_points_is_refused() {
    let search = SpeedSearch {
        grid_points: 2,
        ..SpeedSearch::default()
    };
    assert_invalid(search.validate(), "grid_points", 2.0);
}

#[test]
fn a_search_upper_past_the_maximum_speed_is_refused() {
    let search = SpeedSearch {
        upper_m_s: 2.0e4,
        ..SpeedSearch::default()
    };
    assert_invalid(search.validate(), "upper_m_s", 2.0e4);
}

#[test]
fn a_zero_search_tolerance_is_refused() {
    let search = SpeedSearch {
        tolerance_m_s: 0.0,
        ..SpeedSearch::default()
    };
    assert_invalid(search.validate(), "tolerance_m_s", 0.0);
}

#[test]
fn an_unknown_propulsion_model_is_a_parse_error() {
    let err = serde_json::from_str::<PropulsionConfig>(r#"{"model": "fixed_wing"}"#).unwrap_err();
    assert!(err.to_string().contains("fixed_wing"), "{err}");
}

#[test]
fn a_negative_or_nan_meter_reading_is_refused_and_changes_nothing() {
    let mut meter = EnergyMeter::new(RotaryWing::zeng2019(), 1.0).unwrap();
    meter.add_speed(10.0).unwrap();
    let before = meter.clone();
    let good = meter.reading();
    let negative = MeterReading {
        moving_energy_j: -1.0,
        ..good
    };
    assert_invalid(meter.resume_from(negative), "moving_energy_j", -1.0);
    let nan = MeterReading {
        distance_m: f64::NAN,
        ..good
    };
    let err = meter.resume_from(nan).unwrap_err();
    assert!(
        matches!(err, EnergyError::InvalidParameter { field: "distance_m", value, .. } if value.is_nan()),
        "{err}"
    );
    assert_eq!(meter, before);
}
