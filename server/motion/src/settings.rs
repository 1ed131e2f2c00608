//! The retargeting configuration file (`configs/retarget.toml`): the correspondence used for the
//! task, calibration, the optimiser, and how BVH files are read. Unknown keys are errors.

use std::path::Path;

use kinecorr_correspondence::CorrespondenceConfig;
use serde::{Deserialize, Serialize};

use crate::bvh::BvhOptions;
use crate::calibration::CalibrationConfig;
use crate::error::{Error, Result, invalid};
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
}

impl RetargetingConfig {
    /// Reads and validates a TOML file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_owned(),
            source,
        })?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// Parses and validates TOML text; `origin` names it in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self> {
        let cfg: Self = toml::from_str(text).map_err(|e| {
            invalid(
                format!("config {origin}"),
                e.to_string().trim_end().to_owned(),
            )
        })?;
        cfg.correspondence
            .validate()
            .map_err(|m| invalid(format!("config {origin}"), format!("correspondence.{m}")))?;
        cfg.retarget.validate()?;
        if !(cfg.bvh.scale.is_finite() && cfg.bvh.scale > 0.0) {
            return Err(invalid(
                format!("config {origin}"),
                format!("bvh.scale = {}: expected a finite value > 0", cfg.bvh.scale),
            ));
        }
        if !(cfg.calibration.scale_factor.is_finite() && cfg.calibration.scale_factor > 0.0) {
            return Err(invalid(
                format!("config {origin}"),
                format!(
                    "calibration.scale_factor = {}: expected a finite value > 0",
                    cfg.calibration.scale_factor
                ),
            ));
        }
        Ok(cfg)
    }
}
