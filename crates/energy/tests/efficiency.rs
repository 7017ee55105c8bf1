//! Energy efficiency, problem P2: delivered bits per kJ.

use approx::assert_relative_eq;
use ris_uav_energy::{
    DeliveredBits, DeviceBits, EnergyError, RotaryWing, energy_efficiency_bits_per_kj, hover_energy,
};

fn devices() -> [DeviceBits; 4] {
    [
        DeviceBits {
            required_bits: 50.0,
            received_bits: 57.5,
            served: true,
        },
        DeviceBits {
            required_bits: 60.0,
            received_bits: 12.0,
            served: false,
        },
        DeviceBits {
            required_bits: 90.0,
            received_bits: 90.0,
            served: true,
        },
        DeviceBits {
            required_bits: 50.0,
            received_bits: 0.0,
            served: false,
        },
    ]
}

#[test]
fn numerator_counts_served_data_sizes_or_all_received_bits() {
    assert_eq!(
        DeliveredBits::ServedDevices.count(&devices()).unwrap(),
        140.0
    );
    assert_eq!(DeliveredBits::AllReceived.count(&devices()).unwrap(), 159.5);
    assert_eq!(DeliveredBits::default(), DeliveredBits::ServedDevices);
    assert_eq!(DeliveredBits::AllReceived.count(&[]).unwrap(), 0.0);
}

#[test]
fn efficiency_is_bits_per_kilojoule() {
    // 100 slots of hover at tau = 1 s: 16.849 kJ; 140 bits -> 8.309 bits/kJ.
    let energy = hover_energy(&RotaryWing::zeng2019(), 100, 1.0).unwrap();
    let bits = DeliveredBits::ServedDevices.count(&devices()).unwrap();
    let ee = energy_efficiency_bits_per_kj(bits, energy).unwrap();
    assert_relative_eq!(ee, 140.0 / 16.8484, max_relative = 1e-4);
    assert_eq!(energy_efficiency_bits_per_kj(0.0, 1.0).unwrap(), 0.0);
    assert_eq!(energy_efficiency_bits_per_kj(3.0, 1500.0).unwrap(), 2.0);
}

#[test]
fn bad_input_is_an_error_not_infinity() {
    for e in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            energy_efficiency_bits_per_kj(10.0, e),
            Err(EnergyError::InvalidParameter {
                field: "energy_j",
                ..
            })
        ));
    }
    assert!(matches!(
        energy_efficiency_bits_per_kj(10.0, 1e-320),
        Err(EnergyError::InvalidParameter {
            field: "energy_j",
            ..
        })
    ));
    for b in [-1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            energy_efficiency_bits_per_kj(b, 1.0),
            Err(EnergyError::InvalidParameter {
                field: "delivered_bits",
                ..
            })
        ));
    }
    let mut d = devices();
    d[2].received_bits = -1.0;
    assert_eq!(
        DeliveredBits::AllReceived.count(&d),
        Err(EnergyError::InvalidDeviceBits {
            index: 2,
            field: "received_bits",
            value: -1.0
        })
    );
    d[1].required_bits = f64::INFINITY;
    // Validation does not depend on the counting mode.
    assert_eq!(
        DeliveredBits::ServedDevices.count(&d),
        Err(EnergyError::InvalidDeviceBits {
            index: 1,
            field: "required_bits",
            value: f64::INFINITY
        })
    );
}
