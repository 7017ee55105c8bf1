//! Per-slot channel cost: all direct gains and cascaded coefficients for
//! I = 50 devices and M = 100 elements at one UAV position.

// criterion_group! generates an undocumented `pub fn`.
#![allow(missing_docs)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use num_complex::Complex64;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use ris_uav_channel::{Channel, ChannelBatch, DeviceRisChannels, Point3};

const DEVICES: usize = 50;
const ELEMENTS: usize = 100;

fn slot(c: &mut Criterion) {
    let channel = Channel::paper();
    let ris = Point3::new(150.0, 0.0, 1.0);
    let uav = Point3::new(120.0, 140.0, 50.0);
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let devices: Vec<Point3> = (0..DEVICES)
        .map(|_| {
            Point3::new(
                rng.random_range(0.0..300.0),
                rng.random_range(0.0..300.0),
                1.0,
            )
        })
        .collect();
    let indices: Vec<usize> = (0..DEVICES).collect();
    let cache = DeviceRisChannels::new(&channel, ris, &devices, ELEMENTS).unwrap();
    let mut batch = ChannelBatch::new(ELEMENTS).unwrap();
    let mut direct = vec![Complex64::default(); DEVICES];
    let mut gains = vec![0.0; DEVICES];
    let mut cascaded = vec![Complex64::default(); DEVICES * ELEMENTS];

    c.bench_function("slot_cached_i50_m100", |b| {
        b.iter(|| {
            batch
                .fill(
                    &cache,
                    black_box(uav),
                    &indices,
                    &mut rng,
                    &mut direct,
                    &mut cascaded,
                )
                .unwrap();
            black_box((&direct, &cascaded));
        });
    });
    c.bench_function("slot_from_positions_i50_m100", |b| {
        b.iter(|| {
            batch
                .fill_from_positions(
                    &channel,
                    ris,
                    black_box(uav),
                    &devices,
                    &mut rng,
                    &mut direct,
                    &mut cascaded,
                )
                .unwrap();
            black_box((&direct, &cascaded));
        });
    });

    // Breakdown of the cached slot: the two halves alone.
    c.bench_function("direct_gains_i50", |b| {
        b.iter(|| {
            for (d, &device) in gains.iter_mut().zip(&devices) {
                *d = channel
                    .direct_gain(black_box(uav), device, &mut rng)
                    .unwrap();
            }
            black_box(&gains);
        });
    });
    let h_ru = batch.h_ru().to_vec();
    c.bench_function("cascade_i50_m100", |b| {
        b.iter(|| {
            for (k, row) in cascaded.chunks_exact_mut(ELEMENTS).enumerate() {
                let h_ri = cache.h_ri(k).unwrap();
                ris_uav_channel::cascade(black_box(&h_ru), h_ri, row).unwrap();
            }
            black_box(&cascaded);
        });
    });
}

criterion_group!(benches, slot);
criterion_main!(benches);
