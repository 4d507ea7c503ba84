//! The one error type of the YAML configuration files (the simulator's team file,
//! the bridge file): which file could not be read, the YAML/schema error
//! (`deny_unknown_fields` names the unknown key), or which field holds an
//! unacceptable value and why. Every loader reports in these three shapes, so
//! an operator reads the same kind of message from every executable.

use std::path::PathBuf;

/// An unusable configuration.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// YAML syntax, an unknown key, or a value of the wrong type.
    #[error("invalid configuration: {0}")]
    Yaml(#[from] serde_yaml::Error),
    /// A value that parses but is not acceptable.
    #[error("invalid configuration: {field}: {reason}")]
    Invalid {
        /// Where: a key path (`bridge.fence.polygon`, `vehicles[0].link`) or the
        /// vehicle it concerns (`vehicle 'lauv-1'`).
        field: String,
        /// Why.
        reason: String,
    },
}

impl ConfigError {
    /// An [`ConfigError::Invalid`] value at `field`.
    pub fn invalid(field: impl Into<String>, reason: impl Into<String>) -> Self {
        ConfigError::Invalid {
            field: field.into(),
            reason: reason.into(),
        }
    }

    /// The same error with `prefix` before its field (a vehicle's own checks
    /// reported at their place in the file: `vehicles[2].` + `link`).
    pub fn within(self, prefix: &str) -> Self {
        match self {
            ConfigError::Invalid { field, reason } => ConfigError::Invalid {
                field: format!("{prefix}{field}"),
                reason,
            },
            other => other,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_the_field_and_the_reason() {
        let e = ConfigError::invalid("link", "bad url").within("vehicles[1].");
        assert_eq!(
            e.to_string(),
            "invalid configuration: vehicles[1].link: bad url"
        );
        let yaml = serde_yaml::from_str::<u8>("[").map_err(ConfigError::from);
        assert!(yaml.is_err_and(|e| e.to_string().starts_with("invalid configuration: ")),);
    }
}
