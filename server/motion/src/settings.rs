//! The retargeting configuration file (`configs/retarget.toml`): the correspondence used for the
//! task, calibration, the optimiser, and how BVH files are read (through `kinecorr_config`).
//! Unknown keys are errors; a key left out takes the shipped file's value.

use kinecorr_config::{ConfigError, TomlConfig};
use kinecorr_correspondence::CorrespondenceConfig;
use serde::{Deserialize, Serialize};

use crate::bvh::BvhOptions;
use crate::calibration::CalibrationConfig;
use crate::quality::QualityConfig;
use crate::retarget::RetargetConfig;

/// Everything `kinecorr retarget` and the imitation task read from one file.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RetargetingConfig {
    /// Graph rules, d^v and Eq. 3 hyperparameters, solver (same keys as `correspondence.toml`).
    pub correspondence: CorrespondenceConfig,
    /// Scaling and rest alignment.
    pub calibration: CalibrationConfig,
    /// The per-frame optimiser.
    pub retarget: RetargetConfig,
    /// BVH reading (scale, T-pose frame, up axis).
    pub bvh: BvhOptions,
    /// The clip quality report's contact rule and flag thresholds.
    pub quality: QualityConfig,
}

impl TomlConfig for RetargetingConfig {
    /// Checks every section's ranges; the message names the key.
    fn validate(&self) -> Result<(), ConfigError> {
        self.correspondence
            .validate()
            .map_err(|e| e.under("correspondence"))?;
        self.retarget.validate()?;
        self.quality.validate()?;
        if let Some(scale) = self.bvh.scale
            && !(scale.is_finite() && scale > 0.0)
        {
            return Err(ConfigError::invalid(format!(
                "bvh.scale = {scale}: expected a finite value > 0 (or leave it out: detected)"
            )));
        }
        if !(self.calibration.scale_factor.is_finite() && self.calibration.scale_factor > 0.0) {
            return Err(ConfigError::invalid(format!(
                "calibration.scale_factor = {}: expected a finite value > 0",
                self.calibration.scale_factor
            )));
        }
        Ok(())
    }
}
