//! Invariants over random speeds and trajectories.

use proptest::prelude::*;
use ris_uav_energy::{
    PaperEq13, PropulsionModel, RotaryWing, RotaryWingParams, Speed, speeds_energy,
    trajectory_energy,
};

fn models() -> [Box<dyn PropulsionModel>; 3] {
    let zeng = RotaryWing::zeng2019();
    let no_k = RotaryWing::new(RotaryWingParams {
        induced_power_correction: 0.0,
        ..RotaryWingParams::zeng2019()
    })
    .unwrap_or(zeng);
    [
        Box::new(zeng),
        Box::new(PaperEq13::consistent_with(&zeng)),
        Box::new(no_k),
    ]
}

fn point() -> impl Strategy<Value = [f64; 2]> {
    [-300.0f64..300.0, -300.0f64..300.0]
}

proptest! {
    #[test]
    fn power_is_finite_and_positive_for_every_valid_speed(v in 0.0f64..=Speed::MAX_M_S) {
        for model in models() {
            let p = model.power(v).unwrap();
            prop_assert!(p.is_finite() && p > 0.0, "P({v}) = {p}");
        }
    }

    #[test]
    fn power_never_panics_and_errors_exactly_on_invalid_speeds(bits in any::<u64>()) {
        let v = f64::from_bits(bits);
        for model in models() {
            match model.power(v) {
                Ok(p) => prop_assert!(p.is_finite() && p > 0.0 && (0.0..=Speed::MAX_M_S).contains(&v)),
                Err(_) => prop_assert!(!(v.is_finite() && (0.0..=Speed::MAX_M_S).contains(&v))),
            }
        }
    }

    #[test]
    fn power_is_positive_for_random_valid_parameters(
        w in 0.1f64..1000.0, rho in 0.1f64..2.0, r in 0.05f64..3.0, omega in 10.0f64..1000.0,
        s in 0.01f64..0.2, d0 in 0.01f64..2.0, delta in 0.001f64..0.05, k in 0.0f64..0.5,
        v in 0.0f64..200.0,
    ) {
        let params = RotaryWingParams {
            weight_n: w, air_density_kg_m3: rho, rotor_radius_m: r,
            disc_area_m2: std::f64::consts::PI * r * r, blade_angular_velocity_rad_s: omega,
            rotor_solidity: s, fuselage_drag_ratio: d0, profile_drag_coefficient: delta,
            induced_power_correction: k,
        };
        let zeng = RotaryWing::new(params).unwrap();
        let paper = PaperEq13::consistent_with(&zeng);
        let (pz, pp) = (zeng.power(v).unwrap(), paper.power(v).unwrap());
        prop_assert!(pz.is_finite() && pz > 0.0 && pp.is_finite() && pp > 0.0);
        // Eq. 13 drops only the k part of the induced power.
        prop_assert!(pp <= pz * (1.0 + 1e-12));
        prop_assert!((pz - pp - k * w * paper.induced_velocity_m_s(Speed::new(v).unwrap())).abs() <= 1e-9 * pz);
    }

    #[test]
    fn energy_is_additive_over_concatenated_trajectories(
        a in prop::collection::vec(point(), 1..40),
        b in prop::collection::vec(point(), 0..40),
        tau in 0.5f64..5.0,
    ) {
        let zeng = RotaryWing::zeng2019();
        // a ++ b shares the junction point a.last(): the second piece starts there.
        let junction = *a.last().unwrap_or(&[0.0, 0.0]);
        let mut second = vec![junction];
        second.extend_from_slice(&b);
        let mut whole = a.clone();
        whole.extend_from_slice(&b);
        let ea = trajectory_energy(&zeng, &a, tau).unwrap();
        let eb = trajectory_energy(&zeng, &second, tau).unwrap();
        let e = trajectory_energy(&zeng, &whole, tau).unwrap();
        prop_assert!((e - (ea + eb)).abs() <= 1e-12 * e.max(1.0), "{e} vs {ea} + {eb}");
        prop_assert!(e >= 0.0);
    }

    #[test]
    fn speeds_and_positions_give_the_same_energy(
        path in prop::collection::vec(point(), 0..40),
        tau in 0.5f64..5.0,
    ) {
        let zeng = RotaryWing::zeng2019();
        let speeds: Vec<f64> = path
            .windows(2)
            .map(|w| ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt() / tau)
            .collect();
        let ep = trajectory_energy(&zeng, &path, tau).unwrap();
        let es = speeds_energy(&zeng, &speeds, tau).unwrap();
        prop_assert!((ep - es).abs() <= 1e-12 * ep.max(1.0));
        // Every slot costs at least the minimum power.
        prop_assert!(ep >= speeds.len() as f64 * tau * 125.99 * (1.0 - 1e-6));
    }
}
