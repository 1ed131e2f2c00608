//! One way to read a TOML configuration, for every crate: read the file (the operating system's
//! error kept as the source), parse it with serde (the config types deny unknown keys, so a
//! misspelt key is an error naming it), then check the values. One error shape names the file
//! and the key.
//!
//! The rule for defaults, the same in every crate: the `Default` of a config type holds the
//! values of the file shipped in `configs/`, so leaving a key out means "as shipped" (each crate
//! tests its default against its file).

#![warn(missing_docs)]

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;

/// What can be wrong with a configuration.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read config {}: {source}", path.display())]
    Read {
        /// The file asked for.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// Not TOML, an unknown key, a wrong type or a value out of range.
    #[error("invalid config {}{message}", at(origin))]
    Invalid {
        /// The file, or what the text came from; empty until [`ConfigError::within`] names it.
        origin: String,
        /// The key, what it held and what was expected.
        message: String,
    },
}

fn at(origin: &str) -> String {
    if origin.is_empty() {
        String::new()
    } else {
        format!("{origin}: ")
    }
}

impl ConfigError {
    /// A value of `key` that is out of range: `message` says what it held and what was expected.
    pub fn key(key: impl AsRef<str>, message: impl AsRef<str>) -> Self {
        Self::Invalid {
            origin: String::new(),
            message: format!("{}: {}", key.as_ref(), message.as_ref()),
        }
    }

    /// A problem that names its keys itself.
    pub fn invalid(message: impl Into<String>) -> Self {
        Self::Invalid {
            origin: String::new(),
            message: message.into(),
        }
    }

    /// Names the file (or text) the error is in, unless it is named already.
    pub fn within(mut self, name: &str) -> Self {
        if let Self::Invalid { origin, .. } = &mut self
            && origin.is_empty()
        {
            *origin = name.to_owned();
        }
        self
    }

    /// Puts the keys of a nested section under `section` (`sigma` becomes `reward.sigma`).
    pub fn under(mut self, section: &str) -> Self {
        if let Self::Invalid { message, .. } = &mut self {
            *message = format!("{section}.{message}");
        }
        self
    }
}

/// `value` of `key` is finite and > 0, or the error that says so.
pub fn positive(key: &str, value: f64) -> Result<(), ConfigError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ConfigError::invalid(format!(
            "{key} = {value}: expected a finite value > 0"
        )))
    }
}

/// `value` of `key` is finite and >= 0, or the error that says so.
pub fn non_negative(key: &str, value: f64) -> Result<(), ConfigError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(ConfigError::invalid(format!(
            "{key} = {value}: expected a finite value >= 0"
        )))
    }
}

/// The text of the file at `path`.
pub fn read(path: &Path) -> Result<String, ConfigError> {
    std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
        path: path.to_owned(),
        source,
    })
}

/// `text` parsed as `T`; `origin` names it in errors.
pub fn parse<T: DeserializeOwned>(text: &str, origin: &str) -> Result<T, ConfigError> {
    toml::from_str(text).map_err(|e| ConfigError::Invalid {
        origin: origin.to_owned(),
        message: e.to_string().trim_end().to_owned(),
    })
}

/// A configuration read from TOML: serde's shape, then [`TomlConfig::validate`]'s ranges.
pub trait TomlConfig: DeserializeOwned {
    /// Checks the values; the error names the key.
    fn validate(&self) -> Result<(), ConfigError>;

    /// Parses and checks TOML text; `origin` names it in errors.
    fn from_toml_str(text: &str, origin: &str) -> Result<Self, ConfigError> {
        let config: Self = parse(text, origin)?;
        config.validate().map_err(|e| e.within(origin))?;
        Ok(config)
    }

    /// Reads, parses and checks the file at `path`.
    fn from_file(path: impl AsRef<Path>) -> Result<Self, ConfigError> {
        let path = path.as_ref();
        Self::from_toml_str(&read(path)?, &path.display().to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Example {
        sigma: f64,
    }

    impl TomlConfig for Example {
        fn validate(&self) -> Result<(), ConfigError> {
            if self.sigma > 0.0 {
                Ok(())
            } else {
                Err(
                    ConfigError::key("sigma", format!("{}: expected > 0", self.sigma))
                        .under("reward"),
                )
            }
        }
    }

    #[test]
    fn errors_name_the_file_and_the_key() {
        assert_eq!(
            Example::from_toml_str("sigma = 2.0", "a.toml")
                .unwrap()
                .sigma,
            2.0
        );
        let e = Example::from_toml_str("sigma = -1.0", "a.toml").unwrap_err();
        assert_eq!(
            e.to_string(),
            "invalid config a.toml: reward.sigma: -1: expected > 0"
        );
        let e = Example::from_toml_str("sigmaa = 1.0", "a.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("invalid config a.toml: ") && e.contains("unknown field `sigmaa`"),
            "{e}"
        );
        let e = Example::from_file("/nonexistent/a.toml").unwrap_err();
        assert!(
            matches!(&e, ConfigError::Read { source, .. } if source.kind() == std::io::ErrorKind::NotFound)
        );
        assert!(
            std::error::Error::source(&e).is_some(),
            "the I/O error is kept as the source"
        );
        assert_eq!(ConfigError::invalid("x").to_string(), "invalid config x");
    }
}
