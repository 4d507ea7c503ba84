//! A team's DDS Security keystore in the SROS2 layout, made with the `openssl`
//! command-line tool (`imc_tool keystore create|enclave`):
//!
//! ```text
//! <keystore>/private/ca.key.pem            the CA's key (identity and permissions CA)
//! <keystore>/public/ca.cert.pem            its self-signed certificate
//! <keystore>/enclaves/governance.xml|.p7s  the domain governance, signed
//! <keystore>/enclaves/<enclave>/           per enclave: cert.pem key.pem
//!     identity_ca.cert.pem permissions_ca.cert.pem governance.p7s
//!     permissions.xml permissions.p7s
//! ```
//!
//! The governance ([`governance_xml`]) admits only authenticated participants
//! and encrypts discovery, liveliness, RTPS messages and all topics' data. Each
//! enclave's permissions ([`permissions_xml`]) follow its [`EnclaveRole`]: the
//! coordinator and operators may write the vehicles' request topics and call
//! their services; a bridge serves its vehicle; a viewer only reads. The XML
//! text is made here (pure); signing and keys are openssl's.

use std::path::{Path, PathBuf};
use std::process::Command;

use super::{check_enclave, enclave_dir};

/// Who an enclave is: decides its permissions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EnclaveRole {
    /// `formation_coordinator`: writes requests, serves `/formation/*`.
    Coordinator,
    /// A person's tool: writes requests and calls every service.
    Operator,
    /// `imc_bridge`: publishes telemetry and replies, serves its vehicle.
    Bridge,
    /// Reads everything, commands nothing.
    Viewer,
}

impl std::str::FromStr for EnclaveRole {
    type Err = String;
    fn from_str(s: &str) -> Result<EnclaveRole, String> {
        match s {
            "coordinator" => Ok(EnclaveRole::Coordinator),
            "operator" => Ok(EnclaveRole::Operator),
            "bridge" => Ok(EnclaveRole::Bridge),
            "viewer" => Ok(EnclaveRole::Viewer),
            other => Err(format!(
                "role {other:?}: one of coordinator, operator, bridge, viewer"
            )),
        }
    }
}

/// Errors making a keystore.
#[derive(Debug, thiserror::Error)]
pub enum KeystoreError {
    /// File system.
    #[error("{path}: {source}")]
    Io {
        /// Where.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// `openssl` failed or is not installed.
    #[error("openssl {what}: {why}")]
    Openssl {
        /// Which step.
        what: String,
        /// Its error output.
        why: String,
    },
    /// Bad argument (enclave name, existing keystore ...).
    #[error("{0}")]
    Invalid(String),
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> KeystoreError + '_ {
    move |source| KeystoreError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// The certificate subject of an enclave: `CN=<enclave path>` with the
/// slashes as dots (`/imc_ros2/bridge` -> `CN=imc_ros2.bridge`, `/` -> `CN=root`).
pub fn subject_cn(enclave: &str) -> String {
    let name = enclave.trim_matches('/').replace('/', ".");
    if name.is_empty() { "root".into() } else { name }
}

/// The domain governance: authenticated participants only, join access
/// control, every topic access-controlled; discovery, liveliness, whole RTPS
/// messages and every topic's submessages encrypted.
///
/// `data_protection_kind` is `NONE` on purpose: RustDDS 0.15.1's payload
/// protection does not work between its own participants (with
/// `data_protection_kind` `ENCRYPT`, alone or with the other protections, every
/// DATA payload fails `decode_serialized_payload` with an AES-GCM
/// authentication error, `message_receiver.rs:721`, and no sample of a user
/// topic is delivered; measured, see `docs/security.md`). The payload is still
/// encrypted on the wire: `metadata_protection_kind` `ENCRYPT` encrypts the
/// whole DATA submessage, payload included, with the writer's key, and
/// `rtps_protection_kind` `ENCRYPT` the whole message again. What payload
/// protection would add (a payload kept encrypted through a relay that may
/// route but not read it) is not used here.
pub fn governance_xml() -> String {
    "<?xml version=\"1.0\" encoding=\"UTF-8\"?>
<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\">
  <domain_access_rules>
    <domain_rule>
      <domains>
        <id_range><min>0</min><max>232</max></id_range>
      </domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>NONE</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
"
    .to_string()
}

/// The parameter services every ROS node serves for itself (`/<node>/<name>`):
/// every enclave may answer them (`rr/*/<name>Reply`). DDS permissions name
/// topics, not nodes, so an enclave could answer another node's parameter
/// call; it cannot answer any other service.
pub const PARAMETER_SERVICES: [&str; 6] = [
    "describe_parameters",
    "get_parameter_types",
    "get_parameters",
    "list_parameters",
    "set_parameters",
    "set_parameters_atomically",
];

/// The services a bridge serves for its vehicle (`/<v>/<name>`).
pub const BRIDGE_SERVICES: [&str; 3] = ["plan_control", "abort", "stop_plan"];

/// The topics a bridge publishes (DDS names, `*` = the vehicle's namespace).
const BRIDGE_TOPICS: [&str; 17] = [
    "rt/*/imc/estimated_state",
    "rt/*/imc/vehicle_state",
    "rt/*/imc/plan_control_state",
    "rt/*/imc/plan_control_reply",
    "rt/*/imc/raw",
    "rt/*/imc/audit",
    "rt/*/fix",
    "rt/*/odom",
    "rt/*/link",
    "rt/diagnostics",
    "rt/formation/events",
    "rt/tf",
    "rt/tf_static",
    // `/<frames.prefix>map_origin`, the team's latched map origin.
    "rt/*map_origin",
    // The bridge's action server `/<v>/execute_plan`: its feedback and status
    // topics and the replies of its goal, cancel and result services.
    "rt/*/execute_plan/_action/feedback",
    "rt/*/execute_plan/_action/status",
    "rr/*/execute_plan/_action/*Reply",
];

/// Service replies a bridge may never publish: the coordinator's services
/// (`/formation/*`), whose names the bridge's `rr/*/<name>Reply` patterns
/// would otherwise also match (`/formation/abort`). A deny rule, ahead of the
/// allow rule; RustDDS applies a rule only to the action (publish) it names.
const BRIDGE_DENIED: [&str; 1] = ["rr/formation/*"];

/// DDS topic expressions of a role (ROS topic `/a/b` is DDS `rt/a/b`; a
/// service `/a/s` is `rq/a/sRequest` and `rr/a/sReply`): (denied publish,
/// publish, subscribe). Everything not listed is denied (`<default>DENY`).
pub fn rules(role: EnclaveRole) -> (Vec<String>, Vec<String>, Vec<String>) {
    // Every node publishes its graph information and log and answers its own
    // parameter services.
    let mut publish: Vec<String> = ["ros_discovery_info", "rt/rosout", "rt/parameter_events"]
        .iter()
        .map(|t| t.to_string())
        .collect();
    publish.extend(PARAMETER_SERVICES.iter().map(|s| format!("rr/*/{s}Reply")));
    let mut deny = Vec::new();
    match role {
        // May command: every topic, every service call, and answer its own
        // services (the coordinator serves `/formation/*`).
        EnclaveRole::Coordinator | EnclaveRole::Operator => {
            publish.extend(["rt/*", "rq/*", "rr/*"].iter().map(|t| t.to_string()))
        }
        // A bridge never commands: only its telemetry, events, audit and the
        // replies of its vehicle's services (an allow list: RustDDS 0.15 also
        // applies deny rules to reading).
        EnclaveRole::Bridge => {
            publish.extend(BRIDGE_TOPICS.iter().map(|t| t.to_string()));
            publish.extend(BRIDGE_SERVICES.iter().map(|s| format!("rr/*/{s}Reply")));
            deny.extend(BRIDGE_DENIED.iter().map(|t| t.to_string()));
        }
        // Reads only: no topic but the graph's, no service call, no service
        // but its own parameters.
        EnclaveRole::Viewer => {}
    }
    (deny, publish, vec!["*".to_string()])
}

fn topics(list: &[String]) -> String {
    list.iter()
        .map(|t| format!("            <topic>{t}</topic>\n"))
        .collect()
}

/// The permissions of one enclave (`not_before`, `not_after`: ISO 8601 UTC).
pub fn permissions_xml(
    enclave: &str,
    role: EnclaveRole,
    not_before: &str,
    not_after: &str,
) -> String {
    let (deny, publish, subscribe) = rules(role);
    let deny_rule = if deny.is_empty() {
        String::new()
    } else {
        format!(
            "      <deny_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <publish>
          <topics>
{}          </topics>
        </publish>
      </deny_rule>
",
            topics(&deny)
        )
    };
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>
<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\">
  <permissions>
    <grant name=\"{cn}\">
      <subject_name>CN={cn}</subject_name>
      <validity>
        <not_before>{not_before}</not_before>
        <not_after>{not_after}</not_after>
      </validity>
{deny_rule}      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <publish>
          <topics>
{publish}          </topics>
        </publish>
        <subscribe>
          <topics>
{subscribe}          </topics>
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
",
        cn = subject_cn(enclave),
        publish = topics(&publish),
        subscribe = topics(&subscribe),
    )
}

fn openssl(what: &str, args: &[&str]) -> Result<(), KeystoreError> {
    let out = Command::new("openssl")
        .args(args)
        .output()
        .map_err(|e| KeystoreError::Openssl {
            what: what.into(),
            why: format!("cannot run openssl (is it installed?): {e}"),
        })?;
    if out.status.success() {
        Ok(())
    } else {
        Err(KeystoreError::Openssl {
            what: what.into(),
            why: String::from_utf8_lossy(&out.stderr).trim().to_string(),
        })
    }
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap_or_default()
}

fn utf8(p: &Path) -> Result<(), KeystoreError> {
    if p.to_str().is_none() {
        return Err(KeystoreError::Invalid(format!(
            "{}: the keystore path must be UTF-8",
            p.display()
        )));
    }
    Ok(())
}

fn sign(ks: &Path, xml: &Path, p7s: &Path) -> Result<(), KeystoreError> {
    let (cert, key) = (ks.join("public/ca.cert.pem"), ks.join("private/ca.key.pem"));
    openssl(
        &format!("smime -sign {}", xml.display()),
        &[
            "smime",
            "-sign",
            "-text",
            "-in",
            s(xml),
            "-out",
            s(p7s),
            "-signer",
            s(&cert),
            "-inkey",
            s(&key),
        ],
    )
}

fn key(path: &Path) -> Result<(), KeystoreError> {
    openssl(
        "genpkey",
        &[
            "genpkey",
            "-algorithm",
            "EC",
            "-pkeyopt",
            "ec_paramgen_curve:P-256",
            "-out",
            s(path),
        ],
    )
}

/// Creates a keystore at `ks` (must not exist or be empty): the CA and the
/// signed governance.
pub fn create(ks: &Path) -> Result<(), KeystoreError> {
    utf8(ks)?;
    if ks.exists() && std::fs::read_dir(ks).map_err(io(ks))?.next().is_some() {
        return Err(KeystoreError::Invalid(format!(
            "{}: exists and is not empty (a keystore is never overwritten)",
            ks.display()
        )));
    }
    for d in ["private", "public", "enclaves"] {
        let p = ks.join(d);
        std::fs::create_dir_all(&p).map_err(io(&p))?;
    }
    let (ca_key, ca_cert) = (ks.join("private/ca.key.pem"), ks.join("public/ca.cert.pem"));
    key(&ca_key)?;
    openssl(
        "req -x509 (CA)",
        &[
            "req",
            "-x509",
            "-new",
            "-key",
            s(&ca_key),
            "-subj",
            "/CN=imc_ros2 keystore CA",
            "-days",
            "3650",
            "-sha256",
            "-out",
            s(&ca_cert),
        ],
    )?;
    for name in ["identity_ca.cert.pem", "permissions_ca.cert.pem"] {
        let p = ks.join("public").join(name);
        std::fs::copy(&ca_cert, &p).map_err(io(&p))?;
    }
    let gov = ks.join("enclaves/governance.xml");
    std::fs::write(&gov, governance_xml()).map_err(io(&gov))?;
    sign(ks, &gov, &ks.join("enclaves/governance.p7s"))
}

/// Adds enclave `enclave` (e.g. `/imc_ros2/bridge`) with `role` to keystore
/// `ks`: its key, certificate and signed permissions (valid from `not_before`
/// for ten years, ISO 8601 UTC dates). Returns the enclave's directory.
pub fn add_enclave(
    ks: &Path,
    enclave: &str,
    role: EnclaveRole,
    not_before: &str,
    not_after: &str,
) -> Result<PathBuf, KeystoreError> {
    utf8(ks)?;
    check_enclave(enclave).map_err(|e| KeystoreError::Invalid(e.to_string()))?;
    if enclave == "/" {
        return Err(KeystoreError::Invalid(
            "enclave /: give each node its own enclave (e.g. /imc_ros2/bridge)".into(),
        ));
    }
    let (ca_key, ca_cert) = (ks.join("private/ca.key.pem"), ks.join("public/ca.cert.pem"));
    if !ca_key.is_file() || !ca_cert.is_file() {
        return Err(KeystoreError::Invalid(format!(
            "{}: not a keystore (imc_tool keystore create it first)",
            ks.display()
        )));
    }
    let dir = enclave_dir(ks, enclave);
    if dir.join("cert.pem").exists() {
        return Err(KeystoreError::Invalid(format!(
            "enclave {enclave} exists already in {}",
            ks.display()
        )));
    }
    std::fs::create_dir_all(&dir).map_err(io(&dir))?;
    let (k, csr, cert) = (
        dir.join("key.pem"),
        dir.join("req.csr"),
        dir.join("cert.pem"),
    );
    key(&k)?;
    let subj = format!("/CN={}", subject_cn(enclave));
    openssl(
        "req (enclave)",
        &[
            "req",
            "-new",
            "-key",
            s(&k),
            "-subj",
            &subj,
            "-out",
            s(&csr),
        ],
    )?;
    openssl(
        "x509 -req (enclave)",
        &[
            "x509",
            "-req",
            "-in",
            s(&csr),
            "-CA",
            s(&ca_cert),
            "-CAkey",
            s(&ca_key),
            "-CAcreateserial",
            "-days",
            "3650",
            "-sha256",
            "-out",
            s(&cert),
        ],
    )?;
    let _ = std::fs::remove_file(&csr);
    for (from, to) in [
        ("public/ca.cert.pem", "identity_ca.cert.pem"),
        ("public/ca.cert.pem", "permissions_ca.cert.pem"),
        ("enclaves/governance.p7s", "governance.p7s"),
    ] {
        let p = dir.join(to);
        std::fs::copy(ks.join(from), &p).map_err(io(&p))?;
    }
    let perm = dir.join("permissions.xml");
    std::fs::write(&perm, permissions_xml(enclave, role, not_before, not_after))
        .map_err(io(&perm))?;
    sign(ks, &perm, &dir.join("permissions.p7s"))?;
    Ok(dir)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn subjects_and_roles() {
        assert_eq!(subject_cn("/imc_ros2/bridge"), "imc_ros2.bridge");
        assert_eq!(subject_cn("/"), "root");
        assert_eq!("viewer".parse::<EnclaveRole>(), Ok(EnclaveRole::Viewer));
        assert!("admin".parse::<EnclaveRole>().is_err());
    }

    /// Whether permissions XML `x` lets its subject publish DDS topic `t`:
    /// the first rule whose publish list matches decides (deny rules come
    /// first), else the default DENY; DDS Security matching (fnmatch, `*`
    /// also matches `/`).
    fn allows(x: &str, t: &str) -> bool {
        for rule in x.split("<publish>").skip(1) {
            let list = rule.split("</publish>").next().unwrap();
            if list_matches(list, t) {
                let before = &x[..x.find(list).unwrap()];
                let deny = before.rfind("<deny_rule>") > before.rfind("<allow_rule>");
                return !deny;
            }
        }
        false
    }

    fn list_matches(publish: &str, t: &str) -> bool {
        fn glob(p: &[u8], t: &[u8]) -> bool {
            match (p.first(), t.first()) {
                (None, None) => true,
                (Some(b'*'), _) => glob(&p[1..], t) || (!t.is_empty() && glob(p, &t[1..])),
                (Some(a), Some(b)) if a == b => glob(&p[1..], &t[1..]),
                _ => false,
            }
        }
        publish
            .split("<topic>")
            .skip(1)
            .filter_map(|r| r.split("</topic>").next())
            .any(|p| glob(p.as_bytes(), t.as_bytes()))
    }

    #[test]
    fn a_viewer_may_publish_no_request_and_no_service_call() {
        let x = permissions_xml(
            "/team/viewer",
            EnclaveRole::Viewer,
            "2026-01-01T00:00:00",
            "2036-01-01T00:00:00",
        );
        assert!(x.contains("<subject_name>CN=team.viewer</subject_name>"));
        let publish = &x;
        for t in [
            "rt/lauv_1/imc/plan_control_request",
            "rq/lauv_1/plan_controlRequest",
            "rq/formation/startRequest",
            "rr/lauv_1/plan_controlReply",
            "rt/lauv_1/fix",
        ] {
            assert!(!allows(publish, t), "{t} in {publish}");
        }
        assert!(allows(publish, "rr/team/viewer/get_parametersReply"));
        assert!(x.contains("<default>DENY</default>"));
        let c = permissions_xml("/team/coordinator", EnclaveRole::Coordinator, "a", "b");
        let publish = &c;
        for t in [
            "rt/lauv_1/imc/plan_control_request",
            "rq/lauv_1/plan_controlRequest",
            "rr/formation/startReply",
        ] {
            assert!(allows(publish, t), "{t}");
        }
    }

    #[test]
    fn a_bridge_answers_only_its_vehicles_services_and_commands_nothing() {
        let b = permissions_xml("/team/bridge", EnclaveRole::Bridge, "a", "b");
        let publish = &b;
        for t in [
            "rt/lauv_1/fix",
            "rt/lauv_1/imc/plan_control_reply",
            "rt/tf",
            "rt/map_origin",
            "rt/team_a/map_origin",
            "rt/formation/events",
            "rr/lauv_1/plan_controlReply",
            "rr/lauv_1/abortReply",
            "rr/lauv_1/stop_planReply",
            "rr/lauv_1/execute_plan/_action/send_goalReply",
            "rt/lauv_1/execute_plan/_action/feedback",
            "rr/imc_bridge/get_parametersReply",
        ] {
            assert!(allows(publish, t), "{t}");
        }
        for t in [
            // Requests: topic, service calls, action goals.
            "rt/lauv_1/imc/plan_control_request",
            "rq/lauv_1/plan_controlRequest",
            "rq/formation/startRequest",
            "rq/lauv_1/execute_plan/_action/send_goalRequest",
            // Replies of services it does not own: the coordinator's.
            "rr/formation/startReply",
            "rr/formation/abortReply",
            "rr/formation/load_missionReply",
            "rr/formation/run_mission/_action/send_goalReply",
            "rt/formation/status",
        ] {
            assert!(!allows(publish, t), "{t} allowed to a bridge");
        }
    }

    #[test]
    fn governance_admits_only_authenticated_participants_and_encrypts() {
        let g = governance_xml();
        assert!(g.contains("<allow_unauthenticated_participants>false"));
        for k in ["discovery", "liveliness", "rtps"] {
            assert!(g.contains(&format!("<{k}_protection_kind>ENCRYPT")), "{k}");
        }
        assert!(g.contains("<metadata_protection_kind>ENCRYPT"));
        // Payload protection is off (RustDDS defect); the submessage carries it.
        assert!(g.contains("<data_protection_kind>NONE"));
    }
}
