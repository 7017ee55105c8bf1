//! Power evaluation and 100-slot trajectory energy.

// criterion_group!/criterion_main! generate undocumented items.
#![allow(missing_docs)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use ris_uav_energy::{
    EnergyMeter, PaperEq13, PropulsionModel, RotaryWing, Speed, trajectory_energy,
};

fn bench(c: &mut Criterion) {
    let zeng = RotaryWing::zeng2019();
    let paper = PaperEq13::consistent_with(&zeng);
    let speed = Speed::new(12.3).unwrap_or(Speed::ZERO);
    c.bench_function("rotary_wing_power_at", |b| {
        b.iter(|| black_box(&zeng).power_at(black_box(speed)))
    });
    c.bench_function("paper_eq13_power_at", |b| {
        b.iter(|| black_box(&paper).power_at(black_box(speed)))
    });

    // A 100-slot zig-zag at 0..20 m/s with some hover slots, tau = 1 s.
    let mut path = vec![[0.0f64, 0.0f64]; 101];
    for n in 1..path.len() {
        let step = if n % 10 == 0 {
            0.0
        } else {
            (n % 7) as f64 * 3.0
        };
        path[n] = [path[n - 1][0] + step, path[n - 1][1] + step * 0.5];
    }
    c.bench_function("trajectory_energy_100_slots", |b| {
        b.iter(|| trajectory_energy(black_box(&zeng), black_box(&path), 1.0))
    });
    c.bench_function("energy_meter_100_slots", |b| {
        b.iter(|| {
            let mut meter = EnergyMeter::new(&zeng, 1.0)?;
            for pair in black_box(&path).windows(2) {
                if let [from, to] = pair {
                    meter.add_move(from, to)?;
                }
            }
            Ok::<f64, ris_uav_energy::EnergyError>(meter.energy_j())
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
