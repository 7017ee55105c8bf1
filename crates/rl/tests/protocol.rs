//! The protocol's own pieces, on CartPole and small environments of the
//! test's: CartPole's dynamics end an episode and its state continues
//! exactly; the vector resets ended episodes in the same step, keeps their
//! final observations on any thread count, and a panicking worker is an
//! error, not a hang; an environment that does not snapshot says so; and
//! every bad setting is refused with a typed [`RlError`] naming the field
//! and the value.

use ris_uav_rl::{
    ActionSpace, CartPole, EnvStep, Environment, RlError, Transition, VecEnv, episode_seed,
};

/// Plays `actions` from the current state, stopping at the episode's end.
fn play<E: Environment>(
    env: &mut E,
    actions: &[E::Action],
) -> Vec<(Vec<f32>, Transition<E::Info>)> {
    let mut out = Vec::new();
    for a in actions {
        let mut obs = vec![0.0; env.observation_len()];
        let t = env.step(a, &mut obs).unwrap();
        let done = t.done();
        out.push((obs, t));
        if done {
            break;
        }
    }
    out
}

#[test]
fn cartpole_runs_and_vec_env_resets_it() {
    let mut pole = CartPole::new();
    let mut obs = [0.0f32; 4];
    pole.reset(0, &mut obs).unwrap();
    assert!(obs.iter().all(|o| o.abs() <= 0.05));
    // Always pushing right tips the pole over well before 500 steps.
    let mut steps = 0;
    loop {
        steps += 1;
        let t = pole.step(&1, &mut obs).unwrap();
        assert_eq!(t.reward, 1.0);
        if t.done() {
            assert!(t.terminated && !t.truncated);
            break;
        }
    }
    assert!((5..60).contains(&steps), "{steps}");
    assert!(pole.step(&1, &mut obs).is_err());
    assert!(pole.reset(0, &mut obs).is_ok() && pole.step(&2, &mut obs).is_err());

    let mut venv = VecEnv::new(vec![CartPole::new(), CartPole::new()], 0, 1).unwrap();
    let mut obs = [0.0f32; 8];
    let mut out = vec![EnvStep::default(); 2];
    venv.reset(&mut obs).unwrap();
    let mut finished = 0;
    for _ in 0..200 {
        venv.step(&[1, 1], &mut obs, &mut out).unwrap();
        for o in &out {
            if let Some(s) = o.finished {
                assert_eq!(s.episode_return, f64::from(s.length));
                finished += 1;
            }
        }
    }
    assert!(finished >= 4, "{finished}");
}

#[test]
fn vec_env_keeps_the_final_observation_of_an_ended_episode() {
    // On one thread, and on two (environment 1 then lives on a worker).
    for threads in [1, 2] {
        final_observation_on(threads);
    }
}

fn final_observation_on(threads: usize) {
    // Episodes of 3 steps (truncated), pushing left and right in turn so the
    // pole stays up; a lone CartPole on the same seeds is the reference.
    let seed = 7;
    let mut venv = VecEnv::new(
        vec![CartPole::with_max_steps(3), CartPole::with_max_steps(3)],
        seed,
        threads,
    )
    .unwrap();
    let mut obs = [0.0f32; 8];
    let mut out = vec![EnvStep::default(); 2];
    venv.reset(&mut obs).unwrap();
    let mut lone = CartPole::with_max_steps(3);
    let mut want = [0.0f32; 4];
    lone.reset(episode_seed(seed, 1, 0), &mut want).unwrap();
    let mut final_obs = [0.0f32; 4];
    for (step, action) in [0usize, 1, 0].into_iter().enumerate() {
        // Before an episode has ended there is no final observation.
        assert!(venv.final_observation(1, &mut final_obs).is_err());
        venv.step(&[action, action], &mut obs, &mut out).unwrap();
        lone.step(&action, &mut want).unwrap();
        assert_eq!(out[1].truncated, step == 2);
    }
    venv.final_observation(1, &mut final_obs).unwrap();
    assert_eq!(final_obs, want);
    // The step's own observation is already the next episode's first.
    lone.reset(episode_seed(seed, 1, 1), &mut want).unwrap();
    assert_eq!(&obs[4..], &want);
    assert_ne!(final_obs, want);
    // Wrong buffer length and index are errors, not panics.
    assert!(venv.final_observation(1, &mut [0.0; 3]).is_err());
    assert!(venv.final_observation(2, &mut final_obs).is_err());
    // The next step starts a new episode: no final observation again.
    venv.step(&[1, 1], &mut obs, &mut out).unwrap();
    assert!(venv.final_observation(0, &mut final_obs).is_err());
    // Each environment is reachable wherever it lives.
    assert_eq!(venv.with_env(1, |e| e.observation_len()), Some(4));
    assert_eq!(venv.with_env(2, |e| e.observation_len()), None);
}

/// An environment that panics on its third step when `faulty`.
struct Fragile {
    faulty: bool,
    steps: u32,
}

impl Environment for Fragile {
    type Error = RlError;
    type Action = usize;
    type Info = ();

    fn observation_len(&self) -> usize {
        1
    }

    fn action_space(&self) -> ActionSpace {
        ActionSpace::Discrete { n: 2 }
    }

    fn reset(&mut self, _seed: u64, observation: &mut [f32]) -> Result<(), RlError> {
        self.steps = 0;
        observation[0] = 0.0;
        Ok(())
    }

    fn step(
        &mut self,
        _action: &usize,
        observation: &mut [f32],
    ) -> Result<Transition<()>, RlError> {
        self.steps += 1;
        assert!(!(self.faulty && self.steps == 3), "a faulty environment");
        observation[0] = self.steps as f32;
        Ok(Transition {
            reward: 1.0,
            terminated: false,
            truncated: false,
            info: (),
        })
    }
}

/// A panic on a worker thread is an error of the step, not a hang, and the
/// vector can still be dropped.
#[test]
fn a_panicking_worker_is_an_error() {
    let envs = (0..4)
        .map(|i| Fragile {
            faulty: i == 3,
            steps: 0,
        })
        .collect();
    let mut venv = VecEnv::new(envs, 0, 2).unwrap();
    let mut obs = [0.0f32; 4];
    let mut out = vec![EnvStep::default(); 4];
    venv.reset(&mut obs).unwrap();
    for _ in 0..2 {
        venv.step(&[0; 4], &mut obs, &mut out).unwrap();
    }
    assert_eq!(obs, [2.0; 4]);
    let err = venv.step(&[0; 4], &mut obs, &mut out).unwrap_err();
    assert_eq!(
        err.to_string(),
        "the thread stepping environments 2.. of the vector panicked"
    );
    assert!(venv.step(&[0; 4], &mut obs, &mut out).is_err());
    drop(venv);
}

#[test]
fn cartpole_continues_exactly_and_keeps_its_step_limit() {
    let mut env = CartPole::with_max_steps(40);
    let mut obs = [0.0f32; 4];
    env.reset(5, &mut obs).unwrap();
    play(&mut env, &[1, 0, 1, 1]);
    let state = env.snapshot_state().unwrap().unwrap();
    let mut copy = CartPole::with_max_steps(40);
    copy.restore_state(&state).unwrap();
    let actions: Vec<usize> = (0..50).map(|k| k % 2).collect();
    assert_eq!(play(&mut env, &actions), play(&mut copy, &actions));
    assert!(matches!(
        CartPole::new().restore_state(&state),
        Err(RlError::BadSnapshot { .. })
    ));
}

/// An environment of a user's that does not snapshot says so, and refuses
/// a state; a vector of them has no snapshot.
#[test]
fn environments_without_snapshots_say_so() {
    struct Counter(u32);
    impl Environment for Counter {
        type Error = RlError;
        type Action = usize;
        type Info = ();
        fn observation_len(&self) -> usize {
            1
        }
        fn action_space(&self) -> ActionSpace {
            ActionSpace::Discrete { n: 2 }
        }
        fn reset(&mut self, _seed: u64, obs: &mut [f32]) -> Result<(), RlError> {
            self.0 = 0;
            obs[0] = 0.0;
            Ok(())
        }
        fn step(&mut self, _a: &usize, obs: &mut [f32]) -> Result<Transition<()>, RlError> {
            self.0 += 1;
            obs[0] = self.0 as f32;
            Ok(Transition {
                reward: 1.0,
                terminated: self.0 == 3,
                truncated: false,
                info: (),
            })
        }
    }
    let mut env = Counter(0);
    assert_eq!(env.snapshot_state().unwrap(), None);
    assert!(matches!(
        env.restore_state(b"{}"),
        Err(RlError::SnapshotUnsupported)
    ));
    let vec = VecEnv::new(vec![Counter(0), Counter(0)], 1, 1).unwrap();
    assert_eq!(vec.snapshot().unwrap(), None);
}

/// Asserts `result` is `InvalidConfig` for `field` with `value` (as text).
fn assert_invalid<T>(result: Result<T, RlError>, field: &str, value: &str) {
    match result {
        Err(RlError::InvalidConfig {
            field: got,
            value: v,
            ..
        }) => assert_eq!((got, v.as_str()), (field, value)),
        Err(other) => panic!("expected InvalidConfig for {field}, got {other}"),
        Ok(_) => panic!("expected InvalidConfig for {field}, got Ok"),
    }
}

#[test]
fn a_cartpole_choice_out_of_range_is_refused() {
    let mut env = CartPole::default();
    let mut obs = [0.0; 4];
    env.reset(1, &mut obs).unwrap();
    assert!(matches!(
        env.step(&2, &mut obs),
        Err(RlError::UnknownChoice { choice: 2, n: 2 })
    ));
}

#[test]
fn a_vector_of_no_environments_is_refused() {
    assert_invalid(
        VecEnv::<CartPole>::new(Vec::new(), 1, 1),
        "envs",
        "0 environments",
    );
}

#[test]
fn a_vector_on_zero_threads_is_refused() {
    assert_invalid(VecEnv::new(vec![CartPole::default()], 1, 0), "threads", "0");
}
