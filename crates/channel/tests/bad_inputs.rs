//! The census of bad inputs of the channel model: every bad value below is
//! refused with a typed [`ChannelError`] naming the field and the value, and
//! none panics. The sizes the caller controls are tested at their limit and
//! just past it.

use ris_uav_channel::{
    Channel, ChannelError, ChannelParams, Complex64, MAX_ELEMENTS, aligned_phases, array_response,
    received_amplitude,
};

/// Breaks one field of the paper parameters and checks that `validate` (and
/// [`Channel::new`]) name that field and carry the value.
macro_rules! bad_param {
    ($test:ident, $field:ident = $value:expr) => {
        bad_param!($test, $field = $value, stringify!($field));
    };
    ($test:ident, $field:ident = $value:expr, $named:expr) => {
        #[test]
        fn $test() {
            let mut p = ChannelParams::paper();
            p.$field = $value;
            let expected: f64 = $value;
            match p.validate() {
                Err(ChannelError::InvalidParameter { field, value, .. }) => {
                    assert_eq!(field, $named);
                    assert_eq!(value.to_bits(), expected.to_bits(), "{value}");
                }
                other => panic!("expected InvalidParameter, got {other:?}"),
            }
            let err = Channel::new(p).unwrap_err();
            assert!(err.to_string().contains($named), "{err}");
        }
    };
}

bad_param!(nan_eta_1, eta_1 = f64::NAN);
bad_param!(negative_eta_2, eta_2 = -0.5);
bad_param!(infinite_eta_1, eta_1 = f64::INFINITY);
bad_param!(negative_beta_1, beta_1 = -1.0e-3);
bad_param!(nan_beta_1, beta_1 = f64::NAN);
bad_param!(negative_beta_2, beta_2 = -0.1);
bad_param!(nan_beta_2, beta_2 = f64::NAN);
bad_param!(nan_rho_db, rho_db = f64::NAN);
bad_param!(underflowing_rho_db, rho_db = -4000.0);
bad_param!(zero_alpha, alpha = 0.0);
bad_param!(nan_alpha, alpha = f64::NAN);
bad_param!(nan_rician_k_db, rician_k_db = f64::NAN);
bad_param!(overflowing_rician_k_db, rician_k_db = 4000.0);
bad_param!(infinite_wavelength_m, wavelength_m = f64::INFINITY);
bad_param!(negative_wavelength_m, wavelength_m = -0.1);
bad_param!(nan_element_spacing_m, element_spacing_m = f64::NAN);
bad_param!(zero_element_spacing_m, element_spacing_m = 0.0);
bad_param!(nan_tx_power_dbm, tx_power_dbm = f64::NAN);
bad_param!(overflowing_tx_power_dbm, tx_power_dbm = 4000.0);
bad_param!(underflowing_noise_dbm, noise_dbm = -4000.0);
bad_param!(infinite_noise_dbm, noise_dbm = f64::INFINITY);
bad_param!(negative_bandwidth_hz, bandwidth_hz = -1.0e6);
bad_param!(infinite_bandwidth_hz, bandwidth_hz = f64::INFINITY);
bad_param!(nan_slot_s, slot_s = f64::NAN);
bad_param!(zero_slot_s, slot_s = 0.0);
bad_param!(negative_min_distance_m, min_distance_m = -1.0);
bad_param!(nan_min_distance_m, min_distance_m = f64::NAN);

#[test]
fn array_response_at_the_element_limit_is_accepted() {
    let mut out = vec![Complex64::default(); MAX_ELEMENTS];
    array_response(0.5, &mut out).unwrap();
    assert!((out[MAX_ELEMENTS - 1].norm() - 1.0).abs() < 1e-9);
}

#[test]
fn array_response_past_the_element_limit_is_refused() {
    let mut out = vec![Complex64::default(); MAX_ELEMENTS + 1];
    assert_eq!(
        array_response(0.5, &mut out),
        Err(ChannelError::TooManyElements {
            elements: MAX_ELEMENTS + 1,
            limit: MAX_ELEMENTS,
        })
    );
    let err = array_response(0.5, &mut out).unwrap_err().to_string();
    assert!(err.contains("4097") && err.contains("4096"), "{err}");
}

#[test]
fn non_finite_phase_step_is_refused() {
    let mut out = [Complex64::default(); 4];
    match array_response(f64::NAN, &mut out) {
        Err(ChannelError::InvalidInput { name, value, .. }) => {
            assert_eq!(name, "phase_step");
            assert!(value.is_nan());
        }
        other => panic!("expected InvalidInput, got {other:?}"),
    }
}

#[test]
fn negative_snr_gets_no_bits() {
    let channel = Channel::paper();
    assert!(matches!(
        channel.bits_per_slot(-1.0),
        Err(ChannelError::InvalidInput { name: "snr", value, .. }) if value == -1.0
    ));
}

#[test]
fn nan_snr_gets_no_bits() {
    let channel = Channel::paper();
    assert!(matches!(
        channel.bits_per_slot(f64::NAN),
        Err(ChannelError::InvalidInput { name: "snr", value, .. }) if value.is_nan()
    ));
}

#[test]
fn non_finite_phase_shift_is_refused() {
    let a = [Complex64::new(1.0, 0.0); 2];
    assert!(matches!(
        received_amplitude(1.0, &a, &[0.0, f64::INFINITY]),
        Err(ChannelError::InvalidInput { value, .. }) if value == f64::INFINITY
    ));
}

#[test]
fn aligned_phases_buffer_of_the_wrong_length_is_refused() {
    let a = [Complex64::new(1.0, 0.0); 3];
    let mut out = [0.0; 2];
    assert_eq!(
        aligned_phases(1.0, &a, &mut out),
        Err(ChannelError::BufferLength {
            name: "out",
            expected: 3,
            got: 2,
        })
    );
}
