//! The batch API equals the one-link functions bit for bit.

use num_complex::Complex64;
use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use ris_uav_channel::{
    Channel, ChannelBatch, ChannelError, ChannelParams, DeviceRisChannels, DirectGainModel, Point3,
};

fn point(max_z: f64) -> impl Strategy<Value = Point3> {
    (0.0..300.0, 0.0..300.0, 0.0..max_z).prop_map(|(x, y, z)| Point3::new(x, y, z))
}

fn bits(v: &[Complex64]) -> Vec<(u64, u64)> {
    v.iter().map(|c| (c.re.to_bits(), c.im.to_bits())).collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn batch_equals_one_link(
        ris in point(5.0), uav in point(120.0),
        devices in prop::collection::vec(point(5.0), 1..20),
        picks in prop::collection::vec(0usize..1000, 0..25),
        m in 0usize..=130,
        sampled in any::<bool>(),
        seed in any::<u64>(),
    ) {
        let ch = Channel::new(ChannelParams {
            direct_gain: if sampled { DirectGainModel::Sampled } else { DirectGainModel::Expected },
            ..ChannelParams::paper()
        }).unwrap();
        let indices: Vec<usize> = picks.iter().map(|p| p % devices.len()).collect();
        let k = indices.len();

        // One-link reference, drawing the sampled states in index order.
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut want_direct = Vec::new();
        let mut want_cascaded = Vec::new();
        for &i in &indices {
            want_direct.push(ch.direct_gain(uav, devices[i], &mut rng).unwrap().to_bits());
            want_cascaded.extend(ch.cascaded_coefficients(ris, uav, devices[i], m).unwrap());
        }

        let cache = DeviceRisChannels::new(&ch, ris, &devices, m).unwrap();
        let mut batch = ChannelBatch::new(m).unwrap();
        let mut direct = vec![Complex64::new(f64::NAN, f64::NAN); k];
        let mut cascaded = vec![Complex64::new(f64::NAN, f64::NAN); k * m];
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        batch.fill(&cache, uav, &indices, &mut rng, &mut direct, &mut cascaded).unwrap();
        prop_assert_eq!(direct.iter().map(|x| x.re.to_bits()).collect::<Vec<_>>(), want_direct.clone());
        prop_assert!(direct.iter().all(|x| x.im == 0.0), "the paper's direct gains are real");
        prop_assert_eq!(bits(&cascaded), bits(&want_cascaded));

        // h_RU of the workspace equals the one-link eq. 4 vector.
        let mut h_ru = vec![Complex64::default(); m];
        ch.ris_uav_channel(ris, uav, &mut h_ru).unwrap();
        prop_assert_eq!(bits(batch.h_ru()), bits(&h_ru));

        // The uncached path from positions, too.
        let picked: Vec<Point3> = indices.iter().map(|&i| devices[i]).collect();
        let mut direct2 = vec![Complex64::new(f64::NAN, f64::NAN); k];
        let mut cascaded2 = vec![Complex64::new(f64::NAN, f64::NAN); k * m];
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        batch.fill_from_positions(&ch, ris, uav, &picked, &mut rng, &mut direct2, &mut cascaded2).unwrap();
        prop_assert_eq!(direct2.iter().map(|x| x.re.to_bits()).collect::<Vec<_>>(), want_direct);
        prop_assert_eq!(bits(&cascaded2), bits(&want_cascaded));
    }
}

#[test]
fn cache_rows_equal_eq6() {
    let ch = Channel::paper();
    let ris = Point3::new(150.0, 0.0, 1.0);
    let devices = [Point3::new(10.0, 20.0, 1.0), Point3::new(290.0, 150.0, 1.0)];
    let cache = DeviceRisChannels::new(&ch, ris, &devices, 50).unwrap();
    assert_eq!(cache.len(), 2);
    assert_eq!(cache.elements(), 50);
    assert_eq!(cache.ris(), ris);
    for (k, &d) in devices.iter().enumerate() {
        let mut h = vec![Complex64::default(); 50];
        ch.ris_device_channel(ris, d, &mut h).unwrap();
        assert_eq!(bits(cache.h_ri(k).unwrap()), bits(&h));
    }
    assert!(cache.h_ri(2).is_none());
}

#[test]
fn bad_batch_input_is_an_error() {
    let ch = Channel::paper();
    let ris = Point3::new(150.0, 0.0, 1.0);
    let uav = Point3::new(100.0, 100.0, 50.0);
    let devices = [Point3::new(10.0, 20.0, 1.0)];
    let cache = DeviceRisChannels::new(&ch, ris, &devices, 4).unwrap();
    let mut batch = ChannelBatch::new(4).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut direct = [Complex64::default(); 1];
    let mut cascaded = [Complex64::default(); 4];

    assert_eq!(
        batch.fill(&cache, uav, &[1], &mut rng, &mut direct, &mut cascaded),
        Err(ChannelError::DeviceIndexOutOfRange { index: 1, len: 1 })
    );
    assert!(matches!(
        batch.fill(&cache, uav, &[0], &mut rng, &mut direct, &mut cascaded[..3]),
        Err(ChannelError::BufferLength {
            name: "cascaded",
            expected: 4,
            got: 3
        })
    ));
    assert!(matches!(
        batch.fill(&cache, uav, &[0, 0], &mut rng, &mut direct, &mut cascaded),
        Err(ChannelError::BufferLength { name: "direct", .. })
    ));
    assert!(matches!(
        batch.fill(
            &cache,
            Point3::new(f64::NAN, 0.0, 0.0),
            &[0],
            &mut rng,
            &mut direct,
            &mut cascaded
        ),
        Err(ChannelError::NonFinitePosition { name: "uav", .. })
    ));
    let mut other = ChannelBatch::new(5).unwrap();
    assert!(matches!(
        other.fill(&cache, uav, &[0], &mut rng, &mut direct, &mut cascaded),
        Err(ChannelError::BufferLength {
            name: "ChannelBatch elements",
            ..
        })
    ));
    assert!(matches!(
        ChannelBatch::new(ris_uav_channel::MAX_ELEMENTS + 1),
        Err(ChannelError::TooManyElements { .. })
    ));
    assert!(matches!(
        DeviceRisChannels::new(&ch, ris, &[Point3::new(0.0, f64::INFINITY, 1.0)], 4),
        Err(ChannelError::NonFinitePosition { name: "device", .. })
    ));
}
