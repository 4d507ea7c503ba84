//! DDS Security the SROS2 way: the ROS 2 environment variables decide whether
//! a participant is secured and with which enclave of a keystore.
//!
//! * `ROS_SECURITY_ENABLE=true` turns security on (any other value: off).
//! * `ROS_SECURITY_STRATEGY=Enforce`: a missing or incomplete enclave is an
//!   error at start-up; `Permissive` (the default): the participant runs
//!   unsecured, with a warning.
//! * `ROS_SECURITY_KEYSTORE`: the keystore's root; the enclave is the
//!   directory `<keystore>/enclaves/<enclave path>`.
//! * `ROS_SECURITY_ENCLAVE_OVERRIDE`: the enclave path (e.g. `/imc_ros2/bridge`);
//!   without it the process's default enclave (`/`).
//!
//! An enclave holds the files of the SROS2 layout: [`ENCLAVE_FILES`]. Pure
//! resolution here ([`resolve`]); the participant is built in
//! [`super::participant`]. The keystore itself is made by `imc_tool keystore`
//! ([`keystore`]).

pub mod keystore;

use std::path::{Path, PathBuf};

/// The files of an enclave, as RustDDS and SROS2 name them.
pub const ENCLAVE_FILES: [&str; 6] = [
    "identity_ca.cert.pem",
    "cert.pem",
    "key.pem",
    "permissions_ca.cert.pem",
    "governance.p7s",
    "permissions.p7s",
];

/// The SROS2 environment variables (unset = None).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SecurityEnv {
    /// `ROS_SECURITY_ENABLE`.
    pub enable: Option<String>,
    /// `ROS_SECURITY_STRATEGY`.
    pub strategy: Option<String>,
    /// `ROS_SECURITY_KEYSTORE`.
    pub keystore: Option<String>,
    /// `ROS_SECURITY_ENCLAVE_OVERRIDE`.
    pub enclave_override: Option<String>,
}

impl SecurityEnv {
    /// The variables of this process.
    pub fn from_process() -> SecurityEnv {
        let get = |k: &str| std::env::var(k).ok();
        SecurityEnv {
            enable: get("ROS_SECURITY_ENABLE"),
            strategy: get("ROS_SECURITY_STRATEGY"),
            keystore: get("ROS_SECURITY_KEYSTORE"),
            enclave_override: get("ROS_SECURITY_ENCLAVE_OVERRIDE"),
        }
    }
}

/// What to do about security.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SecurityPlan {
    /// Not asked for.
    Off,
    /// Asked for, not possible, strategy Permissive: run unsecured and say why.
    Unsecured {
        /// Why (for the warning).
        why: String,
    },
    /// Secure the participant with this enclave directory.
    Enclave {
        /// `<keystore>/enclaves/<enclave>`.
        dir: PathBuf,
    },
}

/// Refuses a secured bridge process that would serve more than one vehicle.
///
/// RustDDS 0.15.1 delivers a writer's samples to only one of several readers of
/// the same topic in a secured participant (`docs/security.md`), and every bridge
/// node reads `/formation/status` for its watchdog: in one secured process serving
/// several vehicles all watchdogs but one would never hear the coordinator, and a
/// lost coordinator would leave those vehicles running. `Err` says what to do.
pub fn check_bridge_process(env: &SecurityEnv, vehicles: &[String]) -> Result<(), String> {
    let enabled = env.enable.as_deref().map(str::trim) == Some("true");
    if !enabled || vehicles.len() <= 1 {
        return Ok(());
    }
    Err(format!(
        "ROS_SECURITY_ENABLE=true and this imc_bridge would serve {} vehicles ({}): \
         under DDS Security run one imc_bridge per vehicle (--select NAME with the \
         same --vehicles file), because RustDDS 0.15.1 delivers a topic to only one \
         reader of a secured participant and the other vehicles' watchdogs would never \
         hear the coordinator (docs/security.md)",
        vehicles.len(),
        vehicles.join(", ")
    ))
}

/// Security asked for but impossible under `Enforce`, or a bad variable.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SecurityError {
    /// `ROS_SECURITY_STRATEGY` is neither Enforce nor Permissive.
    #[error("ROS_SECURITY_STRATEGY must be Enforce or Permissive, got {0:?}")]
    Strategy(String),
    /// An enclave path that is not absolute or climbs out of the keystore.
    #[error("enclave {0:?}: must be an absolute path of names (e.g. /imc_ros2/bridge)")]
    Enclave(String),
    /// Enforce, and the enclave cannot be used.
    #[error("ROS_SECURITY_STRATEGY=Enforce: {0}")]
    Enforce(String),
}

/// Checks an enclave path: `/`, or `/name/name...` of letters, digits and `_`.
pub fn check_enclave(path: &str) -> Result<(), SecurityError> {
    let ok = path == "/"
        || (path.starts_with('/')
            && path[1..].split('/').all(|n| {
                !n.is_empty() && n.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
            }));
    if ok {
        Ok(())
    } else {
        Err(SecurityError::Enclave(path.to_string()))
    }
}

/// Decides from the environment; `built_with_security` is whether this binary
/// has the `security` feature; `missing` lists the enclave files not there.
pub fn resolve(
    env: &SecurityEnv,
    built_with_security: bool,
    missing: impl Fn(&Path) -> Vec<String>,
) -> Result<SecurityPlan, SecurityError> {
    let enabled = env.enable.as_deref().map(str::trim) == Some("true");
    if !enabled {
        return Ok(SecurityPlan::Off);
    }
    let enforce = match env.strategy.as_deref().map(str::trim) {
        None | Some("") | Some("Permissive") => false,
        Some("Enforce") => true,
        Some(other) => return Err(SecurityError::Strategy(other.to_string())),
    };
    let fail = |why: String| {
        if enforce {
            Err(SecurityError::Enforce(why))
        } else {
            Ok(SecurityPlan::Unsecured { why })
        }
    };
    if !built_with_security {
        return fail(
            "ROS_SECURITY_ENABLE=true, but this binary was built without DDS Security \
             (cargo build --features security)"
                .into(),
        );
    }
    let enclave = match env.enclave_override.as_deref().map(str::trim) {
        None | Some("") => "/",
        Some(e) => e,
    };
    check_enclave(enclave)?;
    let Some(keystore) = env
        .keystore
        .as_deref()
        .map(str::trim)
        .filter(|k| !k.is_empty())
    else {
        return fail("ROS_SECURITY_KEYSTORE is not set".into());
    };
    let dir = enclave_dir(Path::new(keystore), enclave);
    let gone = missing(&dir);
    if !gone.is_empty() {
        return fail(format!(
            "enclave {enclave} of keystore {keystore}: missing {} in {}",
            gone.join(", "),
            dir.display()
        ));
    }
    Ok(SecurityPlan::Enclave { dir })
}

/// `<keystore>/enclaves/<enclave>` (enclave `/` is `<keystore>/enclaves`).
pub fn enclave_dir(keystore: &Path, enclave: &str) -> PathBuf {
    let mut dir = keystore.join("enclaves");
    for part in enclave.split('/').filter(|p| !p.is_empty()) {
        dir.push(part);
    }
    dir
}

/// The enclave files not present (as files) in `dir`.
pub fn missing_files(dir: &Path) -> Vec<String> {
    ENCLAVE_FILES
        .iter()
        .filter(|f| !dir.join(f).is_file())
        .map(|f| f.to_string())
        .collect()
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn a_secured_bridge_process_serves_one_vehicle() {
        let on = SecurityEnv {
            enable: Some("true".into()),
            ..SecurityEnv::default()
        };
        let two = ["lauv_1".to_string(), "lauv_2".to_string()];
        let err = check_bridge_process(&on, &two).unwrap_err();
        assert!(err.contains("2 vehicles (lauv_1, lauv_2)"), "{err}");
        assert!(err.contains("--select"), "{err}");
        assert_eq!(check_bridge_process(&on, &two[..1]), Ok(()));
        assert_eq!(check_bridge_process(&SecurityEnv::default(), &two), Ok(()));
    }

    fn env(enable: &str, strategy: Option<&str>, ks: Option<&str>, e: Option<&str>) -> SecurityEnv {
        SecurityEnv {
            enable: Some(enable.into()),
            strategy: strategy.map(String::from),
            keystore: ks.map(String::from),
            enclave_override: e.map(String::from),
        }
    }

    #[test]
    fn off_unless_enabled() {
        let none = |_: &Path| vec!["x".to_string()];
        assert_eq!(
            resolve(&SecurityEnv::default(), true, none),
            Ok(SecurityPlan::Off)
        );
        assert_eq!(
            resolve(&env("false", None, None, None), true, none),
            Ok(SecurityPlan::Off)
        );
    }

    #[test]
    fn the_enclave_directory_follows_the_sros2_layout() {
        let all = |_: &Path| Vec::new();
        let e = env(
            "true",
            Some("Enforce"),
            Some("/ks"),
            Some("/imc_ros2/bridge"),
        );
        assert_eq!(
            resolve(&e, true, all),
            Ok(SecurityPlan::Enclave {
                dir: PathBuf::from("/ks/enclaves/imc_ros2/bridge")
            })
        );
        let root = env("true", None, Some("/ks"), None);
        assert_eq!(
            resolve(&root, true, all),
            Ok(SecurityPlan::Enclave {
                dir: PathBuf::from("/ks/enclaves")
            })
        );
    }

    #[test]
    fn enforce_fails_clearly_and_permissive_runs_unsecured() {
        let gone = |_: &Path| vec!["cert.pem".to_string(), "key.pem".to_string()];
        let e = env("true", Some("Enforce"), Some("/nowhere"), Some("/a"));
        let err = resolve(&e, true, gone).unwrap_err().to_string();
        assert!(
            err.starts_with(
                "ROS_SECURITY_STRATEGY=Enforce: enclave /a of keystore /nowhere: \
                             missing cert.pem, key.pem"
            ),
            "{err}"
        );
        let p = env("true", Some("Permissive"), Some("/nowhere"), Some("/a"));
        assert!(matches!(
            resolve(&p, true, gone),
            Ok(SecurityPlan::Unsecured { .. })
        ));
        let no_ks = env("true", Some("Enforce"), None, None);
        assert!(
            resolve(&no_ks, true, gone)
                .unwrap_err()
                .to_string()
                .contains("KEYSTORE")
        );
        let not_built = env("true", Some("Enforce"), Some("/ks"), None);
        assert!(
            resolve(&not_built, false, |_| Vec::new())
                .unwrap_err()
                .to_string()
                .contains("--features security")
        );
        let bad = env("true", Some("enforce!"), Some("/ks"), None);
        assert!(matches!(
            resolve(&bad, true, gone),
            Err(SecurityError::Strategy(_))
        ));
        for e in ["a", "/a/../b", "/a//b", "/a b"] {
            let x = env("true", None, Some("/ks"), Some(e));
            assert!(
                matches!(resolve(&x, true, gone), Err(SecurityError::Enclave(_))),
                "{e}"
            );
        }
    }

    #[test]
    fn missing_files_are_listed() {
        let d = tempfile::tempdir().unwrap();
        assert_eq!(missing_files(d.path()).len(), 6);
        std::fs::write(d.path().join("cert.pem"), "x").unwrap();
        assert!(!missing_files(d.path()).contains(&"cert.pem".to_string()));
    }
}
