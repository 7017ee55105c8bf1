//! The census of bad PPO configurations: every bad value below is refused by
//! [`PpoConfig::validate`] with a typed [`PpoError`] naming the field and the
//! value, and none panics. Every size a config controls is tested at its
//! maximum and just past it.

use ris_uav_ppo::{
    MAX_BATCH_SIZE, MAX_HIDDEN, MAX_HIDDEN_LAYERS, MAX_N_STEPS, MAX_NUM_ENVS, MAX_THREADS,
    MAX_UPDATE_EPOCHS, MlpConfig, PpoConfig, PpoError,
};

/// Asserts `config` is refused with `InvalidCount` for `field` and `value`,
/// the message naming both.
fn assert_count(config: &PpoConfig, field: &str, value: u64) {
    let err = config.validate().unwrap_err();
    match &err {
        PpoError::InvalidCount {
            field: got,
            value: v,
            ..
        } => assert_eq!((*got, *v), (field, value)),
        other => panic!("expected InvalidCount for {field}, got {other:?}"),
    }
    let message = err.to_string();
    assert!(
        message.contains(field) && message.contains(&value.to_string()),
        "{message}"
    );
}

/// Asserts `config` is refused with `OutOfRange` for `field`.
fn assert_range(config: &PpoConfig, field: &str) {
    match config.validate() {
        Err(PpoError::OutOfRange { field: got, .. }) => assert_eq!(got, field),
        other => panic!("expected OutOfRange for {field}, got {other:?}"),
    }
}

/// A config whose batch divides by any minibatch we pick.
fn base() -> PpoConfig {
    PpoConfig {
        num_envs: 1,
        n_steps: 1,
        minibatch_size: 1,
        ..PpoConfig::default()
    }
}

#[test]
fn every_size_at_its_maximum_is_accepted() {
    let c = PpoConfig {
        num_envs: MAX_NUM_ENVS,
        n_steps: MAX_N_STEPS,
        minibatch_size: MAX_BATCH_SIZE,
        update_epochs: MAX_UPDATE_EPOCHS,
        hidden: MAX_HIDDEN,
        item_hidden: MAX_HIDDEN,
        hidden_layers: MAX_HIDDEN_LAYERS,
        env_threads: MAX_THREADS,
        torch_threads: MAX_THREADS as i32,
        ..PpoConfig::default()
    };
    c.validate().unwrap();
    assert_eq!(c.batch_size(), MAX_BATCH_SIZE);
}

#[test]
fn num_envs_past_the_maximum_are_refused() {
    let c = PpoConfig {
        num_envs: MAX_NUM_ENVS + 1,
        ..base()
    };
    assert_count(&c, "num_envs", 4097);
}

#[test]
fn n_steps_past_the_maximum_are_refused() {
    let c = PpoConfig {
        n_steps: MAX_N_STEPS + 1,
        ..base()
    };
    assert_count(&c, "n_steps", (1 << 20) + 1);
}

#[test]
fn a_batch_past_the_maximum_is_refused() {
    let c = PpoConfig {
        num_envs: 2 * MAX_NUM_ENVS,
        n_steps: MAX_N_STEPS,
        ..base()
    };
    assert_count(&c, "n_steps", MAX_N_STEPS as u64);
}

#[test]
fn a_batch_that_overflows_usize_is_refused() {
    let c = PpoConfig {
        num_envs: usize::MAX,
        n_steps: 2,
        ..base()
    };
    assert_count(&c, "n_steps", 2);
}

#[test]
fn a_minibatch_larger_than_the_batch_is_refused() {
    let c = PpoConfig {
        num_envs: 4,
        n_steps: 128,
        minibatch_size: 513,
        ..PpoConfig::default()
    };
    assert_count(&c, "minibatch_size", 513);
}

#[test]
fn a_minibatch_equal_to_the_batch_is_accepted() {
    let c = PpoConfig {
        num_envs: 4,
        n_steps: 128,
        minibatch_size: 512,
        ..PpoConfig::default()
    };
    c.validate().unwrap();
}

#[test]
fn update_epochs_past_the_maximum_are_refused() {
    let c = PpoConfig {
        update_epochs: MAX_UPDATE_EPOCHS + 1,
        ..base()
    };
    assert_count(&c, "update_epochs", 10_001);
}

#[test]
fn hidden_past_the_maximum_is_refused() {
    let c = PpoConfig {
        hidden: MAX_HIDDEN + 1,
        ..base()
    };
    assert_count(&c, "hidden", 16_385);
}

#[test]
fn item_hidden_past_the_maximum_is_refused() {
    let c = PpoConfig {
        item_hidden: MAX_HIDDEN + 1,
        ..base()
    };
    assert_count(&c, "item_hidden", 16_385);
}

#[test]
fn hidden_layers_past_the_maximum_are_refused() {
    let c = PpoConfig {
        hidden_layers: MAX_HIDDEN_LAYERS + 1,
        ..base()
    };
    assert_count(&c, "hidden_layers", 65);
}

#[test]
fn env_threads_past_the_maximum_are_refused() {
    let c = PpoConfig {
        env_threads: MAX_THREADS + 1,
        ..base()
    };
    assert_count(&c, "env_threads", 1025);
}

#[test]
fn torch_threads_past_the_maximum_are_refused() {
    let c = PpoConfig {
        torch_threads: MAX_THREADS as i32 + 1,
        ..base()
    };
    assert_count(&c, "torch_threads", 1025);
}

macro_rules! zero_count {
    ($test:ident, $field:ident) => {
        #[test]
        fn $test() {
            let c = PpoConfig {
                $field: 0,
                ..base()
            };
            assert_count(&c, stringify!($field), 0);
        }
    };
}

zero_count!(zero_num_envs, num_envs);
zero_count!(zero_n_steps, n_steps);
zero_count!(zero_total_timesteps, total_timesteps);
zero_count!(zero_minibatch_size, minibatch_size);
zero_count!(zero_update_epochs, update_epochs);
zero_count!(zero_hidden_layers, hidden_layers);
zero_count!(zero_env_threads, env_threads);

#[test]
fn zero_torch_threads_are_refused() {
    let c = PpoConfig {
        torch_threads: 0,
        ..base()
    };
    assert_range(&c, "torch_threads");
}

#[test]
fn zero_hidden_is_refused() {
    let c = PpoConfig {
        hidden: 0,
        ..base()
    };
    assert!(
        matches!(
            c.validate(),
            Err(PpoError::BadDimension {
                field: "hidden",
                value: 0
            })
        ),
        "{:?}",
        c.validate()
    );
}

#[test]
fn negative_item_hidden_is_refused() {
    let c = PpoConfig {
        item_hidden: -8,
        ..base()
    };
    assert!(
        matches!(
            c.validate(),
            Err(PpoError::BadDimension {
                field: "item_hidden",
                value: -8
            })
        ),
        "{:?}",
        c.validate()
    );
}

macro_rules! bad_float {
    ($test:ident, $field:ident = $value:expr) => {
        #[test]
        fn $test() {
            let c = PpoConfig {
                $field: $value,
                ..base()
            };
            assert_range(&c, stringify!($field));
        }
    };
}

bad_float!(zero_learning_rate, learning_rate = 0.0);
bad_float!(nan_learning_rate, learning_rate = f64::NAN);
bad_float!(negative_gamma, gamma = -0.1);
bad_float!(gae_lambda_above_one, gae_lambda = 1.01);
bad_float!(zero_clip_coef, clip_coef = 0.0);
bad_float!(negative_ent_coef, ent_coef = -0.01);
bad_float!(infinite_vf_coef, vf_coef = f64::INFINITY);
bad_float!(zero_max_grad_norm, max_grad_norm = Some(0.0));
bad_float!(nan_target_kl, target_kl = Some(f64::NAN));
bad_float!(zero_adam_eps, adam_eps = 0.0);
bad_float!(adam_beta1_of_one, adam_beta1 = 1.0);
bad_float!(negative_adam_beta2, adam_beta2 = -0.5);

#[test]
fn an_mlp_with_zero_inputs_is_refused() {
    let c = MlpConfig::policy(0, 5);
    assert!(
        matches!(
            c.validate(),
            Err(PpoError::BadDimension {
                field: "inputs",
                value: 0
            })
        ),
        "{:?}",
        c.validate()
    );
}

#[test]
fn an_mlp_with_a_nan_gain_is_refused() {
    let c = MlpConfig {
        output_gain: f64::NAN,
        ..MlpConfig::value(4)
    };
    assert!(matches!(
        c.validate(),
        Err(PpoError::OutOfRange {
            field: "output_gain",
            ..
        })
    ));
}

#[test]
fn an_unknown_config_field_is_refused() {
    let json = serde_json::to_string(&PpoConfig::default())
        .unwrap()
        .replacen("\"gamma\"", "\"gama\"", 1);
    let err = serde_json::from_str::<PpoConfig>(&json).unwrap_err();
    assert!(err.to_string().contains("gama"), "{err}");
}
