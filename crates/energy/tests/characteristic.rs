//! Minimum-power and maximum-range speeds.

use approx::assert_relative_eq;
use ris_uav_energy::{
    EnergyError, PaperEq13, PropulsionModel, RotaryWing, SpeedSearch, characteristic_speeds,
    max_range_speed, min_power_speed,
};

fn derivative(f: impl Fn(f64) -> f64, v: f64, h: f64) -> f64 {
    (f(v + h) - f(v - h)) / (2.0 * h)
}

fn check_stationary<M: PropulsionModel>(model: &M) {
    let c = characteristic_speeds(model, &SpeedSearch::default()).unwrap();
    let (vmp, vmr) = (c.min_power.get(), c.max_range.get());
    assert!(0.0 < vmp && vmp < vmr, "0 < {vmp} < {vmr}");

    let p = |v: f64| model.power(v).unwrap();
    let h = 1e-3;
    // dP/dv = 0 at v_mp, relative to the slope a few m/s away.
    let scale = derivative(p, 0.5 * vmp, h)
        .abs()
        .max(derivative(p, 1.5 * vmp, h).abs());
    assert!(derivative(p, vmp, h).abs() < 1e-5 * scale);
    assert!(p(vmp) < p(vmp - 0.01) && p(vmp) < p(vmp + 0.01));

    // d(P/v)/dv = 0 at v_mr, i.e. the tangent through the origin: P'(v) = P(v)/v.
    let per_m = |v: f64| p(v) / v;
    let scale = derivative(per_m, 0.5 * vmr, h)
        .abs()
        .max(derivative(per_m, 1.5 * vmr, h).abs());
    assert!(derivative(per_m, vmr, h).abs() < 1e-5 * scale);
    assert_relative_eq!(derivative(p, vmr, h), p(vmr) / vmr, max_relative = 1e-5);
    assert_relative_eq!(c.max_range_energy_j_per_m, per_m(vmr), max_relative = 1e-15);
    assert_relative_eq!(c.min_power_w, p(vmp), max_relative = 1e-15);
}

#[test]
fn zeng_speeds_are_stationary_points_near_the_published_values() {
    let zeng = RotaryWing::zeng2019();
    check_stationary(&zeng);
    let c = characteristic_speeds(&zeng, &SpeedSearch::default()).unwrap();
    // Zeng, Xu, Zhang 2019 report about 10.2 m/s and 18.3 m/s for Table I.
    assert!((c.min_power.get() - 10.2).abs() < 0.05, "{:?}", c.min_power);
    assert!((c.max_range.get() - 18.3).abs() < 0.05, "{:?}", c.max_range);
}

#[test]
fn eq13_speeds_are_stationary_points_and_lower() {
    let zeng = RotaryWing::zeng2019();
    let paper = PaperEq13::consistent_with(&zeng);
    check_stationary(&paper);
    // Less induced power shifts both optima down.
    let s = SpeedSearch::default();
    assert!(min_power_speed(&paper, &s).unwrap() < min_power_speed(&zeng, &s).unwrap());
    assert!(max_range_speed(&paper, &s).unwrap() < max_range_speed(&zeng, &s).unwrap());
}

#[test]
fn search_refinement_does_not_move_the_answer() {
    let zeng = RotaryWing::zeng2019();
    let coarse = SpeedSearch {
        upper_m_s: 50.0,
        grid_points: 11,
        tolerance_m_s: 1e-7,
    };
    let fine = SpeedSearch {
        upper_m_s: 100.0,
        grid_points: 5001,
        tolerance_m_s: 1e-7,
    };
    for f in [min_power_speed::<RotaryWing>, max_range_speed::<RotaryWing>] {
        let (a, b) = (f(&zeng, &coarse).unwrap(), f(&zeng, &fine).unwrap());
        assert!((a.get() - b.get()).abs() < 1e-5, "{a:?} vs {b:?}");
    }
}

#[test]
fn a_too_small_interval_is_an_error() {
    let zeng = RotaryWing::zeng2019();
    let short = SpeedSearch {
        upper_m_s: 8.0,
        ..SpeedSearch::default()
    };
    assert!(matches!(
        min_power_speed(&zeng, &short),
        Err(EnergyError::NoInteriorMinimum {
            objective: "power",
            ..
        })
    ));
    let short = SpeedSearch {
        upper_m_s: 15.0,
        ..SpeedSearch::default()
    };
    assert!(matches!(
        max_range_speed(&zeng, &short),
        Err(EnergyError::NoInteriorMinimum {
            objective: "power per speed",
            ..
        })
    ));
}

#[test]
fn bad_search_settings_name_the_field() {
    let zeng = RotaryWing::zeng2019();
    let base = SpeedSearch::default();
    let cases = [
        (
            "upper_m_s",
            SpeedSearch {
                upper_m_s: 0.0,
                ..base
            },
        ),
        (
            "upper_m_s",
            SpeedSearch {
                upper_m_s: 2e4,
                ..base
            },
        ),
        (
            "grid_points",
            SpeedSearch {
                grid_points: 2,
                ..base
            },
        ),
        (
            "tolerance_m_s",
            SpeedSearch {
                tolerance_m_s: f64::NAN,
                ..base
            },
        ),
    ];
    for (field, search) in cases {
        match min_power_speed(&zeng, &search) {
            Err(EnergyError::InvalidParameter { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: expected InvalidParameter, got {other:?}"),
        }
    }
}

/// A toy model with known optima: P(v) = 100 + (v - 7)^2 W, so v_mp = 7 m/s and
/// d/dv (P/v) = 0 at v^2 = 100 + 49, v_mr = sqrt(149) m/s.
struct Parabola;

impl PropulsionModel for Parabola {
    fn power_at(&self, speed: ris_uav_energy::Speed) -> f64 {
        100.0 + (speed.get() - 7.0).powi(2)
    }
}

#[test]
fn search_finds_analytic_optima_of_any_model() {
    let c = characteristic_speeds(&Parabola, &SpeedSearch::default()).unwrap();
    assert!((c.min_power.get() - 7.0).abs() < 1e-6, "{:?}", c.min_power);
    assert!(
        (c.max_range.get() - 149f64.sqrt()).abs() < 1e-6,
        "{:?}",
        c.max_range
    );
    assert_relative_eq!(c.min_power_w, 100.0, max_relative = 1e-12);
}

#[test]
fn search_up_to_the_maximum_speed_works() {
    let zeng = RotaryWing::zeng2019();
    let wide = SpeedSearch {
        upper_m_s: ris_uav_energy::Speed::MAX_M_S,
        grid_points: 100_001,
        tolerance_m_s: 1e-6,
    };
    let a = min_power_speed(&zeng, &wide).unwrap();
    let b = min_power_speed(&zeng, &SpeedSearch::default()).unwrap();
    assert!((a.get() - b.get()).abs() < 1e-5);
}
