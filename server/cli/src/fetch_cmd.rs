//! `kinecorr fetch`, and the default walk obtained on first use by `serve` and `retarget`.
//!
//! The download is the Python client's `kinecorr_client/data.py` (standard library only),
//! embedded here and run with the machine's Python: pip is the one client this project uses
//! for PyPI, and one implementation keeps the file list and sums in one place.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Result, bail};

/// The downloader, the same file the Python client runs.
const DATA_PY: &str = include_str!("../../../client_py/kinecorr_client/data.py");

/// The files of the default walk that `serve` and `retarget` need.
const DEFAULT_WALK: [&str; 2] = ["humanoid3d_walk.txt", "humanoid.urdf"];

/// Arguments of `kinecorr fetch`.
#[derive(clap::Args, Debug)]
pub struct FetchArgs {
    /// The data folder [default: $KINECORR_CACHE/data, else ~/.cache/kinecorr/data].
    data_dir: Option<PathBuf>,
}

/// `$KINECORR_CACHE/data`, else `~/.cache/kinecorr/data` (as `kinecorr_client.data`).
fn default_data_dir() -> PathBuf {
    let cache = std::env::var_os("KINECORR_CACHE")
        .filter(|c| !c.is_empty())
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(std::env::var_os("HOME").unwrap_or_default()).join(".cache/kinecorr")
        });
    cache.join("data")
}

/// The default walk's folder: `$KINECORR_MOTION_DIR`, else the cache's `data/deepmimic`.
pub fn default_motion_dir() -> PathBuf {
    match std::env::var_os("KINECORR_MOTION_DIR").filter(|d| !d.is_empty()) {
        Some(d) => d.into(),
        None => default_data_dir().join("deepmimic"),
    }
}

/// The default walk's folder, downloaded into the cache first if it is not there (a line on
/// stderr says what comes from where). A `$KINECORR_MOTION_DIR` that lacks the walk is an error,
/// not a download: the user chose that folder.
pub fn default_motion_dir_fetched() -> Result<PathBuf> {
    let dir = default_motion_dir();
    let missing = |d: &Path| DEFAULT_WALK.iter().map(|f| d.join(f)).find(|p| !p.exists());
    let Some(file) = missing(&dir) else {
        return Ok(dir);
    };
    if std::env::var_os("KINECORR_MOTION_DIR").is_some_and(|d| !d.is_empty()) {
        bail!(
            "the default walk is not in $KINECORR_MOTION_DIR ({} is missing): unset it to use the \
             cache, or run `kinecorr fetch` and point it at the folder that prints",
            file.display()
        );
    }
    fetch(&default_data_dir())?;
    match missing(&dir) {
        None => Ok(dir),
        Some(f) => bail!(
            "the download finished but {} is still missing (cache folder {})",
            f.display(),
            dir.display()
        ),
    }
}

/// Runs the embedded downloader for the motion library into `data`.
fn fetch(data: &Path) -> Result<()> {
    let python = std::env::var_os("KINECORR_PYTHON")
        .filter(|p| !p.is_empty())
        .unwrap_or_else(|| "python3".into());
    let status = Command::new(&python)
        .arg("-c")
        .arg(DATA_PY)
        .arg("motion")
        .arg(data)
        .stdout(std::process::Stdio::null())
        .status();
    match status {
        Ok(s) if s.success() => Ok(()),
        // The downloader printed what failed (file, cache folder, command).
        Ok(s) => bail!(
            "downloading the default walk into {} failed ({s}; its message is above)",
            data.join("deepmimic").display()
        ),
        Err(e) => bail!(
            "the default walk is not downloaded ({} is missing) and {} could not be run to fetch it \
             ({e}): install Python 3 with pip, or set KINECORR_PYTHON, or run `kinecorr-fetch` from \
             the Python client",
            data.join("deepmimic").join(DEFAULT_WALK[0]).display(),
            Path::new(&python).display()
        ),
    }
}

pub fn run(args: &FetchArgs) -> Result<()> {
    let data = args.data_dir.clone().unwrap_or_else(default_data_dir);
    fetch(&data)?;
    println!("{}", data.join("deepmimic").display());
    Ok(())
}
