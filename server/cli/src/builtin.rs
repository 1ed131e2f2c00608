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

/// A file of the repository compiled in: its path (relative to the repository root) names it.
macro_rules! builtin {
    ($id:ident = $path:literal) => {
        #[doc = concat!("`", $path, "`.")]
        pub const $id: Builtin = Builtin {
            name: concat!($path, " (built in)"),
            text: include_str!(concat!("../../../", $path)),
        };
    };
}

builtin!(TASK = "configs/h1_imitation.toml");
builtin!(RETARGET = "configs/retarget.toml");
builtin!(H1 = "configs/robots/h1.urdf");
builtin!(TELEOP = "configs/teleop.toml");
builtin!(UR10E_SIM = "configs/ur10e_sim.toml");
builtin!(PANDA = "configs/robots/panda.urdf");
builtin!(UR10E = "configs/robots/ur10e.urdf");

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
