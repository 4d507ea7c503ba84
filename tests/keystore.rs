//! `imc_tool keystore`: a keystore in the SROS2 layout whose certificates chain
//! to its CA and whose governance and permissions verify as S/MIME signed by
//! it (checked with the openssl CLI, as a DDS Security implementation would);
//! bad arguments change nothing. Needs `openssl` (skipped without it, failing
//! when CI=true).
#![allow(clippy::unwrap_used)]

use std::path::Path;
use std::process::{Command, Output};

use imc_ros2::ros::security::{ENCLAVE_FILES, enclave_dir, missing_files};

fn have_openssl() -> bool {
    let ok = Command::new("openssl")
        .arg("version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        imc_ros2_dev::ci::skip_or_fail("openssl not installed (apt-get install openssl)");
    }
    ok
}

fn tool(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_imc_tool"))
        .args(args)
        .output()
        .unwrap()
}

fn openssl(args: &[&str]) -> Output {
    Command::new("openssl").args(args).output().unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn a_team_keystore_verifies_with_openssl() {
    if !have_openssl() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let ks = tmp.path().join("ks");
    let out = tool(&["keystore", "create", s(&ks)]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for (enclave, role) in [
        ("/team/coordinator", "coordinator"),
        ("/team/bridge", "bridge"),
        ("/team/viewer", "viewer"),
    ] {
        let out = tool(&["keystore", "enclave", s(&ks), enclave, "--role", role]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let dir = enclave_dir(&ks, enclave);
        assert_eq!(missing_files(&dir), Vec::<String>::new(), "{enclave}");
        let ca = dir.join("identity_ca.cert.pem");
        let v = openssl(&["verify", "-CAfile", s(&ca), s(&dir.join("cert.pem"))]);
        assert!(v.status.success(), "{}", String::from_utf8_lossy(&v.stderr));
        let subject = openssl(&[
            "x509",
            "-noout",
            "-subject",
            "-in",
            s(&dir.join("cert.pem")),
        ]);
        let subject = String::from_utf8_lossy(&subject.stdout).to_string();
        let cn = enclave.trim_start_matches('/').replace('/', ".");
        assert!(subject.contains(&cn), "{subject}");
        for doc in ["governance.p7s", "permissions.p7s"] {
            let v = openssl(&[
                "smime",
                "-verify",
                "-in",
                s(&dir.join(doc)),
                "-CAfile",
                s(&dir.join("permissions_ca.cert.pem")),
            ]);
            assert!(
                v.status.success(),
                "{enclave} {doc}: {}",
                String::from_utf8_lossy(&v.stderr)
            );
            let text = String::from_utf8_lossy(&v.stdout);
            if doc == "permissions.p7s" {
                assert!(text.contains(&format!("<subject_name>CN={cn}</subject_name>")));
            } else {
                assert!(text.contains("<allow_unauthenticated_participants>false"));
            }
        }
    }
    // A tampered permissions document no longer verifies.
    let p = enclave_dir(&ks, "/team/viewer").join("permissions.p7s");
    let text = std::fs::read_to_string(&p).unwrap();
    let forged = text.replacen("<topic>rt/rosout</topic>", "<topic>rq/*</topic>", 1);
    assert_ne!(forged, text);
    std::fs::write(&p, forged).unwrap();
    let v = openssl(&[
        "smime",
        "-verify",
        "-in",
        s(&p),
        "-CAfile",
        s(&ks.join("public/ca.cert.pem")),
    ]);
    assert!(!v.status.success(), "a forged document must not verify");
    assert_eq!(ENCLAVE_FILES.len(), 6);
}

#[test]
fn bad_requests_are_refused_and_change_nothing() {
    if !have_openssl() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let ks = tmp.path().join("ks");
    // No keystore yet.
    let out = tool(&["keystore", "enclave", s(&ks), "/a", "--role", "viewer"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("not a keystore"));
    assert!(!ks.join("enclaves/a").exists());
    assert!(tool(&["keystore", "create", s(&ks)]).status.success());
    let ca = std::fs::read(ks.join("public/ca.cert.pem")).unwrap();
    // A keystore is never overwritten.
    let out = tool(&["keystore", "create", s(&ks)]);
    assert!(!out.status.success());
    assert_eq!(std::fs::read(ks.join("public/ca.cert.pem")).unwrap(), ca);
    for bad in ["a", "/a/../b", "/", "/a b"] {
        let out = tool(&["keystore", "enclave", s(&ks), bad, "--role", "viewer"]);
        assert!(!out.status.success(), "{bad}");
    }
    let out = tool(&["keystore", "enclave", s(&ks), "/a", "--role", "admin"]);
    assert!(!out.status.success());
    assert!(
        tool(&["keystore", "enclave", s(&ks), "/a", "--role", "viewer"])
            .status
            .success()
    );
    let cert = std::fs::read(ks.join("enclaves/a/cert.pem")).unwrap();
    let out = tool(&["keystore", "enclave", s(&ks), "/a", "--role", "operator"]);
    assert!(!out.status.success(), "an enclave is never overwritten");
    assert_eq!(std::fs::read(ks.join("enclaves/a/cert.pem")).unwrap(), cert);
}
