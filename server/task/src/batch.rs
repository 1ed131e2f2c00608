//! N environments stepped in parallel (rayon), one call for all, with automatic resets.
//!
//! Auto-reset (gymnasium's SAME_STEP): when an env terminates or truncates, it is reset inside
//! the same `step` call; the returned observation is the new episode's first, and the finished
//! episode's last observation is in `final_observation` for that env.

use std::sync::Arc;

use kinecorr_config::TomlConfig;
use kinecorr_correspondence::KinematicModel;
use kinecorr_motion::{Motion, RetargetingConfig};
use rayon::prelude::*;

use crate::config::{ResetPhase, TaskConfig};
use crate::env::{Clip, Env, EnvParams, Shared, Snapshot, Termination, observation_size};
use crate::error::{Error, Result, argument};
use crate::library::{Library, ReferenceKey};
use crate::reference::{Ground, Reference};
use crate::reward::{self, TERM_COUNT};

/// Everything one batched step returns; arrays are row-major, one row per env.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StepOutput {
    /// Observations, N x obs_size.
    pub observation: Vec<f32>,
    /// Rewards, N.
    pub reward: Vec<f32>,
    /// Per-term rewards (unweighted), N x TERM_COUNT.
    pub terms: Vec<f32>,
    /// Ended early, N.
    pub terminated: Vec<bool>,
    /// Reached the episode length, N.
    pub truncated: Vec<bool>,
    /// The finished episode's last observation where terminated or truncated (zeros elsewhere).
    pub final_observation: Vec<f32>,
    /// Why each env's episode ended early (a [`crate::env::Termination`] as u8; 0 where it did
    /// not), N.
    pub termination: Vec<u8>,
    /// The step's place in the clip's cycle, in [0, 1) (before any reset), N.
    pub phase: Vec<f32>,
    /// The step's clip, its position in the session's clips (before any reset), N.
    pub clip: Vec<u16>,
}

/// A batch of imitation envs.
pub struct BatchEnv {
    shared: Arc<Shared>,
    envs: Vec<Env>,
    obs_size: usize,
}

impl BatchEnv {
    /// Calibrates and retargets `motion` (a library of one clip) and builds `n` envs seeded
    /// `seed, seed + 1, ...`.
    pub fn new(
        config: TaskConfig,
        motion: &Motion,
        model: KinematicModel,
        urdf: urdf_rs::Robot,
        retargeting: &RetargetingConfig,
        n: usize,
        seed: u64,
    ) -> Result<Self> {
        let ground = Ground::new(&model, &urdf, &config.physics.ground_contact);
        let library =
            Library::single(&motion.name, motion.clone(), &model, retargeting)?.with_ground(ground);
        let clips = Self::build_clips(&config, &library, retargeting)?;
        Self::with_clips(config, clips, model, urdf, retargeting, n, seed)
    }

    /// The clips `config` asks of `library`, each retargeted (the slow part of opening a batch).
    pub fn build_clips(
        config: &TaskConfig,
        library: &Library,
        retargeting: &RetargetingConfig,
    ) -> Result<Vec<Clip>> {
        Self::clips_of(config, library, |key| {
            Ok(Arc::new(library.build_reference(key, retargeting)?))
        })
    }

    /// The clips `config` asks of `library`, their references from `reference` (a server's
    /// cache, by [`Library::reference_key`]).
    pub fn clips_of(
        config: &TaskConfig,
        library: &Library,
        mut reference: impl FnMut(ReferenceKey) -> Result<Arc<Reference>>,
    ) -> Result<Vec<Clip>> {
        config.validate()?;
        library
            .select(config)?
            .into_iter()
            .map(|(k, weight)| {
                Ok(Clip {
                    name: library.names()[k].clone(),
                    weight,
                    reference: reference(library.reference_key(config, k))?,
                })
            })
            .collect()
    }

    /// `n` envs seeded `seed, seed + 1, ...` imitating `clips` (built for a config with the same
    /// reference keys, sharing one calibration).
    pub fn with_clips(
        config: TaskConfig,
        clips: Vec<Clip>,
        model: KinematicModel,
        urdf: urdf_rs::Robot,
        retargeting: &RetargetingConfig,
        n: usize,
        seed: u64,
    ) -> Result<Self> {
        config.validate()?;
        if n == 0 {
            return Err(argument("num_envs", "0: expected at least 1"));
        }
        let Some(first) = clips.first() else {
            return Err(argument("clips", "none: expected at least one"));
        };
        let pairs = &first.reference.calibration.correspondence().pairs;
        if let Some(other) = clips
            .iter()
            .find(|c| &c.reference.calibration.correspondence().pairs != pairs)
        {
            return Err(argument(
                "clips",
                format!(
                    "{:?} and {:?} have different correspondences: a batch's clips share one \
                     calibration (build them from one Library)",
                    first.name, other.name
                ),
            ));
        }
        let mut standing = retargeting.calibration.robot_rest.iter().fold(
            model.zero_configuration(),
            |mut c, (name, v)| {
                let _ = model.set_joint(&mut c, name, &[*v]);
                c
            },
        );
        standing.base = nalgebra::Isometry3::identity();
        let matched_expert = pairs.iter().map(|p| p.0).collect::<Vec<_>>();
        let obs_size = observation_size(
            model.nq(),
            matched_expert.len(),
            config.reference_lookahead.len(),
            clips.len(),
        );
        let weights = reward::Weights::new(&config.reward.weights);
        let shared = Arc::new(Shared {
            weights,
            config,
            clips,
            model,
            urdf,
            standing: standing.q,
            matched_expert,
        });
        let spread = shared.config.reset_phase == ResetPhase::Spread;
        let envs = (0..n)
            .into_par_iter()
            .map(|k| {
                let start = spread.then(|| spread_start(&shared, k, n));
                Env::new(shared.clone(), seed.wrapping_add(k as u64), start)
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            shared,
            envs,
            obs_size,
        })
    }

    /// Number of envs.
    pub fn num_envs(&self) -> usize {
        self.envs.len()
    }
    /// Values per observation.
    pub fn observation_size(&self) -> usize {
        self.obs_size
    }
    /// Values per action (one per actuated joint).
    pub fn action_size(&self) -> usize {
        self.shared.model.nq()
    }
    /// The shared task data.
    pub fn shared(&self) -> &Shared {
        &self.shared
    }
    /// One env, for inspection.
    pub fn env(&self, index: usize) -> Result<&Env> {
        self.envs.get(index).ok_or(Error::EnvIndex {
            index,
            envs: self.envs.len(),
        })
    }

    /// Snapshots of the envs at `indices` (all when empty).
    pub fn snapshots(&mut self, indices: &[usize]) -> Result<Vec<Snapshot>> {
        let n = self.envs.len();
        if let Some(&index) = indices.iter().find(|&&i| i >= n) {
            return Err(Error::EnvIndex { index, envs: n });
        }
        let all: Vec<usize> = (0..n).collect();
        let indices = if indices.is_empty() {
            &all[..]
        } else {
            indices
        };
        Ok(indices.iter().map(|&i| self.envs[i].snapshot()).collect())
    }

    /// Shoves env `index`'s robot (see `Env::push`); a non-finite `dv` is refused.
    pub fn push(&mut self, index: usize, dv: nalgebra::Vector3<f64>) -> Result<()> {
        let n = self.envs.len();
        let env = self
            .envs
            .get_mut(index)
            .ok_or(Error::EnvIndex { index, envs: n })?;
        if !dv.iter().all(|v| v.is_finite()) {
            return Err(argument("push", format!("{dv:?}: expected finite values")));
        }
        env.push(&dv);
        Ok(())
    }

    /// The observation, reward and termination of each of `states` (another simulator's),
    /// state k scored by env `indices[k]` (its physical parameters; its episode untouched):
    /// see `Env::evaluate`. Returns the observations (states x observation size) and each
    /// state's evaluation, in the order of `states`; nothing is reset (the caller keeps time).
    pub fn evaluate(
        &mut self,
        indices: &[usize],
        states: &[crate::env::ExternalState],
    ) -> Result<(Vec<f32>, Vec<crate::env::Evaluation>)> {
        let n = self.envs.len();
        if let Some(&index) = indices.iter().find(|&&i| i >= n) {
            return Err(Error::EnvIndex { index, envs: n });
        }
        if indices.len() != states.len() {
            return Err(argument(
                "states",
                format!(
                    "{} states for {} env indices: expected one per index",
                    states.len(),
                    indices.len()
                ),
            ));
        }
        let obs = self.obs_size;
        let mut observation = vec![0.0; states.len() * obs];
        let mut out = Vec::with_capacity(states.len());
        for (k, (&i, s)) in indices.iter().zip(states).enumerate() {
            let e = self.envs[i]
                .evaluate(s, &mut observation[k * obs..(k + 1) * obs])
                .map_err(|e| match e {
                    Error::Argument { what, message } => Error::Argument {
                        what: format!("{what} (state {k})"),
                        message,
                    },
                    e => e,
                })?;
            out.push(e);
        }
        Ok((observation, out))
    }

    /// Current observations of all envs, N x obs_size.
    pub fn observations(&self) -> Vec<f32> {
        let mut out = vec![0.0; self.envs.len() * self.obs_size];
        out.par_chunks_mut(self.obs_size)
            .zip(&self.envs)
            .for_each(|(o, e)| e.observe(o));
        out
    }

    /// Resets the envs at `indices` (new episodes; `params` overrides their randomised physical
    /// parameters, one entry per index; `at` starts them all at that (clip, reference frame)
    /// instead of a clip by weight at a random phase). Other envs are untouched.
    pub fn reset(
        &mut self,
        indices: &[usize],
        params: Option<&[EnvParams]>,
        at: Option<(usize, usize)>,
    ) -> Result<()> {
        let n = self.envs.len();
        if let Some(&index) = indices.iter().find(|&&i| i >= n) {
            return Err(Error::EnvIndex { index, envs: n });
        }
        if let Some(p) = params
            && p.len() != indices.len()
        {
            return Err(argument(
                "params",
                format!("{} entries for {} envs", p.len(), indices.len()),
            ));
        }
        for (k, &i) in indices.iter().enumerate() {
            self.envs[i].reset(params.map(|p| p[k]), at)?;
        }
        Ok(())
    }

    /// Steps every env with its row of `actions` (N x action_size); rejects the whole call, with
    /// nothing stepped, if the shape is wrong or a value is not finite.
    pub fn step(&mut self, actions: &[f32]) -> Result<StepOutput> {
        let (n, a) = (self.envs.len(), self.action_size());
        if actions.len() != n * a {
            return Err(Error::ActionShape {
                expected: n * a,
                envs: n,
                per_env: a,
                got: actions.len(),
            });
        }
        if let Some(k) = actions.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFiniteAction {
                env: k / a,
                joint: k % a,
                value: actions[k],
            });
        }
        let obs = self.obs_size;
        let mut out = StepOutput {
            observation: vec![0.0; n * obs],
            reward: vec![0.0; n],
            terms: vec![0.0; n * TERM_COUNT],
            terminated: vec![false; n],
            truncated: vec![false; n],
            final_observation: vec![0.0; n * obs],
            termination: vec![0; n],
            phase: vec![0.0; n],
            clip: vec![0; n],
        };
        let results: Vec<Result<(u8, f32, u16)>> = self
            .envs
            .par_iter_mut()
            .zip(actions.par_chunks(a))
            .zip(out.observation.par_chunks_mut(obs))
            .zip(out.final_observation.par_chunks_mut(obs))
            .zip(out.terms.par_chunks_mut(TERM_COUNT))
            .zip(out.reward.par_iter_mut())
            .zip(
                out.terminated
                    .par_iter_mut()
                    .zip(out.truncated.par_iter_mut()),
            )
            .map(
                |((((((env, action), o), f), terms), reward), (term, trunc))| {
                    step_one(env, action, (o, f, terms), (reward, term, trunc))
                },
            )
            .collect();
        for (k, r) in results.into_iter().enumerate() {
            (out.termination[k], out.phase[k], out.clip[k]) = r?;
        }
        Ok(out)
    }
}

/// Steps one env and writes its row of the output; resets it when its episode ended.
fn step_one(
    env: &mut Env,
    action: &[f32],
    (o, f, terms): (&mut [f32], &mut [f32], &mut [f32]),
    (reward, term, trunc): (&mut f32, &mut bool, &mut bool),
) -> Result<(u8, f32, u16)> {
    let r = env.step(action);
    *reward = r.reward as f32;
    for (t, v) in terms.iter_mut().zip(r.terms) {
        *t = v as f32;
    }
    (*term, *trunc) = (r.termination != Termination::None, r.truncated);
    if *term || r.truncated {
        // A broken world's state is not worth observing: the final observation stays zeros.
        if r.termination != Termination::Physics {
            env.observe(f);
        }
        env.reset(None, None)?;
    }
    env.observe(o);
    Ok((r.termination as u8, r.phase as f32, r.clip as u16))
}

/// Where env `k` of `n` starts under `reset_phase = "spread"`: the envs take the clips in turn,
/// and each clip's envs start at evenly spaced phases of its cycle.
fn spread_start(shared: &Shared, k: usize, n: usize) -> (usize, usize) {
    let clips = shared.clips.len();
    let clip = k % clips;
    let count = (n - clip).div_ceil(clips);
    let cycle = shared.clips[clip].reference.cycle_steps;
    (clip, (k / clips) * cycle / count)
}
