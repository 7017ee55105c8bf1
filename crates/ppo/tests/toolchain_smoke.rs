//! Proves the libtorch toolchain end to end: the paper's network, trained with
//! Adam, fits a known function. If this fails, tch/libtorch is broken, not PPO.

use rand::SeedableRng;
use ris_uav_ppo::{Mlp, MlpConfig};
use tch::{Device, Kind, Tensor, nn, nn::OptimizerConfig};

/// Regression of y = sin(3x) on [-1, 1] with the value-network shape (64-64 tanh).
/// The constant predictor has MSE = Var(sin 3x) ~ 0.47; a working learner gets
/// below 0.01 in a few hundred full-batch Adam steps.
#[test]
fn adam_fits_a_sine() {
    tch::manual_seed(7);
    tch::set_num_threads(1);
    let vs = nn::VarStore::new(Device::Cpu);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let net = Mlp::new_seeded(&vs.root(), &MlpConfig::value(1), &mut rng).expect("valid config");
    let mut opt = nn::Adam::default().build(&vs, 1e-2).expect("adam");
    let x = Tensor::linspace(-1.0, 1.0, 256, (Kind::Float, Device::Cpu)).unsqueeze(1);
    let y = (&x * 3.0).sin();
    let mse = |net: &Mlp| (net.forward(&x) - &y).square().mean(Kind::Float);
    let initial = mse(&net).double_value(&[]);
    for _ in 0..500 {
        let loss = mse(&net);
        opt.backward_step(&loss);
    }
    let last = mse(&net).double_value(&[]);
    assert!(initial > 0.1, "initial loss {initial} suspiciously small");
    assert!(last < 0.01, "loss only fell from {initial} to {last}");
}

/// Invalid network shapes are errors, not libtorch aborts.
#[test]
fn bad_shape_is_an_error() {
    let vs = nn::VarStore::new(Device::Cpu);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let err = Mlp::new_seeded(&vs.root(), &MlpConfig::policy(0, 5), &mut rng).unwrap_err();
    assert_eq!(
        err.to_string(),
        "network field `inputs` must be at least 1, got 0"
    );
}
