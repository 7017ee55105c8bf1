//! The paper's eq. 13 and its agreement with Zeng's eq. (12).

use approx::assert_relative_eq;
use ris_uav_energy::{
    EnergyError, PaperEq13, PaperEq13Params, PropulsionModel, RotaryWing, RotaryWingParams,
    STANDARD_GRAVITY_M_S2, Speed,
};

/// Eq. 13 exactly as the paper prints it (with v restored in the profile
/// term), evaluated naively.
fn eq13_direct(p: &PaperEq13Params, v: f64) -> f64 {
    let mg = p.mass_kg * p.gravity_m_s2;
    let rho = p.air_density_kg_m3;
    p.blade_profile_power_w * (1.0 + 3.0 * v.powi(2) / p.tip_speed_m_s.powi(2))
        + 0.5 * rho * v.powi(3) * p.parasite_area_m2
        + mg * ((-v.powi(2) + (v.powi(4) + (mg / (rho * p.disc_area_m2)).powi(2)).sqrt()) / 2.0)
            .sqrt()
}

const SPEEDS: [f64; 9] = [0.0, 1.0, 4.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0];

#[test]
fn matches_the_printed_formula() {
    let paper = PaperEq13::new(PaperEq13Params::default()).unwrap();
    for v in SPEEDS {
        assert_relative_eq!(
            paper.power(v).unwrap(),
            eq13_direct(paper.params(), v),
            max_relative = 1e-12
        );
    }
}

#[test]
fn induced_velocity_solves_momentum_theory() {
    // v_i^4 + v^2 v_i^2 = v_h^4 with v_h^2 = m g / (2 rho A).
    let paper = PaperEq13::new(PaperEq13Params::default()).unwrap();
    let p = paper.params();
    let vh2 = p.mass_kg * p.gravity_m_s2 / (2.0 * p.air_density_kg_m3 * p.disc_area_m2);
    for v in SPEEDS {
        let vi = paper.induced_velocity_m_s(Speed::new(v).unwrap());
        assert_relative_eq!(
            vi.powi(4) + v * v * vi * vi,
            vh2 * vh2,
            max_relative = 1e-12
        );
    }
    assert_relative_eq!(
        paper.induced_velocity_m_s(Speed::ZERO),
        vh2.sqrt(),
        max_relative = 1e-15
    );
}

#[test]
fn consistent_parameters_map_symbol_by_symbol() {
    let zeng = RotaryWing::zeng2019();
    let p = PaperEq13Params::from_rotary_wing(&zeng);
    assert_eq!(p.blade_profile_power_w, zeng.blade_profile_power_w());
    assert_eq!(p.tip_speed_m_s, 120.0);
    assert_eq!(p.air_density_kg_m3, 1.225);
    assert_relative_eq!(p.parasite_area_m2, 0.6 * 0.05 * 0.503, max_relative = 1e-15);
    assert_relative_eq!(p.mass_kg * p.gravity_m_s2, 20.0, max_relative = 1e-15);
    assert_eq!(p.gravity_m_s2, STANDARD_GRAVITY_M_S2);
    assert_eq!(PaperEq13::new(p), Ok(PaperEq13::consistent_with(&zeng)));
    assert_eq!(PaperEq13Params::default(), p);
}

#[test]
fn agree_at_every_speed_without_induced_correction() {
    let zeng = RotaryWing::new(RotaryWingParams {
        induced_power_correction: 0.0,
        ..RotaryWingParams::zeng2019()
    })
    .unwrap();
    let paper = PaperEq13::consistent_with(&zeng);
    for v in SPEEDS.into_iter().chain([60.0, 500.0]) {
        assert_relative_eq!(
            paper.power(v).unwrap(),
            zeng.power(v).unwrap(),
            max_relative = 1e-12
        );
    }
}

#[test]
fn with_correction_k_eq13_is_lower_by_k_w_vi() {
    let zeng = RotaryWing::zeng2019();
    let k = zeng.params().induced_power_correction;
    let w = zeng.params().weight_n;
    let paper = PaperEq13::consistent_with(&zeng);
    // In hover the gap is k W v0 = k / (1 + k) Pi = 8.06 W.
    let gap0 = zeng.hover_power() - paper.hover_power();
    assert_relative_eq!(
        gap0,
        k * w * zeng.hover_induced_velocity_m_s(),
        max_relative = 1e-12
    );
    assert_relative_eq!(
        gap0,
        k / (1.0 + k) * zeng.induced_power_w(),
        max_relative = 1e-12
    );
    assert_relative_eq!(gap0, 8.06, max_relative = 1e-3);
    let mut previous = f64::INFINITY;
    for v in SPEEDS {
        let s = Speed::new(v).unwrap();
        let gap = zeng.power_at(s) - paper.power_at(s);
        assert_relative_eq!(
            gap,
            k * w * paper.induced_velocity_m_s(s),
            max_relative = 1e-9
        );
        // Profile and parasite terms are identical.
        let (a, b) = (zeng.terms(s), paper.terms(s));
        assert_relative_eq!(a.blade_profile_w, b.blade_profile_w, max_relative = 1e-15);
        assert_relative_eq!(a.parasite_w, b.parasite_w, max_relative = 1e-14);
        // The gap shrinks with speed.
        assert!(gap < previous);
        previous = gap;
    }
}

#[test]
fn bad_parameters_name_the_field() {
    let base = PaperEq13Params::default();
    let cases = [
        (
            "blade_profile_power_w",
            PaperEq13Params {
                blade_profile_power_w: 0.0,
                ..base
            },
        ),
        (
            "tip_speed_m_s",
            PaperEq13Params {
                tip_speed_m_s: -1.0,
                ..base
            },
        ),
        (
            "air_density_kg_m3",
            PaperEq13Params {
                air_density_kg_m3: f64::NAN,
                ..base
            },
        ),
        (
            "parasite_area_m2",
            PaperEq13Params {
                parasite_area_m2: 0.0,
                ..base
            },
        ),
        (
            "mass_kg",
            PaperEq13Params {
                mass_kg: -2.0,
                ..base
            },
        ),
        (
            "gravity_m_s2",
            PaperEq13Params {
                gravity_m_s2: 0.0,
                ..base
            },
        ),
        (
            "disc_area_m2",
            PaperEq13Params {
                disc_area_m2: f64::INFINITY,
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
    let heavy = PaperEq13Params {
        parasite_area_m2: 1e300,
        ..base
    };
    assert!(matches!(
        heavy.validate(),
        Err(EnergyError::PowerOverflow { .. })
    ));
}
