//! The clips a server imitates (a motion library). The first clip is the default one; its
//! calibration (X*, scale, rest alignment), solved once at its rest pose, serves every clip,
//! placed where each clip starts: clips such as a crawl or a roll start far from any rest pose,
//! where solving X* again would pair the wrong joints.

use kinecorr_config::ConfigError;
use kinecorr_correspondence::KinematicModel;
use kinecorr_motion::{Calibration, Motion, RetargetingConfig};

use crate::config::TaskConfig;
use crate::error::{Result, argument};
use crate::reference::{Ground, Reference};

/// Named clips sharing one calibration.
pub struct Library {
    names: Vec<String>,
    motions: Vec<Motion>,
    calibrations: Vec<Calibration>,
    /// The robot's shapes and feet, for references whose feet are held on the ground.
    ground: Option<Ground>,
}

/// What a clip's reference depends on besides the library: the clip, the control rate's bits and
/// the frames it covers. Sessions whose keys are equal share one reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ReferenceKey {
    /// Index of the clip in the library.
    pub clip: usize,
    /// The control rate, `f64::to_bits`.
    pub rate: u64,
    /// Frames sampled.
    pub frames: usize,
}

impl Library {
    /// Calibrates the first clip to `robot` and places the others with that calibration; every
    /// clip needs the first one's skeleton, and names must be distinct.
    pub fn new(
        clips: Vec<(String, Motion)>,
        robot: &KinematicModel,
        retargeting: &RetargetingConfig,
    ) -> Result<Self> {
        let Some((_, first)) = clips.first() else {
            return Err(argument(
                "motion library",
                "no clips: expected at least one",
            ));
        };
        let base = Calibration::new(
            first,
            robot.clone(),
            &retargeting.correspondence,
            &retargeting.calibration,
        )?;
        let mut names: Vec<String> = Vec::with_capacity(clips.len());
        let mut motions = Vec::with_capacity(clips.len());
        let mut calibrations = Vec::with_capacity(clips.len());
        for (name, motion) in clips {
            if names.contains(&name) {
                return Err(argument(
                    "motion library",
                    format!(
                        "two clips are named {name:?} ({}): expected distinct names",
                        motion.name
                    ),
                ));
            }
            calibrations.push(base.for_clip(&motion)?);
            names.push(name);
            motions.push(motion);
        }
        Ok(Self {
            names,
            motions,
            calibrations,
            ground: None,
        })
    }

    /// References built with the robot's feet held on the ground where the person's are
    /// planted (contact-aware retargeting, `kinecorr_motion::contact`).
    pub fn with_ground(mut self, ground: Ground) -> Self {
        self.ground = Some(ground);
        self
    }

    /// A library of one clip.
    pub fn single(
        name: &str,
        motion: Motion,
        robot: &KinematicModel,
        retargeting: &RetargetingConfig,
    ) -> Result<Self> {
        Self::new(vec![(name.to_owned(), motion)], robot, retargeting)
    }

    /// Clip names, library order (the first is the default).
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Clip `k`.
    pub fn motion(&self, k: usize) -> &Motion {
        &self.motions[k]
    }

    /// The clips `config` asks for, as (library index, weight), in the order of its `clips`
    /// table (by name); the default clip with weight 1 when the table is empty.
    pub fn select(&self, config: &TaskConfig) -> Result<Vec<(usize, f64)>> {
        if config.clips.is_empty() {
            return Ok(vec![(0, 1.0)]);
        }
        config
            .clips
            .iter()
            .map(
                |(name, &w)| match self.names.iter().position(|n| n == name) {
                    Some(k) => Ok((k, w)),
                    None => Err(ConfigError::key(
                        format!("clips.{name}"),
                        format!("no such clip; this server has {:?}", self.names),
                    )
                    .into()),
                },
            )
            .collect()
    }

    /// The key of clip `k`'s reference under `config`: one cycle, an episode and the lookahead
    /// at the control rate.
    pub fn reference_key(&self, config: &TaskConfig, k: usize) -> ReferenceKey {
        let rate = 1.0 / config.physics.control_dt();
        let lookahead = config
            .reference_lookahead
            .iter()
            .copied()
            .max()
            .unwrap_or(0);
        let cycle = ((self.motions[k].duration() * rate).round() as usize).max(1);
        ReferenceKey {
            clip: k,
            rate: rate.to_bits(),
            frames: cycle + config.episode_steps() + lookahead + 2,
        }
    }

    /// Retargets clip `key.clip` (the slow part of opening a batch: about 0.4 s for the walk).
    pub fn build_reference(
        &self,
        key: ReferenceKey,
        retargeting: &RetargetingConfig,
    ) -> Result<Reference> {
        Reference::with_calibration(
            &self.motions[key.clip],
            self.calibrations[key.clip].clone(),
            retargeting,
            f64::from_bits(key.rate),
            key.frames,
            self.ground.as_ref(),
        )
    }
}
