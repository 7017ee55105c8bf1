//! The census of bad inputs of the phase optimisers: every bad value below is
//! refused with a typed [`PhaseError`] naming the field and the value, and
//! none panics. The sizes a caller controls (codebook bits, the exhaustive
//! budget) are tested at their maximum and just past it.

use num_complex::Complex64;
use ris_uav_phase::{
    AlignTo, Bcd, BcdConfig, Codebook, ExactSingleUser, Exhaustive, ExhaustiveConfig, MAX_BITS,
    PhaseError, ProblemRef, Solver,
};

fn c(re: f64, im: f64) -> Complex64 {
    Complex64::new(re, im)
}

#[test]
fn bits_at_the_maximum_are_accepted() {
    let codebook = Codebook::new(MAX_BITS).unwrap();
    assert_eq!(codebook.levels(), 256);
}

#[test]
fn bits_past_the_maximum_are_refused() {
    assert_eq!(
        Codebook::new(MAX_BITS + 1).unwrap_err(),
        PhaseError::CodebookBits { bits: 9 }
    );
    let err = Codebook::new(9).unwrap_err().to_string();
    assert!(err.contains("bits = 9"), "{err}");
}

#[test]
fn zero_bits_are_refused() {
    assert_eq!(
        Codebook::new(0).unwrap_err(),
        PhaseError::CodebookBits { bits: 0 }
    );
}

#[test]
fn u32_max_bits_are_refused_without_overflow() {
    assert_eq!(
        Codebook::new(u32::MAX).unwrap_err(),
        PhaseError::CodebookBits { bits: u32::MAX }
    );
}

#[test]
fn a_problem_without_devices_is_refused() {
    assert_eq!(
        ProblemRef::new(&[], &[], &[]).unwrap_err(),
        PhaseError::NoDevices
    );
}

#[test]
fn a_ragged_cascaded_matrix_is_refused() {
    let direct = [c(1.0, 0.0); 2];
    let cascaded = [c(1.0, 0.0); 5];
    assert_eq!(
        ProblemRef::new(&direct, &cascaded, &[1.0, 1.0]).unwrap_err(),
        PhaseError::CascadedLength { len: 5, devices: 2 }
    );
}

#[test]
fn a_short_snr_scale_is_refused() {
    let direct = [c(1.0, 0.0); 2];
    let cascaded = [c(1.0, 0.0); 4];
    assert_eq!(
        ProblemRef::new(&direct, &cascaded, &[1.0]).unwrap_err(),
        PhaseError::SnrScaleLength {
            expected: 2,
            got: 1
        }
    );
}

#[test]
fn a_nan_direct_coefficient_is_refused() {
    let direct = [c(1.0, 0.0), c(f64::NAN, 0.0)];
    let cascaded = [c(1.0, 0.0); 4];
    match ProblemRef::new(&direct, &cascaded, &[1.0, 1.0]) {
        Err(PhaseError::NonFiniteCoefficient { field, index, .. }) => {
            assert_eq!((field, index), ("direct", 1));
        }
        other => panic!("expected NonFiniteCoefficient, got {other:?}"),
    }
}

#[test]
fn an_infinite_cascaded_coefficient_is_refused() {
    let direct = [c(1.0, 0.0)];
    let cascaded = [c(1.0, 0.0), c(0.0, f64::INFINITY), c(1.0, 0.0)];
    let err = ProblemRef::new(&direct, &cascaded, &[1.0]).unwrap_err();
    assert!(
        matches!(
            err,
            PhaseError::NonFiniteCoefficient {
                field: "cascaded",
                index: 1,
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("cascaded[1]"), "{err}");
}

#[test]
fn a_nan_snr_scale_is_refused() {
    let direct = [c(1.0, 0.0)];
    let cascaded = [c(1.0, 0.0); 2];
    match ProblemRef::new(&direct, &cascaded, &[f64::NAN]) {
        Err(PhaseError::SnrScale { index: 0, value }) => assert!(value.is_nan()),
        other => panic!("expected SnrScale, got {other:?}"),
    }
}

#[test]
fn a_negative_snr_scale_is_refused() {
    let direct = [c(1.0, 0.0); 2];
    let cascaded = [c(1.0, 0.0); 2];
    assert_eq!(
        ProblemRef::new(&direct, &cascaded, &[1.0, -2.0]).unwrap_err(),
        PhaseError::SnrScale {
            index: 1,
            value: -2.0
        }
    );
}

#[test]
fn an_infinite_snr_scale_is_refused() {
    let direct = [c(1.0, 0.0)];
    let cascaded = [c(1.0, 0.0); 2];
    assert_eq!(
        ProblemRef::new(&direct, &cascaded, &[f64::INFINITY]).unwrap_err(),
        PhaseError::SnrScale {
            index: 0,
            value: f64::INFINITY
        }
    );
}

fn one_device() -> ([Complex64; 1], [Complex64; 3], [f64; 1]) {
    ([c(1.0, 0.0)], [c(0.5, 0.5); 3], [1.0])
}

#[test]
fn an_index_past_the_codebook_is_refused() {
    let (d, a, s) = one_device();
    let p = ProblemRef::new(&d, &a, &s).unwrap();
    let codebook = Codebook::new(2).unwrap();
    assert_eq!(
        p.objective(&codebook, &[0, 4, 1]).unwrap_err(),
        PhaseError::IndexOutOfRange {
            element: 1,
            index: 4,
            levels: 4
        }
    );
}

#[test]
fn an_index_buffer_of_the_wrong_length_is_refused() {
    let (d, a, s) = one_device();
    let p = ProblemRef::new(&d, &a, &s).unwrap();
    let codebook = Codebook::new(2).unwrap();
    let mut indices = [0; 2];
    assert_eq!(
        Bcd::default()
            .solve_into(&p, &codebook, &mut indices)
            .unwrap_err(),
        PhaseError::IndicesLength {
            expected: 3,
            got: 2
        }
    );
}

#[test]
fn a_rates_buffer_of_the_wrong_length_is_refused() {
    let (d, a, s) = one_device();
    let p = ProblemRef::new(&d, &a, &s).unwrap();
    let codebook = Codebook::new(2).unwrap();
    let mut indices = [0; 3];
    let mut rates = [0.0; 2];
    assert_eq!(
        Bcd::default()
            .solve_with_rates(&p, &codebook, &mut indices, &mut rates)
            .unwrap_err(),
        PhaseError::RatesLength {
            expected: 1,
            got: 2
        }
    );
}

#[test]
fn aligning_to_a_device_that_does_not_exist_is_refused() {
    let (d, a, s) = one_device();
    let p = ProblemRef::new(&d, &a, &s).unwrap();
    assert_eq!(
        AlignTo::Device(3).resolve(&p).unwrap_err(),
        PhaseError::DeviceOutOfRange {
            device: 3,
            devices: 1
        }
    );
}

#[test]
fn the_exact_single_user_solver_refuses_two_devices() {
    let d = [c(1.0, 0.0); 2];
    let a = [c(1.0, 0.0); 4];
    let p = ProblemRef::new(&d, &a, &[1.0, 1.0]).unwrap();
    let codebook = Codebook::new(1).unwrap();
    let err = ExactSingleUser::new().solve(&p, &codebook).unwrap_err();
    assert!(
        matches!(err, PhaseError::SingleUserOnly { devices: 2, .. }),
        "{err}"
    );
}

#[test]
fn bcd_with_zero_sweeps_is_refused() {
    let config = BcdConfig {
        max_sweeps: 0,
        ..BcdConfig::default()
    };
    assert!(matches!(
        Bcd::new(config),
        Err(PhaseError::InvalidConfig { field: "max_sweeps", value, .. }) if value == "0"
    ));
}

#[test]
fn bcd_with_a_nan_margin_is_refused() {
    let config = BcdConfig {
        min_relative_gain: f64::NAN,
        ..BcdConfig::default()
    };
    assert!(matches!(
        Bcd::new(config),
        Err(PhaseError::InvalidConfig { field: "min_relative_gain", value, .. }) if value == "NaN"
    ));
}

#[test]
fn bcd_with_a_margin_of_one_is_refused() {
    let config = BcdConfig {
        min_relative_gain: 1.0,
        ..BcdConfig::default()
    };
    assert!(matches!(
        config.validate(),
        Err(PhaseError::InvalidConfig { field: "min_relative_gain", value, .. }) if value == "1"
    ));
}

#[test]
fn bcd_with_a_negative_margin_is_refused() {
    let config = BcdConfig {
        min_relative_gain: -1e-9,
        ..BcdConfig::default()
    };
    assert!(matches!(
        config.validate(),
        Err(PhaseError::InvalidConfig {
            field: "min_relative_gain",
            ..
        })
    ));
}

#[test]
fn an_exhaustive_budget_of_zero_is_refused() {
    let err = Exhaustive::new(ExhaustiveConfig {
        max_configurations: 0,
    })
    .unwrap_err();
    assert!(
        matches!(&err, PhaseError::InvalidConfig { field: "max_configurations", value, .. } if value == "0"),
        "{err}"
    );
}

#[test]
fn an_exhaustive_budget_at_the_maximum_is_accepted() {
    let config = ExhaustiveConfig {
        max_configurations: ExhaustiveConfig::MAX_CONFIGURATIONS,
    };
    let mut solver = Exhaustive::new(config).unwrap();
    let (d, a, s) = one_device();
    let p = ProblemRef::new(&d, &a, &s).unwrap();
    let solution = solver.solve(&p, &Codebook::new(1).unwrap()).unwrap();
    assert_eq!(solution.indices.len(), 3);
}

#[test]
fn an_exhaustive_budget_past_the_maximum_is_refused() {
    let config = ExhaustiveConfig {
        max_configurations: ExhaustiveConfig::MAX_CONFIGURATIONS + 1,
    };
    let err = Exhaustive::new(config).unwrap_err();
    match &err {
        PhaseError::InvalidConfig {
            field: "max_configurations",
            value,
            expected,
        } => {
            assert_eq!(value, "1099511627777");
            assert!(expected.contains("1099511627776"), "{expected}");
        }
        other => panic!("expected InvalidConfig, got {other:?}"),
    }
}

#[test]
fn an_exhaustive_problem_past_its_budget_is_refused() {
    let d = [c(1.0, 0.0)];
    let a = [c(0.5, 0.0); 11];
    let p = ProblemRef::new(&d, &a, &[1.0]).unwrap();
    let mut solver = Exhaustive::new(ExhaustiveConfig {
        max_configurations: 1 << 21,
    })
    .unwrap();
    assert_eq!(
        solver.solve(&p, &Codebook::new(2).unwrap()).unwrap_err(),
        PhaseError::TooManyConfigurations {
            levels: 4,
            elements: 11,
            limit: 1 << 21
        }
    );
}

#[test]
fn an_exhaustive_problem_whose_size_overflows_u64_is_refused() {
    let d = [c(1.0, 0.0)];
    let a = [c(0.5, 0.0); 40];
    let p = ProblemRef::new(&d, &a, &[1.0]).unwrap();
    let mut solver = Exhaustive::default();
    assert!(matches!(
        solver.solve(&p, &Codebook::new(8).unwrap()),
        Err(PhaseError::TooManyConfigurations {
            levels: 256,
            elements: 40,
            ..
        })
    ));
}
