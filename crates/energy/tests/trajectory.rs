//! Trajectory energy E = sum_n P(v^n) tau and the per-slot meter.

use approx::assert_relative_eq;
use ris_uav_energy::{
    EnergyError, EnergyMeter, PaperEq13, PropulsionModel, RotaryWing, constant_speed_energy,
    hover_energy, speeds_energy, trajectory_energy,
};

#[test]
fn hovering_n_slots_costs_exactly_n_tau_p0() {
    let uav = RotaryWing::zeng2019();
    for (n, tau) in [(1usize, 1.0), (7, 0.5), (100, 1.0), (1000, 0.1), (3, 2.7)] {
        let expected = n as f64 * (uav.hover_power() * tau);
        let path = vec![[12.5, -3.0]; n + 1];
        assert_eq!(trajectory_energy(&uav, &path, tau).unwrap(), expected);
        assert_eq!(speeds_energy(&uav, &vec![0.0; n], tau).unwrap(), expected);
        assert_eq!(hover_energy(&uav, n as u64, tau).unwrap(), expected);
        let mut meter = EnergyMeter::new(uav, tau).unwrap();
        for _ in 0..n {
            assert_eq!(meter.add_hover(), uav.hover_power() * tau);
        }
        assert_eq!(meter.energy_j(), expected);
        assert_eq!(meter.hover_slots(), n as u64);
        assert_eq!(meter.distance_m(), 0.0);
        // Close to the plain product too.
        assert_relative_eq!(
            expected,
            n as f64 * tau * uav.hover_power(),
            max_relative = 1e-15
        );
    }
}

#[test]
fn straight_flight_costs_p_d_over_v() {
    let uav = RotaryWing::zeng2019();
    let paper = PaperEq13::consistent_with(&uav);
    // d = 300 m along a diagonal, flown in n slots of tau = d / (v n).
    for (v, n) in [(5.0, 60usize), (10.0, 30), (18.3, 7), (25.0, 12)] {
        let d = 300.0;
        let tau = d / (v * n as f64);
        let dir = [0.6, 0.8];
        let path: Vec<[f64; 2]> = (0..=n)
            .map(|k| {
                let s = d * k as f64 / n as f64;
                [10.0 + s * dir[0], 20.0 + s * dir[1]]
            })
            .collect();
        for model in [&uav as &dyn PropulsionModel, &paper] {
            let closing_formula = model.power(v).unwrap() * d / v;
            assert_relative_eq!(
                trajectory_energy(&model, &path, tau).unwrap(),
                closing_formula,
                max_relative = 1e-9
            );
            assert_relative_eq!(
                constant_speed_energy(&model, d, v).unwrap(),
                closing_formula,
                max_relative = 1e-15
            );
        }
    }
}

#[test]
fn three_d_positions_use_the_euclidean_distance() {
    let uav = RotaryWing::zeng2019();
    // 3-4-12 box diagonal: 13 m per 1 s slot.
    let path = [[0.0, 0.0, 50.0], [3.0, 4.0, 62.0], [3.0, 4.0, 62.0]];
    let e = trajectory_energy(&uav, &path, 1.0).unwrap();
    assert_relative_eq!(
        e,
        uav.power(13.0).unwrap() + uav.hover_power(),
        max_relative = 1e-12
    );
    // Same path at constant altitude, as 2-D points.
    let flat = [[0.0, 0.0], [5.0, 12.0]];
    assert_relative_eq!(
        trajectory_energy(&uav, &flat, 0.5).unwrap(),
        uav.power(26.0).unwrap() * 0.5,
        max_relative = 1e-12
    );
}

#[test]
fn n_plus_one_positions_are_n_slots() {
    let uav = RotaryWing::zeng2019();
    let empty: [[f64; 2]; 0] = [];
    assert_eq!(trajectory_energy(&uav, &empty, 1.0).unwrap(), 0.0);
    assert_eq!(trajectory_energy(&uav, &[[1.0, 2.0]], 1.0).unwrap(), 0.0);
    let path = [[0.0, 0.0], [3.0, 4.0], [3.0, 4.0], [0.0, 0.0]];
    let speeds = [5.0, 0.0, 5.0];
    assert_relative_eq!(
        trajectory_energy(&uav, &path, 1.0).unwrap(),
        speeds_energy(&uav, &speeds, 1.0).unwrap(),
        max_relative = 1e-15
    );
    let mut meter = EnergyMeter::new(&uav, 1.0).unwrap();
    for pair in path.windows(2) {
        meter.add_move(&pair[0], &pair[1]).unwrap();
    }
    assert_eq!(meter.slots(), 3);
    assert_eq!(meter.hover_slots(), 1);
    assert_eq!(meter.duration_s(), 3.0);
    assert_relative_eq!(meter.distance_m(), 10.0, max_relative = 1e-15);
    assert_relative_eq!(
        meter.energy_j(),
        2.0 * uav.power(5.0).unwrap() + uav.hover_power(),
        max_relative = 1e-15
    );
    meter.reset();
    assert_eq!(
        (meter.slots(), meter.energy_j(), meter.distance_m()),
        (0, 0.0, 0.0)
    );
}

#[test]
fn meter_slot_kinds_agree() {
    let uav = RotaryWing::zeng2019();
    let mut a = EnergyMeter::new(uav, 0.5).unwrap();
    let mut b = EnergyMeter::new(uav, 0.5).unwrap();
    let ea = a.add_speed(8.0).unwrap();
    let eb = b.add_distance(4.0).unwrap();
    assert_eq!(ea, eb);
    assert_eq!(ea, uav.power(8.0).unwrap() * 0.5);
    // A zero speed is a hover slot.
    a.add_speed(0.0).unwrap();
    b.add_hover();
    assert_eq!(a, b);
    assert_eq!(a.tau_s(), 0.5);
    assert_eq!(a.model(), &uav);
}

#[test]
fn bad_input_is_an_error_and_leaves_the_meter_unchanged() {
    let uav = RotaryWing::zeng2019();
    for tau in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            EnergyMeter::new(uav, tau),
            Err(EnergyError::InvalidParameter { field: "tau_s", .. })
        ));
        assert!(matches!(
            trajectory_energy(&uav, &[[0.0, 0.0], [1.0, 0.0]], tau),
            Err(EnergyError::InvalidParameter { field: "tau_s", .. })
        ));
        assert!(hover_energy(&uav, 3, tau).is_err());
        assert!(speeds_energy(&uav, &[1.0], tau).is_err());
    }
    match trajectory_energy(&uav, &[[0.0, 0.0], [1.0, 0.0], [1.0, f64::NAN]], 1.0) {
        Err(EnergyError::InvalidPosition {
            index: 2,
            axis: 1,
            value,
        }) => assert!(value.is_nan()),
        other => panic!("expected InvalidPosition, got {other:?}"),
    }
    assert_eq!(
        trajectory_energy(&uav, &[[0.0, 0.0], [1.0, 0.0], [1.0e5, 0.0]], 1.0),
        Err(EnergyError::InvalidSlotSpeed {
            slot: 1,
            value: 1.0e5 - 1.0
        })
    );
    assert_eq!(
        speeds_energy(&uav, &[1.0, 2.0, -3.0], 1.0),
        Err(EnergyError::InvalidSlotSpeed {
            slot: 2,
            value: -3.0
        })
    );

    let mut meter = EnergyMeter::new(uav, 1.0).unwrap();
    meter.add_speed(10.0).unwrap();
    let before = meter.clone();
    assert!(meter.add_speed(-1.0).is_err());
    assert!(meter.add_speed(f64::NAN).is_err());
    assert!(meter.add_distance(-2.0).is_err());
    assert!(meter.add_distance(f64::INFINITY).is_err());
    assert!(meter.add_distance(1.0e9).is_err());
    assert!(meter.add_move(&[0.0, f64::INFINITY], &[1.0, 1.0]).is_err());
    assert!(meter.add_move(&[0.0, 0.0], &[f64::NAN, 1.0]).is_err());
    assert_eq!(meter, before);

    assert_eq!(constant_speed_energy(&uav, 0.0, 0.0), Ok(0.0));
    assert!(matches!(
        constant_speed_energy(&uav, 10.0, 0.0),
        Err(EnergyError::InvalidParameter {
            field: "speed_m_s",
            ..
        })
    ));
    assert!(matches!(
        constant_speed_energy(&uav, -10.0, 5.0),
        Err(EnergyError::InvalidParameter {
            field: "distance_m",
            ..
        })
    ));
    assert!(matches!(
        constant_speed_energy(&uav, 10.0, f64::NAN),
        Err(EnergyError::InvalidSpeed { .. })
    ));
}
