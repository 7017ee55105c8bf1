//! Checkpoints: a directory holding `weights-<iteration>.safetensors` (both
//! networks and Adam's moments) and `checkpoint.json` (config, environment shape,
//! tensor shapes, counters, RNG state, and the weights file's length and FNV-1a
//! hash). Every file is written to a temporary name in the same directory, synced,
//! then renamed, and the sidecar is renamed last: a crash at any moment leaves the
//! previous checkpoint or the new one, never a mix.

use std::collections::{BTreeMap, HashMap, VecDeque};
use std::fs::{self, File};
use std::io::Write;
use std::path::{Path, PathBuf};

use rand_chacha::ChaCha8Rng;
use ris_uav_rl::{ActionSpace, Environment, EpisodeInFlight, PolicyAction, VecEnvState};
use serde::{Deserialize, Serialize};
use tch::Tensor;

use crate::ppo::{Progress, Resumed, config_seed_env};
use crate::{Agent, AgentShape, LayoutRecord, Ppo, PpoConfig, PpoError};

/// Name of the sidecar in a checkpoint directory.
pub const SIDECAR: &str = "checkpoint.json";
const FORMAT: u32 = 1;

/// State of the sampling RNG (ChaCha8: seed, stream, word position).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RngRecord {
    /// The 32-byte seed, hex.
    pub seed: String,
    /// The stream.
    pub stream: u64,
    /// The word position, decimal (a `u128`).
    pub word_pos: String,
}

/// The sidecar `checkpoint.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckpointMeta {
    /// Format version (1).
    pub format: u32,
    /// The run's configuration.
    pub config: PpoConfig,
    /// Observation length of the environments.
    pub observation_len: usize,
    /// Action space of the environments.
    pub action_space: ActionSpace,
    /// The item layout the item scorer was built on (`None` for the MLP; absent
    /// in checkpoints written before the item scorer existed).
    #[serde(default)]
    pub item_layout: Option<LayoutRecord>,
    /// The leading observation entries the policy reads when the rest is a
    /// centralised critic's ([`AgentShape::policy_inputs`]); absent: all.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub policy_inputs: Option<usize>,
    /// Every network variable and its shape.
    pub tensors: BTreeMap<String, Vec<i64>>,
    /// File name of the weights in the same directory.
    pub weights_file: String,
    /// Its length in bytes.
    pub weights_bytes: u64,
    /// Its FNV-1a 64-bit hash, hex.
    pub weights_fnv1a: String,
    /// Iterations completed.
    pub iteration: u64,
    /// Environment steps taken.
    pub env_steps: u64,
    /// Episodes finished.
    pub episodes: u64,
    /// Adam updates taken.
    pub adam_steps: u64,
    /// Wall seconds of the run so far.
    pub wall_seconds: f64,
    /// The last episodes' (return, length), for the rolling mean.
    pub recent_episodes: Vec<(f64, u32)>,
    /// The sampling RNG.
    pub rng: RngRecord,
    /// The episodes in flight, when every environment could snapshot
    /// ([`Environment::snapshot_state`]): a resume then continues them
    /// exactly. Absent: a resume restarts them (and in checkpoints written
    /// before environments snapshotted).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub in_flight: Option<EpisodesRecord>,
}

/// The episodes in flight at a checkpoint: the vector's seed and each
/// environment's counters. Their states and the current observations are in
/// the weights file, as the tensors `episodes/state/<i>` (bytes) and
/// `episodes/observations`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EpisodesRecord {
    /// The seed of the environments' episode streams.
    pub seed: u64,
    /// Each environment's episode: which one of its stream, its return and
    /// length so far.
    pub envs: Vec<EpisodeCounters>,
}

/// One environment's running episode in an [`EpisodesRecord`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EpisodeCounters {
    /// Which episode of the environment's stream (0 for the first).
    pub episode: u64,
    /// Its return so far.
    pub episode_return: f64,
    /// Its steps so far.
    pub length: u32,
}

/// Name of environment `i`'s state tensor in the weights file.
fn state_tensor(i: usize) -> String {
    format!("episodes/state/{i:05}")
}

/// Name of the current observations' tensor in the weights file.
const OBSERVATIONS: &str = "episodes/observations";

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> PpoError + '_ {
    move |e| PpoError::Checkpoint {
        path: path.display().to_string(),
        reason: e.to_string(),
    }
}

/// Writes `bytes` to `dir/name` atomically (temp file, fsync, rename).
fn write_atomic(dir: &Path, name: &str, bytes: &[u8]) -> Result<(), PpoError> {
    let tmp = dir.join(format!(".{name}.tmp"));
    let dst = dir.join(name);
    let mut f = File::create(&tmp).map_err(io_err(&tmp))?;
    f.write_all(bytes).map_err(io_err(&tmp))?;
    f.sync_all().map_err(io_err(&tmp))?;
    fs::rename(&tmp, &dst).map_err(io_err(&dst))
}

/// The weights file `name` of a sidecar: a plain file name, read from the
/// checkpoint directory `dir` itself. A name with a directory part (`../x`,
/// `/dev/zero`, `sub/x`), `.`, `..` or nothing is an error naming the
/// sidecar, so a sidecar cannot send the reader to a file outside its
/// checkpoint.
fn weights_path(dir: &Path, name: &str, sidecar: &Path) -> Result<PathBuf, PpoError> {
    let mut parts = Path::new(name).components();
    match (parts.next(), parts.next()) {
        (Some(std::path::Component::Normal(file)), None) if file == name => Ok(dir.join(name)),
        _ => Err(PpoError::Checkpoint {
            path: sidecar.display().to_string(),
            reason: format!(
                "`weights_file` = {name:?}: expected the name of a file in the checkpoint directory"
            ),
        }),
    }
}

fn mismatch(
    what: &str,
    checkpoint: impl std::fmt::Debug,
    current: impl std::fmt::Debug,
) -> PpoError {
    PpoError::CheckpointMismatch {
        what: what.to_string(),
        checkpoint: format!("{checkpoint:?}"),
        current: format!("{current:?}"),
    }
}

/// A checkpoint read from disk and verified against its sidecar.
#[derive(Debug)]
pub struct Checkpoint {
    /// The sidecar.
    pub meta: CheckpointMeta,
    tensors: HashMap<String, Tensor>,
    weights_path: PathBuf,
}

impl Checkpoint {
    /// Reads `dir/checkpoint.json` and the weights it names, checking the weights'
    /// length and hash: a missing, truncated or replaced file is an error naming it.
    pub fn read(dir: &Path) -> Result<Self, PpoError> {
        let sidecar = dir.join(SIDECAR);
        let text = fs::read_to_string(&sidecar).map_err(io_err(&sidecar))?;
        let meta: CheckpointMeta =
            serde_json::from_str(&text).map_err(|e| PpoError::Checkpoint {
                path: sidecar.display().to_string(),
                reason: format!("unreadable sidecar (truncated or corrupt?): {e}"),
            })?;
        if meta.format != FORMAT {
            return Err(mismatch("format", meta.format, FORMAT));
        }
        meta.config.validate()?;
        let weights_path = weights_path(dir, &meta.weights_file, &sidecar)?;
        let bad = |reason: String| PpoError::Checkpoint {
            path: weights_path.display().to_string(),
            reason,
        };
        let wrong_length = |len: u64| {
            bad(format!(
                "{len} bytes, the sidecar expects {} (truncated or replaced)",
                meta.weights_bytes
            ))
        };
        // Checked before reading, so that only a regular file of the expected
        // length is ever read into memory.
        let file = fs::metadata(&weights_path).map_err(io_err(&weights_path))?;
        if !file.is_file() {
            return Err(bad("not a regular file".into()));
        }
        if file.len() != meta.weights_bytes {
            return Err(wrong_length(file.len()));
        }
        let bytes = fs::read(&weights_path).map_err(io_err(&weights_path))?;
        if bytes.len() as u64 != meta.weights_bytes {
            return Err(wrong_length(bytes.len() as u64));
        }
        let hash = format!("{:016x}", fnv1a(&bytes));
        if hash != meta.weights_fnv1a {
            return Err(bad(format!(
                "FNV-1a hash {hash}, the sidecar expects {} (corrupt or replaced)",
                meta.weights_fnv1a
            )));
        }
        let tensors = Tensor::read_safetensors(&weights_path)
            .map_err(|e| bad(e.to_string()))?
            .into_iter()
            .collect();
        Ok(Checkpoint {
            meta,
            tensors,
            weights_path,
        })
    }

    /// The agent shape the checkpoint was trained with.
    pub fn shape(&self) -> AgentShape {
        AgentShape {
            observation_len: self.meta.observation_len,
            action_space: self.meta.action_space,
            hidden: self.meta.config.hidden,
            hidden_layers: self.meta.config.hidden_layers,
            arch: self.meta.config.policy_arch,
            item_hidden: self.meta.config.item_hidden,
            item_layout: self.meta.item_layout.clone(),
            policy_inputs: self.meta.policy_inputs,
        }
    }

    /// Checks the checkpoint fits environments of this observation length and
    /// action space.
    pub fn check_env(&self, observation_len: usize, space: ActionSpace) -> Result<(), PpoError> {
        if self.meta.observation_len != observation_len {
            return Err(mismatch(
                "observation_len",
                self.meta.observation_len,
                observation_len,
            ));
        }
        if self.meta.action_space != space {
            return Err(mismatch("action_space", self.meta.action_space, space));
        }
        Ok(())
    }

    /// Copies the network weights into `agent`, checking every variable's name
    /// and shape.
    pub fn load_into<A: PolicyAction>(&self, agent: &mut Agent<A>) -> Result<(), PpoError> {
        let path = self.weights_path.display().to_string();
        let vars = agent.var_store().variables();
        for (name, mut var) in vars {
            let src = self
                .tensors
                .get(&name)
                .ok_or_else(|| PpoError::Checkpoint {
                    path: path.clone(),
                    reason: format!("network tensor `{name}` is missing"),
                })?;
            if src.size() != var.size() {
                return Err(mismatch(
                    &format!("shape of `{name}`"),
                    src.size(),
                    var.size(),
                ));
            }
            tch::no_grad(|| var.f_copy_(src))?;
        }
        Ok(())
    }

    /// Refuses, before anything is allocated, an agent shape with more network
    /// parameters than the weights file holds values in all: a sidecar whose
    /// sizes were altered (or a configuration far larger than the stored
    /// networks) would otherwise build that agent before its tensors' shapes
    /// are compared.
    fn check_size(&self, shape: &AgentShape) -> Result<(), PpoError> {
        let needed = shape.parameter_count()?;
        let stored = self
            .tensors
            .values()
            .map(|t| u64::try_from(t.numel()).unwrap_or(u64::MAX))
            .fold(0u64, u64::saturating_add);
        if needed > stored {
            return Err(PpoError::Checkpoint {
                path: self.weights_path.display().to_string(),
                reason: format!(
                    "the agent described has {needed} network parameters, the weights file holds {stored} values in all (corrupt sidecar?)"
                ),
            });
        }
        Ok(())
    }

    /// The agent stored in the checkpoint (for evaluation).
    pub fn agent<A: PolicyAction>(&self) -> Result<Agent<A>, PpoError> {
        let shape = self.shape();
        self.check_size(&shape)?;
        let mut agent = Agent::new(shape, 0)?;
        self.load_into(&mut agent)?;
        Ok(agent)
    }
}

impl<A: PolicyAction> Agent<A> {
    /// Loads the agent of the checkpoint in `dir`, checking it fits environments
    /// with this observation length and action space.
    pub fn load(dir: &Path, observation_len: usize, space: ActionSpace) -> Result<Self, PpoError> {
        let ckpt = Checkpoint::read(dir)?;
        ckpt.check_env(observation_len, space)?;
        ckpt.agent()
    }
}

impl<E> Ppo<E>
where
    E: Environment + Send + 'static,
    E::Action: PolicyAction,
{
    /// Writes a checkpoint of the run into `dir` (created if needed), atomically,
    /// and removes the weights of older checkpoints there.
    pub fn save(&self, dir: &Path) -> Result<(), PpoError> {
        fs::create_dir_all(dir).map_err(io_err(dir))?;
        let mut named: Vec<(String, Tensor)> =
            self.agent.var_store().variables().into_iter().collect();
        named.sort_by(|a, b| a.0.cmp(&b.0));
        let tensors = named.iter().map(|(n, t)| (n.clone(), t.size())).collect();
        named.extend(self.adam.state());
        let in_flight = self.envs.snapshot().map_err(PpoError::env)?;
        if let Some(state) = &in_flight {
            for (i, e) in state.envs.iter().enumerate() {
                named.push((state_tensor(i), Tensor::from_slice(&e.state)));
            }
            let obs_len = self.agent.shape().observation_len as i64;
            let obs = Tensor::from_slice(&self.obs).view([-1, obs_len]);
            named.push((OBSERVATIONS.to_string(), obs));
        }
        let in_flight = in_flight.map(|state| EpisodesRecord {
            seed: state.seed,
            envs: state
                .envs
                .iter()
                .map(|e| EpisodeCounters {
                    episode: e.episode,
                    episode_return: e.episode_return,
                    length: e.length,
                })
                .collect(),
        });
        let weights_file = format!("weights-{:08}.safetensors", self.progress.iteration);
        let tmp = dir.join(format!(".{weights_file}.tmp"));
        Tensor::write_safetensors(&named, &tmp).map_err(|e| PpoError::Checkpoint {
            path: tmp.display().to_string(),
            reason: e.to_string(),
        })?;
        let bytes = fs::read(&tmp).map_err(io_err(&tmp))?;
        write_atomic(dir, &weights_file, &bytes)?;
        let _ = fs::remove_file(&tmp);
        let shape = self.agent.shape();
        let meta = CheckpointMeta {
            format: FORMAT,
            config: self.config.clone(),
            observation_len: shape.observation_len,
            action_space: shape.action_space,
            item_layout: shape.item_layout.clone(),
            policy_inputs: shape.policy_inputs,
            tensors,
            weights_bytes: bytes.len() as u64,
            weights_fnv1a: format!("{:016x}", fnv1a(&bytes)),
            weights_file: weights_file.clone(),
            iteration: self.progress.iteration,
            env_steps: self.progress.env_steps,
            episodes: self.progress.episodes,
            adam_steps: self.adam.steps(),
            wall_seconds: self.wall_seconds(),
            recent_episodes: self.progress.recent.iter().copied().collect(),
            rng: RngRecord {
                seed: self
                    .rng
                    .get_seed()
                    .iter()
                    .map(|b| format!("{b:02x}"))
                    .collect(),
                stream: self.rng.get_stream(),
                word_pos: self.rng.get_word_pos().to_string(),
            },
            in_flight,
        };
        let json = serde_json::to_vec_pretty(&meta).map_err(|e| PpoError::Checkpoint {
            path: dir.join(SIDECAR).display().to_string(),
            reason: e.to_string(),
        })?;
        write_atomic(dir, SIDECAR, &json)?;
        if let Ok(d) = File::open(dir) {
            let _ = d.sync_all();
        }
        // Old weights are unreachable now; remove them (best effort).
        if let Ok(entries) = fs::read_dir(dir) {
            for e in entries.flatten() {
                let name = e.file_name().to_string_lossy().to_string();
                if name.starts_with("weights-")
                    && name.ends_with(".safetensors")
                    && name != weights_file
                {
                    let _ = fs::remove_file(e.path());
                }
            }
        }
        Ok(())
    }

    /// Continues the run checkpointed in `dir` with its stored configuration on
    /// `envs` (which must match its observation length and action space).
    ///
    /// Restored exactly: weights, Adam moments and step, counters, the rolling
    /// episode window, the sampling RNG and, when the environments snapshot
    /// ([`Environment::snapshot_state`]; every built-in one does), the
    /// episodes in flight and their observations: the run then goes on
    /// exactly as the uninterrupted run, bit for bit
    /// ([`Resumed::Exactly`]). `envs` must be built as the saved run's were.
    /// A checkpoint without episode states (some environment cannot
    /// snapshot) restarts the episodes from a `VecEnv` seeded from the run
    /// seed and the iteration: reproducible, not identical
    /// ([`Resumed::EpisodesRestarted`]). [`Ppo::resumed`] says which.
    pub fn resume(dir: &Path, envs: Vec<E>) -> Result<Self, PpoError> {
        let ckpt = Checkpoint::read(dir)?;
        let config = ckpt.meta.config.clone();
        Self::resume_checked(ckpt, envs, config)
    }

    /// As [`resume`](Self::resume) with another configuration (e.g. a longer
    /// `total_timesteps`); its network fields must describe the stored networks.
    pub fn resume_with_config(
        dir: &Path,
        envs: Vec<E>,
        config: PpoConfig,
    ) -> Result<Self, PpoError> {
        config.validate()?;
        Self::resume_checked(Checkpoint::read(dir)?, envs, config)
    }

    fn resume_checked(ckpt: Checkpoint, envs: Vec<E>, config: PpoConfig) -> Result<Self, PpoError> {
        // A resumed run goes on with the environments it was saved with.
        if envs.len() != config.num_envs {
            return Err(PpoError::LengthMismatch {
                field: "envs",
                got: envs.len(),
                expected: config.num_envs,
            });
        }
        let shape = Self::shape_of(&config, &envs)?;
        ckpt.check_env(shape.observation_len, shape.action_space)?;
        let stored = ckpt.shape();
        if stored.arch != shape.arch {
            return Err(mismatch("policy_arch", stored.arch, shape.arch));
        }
        if stored.item_hidden != shape.item_hidden && shape.arch == crate::PolicyArch::ItemScorer {
            return Err(mismatch(
                "item_hidden",
                stored.item_hidden,
                shape.item_hidden,
            ));
        }
        if stored.item_layout != shape.item_layout {
            return Err(mismatch(
                "item_layout",
                stored.item_layout,
                shape.item_layout,
            ));
        }
        if stored.policy_inputs != shape.policy_inputs {
            return Err(mismatch(
                "policy_inputs",
                stored.policy_inputs,
                shape.policy_inputs,
            ));
        }
        ckpt.check_size(&shape)?;
        tch::set_num_threads(config.torch_threads);
        let mut agent = Agent::new(shape, 0)?;
        ckpt.load_into(&mut agent)?;
        let m = &ckpt.meta;
        let rng = restore_rng(&m.rng, &dir_name(&ckpt))?;
        let progress = Progress {
            iteration: m.iteration,
            env_steps: m.env_steps,
            episodes: m.episodes,
            wall_seconds: m.wall_seconds,
            recent: m.recent_episodes.iter().copied().collect::<VecDeque<_>>(),
        };
        let env_seed = match &m.in_flight {
            Some(episodes) => episodes.seed,
            None => config_seed_env(&config, m.iteration),
        };
        let mut ppo = Self::assemble(config, agent, envs, rng, progress, env_seed)?;
        ppo.adam.load_state(
            &ckpt.tensors,
            m.adam_steps,
            &ckpt.weights_path.display().to_string(),
        )?;
        ppo.resumed = Some(match &m.in_flight {
            Some(episodes) => {
                ckpt.restore_episodes(episodes, &mut ppo)?;
                Resumed::Exactly
            }
            None => Resumed::EpisodesRestarted,
        });
        Ok(ppo)
    }
}

impl Checkpoint {
    /// Puts the episodes in flight and their observations back into `ppo`'s
    /// environments.
    fn restore_episodes<E>(
        &self,
        episodes: &EpisodesRecord,
        ppo: &mut Ppo<E>,
    ) -> Result<(), PpoError>
    where
        E: Environment + Send + 'static,
        E::Action: PolicyAction,
    {
        let path = self.weights_path.display().to_string();
        let missing = |name: &str| PpoError::Checkpoint {
            path: path.clone(),
            reason: format!("tensor `{name}` is missing (the sidecar lists episodes in flight)"),
        };
        if episodes.envs.len() != ppo.envs.len() {
            return Err(mismatch(
                "environments in flight",
                episodes.envs.len(),
                ppo.envs.len(),
            ));
        }
        let mut envs = Vec::with_capacity(episodes.envs.len());
        for (i, c) in episodes.envs.iter().enumerate() {
            let name = state_tensor(i);
            let t = self.tensors.get(&name).ok_or_else(|| missing(&name))?;
            envs.push(EpisodeInFlight {
                episode: c.episode,
                episode_return: c.episode_return,
                length: c.length,
                state: Vec::<u8>::try_from(t)?,
            });
        }
        let obs = self
            .tensors
            .get(OBSERVATIONS)
            .ok_or_else(|| missing(OBSERVATIONS))?;
        let obs = Vec::<f32>::try_from(&obs.flatten(0, -1))?;
        if obs.len() != ppo.obs.len() {
            return Err(mismatch("observations in flight", obs.len(), ppo.obs.len()));
        }
        ppo.envs
            .restore(&VecEnvState {
                seed: episodes.seed,
                envs,
            })
            .map_err(PpoError::env)?;
        ppo.obs.copy_from_slice(&obs);
        Ok(())
    }
}

fn dir_name(c: &Checkpoint) -> String {
    c.weights_path.display().to_string()
}

fn restore_rng(r: &RngRecord, path: &str) -> Result<ChaCha8Rng, PpoError> {
    use rand::SeedableRng;
    let bad = |what: &str| PpoError::Checkpoint {
        path: path.to_string(),
        reason: format!("bad RNG {what} in the sidecar"),
    };
    if r.seed.len() != 64 || !r.seed.is_ascii() {
        return Err(bad("seed"));
    }
    let mut seed = [0u8; 32];
    for (i, b) in seed.iter_mut().enumerate() {
        *b = u8::from_str_radix(&r.seed[2 * i..2 * i + 2], 16).map_err(|_| bad("seed"))?;
    }
    let mut rng = ChaCha8Rng::from_seed(seed);
    rng.set_stream(r.stream);
    rng.set_word_pos(r.word_pos.parse().map_err(|_| bad("word position"))?);
    Ok(rng)
}
