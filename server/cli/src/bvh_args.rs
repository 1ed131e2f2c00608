//! Command-line options for reading BVH files, shared by the subcommands.

use anyhow::{Result, bail};
use kinecorr_motion::{BvhOptions, UpAxis};

/// How BVH inputs are read.
#[derive(clap::Args, Debug, Default)]
pub struct BvhArgs {
    /// Metres per BVH unit (CMU conversions: 0.056444) [default: detected from the skeleton's
    /// height, and said so].
    #[arg(long)]
    bvh_scale: Option<f64>,
    /// The BVH file's frame 0 is a T-pose (used as the rest frame, not as motion).
    #[arg(long)]
    bvh_tpose: bool,
    /// The BVH file's vertical axis: y or z [default: detected, and said so].
    #[arg(long)]
    bvh_up: Option<String>,
}

impl BvhArgs {
    /// The options these flags ask for, on top of `base` (a config file's `[bvh]`).
    pub fn apply(&self, base: BvhOptions) -> Result<BvhOptions> {
        let mut o = base;
        if let Some(s) = self.bvh_scale {
            if !(s.is_finite() && s > 0.0) {
                bail!("--bvh-scale {s}: expected a finite value > 0 (metres per file unit)");
            }
            o.scale = Some(s);
        }
        if self.bvh_tpose {
            o.tpose_frame = true;
        }
        match self.bvh_up.as_deref() {
            None => {}
            Some("y") | Some("Y") => o.up = Some(UpAxis::Y),
            Some("z") | Some("Z") => o.up = Some(UpAxis::Z),
            Some(other) => bail!("--bvh-up {other:?}: expected y or z"),
        }
        Ok(o)
    }

    /// The options these flags ask for, on top of the defaults.
    pub fn options(&self) -> Result<BvhOptions> {
        self.apply(BvhOptions::default())
    }
}
