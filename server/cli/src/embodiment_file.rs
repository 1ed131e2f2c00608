//! Loading an embodiment from a file named on the command line: a URDF (at its zero
//! configuration), a BVH motion or a DeepMimic motion with its skeleton (at the motion's rest
//! frame: the T-pose frame if the file has one, else the first frame). Either way the root sits at
//! the world origin.

use kinecorr_config::TomlConfig;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use kinecorr_correspondence::{
    Configuration, CorrespondenceConfig, Embodiment, EmbodimentGraph, GraphConfig, KinematicModel,
};
use kinecorr_motion::{BvhOptions, Motion, deepmimic};
use nalgebra::Isometry3;

/// A loaded description and its graph at rest.
pub struct LoadedEmbodiment {
    pub embodiment: Embodiment,
    pub graph: EmbodimentGraph,
}

/// What a path on the command line holds.
pub enum Source {
    Urdf(KinematicModel),
    Motion(Motion),
}

/// Reads a URDF file, printing what was ignored to read it as a warning.
pub fn read_urdf_file(path: &Path) -> Result<KinematicModel> {
    let origin = path.display().to_string();
    let text =
        std::fs::read_to_string(path).map_err(|source| kinecorr_correspondence::Error::Io {
            path: path.to_owned(),
            source,
        })?;
    let (robot, warning) = kinecorr_correspondence::kinematics::read_urdf(&text, &origin)?;
    if let Some(w) = warning {
        eprintln!("kinecorr: warning: {w}");
    }
    Ok(KinematicModel::from_urdf(&robot, &origin)?)
}

/// Reads a URDF, a `.bvh` file, or a DeepMimic motion (any other extension; its skeleton is
/// `skeleton`, or `humanoid.urdf` beside the motion).
pub fn read(path: &Path, skeleton: Option<&Path>, bvh: &BvhOptions) -> Result<Source> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    Ok(match ext.as_deref() {
        Some("urdf") | Some("xml") => Source::Urdf(read_urdf_file(path)?),
        Some("bvh") => {
            let motion = kinecorr_motion::load_bvh(path, bvh)?;
            for note in &motion.notes {
                eprintln!("kinecorr: {}: {note}", path.display());
            }
            Source::Motion(motion)
        }
        _ => {
            let skeleton: PathBuf = match skeleton {
                Some(s) => s.to_owned(),
                None => path.with_file_name("humanoid.urdf"),
            };
            if !skeleton.exists() {
                bail!(
                    "{} is read as a DeepMimic motion and needs its skeleton: pass --expert-skeleton / --learner-skeleton / --skeleton (looked for {})",
                    path.display(),
                    skeleton.display()
                );
            }
            Source::Motion(kinecorr_motion::load_deepmimic(
                path,
                &skeleton,
                deepmimic::HUMANOID_SCALE,
            )?)
        }
    })
}

/// The clips of `paths` (files, or folders of `.bvh` and DeepMimic `.txt` files), named by file
/// stem, in the order given (a folder's sorted); a file named twice (a folder holding the
/// default clip) is read once.
pub fn read_clips(
    paths: &[PathBuf],
    skeleton: Option<&Path>,
    bvh: &BvhOptions,
) -> Result<Vec<(String, Motion)>> {
    let mut files: Vec<PathBuf> = Vec::new();
    for path in paths {
        if path.is_dir() {
            let mut inside: Vec<PathBuf> = std::fs::read_dir(path)
                .with_context(|| format!("reading the folder {}", path.display()))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    matches!(
                        p.extension().and_then(|x| x.to_str()),
                        Some("bvh" | "BVH" | "txt")
                    )
                })
                .collect();
            inside.sort();
            if inside.is_empty() {
                bail!(
                    "{}: no .bvh or DeepMimic .txt clips in this folder",
                    path.display()
                );
            }
            files.extend(inside);
        } else {
            files.push(path.clone());
        }
    }
    let mut clips: Vec<(String, Motion)> = Vec::new();
    let mut seen: Vec<PathBuf> = Vec::new();
    for file in files {
        let canonical = file.canonicalize().unwrap_or_else(|_| file.clone());
        if seen.contains(&canonical) {
            continue;
        }
        seen.push(canonical);
        let Source::Motion(clip) = read(&file, skeleton, bvh)? else {
            bail!("{} is not a motion", file.display());
        };
        let name = file
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        if let Some((_, other)) = clips.iter().find(|(n, _)| *n == name) {
            bail!(
                "{} and {} are both named {name:?}: clips are named by file stem, so serve one of them",
                other.name,
                file.display()
            );
        }
        clips.push((name, clip));
    }
    Ok(clips)
}

/// Loads any [`read`]-able file and builds its rest graph under `graph`.
pub fn load(
    path: &Path,
    skeleton: Option<&Path>,
    bvh: &BvhOptions,
    graph: &GraphConfig,
) -> Result<LoadedEmbodiment> {
    let (model, rest) = match read(path, skeleton, bvh)? {
        Source::Urdf(model) => {
            let rest = model.zero_configuration();
            (model, rest)
        }
        Source::Motion(motion) => {
            let mut rest: Configuration = motion.rest.clone();
            rest.base = Isometry3::from_parts(Default::default(), rest.base.rotation);
            (motion.skeleton, rest)
        }
    };
    let embodiment = Embodiment::new(model, graph)
        .with_context(|| format!("building the graph of {}", path.display()))?;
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

/// Resolves the collision meshes of `urdf`, read from the file `file`, against its folders and
/// `package_path` (`kinecorr_sim::meshes`); `role` names the description in the error.
pub fn resolve_meshes(
    urdf: &mut urdf_rs::Robot,
    file: &Path,
    package_path: &[PathBuf],
    role: &str,
) -> Result<()> {
    let search = kinecorr_sim::meshes::MeshSearch::for_file(file, package_path);
    let n = kinecorr_sim::meshes::resolve(urdf, &search)
        .map_err(|e| anyhow::anyhow!("{role} {}: {e}", file.display()))?;
    if n > 0 {
        tracing::info!(meshes = n, "{role}: collision meshes resolved");
    }
    Ok(())
}
