//! The shipped task, retargeting settings and H1 description, compiled into the binary so that
//! `kinecorr` works from any folder; a path given on the command line replaces the built-in file.

use std::path::Path;

use anyhow::{Context, Result};

/// A file of `configs/` as shipped.
pub struct Builtin {
    /// Its path in the repository, named in errors and logs.
    pub name: &'static str,
    /// Its text.
    pub text: &'static str,
}

/// `configs/h1_imitation.toml`.
pub const TASK: Builtin = Builtin {
    name: "configs/h1_imitation.toml (built in)",
    text: include_str!("../../../configs/h1_imitation.toml"),
};

/// `configs/retarget.toml`.
pub const RETARGET: Builtin = Builtin {
    name: "configs/retarget.toml (built in)",
    text: include_str!("../../../configs/retarget.toml"),
};

/// `configs/robots/h1.urdf`.
pub const H1: Builtin = Builtin {
    name: "configs/robots/h1.urdf (built in)",
    text: include_str!("../../../configs/robots/h1.urdf"),
};

/// The text of `path`, or of the built-in file when there is none; and the name to report.
pub fn read(path: Option<&Path>, builtin: &Builtin) -> Result<(String, String)> {
    match path {
        Some(p) => {
            let text =
                std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
            Ok((text, p.display().to_string()))
        }
        None => Ok((builtin.text.to_string(), builtin.name.to_string())),
    }
}
