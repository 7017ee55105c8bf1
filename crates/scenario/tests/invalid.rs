//! Bad documents give typed errors that name the field; nothing panics.

use proptest::prelude::*;
use ris_uav_scenario::{DeviceLayout, ScenarioConfig, ScenarioError};

/// Parses and validates, returning the field paths of every problem.
fn problems(toml: &str) -> Vec<String> {
    let config = ScenarioConfig::from_toml_str(toml).unwrap_or_else(|e| panic!("{toml}: {e}"));
    match config.validate() {
        Ok(()) => vec![],
        Err(e) => e.field_errors().iter().map(|f| f.path.clone()).collect(),
    }
}

#[test]
fn each_bad_value_names_its_field() {
    let table: &[(&str, &str)] = &[
        ("[devices]\ncount = 0", "devices.count"),
        ("[devices]\ncount = 20000", "devices.count"),
        ("[area]\nsize_x_m = 0.0", "area.size_x_m"),
        ("[area]\nsize_y_m = -300.0", "area.size_y_m"),
        ("[area]\nsize_x_m = nan", "area.size_x_m"),
        ("[uav]\nspeed_m_s = 0.0", "uav.speed_m_s"),
        ("[uav]\naltitude_m = inf", "uav.altitude_m"),
        ("[time]\nhorizon_slots = 0", "time.horizon_slots"),
        ("[devices]\nwindow_slots = 101", "devices.window_slots"),
        ("[devices]\nwindow_slots = 0", "devices.window_slots"),
        ("[ris]\nx_m = 301.0", "ris.x_m"),
        ("[ris]\ny_m = -1.0", "ris.y_m"),
        ("[uav]\nstart_x_m = 400.0", "uav.start_x_m"),
        ("[uav]\nstart_y_m = nan", "uav.start_y_m"),
        ("[ris]\nbits = 0", "ris.bits"),
        ("[ris]\nbits = 9", "ris.bits"),
        ("[ris]\nelements = 100000000", "ris.elements"),
        ("[radio]\nchannels = 0", "radio.channels"),
        ("[devices]\nheight_m = 60.0", "devices.height_m"),
        (
            "[devices.data_bits]\nfixed = 0.0",
            "devices.data_bits.fixed",
        ),
        (
            "[devices.data_bits]\nuniform = { min = 60.0, max = 40.0 }",
            "devices.data_bits.uniform.max",
        ),
        (
            "[devices.data_bits]\nuniform = { min = -1.0, max = 40.0 }",
            "devices.data_bits.uniform.min",
        ),
        ("[channel]\nwavelength_m = 0.0", "channel.wavelength_m"),
        ("[channel]\nbeta_2 = 2.0", "channel.beta_2"),
        (
            "[uav.propulsion]\nmodel = \"rotary_wing\"\nweight_n = 20.0\nair_density_kg_m3 = -1.0\nrotor_radius_m = 0.4\ndisc_area_m2 = 0.503\nblade_angular_velocity_rad_s = 300.0\nrotor_solidity = 0.05\nfuselage_drag_ratio = 0.6\nprofile_drag_coefficient = 0.012\ninduced_power_correction = 0.1",
            "uav.propulsion.air_density_kg_m3",
        ),
    ];
    assert!(table.len() >= 15);
    for (doc, path) in table {
        // The bad field comes first; a bad area or horizon also puts what must fit in it out.
        let got = problems(doc);
        assert_eq!(
            got.first().map(String::as_str),
            Some(*path),
            "document:\n{doc}\ngot {got:?}"
        );
        if !path.starts_with("area.") && !path.starts_with("time.") {
            assert_eq!(got.len(), 1, "document:\n{doc}\ngot {got:?}");
        }
    }
}

#[test]
fn every_problem_is_reported_at_once() {
    let doc =
        "[area]\nsize_x_m = 0.0\n[ris]\nbits = 12\n[radio]\nchannels = 0\n[devices]\ncount = 0\n";
    let got = problems(doc);
    for want in [
        "area.size_x_m",
        "ris.bits",
        "radio.channels",
        "devices.count",
    ] {
        assert!(got.iter().any(|p| p == want), "{want} missing from {got:?}");
    }
    // The message carries value and allowed range.
    let err = ScenarioConfig::from_toml_str("[ris]\nbits = 12")
        .unwrap()
        .validate()
        .unwrap_err();
    assert_eq!(
        err.to_string(),
        "invalid scenario config: `ris.bits` = 12: expected an integer in 1..=8"
    );
}

#[test]
fn unknown_fields_are_named_with_their_position() {
    let err = ScenarioConfig::from_toml_str("[ris]\nelements = 10\nbitz = 2\n").unwrap_err();
    match &err {
        ScenarioError::Parse {
            format,
            line,
            message,
            ..
        } => {
            assert_eq!(*format, "TOML");
            assert_eq!(*line, 3);
            assert!(message.contains("bitz"), "{message}");
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
    let err = ScenarioConfig::from_toml_str("[rsi]\n").unwrap_err();
    assert!(err.to_string().contains("unknown field"), "{err}");
    let err = ScenarioConfig::from_json_str("{\"radio\": {\"channels\": 3, \"chanels\": 4}}")
        .unwrap_err();
    assert!(
        matches!(
            err,
            ScenarioError::Parse {
                format: "JSON",
                line: 1,
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("chanels"), "{err}");
}

#[test]
fn wrong_types_and_syntax_are_parse_errors() {
    for doc in [
        "[ris]\nbits = -1",
        "[ris]\nbits = \"two\"",
        "[ris\nbits = 2",
        "[devices]\nactivation = \"poisson\"",
    ] {
        let err = ScenarioConfig::from_toml_str(doc).unwrap_err();
        assert!(matches!(err, ScenarioError::Parse { .. }), "{doc}: {err}");
    }
}

#[test]
fn missing_files_and_unknown_extensions_are_typed() {
    let err = ScenarioConfig::load(std::path::Path::new("/nonexistent/scenario.toml")).unwrap_err();
    assert!(matches!(err, ScenarioError::Io { .. }), "{err}");
    assert!(err.to_string().contains("/nonexistent/scenario.toml"));
    let err = ScenarioConfig::load(std::path::Path::new("scenario.yaml")).unwrap_err();
    assert!(matches!(err, ScenarioError::UnknownFormat { .. }), "{err}");
}

#[test]
fn layouts_parse_and_are_checked_like_generated_ones() {
    let mut config = ScenarioConfig::paper();
    config.devices.count = 2;
    let csv =
        "# measured\nx_m,y_m,window_start,deadline,data_bits\n10,20,0,10,50\n290.5,3,40,55,80\n";
    let layout = DeviceLayout::from_csv_str(csv).unwrap();
    let s = layout.scenario(&config).unwrap();
    assert_eq!(s.devices[1].position.x, 290.5);
    assert_eq!(s.devices[1].position.z, 1.0);
    assert_eq!((s.devices[1].window_start, s.devices[1].deadline), (40, 55));
    assert_eq!(s.seed, None);

    let toml = "[[device]]\nx_m = 10.0\ny_m = 20.0\nwindow_start = 0\ndeadline = 10\ndata_bits = 50.0\n\n[[device]]\nx_m = 290.5\ny_m = 3.0\nwindow_start = 40\ndeadline = 55\ndata_bits = 80.0\n";
    assert_eq!(
        DeviceLayout::from_toml_str(toml)
            .unwrap()
            .scenario(&config)
            .unwrap(),
        s
    );

    let bad = "x_m,y_m,window_start,deadline,data_bits\n10,400,0,10,50\n20,20,30,20,0\n";
    let err = DeviceLayout::from_csv_str(bad)
        .unwrap()
        .scenario(&config)
        .unwrap_err();
    let paths: Vec<_> = err.field_errors().iter().map(|e| e.path.as_str()).collect();
    assert_eq!(
        paths,
        [
            "devices[0].y_m",
            "devices[1].deadline",
            "devices[1].data_bits"
        ]
    );

    config.devices.count = 3;
    let err = layout.scenario(&config).unwrap_err();
    assert_eq!(err.field_errors()[0].path, "devices");
}

#[test]
fn csv_errors_carry_line_and_column() {
    let err = DeviceLayout::from_csv_str("x_m,y_m,window_start,deadline,data_bits\n1,2,3,x,5\n")
        .unwrap_err();
    assert!(
        matches!(
            err,
            ScenarioError::Parse {
                format: "CSV",
                line: 2,
                column: 4,
                ..
            }
        ),
        "{err}"
    );
    let err = DeviceLayout::from_csv_str("x_m,y_m,speed\n").unwrap_err();
    assert!(err.to_string().contains("unknown column `speed`"), "{err}");
    let err = DeviceLayout::from_csv_str("x_m,y_m,window_start,deadline\n").unwrap_err();
    assert!(
        err.to_string().contains("missing column `data_bits`"),
        "{err}"
    );
    let err =
        DeviceLayout::from_csv_str("x_m,y_m,window_start,deadline,data_bits\n1,2,3\n").unwrap_err();
    assert!(matches!(err, ScenarioError::Parse { line: 2, .. }), "{err}");
    let err = DeviceLayout::from_csv_str("x_m,y_m,window_start,deadline,data_bits\n1,2,-3,4,5\n")
        .unwrap_err();
    assert!(err.to_string().contains("slot number"), "{err}");
}

proptest! {
    /// Arbitrary text never panics any parser.
    #[test]
    fn arbitrary_strings_never_panic(text in ".{0,200}") {
        let _ = ScenarioConfig::from_toml_str(&text).map(|c| c.validate());
        let _ = ScenarioConfig::from_json_str(&text).map(|c| c.validate());
        let _ = DeviceLayout::from_csv_str(&text);
        let _ = DeviceLayout::from_toml_str(&text);
    }

    /// Mutated valid documents never panic either (closer to real typos).
    #[test]
    fn mutated_presets_never_panic(at in 0usize..2_000, byte in any::<u8>()) {
        let mut text = ris_uav_scenario::preset_toml("paper").unwrap().as_bytes().to_vec();
        let at = at % text.len();
        text[at] = byte;
        if let Ok(text) = String::from_utf8(text) {
            let _ = ScenarioConfig::from_toml_str(&text).map(|c| c.validate());
        }
    }
}
