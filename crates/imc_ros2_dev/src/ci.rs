//! Tests that need a tool from outside the project (python3, shellcheck, openssl,
//! chromium, the rosbags readers): skipped on a developer's machine that lacks it,
//! a failure under CI, where `.ci/run` installs every one of them.

/// Whether this run is CI (`CI=true`).
pub fn is_ci() -> bool {
    std::env::var("CI").as_deref() == Ok("true")
}

/// A check whose tool is missing (`what` says which, and how to install it): it
/// panics under CI, so CI cannot pass without the check; elsewhere it prints
/// `SKIPPED <what>` and the caller returns.
pub fn skip_or_fail(what: &str) {
    assert!(!is_ci(), "{what}, and CI=true: the check must run");
    println!("SKIPPED {what}");
}
