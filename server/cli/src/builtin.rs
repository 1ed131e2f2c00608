//! The shipped task, retargeting settings and H1 description, compiled into the binary so that
//! `kinecorr` works from any folder; a path given on the command line replaces the built-in file.

use std::path::Path;

use anyhow::Result;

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
            let text = kinecorr_config::read(p)?;
            Ok((text, p.display().to_string()))
        }
        None => Ok((builtin.text.to_string(), builtin.name.to_string())),
    }
}

/// `configs/teleop.toml`.
pub const TELEOP: Builtin = Builtin {
    name: "configs/teleop.toml (built in)",
    text: include_str!("../../../configs/teleop.toml"),
};

/// `configs/ur10e_sim.toml`.
pub const UR10E_SIM: Builtin = Builtin {
    name: "configs/ur10e_sim.toml (built in)",
    text: include_str!("../../../configs/ur10e_sim.toml"),
};

/// `configs/robots/panda.urdf`.
pub const PANDA: Builtin = Builtin {
    name: "configs/robots/panda.urdf (built in)",
    text: include_str!("../../../configs/robots/panda.urdf"),
};

/// `configs/robots/ur10e.urdf`.
pub const UR10E: Builtin = Builtin {
    name: "configs/robots/ur10e.urdf (built in)",
    text: include_str!("../../../configs/robots/ur10e.urdf"),
};

/// A robot named in a config: `builtin:<name>` or a path.
pub fn robot(spec: &str) -> Result<(String, String)> {
    match spec.strip_prefix("builtin:") {
        Some("panda") => read(None, &PANDA),
        Some("ur10e") => read(None, &UR10E),
        Some("h1") => read(None, &H1),
        Some(other) => anyhow::bail!(
            "robot {spec:?}: no built-in robot {other:?} (built in: panda, ur10e, h1; or give a URDF path)"
        ),
        None => read(Some(Path::new(spec)), &H1),
    }
}
