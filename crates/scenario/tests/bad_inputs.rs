//! The census of bad scenario inputs: every bad value below is refused with a
//! typed [`ScenarioError`] whose field error names the field and the value,
//! and none panics. The sizes a config controls (devices, horizon, channels,
//! RIS elements, phase bits) are tested at their maximum and just past it.

use ris_uav_channel::MAX_ELEMENTS;
use ris_uav_scenario::{
    DataSize, DeviceLayout, MAX_CHANNELS, MAX_DEVICES, MAX_HORIZON_SLOTS, Scenario, ScenarioConfig,
    ScenarioError, SweepParameter, SweepSetting, SweepSpec,
};

/// The one field error of `err`, as `(path, value)`.
fn only_problem(err: &ScenarioError) -> (String, String) {
    let problems = err.field_errors();
    assert_eq!(problems.len(), 1, "{err}");
    (problems[0].path.clone(), problems[0].value.clone())
}

/// Breaks the paper config with `$break` and checks that `validate` reports
/// exactly the field `$path` with the value `$value` (as text), in the
/// message too.
macro_rules! bad_config {
    ($test:ident, |$c:ident| $break:expr, $path:expr, $value:expr) => {
        #[test]
        fn $test() {
            let mut $c = ScenarioConfig::paper();
            $break;
            let err = $c.validate().unwrap_err();
            assert!(matches!(err, ScenarioError::Invalid(_)), "{err}");
            assert_eq!(only_problem(&err), ($path.to_string(), $value.to_string()));
            let message = err.to_string();
            assert!(message.contains($path), "{message}");
            assert!(Scenario::generate(&$c, 1).is_err());
        }
    };
}

bad_config!(
    devices_count_past_max,
    |c| c.devices.count = MAX_DEVICES + 1,
    "devices.count",
    MAX_DEVICES + 1
);
bad_config!(
    devices_count_u32_max,
    |c| c.devices.count = u32::MAX,
    "devices.count",
    u32::MAX
);
bad_config!(
    horizon_past_max,
    |c| {
        c.time.horizon_slots = MAX_HORIZON_SLOTS + 1;
    },
    "time.horizon_slots",
    MAX_HORIZON_SLOTS + 1
);
bad_config!(
    channels_past_max,
    |c| c.radio.channels = MAX_CHANNELS + 1,
    "radio.channels",
    MAX_CHANNELS + 1
);
bad_config!(
    ris_elements_past_max,
    |c| c.ris.elements = MAX_ELEMENTS as u32 + 1,
    "ris.elements",
    MAX_ELEMENTS + 1
);
bad_config!(
    ris_bits_u32_max,
    |c| c.ris.bits = u32::MAX,
    "ris.bits",
    u32::MAX
);
bad_config!(
    window_slots_past_horizon,
    |c| {
        c.time.horizon_slots = 20;
        c.devices.window_slots = 21;
    },
    "devices.window_slots",
    21
);
bad_config!(
    infinite_area_size_y,
    |c| c.area.size_y_m = f64::INFINITY,
    "area.size_y_m",
    "inf"
);
bad_config!(
    minus_infinite_altitude,
    |c| c.uav.altitude_m = f64::NEG_INFINITY,
    "uav.altitude_m",
    "-inf"
);
bad_config!(
    nan_speed,
    |c| c.uav.speed_m_s = f64::NAN,
    "uav.speed_m_s",
    "NaN"
);
bad_config!(
    negative_speed,
    |c| c.uav.speed_m_s = -10.0,
    "uav.speed_m_s",
    -10
);
bad_config!(
    negative_device_height,
    |c| c.devices.height_m = -1.0,
    "devices.height_m",
    -1
);
bad_config!(
    nan_device_height,
    |c| c.devices.height_m = f64::NAN,
    "devices.height_m",
    "NaN"
);
bad_config!(
    device_height_at_altitude,
    |c| c.devices.height_m = 50.0,
    "devices.height_m",
    50
);
bad_config!(
    nan_fixed_data_bits,
    |c| c.devices.data_bits = DataSize::Fixed(f64::NAN),
    "devices.data_bits.fixed",
    "NaN"
);
bad_config!(
    negative_fixed_data_bits,
    |c| c.devices.data_bits = DataSize::Fixed(-5.0),
    "devices.data_bits.fixed",
    -5
);
bad_config!(
    infinite_uniform_max,
    |c| {
        c.devices.data_bits = DataSize::Uniform {
            min: 10.0,
            max: f64::INFINITY,
        };
    },
    "devices.data_bits.uniform.max",
    "inf"
);
bad_config!(
    zero_uniform_min,
    |c| {
        c.devices.data_bits = DataSize::Uniform {
            min: 0.0,
            max: 10.0,
        };
    },
    "devices.data_bits.uniform.min",
    0
);
bad_config!(negative_ris_z, |c| c.ris.z_m = -1.0, "ris.z_m", -1);
bad_config!(nan_ris_z, |c| c.ris.z_m = f64::NAN, "ris.z_m", "NaN");
bad_config!(nan_ris_x, |c| c.ris.x_m = f64::NAN, "ris.x_m", "NaN");
bad_config!(ris_y_past_area, |c| c.ris.y_m = 300.5, "ris.y_m", 300.5);
bad_config!(
    negative_uav_start_x,
    |c| c.uav.start_x_m = -0.5,
    "uav.start_x_m",
    -0.5
);
bad_config!(
    uav_start_y_past_area,
    |c| c.uav.start_y_m = 301.0,
    "uav.start_y_m",
    301
);
bad_config!(
    nan_channel_alpha,
    |c| c.channel.alpha = f64::NAN,
    "channel.alpha",
    "NaN"
);
bad_config!(
    zero_channel_slot,
    |c| c.channel.slot_s = 0.0,
    "channel.slot_s",
    0
);
bad_config!(
    negative_channel_bandwidth,
    |c| c.channel.bandwidth_hz = -1.0,
    "channel.bandwidth_hz",
    -1
);

#[test]
fn every_size_at_its_maximum_is_accepted() {
    let mut c = ScenarioConfig::paper();
    c.devices.count = MAX_DEVICES;
    c.time.horizon_slots = MAX_HORIZON_SLOTS;
    c.radio.channels = MAX_CHANNELS;
    c.ris.elements = MAX_ELEMENTS as u32;
    c.ris.bits = 8;
    c.validate().unwrap();
    let s = Scenario::generate(&c, 7).unwrap();
    assert_eq!(s.devices.len(), MAX_DEVICES as usize);
}

#[test]
fn a_toml_count_past_max_names_field_and_value() {
    let c = ScenarioConfig::from_toml_str("[devices]\ncount = 10001").unwrap();
    let err = c.validate().unwrap_err();
    assert_eq!(
        only_problem(&err),
        ("devices.count".to_string(), "10001".to_string())
    );
    assert!(err.to_string().contains("1..=10000"), "{err}");
}

#[test]
fn a_negative_count_is_a_parse_error() {
    let err = ScenarioConfig::from_toml_str("[devices]\ncount = -3").unwrap_err();
    assert!(
        matches!(
            err,
            ScenarioError::Parse {
                format: "TOML",
                line: 2,
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn a_json_unknown_field_is_a_parse_error_naming_it() {
    let err = ScenarioConfig::from_json_str(r#"{"radio": {"chanels": 3}}"#).unwrap_err();
    assert!(
        matches!(err, ScenarioError::Parse { format: "JSON", .. }),
        "{err}"
    );
    assert!(err.to_string().contains("chanels"), "{err}");
}

#[test]
fn an_unknown_preset_names_itself() {
    let err = ScenarioConfig::preset("no-such-preset").unwrap_err();
    match &err {
        ScenarioError::UnknownPreset { name, available } => {
            assert_eq!(name, "no-such-preset");
            assert!(available.contains("paper"), "{available}");
        }
        other => panic!("expected UnknownPreset, got {other:?}"),
    }
}

#[test]
fn an_unknown_sweep_preset_names_itself() {
    let err = SweepSpec::preset("fig99").unwrap_err();
    assert!(
        matches!(&err, ScenarioError::UnknownPreset { name, .. } if name == "fig99"),
        "{err}"
    );
}

fn sweep(parameter: SweepParameter, values: Vec<f64>) -> SweepSpec {
    SweepSpec {
        description: "test".into(),
        base: "paper".into(),
        parameter,
        values,
        set: Vec::new(),
    }
}

#[test]
fn a_fractional_uav_count_in_a_sweep_is_refused() {
    let err = sweep(SweepParameter::FleetUavs, vec![2.5])
        .points()
        .unwrap_err();
    assert_eq!(
        only_problem(&err),
        ("fleet.uavs".to_string(), "2.5".to_string())
    );
}

#[test]
fn a_negative_separation_in_a_sweep_is_refused() {
    let mut spec = sweep(SweepParameter::MinSeparation, vec![-5.0]);
    spec.base = "multi-uav".into();
    let err = spec.points().unwrap_err();
    assert_eq!(only_problem(&err).0, "fleet.min_separation_m".to_string());
}

#[test]
fn a_bad_setting_of_a_sweep_names_its_parameter() {
    let mut spec = sweep(SweepParameter::FleetUavs, vec![2.0]);
    spec.set.push(SweepSetting {
        parameter: SweepParameter::RisElements,
        value: 0.5,
    });
    let err = spec.points().unwrap_err();
    assert_eq!(
        only_problem(&err),
        ("ris.elements".to_string(), "0.5".to_string())
    );
}

#[test]
fn a_sweep_without_values_is_refused() {
    let err = sweep(SweepParameter::DeviceCount, vec![])
        .points()
        .unwrap_err();
    assert_eq!(only_problem(&err), ("values".to_string(), "[]".to_string()));
}

#[test]
fn a_sweep_with_a_repeated_value_is_refused() {
    let err = sweep(SweepParameter::DeviceCount, vec![10.0, 20.0, 10.0])
        .points()
        .unwrap_err();
    assert_eq!(only_problem(&err), ("values".to_string(), "10".to_string()));
}

#[test]
fn a_fractional_device_count_in_a_sweep_is_refused() {
    let err = sweep(SweepParameter::DeviceCount, vec![10.5])
        .points()
        .unwrap_err();
    assert_eq!(
        only_problem(&err),
        ("devices.count".to_string(), "10.5".to_string())
    );
}

#[test]
fn a_negative_element_count_in_a_sweep_is_refused() {
    let err = sweep(SweepParameter::RisElements, vec![-4.0])
        .points()
        .unwrap_err();
    assert_eq!(
        only_problem(&err),
        ("ris.elements".to_string(), "-4".to_string())
    );
}

#[test]
fn an_element_count_past_max_in_a_sweep_is_refused() {
    let err = sweep(SweepParameter::RisElements, vec![5000.0])
        .points()
        .unwrap_err();
    assert_eq!(
        only_problem(&err),
        ("ris.elements".to_string(), "5000".to_string())
    );
}

#[test]
fn a_zero_data_size_in_a_sweep_is_refused() {
    let err = sweep(SweepParameter::DataBits, vec![0.0])
        .points()
        .unwrap_err();
    assert_eq!(
        only_problem(&err),
        ("devices.data_bits.fixed".to_string(), "0".to_string())
    );
}

#[test]
fn a_sweep_over_an_unknown_base_is_refused() {
    let mut spec = sweep(SweepParameter::DeviceCount, vec![10.0]);
    spec.base = "nowhere".into();
    assert!(matches!(
        spec.points(),
        Err(ScenarioError::UnknownPreset { name, .. }) if name == "nowhere"
    ));
}

const HEADER: &str = "x_m,y_m,window_start,deadline,data_bits\n";

fn layout_error(rows: &str, count: u32) -> (String, String) {
    let mut config = ScenarioConfig::paper();
    config.devices.count = count;
    let err = DeviceLayout::from_csv_str(&format!("{HEADER}{rows}"))
        .unwrap()
        .scenario(&config)
        .unwrap_err();
    assert!(matches!(err, ScenarioError::Layout(_)), "{err}");
    only_problem(&err)
}

#[test]
fn a_layout_device_with_nan_x_is_refused() {
    assert_eq!(
        layout_error("nan,20,0,10,50\n", 1),
        ("devices[0].x_m".to_string(), "NaN".to_string())
    );
}

#[test]
fn a_layout_device_below_the_ground_is_refused() {
    let mut config = ScenarioConfig::paper();
    config.devices.count = 1;
    let err =
        DeviceLayout::from_csv_str("x_m,y_m,z_m,window_start,deadline,data_bits\n1,2,-1,0,10,50\n")
            .unwrap()
            .scenario(&config)
            .unwrap_err();
    assert_eq!(
        only_problem(&err),
        ("devices[0].z_m".to_string(), "-1".to_string())
    );
}

#[test]
fn a_layout_deadline_past_the_horizon_is_refused() {
    assert_eq!(
        layout_error("1,2,0,101,50\n", 1),
        ("devices[0].deadline".to_string(), "101".to_string())
    );
}

#[test]
fn a_layout_with_negative_data_bits_is_refused() {
    assert_eq!(
        layout_error("1,2,0,10,-50\n", 1),
        ("devices[0].data_bits".to_string(), "-50".to_string())
    );
}

#[test]
fn a_layout_with_fewer_devices_than_count_is_refused() {
    assert_eq!(
        layout_error("1,2,0,10,50\n", 2),
        ("devices".to_string(), "1 devices".to_string())
    );
}

#[test]
fn an_empty_csv_layout_is_a_parse_error() {
    let err = DeviceLayout::from_csv_str("# only a comment\n").unwrap_err();
    assert!(
        matches!(&err, ScenarioError::Parse { format: "CSV", line: 1, message, .. } if message.contains("empty layout")),
        "{err}"
    );
}

#[test]
fn a_duplicate_csv_column_is_a_parse_error() {
    let err =
        DeviceLayout::from_csv_str("x_m,x_m,y_m,window_start,deadline,data_bits\n").unwrap_err();
    assert!(
        matches!(&err, ScenarioError::Parse { column: 2, message, .. } if message.contains("duplicate column `x_m`")),
        "{err}"
    );
}

#[test]
fn a_csv_row_with_two_columns_is_a_parse_error() {
    let err = DeviceLayout::from_csv_str(&format!("{HEADER}1,2\n")).unwrap_err();
    assert!(
        matches!(&err, ScenarioError::Parse { line: 2, message, .. } if message.contains("2 fields, expected 5")),
        "{err}"
    );
}

#[test]
fn a_non_numeric_csv_coordinate_is_a_parse_error() {
    let err = DeviceLayout::from_csv_str(&format!("{HEADER}east,2,0,10,50\n")).unwrap_err();
    assert!(
        matches!(&err, ScenarioError::Parse { line: 2, column: 1, message, .. } if message.contains("`east` is not a number (x_m)")),
        "{err}"
    );
}

#[test]
fn a_layout_file_of_unknown_type_is_refused() {
    let err = DeviceLayout::load(std::path::Path::new("devices.xlsx")).unwrap_err();
    assert!(matches!(err, ScenarioError::UnknownFormat { .. }), "{err}");
    assert!(err.to_string().contains("devices.xlsx"), "{err}");
}

#[test]
fn a_missing_layout_file_is_an_io_error() {
    let err = DeviceLayout::load(std::path::Path::new("/nonexistent/devices.csv")).unwrap_err();
    assert!(matches!(err, ScenarioError::Io { .. }), "{err}");
    assert!(
        err.to_string().contains("/nonexistent/devices.csv"),
        "{err}"
    );
}

#[test]
fn a_toml_layout_with_an_unknown_field_is_a_parse_error() {
    let err = DeviceLayout::from_toml_str(
        "[[device]]\nx_m = 1.0\ny_m = 2.0\nwindow_start = 0\ndeadline = 10\ndata_bits = 5.0\ncolour = 1\n",
    )
    .unwrap_err();
    assert!(
        matches!(err, ScenarioError::Parse { format: "TOML", .. }),
        "{err}"
    );
    assert!(err.to_string().contains("colour"), "{err}");
}
