//! Loading an embodiment (its graph at rest) from a description file given on the command line.

use std::path::Path;

use anyhow::{Context, Result};
use kinecorr_correspondence::{CorrespondenceConfig, Embodiment, EmbodimentGraph, GraphConfig, KinematicModel};

/// A loaded description and its graph at the rest configuration (base at the origin, all joint
/// coordinates zero).
pub struct LoadedEmbodiment {
    pub embodiment: Embodiment,
    pub graph: EmbodimentGraph,
}

/// Loads a URDF and builds its rest graph under `graph`.
pub fn load(path: &Path, graph: &GraphConfig) -> Result<LoadedEmbodiment> {
    let model = KinematicModel::from_urdf_file(path)?;
    let embodiment = Embodiment::new(model, graph).with_context(|| format!("building the graph of {}", path.display()))?;
    let rest = embodiment.model().zero_configuration();
    let graph = embodiment.graph(&rest)?;
    Ok(LoadedEmbodiment { embodiment, graph })
}

/// The configuration file, or the documented defaults.
pub fn config(path: Option<&Path>) -> Result<CorrespondenceConfig> {
    Ok(match path {
        Some(p) => CorrespondenceConfig::from_file(p)?,
        None => CorrespondenceConfig::default(),
    })
}
