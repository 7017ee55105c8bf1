//! Zeng, Xu, Zhang 2019, eq. (12), with their Table I.

use approx::assert_relative_eq;
use ris_uav_energy::{EnergyError, PropulsionModel, RotaryWing, RotaryWingParams, Speed};

/// Zeng's eq. (12) written out directly as printed (no cancellation-free
/// rewrite), as an independent implementation.
fn zeng_direct(p: &RotaryWingParams, v: f64) -> f64 {
    let RotaryWingParams {
        weight_n: w,
        air_density_kg_m3: rho,
        rotor_radius_m: r,
        disc_area_m2: a,
        blade_angular_velocity_rad_s: omega,
        rotor_solidity: s,
        fuselage_drag_ratio: d0,
        profile_drag_coefficient: delta,
        induced_power_correction: k,
    } = *p;
    let p0 = delta / 8.0 * rho * s * a * omega.powi(3) * r.powi(3);
    let pi = (1.0 + k) * w.powf(1.5) / (2.0 * rho * a).sqrt();
    let v0 = (w / (2.0 * rho * a)).sqrt();
    let u_tip = omega * r;
    p0 * (1.0 + 3.0 * v.powi(2) / u_tip.powi(2))
        + pi * ((1.0 + v.powi(4) / (4.0 * v0.powi(4))).sqrt() - v.powi(2) / (2.0 * v0.powi(2)))
            .sqrt()
        + 0.5 * d0 * rho * s * a * v.powi(3)
}

#[test]
fn table_one_gives_zengs_derived_values() {
    let uav = RotaryWing::zeng2019();
    assert_relative_eq!(uav.blade_profile_power_w(), 79.86, max_relative = 1e-3);
    assert_relative_eq!(uav.induced_power_w(), 88.63, max_relative = 1e-3);
    assert_relative_eq!(uav.hover_induced_velocity_m_s(), 4.03, max_relative = 1e-3);
    assert_relative_eq!(uav.hover_power(), 168.49, max_relative = 1e-3);
    assert_relative_eq!(uav.tip_speed_m_s(), 120.0, max_relative = 1e-15);
    // By hand: P0 = 0.0015 * 1.225 * 0.05 * 0.503 * 120^3.
    assert_relative_eq!(
        uav.blade_profile_power_w(),
        0.0015 * 1.225 * 0.05 * 0.503 * 1_728_000.0,
        max_relative = 1e-12
    );
    // The preset equals the validated constructor.
    assert_eq!(RotaryWing::new(RotaryWingParams::zeng2019()), Ok(uav));
    assert_eq!(RotaryWingParams::default(), RotaryWingParams::zeng2019());
}

#[test]
fn power_matches_the_direct_formula() {
    let uav = RotaryWing::zeng2019();
    for v in [0.0, 0.5, 3.0, 4.03, 10.0, 18.3, 30.0, 60.0] {
        assert_relative_eq!(
            uav.power(v).unwrap(),
            zeng_direct(uav.params(), v),
            max_relative = 1e-12
        );
    }
    // Hand value at 10 m/s: 81.520 + 9.243 + 35.254 W.
    assert_relative_eq!(uav.power(10.0).unwrap(), 126.017, max_relative = 1e-4);
}

#[test]
fn terms_add_up_and_behave() {
    let uav = RotaryWing::zeng2019();
    let hover = uav.terms(Speed::ZERO);
    assert_eq!(hover.parasite_w, 0.0);
    assert_relative_eq!(
        hover.blade_profile_w,
        uav.blade_profile_power_w(),
        max_relative = 1e-15
    );
    assert_relative_eq!(hover.induced_w, uav.induced_power_w(), max_relative = 1e-15);
    let t = uav.terms(Speed::new(20.0).unwrap());
    assert_relative_eq!(t.total_w(), uav.power(20.0).unwrap(), max_relative = 1e-15);
    // Induced power at high speed tends to Pi v0 / v (v_i -> v0^2 / v, momentum theory).
    let v = 1000.0;
    let induced = uav.terms(Speed::new(v).unwrap()).induced_w;
    let v0 = uav.hover_induced_velocity_m_s();
    assert_relative_eq!(induced, uav.induced_power_w() * v0 / v, max_relative = 1e-3);
}

#[test]
fn power_first_falls_then_rises() {
    let uav = RotaryWing::zeng2019();
    let p: Vec<f64> = (0..=60)
        .map(|i| uav.power(i as f64 * 0.5).unwrap())
        .collect();
    let argmin = p
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .map(|(i, _)| i)
        .unwrap();
    assert!(
        argmin > 0 && argmin < p.len() - 1,
        "interior minimum, got {argmin}"
    );
    assert!(
        p[..=argmin].windows(2).all(|w| w[1] < w[0]),
        "falls up to the minimum"
    );
    assert!(
        p[argmin..].windows(2).all(|w| w[1] > w[0]),
        "rises after it"
    );
    assert!(p[0] > p[argmin] && *p.last().unwrap() > p[0]);
}

#[test]
fn bad_speeds_are_errors() {
    let uav = RotaryWing::zeng2019();
    for v in [
        -1.0,
        -1e-300,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1.0e4 + 1.0,
    ] {
        match uav.power(v) {
            Err(EnergyError::InvalidSpeed { value }) => {
                assert!(value.to_bits() == v.to_bits())
            }
            other => panic!("speed {v}: expected InvalidSpeed, got {other:?}"),
        }
    }
    assert_eq!(uav.power(-0.0), uav.power(0.0));
    assert!(uav.power(Speed::MAX_M_S).unwrap().is_finite());
}

#[test]
fn bad_parameters_name_the_field() {
    let base = RotaryWingParams::zeng2019();
    let cases: [(&str, RotaryWingParams); 10] = [
        (
            "weight_n",
            RotaryWingParams {
                weight_n: 0.0,
                ..base
            },
        ),
        (
            "air_density_kg_m3",
            RotaryWingParams {
                air_density_kg_m3: -1.225,
                ..base
            },
        ),
        (
            "rotor_radius_m",
            RotaryWingParams {
                rotor_radius_m: f64::NAN,
                ..base
            },
        ),
        (
            "disc_area_m2",
            RotaryWingParams {
                disc_area_m2: 0.0,
                ..base
            },
        ),
        (
            "blade_angular_velocity_rad_s",
            RotaryWingParams {
                blade_angular_velocity_rad_s: f64::INFINITY,
                ..base
            },
        ),
        (
            "rotor_solidity",
            RotaryWingParams {
                rotor_solidity: -0.05,
                ..base
            },
        ),
        (
            "fuselage_drag_ratio",
            RotaryWingParams {
                fuselage_drag_ratio: 0.0,
                ..base
            },
        ),
        (
            "profile_drag_coefficient",
            RotaryWingParams {
                profile_drag_coefficient: 0.0,
                ..base
            },
        ),
        (
            "induced_power_correction",
            RotaryWingParams {
                induced_power_correction: -0.1,
                ..base
            },
        ),
        (
            "induced_power_correction",
            RotaryWingParams {
                induced_power_correction: f64::NAN,
                ..base
            },
        ),
    ];
    for (field, params) in cases {
        match params.validate() {
            Err(EnergyError::InvalidParameter { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: expected InvalidParameter, got {other:?}"),
        }
    }
    // k = 0 is allowed.
    assert!(
        RotaryWingParams {
            induced_power_correction: 0.0,
            ..base
        }
        .validate()
        .is_ok()
    );
    // Individually finite but overflowing parameters are caught.
    let huge = RotaryWingParams {
        blade_angular_velocity_rad_s: 1e120,
        ..base
    };
    assert!(matches!(
        huge.validate(),
        Err(EnergyError::InvalidParameter { .. } | EnergyError::PowerOverflow { .. })
    ));
    let dense = RotaryWingParams {
        air_density_kg_m3: 1e300,
        ..base
    };
    assert!(matches!(
        dense.validate(),
        Err(EnergyError::PowerOverflow { .. })
    ));
    // The message names field and value.
    let msg = RotaryWingParams {
        weight_n: -3.0,
        ..base
    }
    .validate()
    .unwrap_err()
    .to_string();
    assert!(msg.contains("weight_n") && msg.contains("-3"), "{msg}");
}
