//! Topic and service remapping (`--ros-args -r from:=to`), applied where a node
//! creates a topic, subscription or service, as rcl does: the node's name is
//! expanded to an absolute one (relative names under the node's namespace, `~`
//! the node itself), the first rule whose `from` expands to the same name
//! replaces it with its `to` (expanded the same way). A rule `node:from:=to`
//! applies only to the nodes called `node`.
//!
//! The executable installs its rules once at start-up ([`install`]); a process
//! without rules (every library test) leaves every name as it is. The name
//! logic is pure ([`resolve_with`]).

use std::sync::OnceLock;

use ros2_client::{Name, Node};

use crate::ros::args::RosArgs;

static RULES: OnceLock<RosArgs> = OnceLock::new();

/// Installs this process's remap rules (the `-r from:=to` of its command line).
/// A second call is refused: the rules of a running process do not change.
pub fn install(ros: &RosArgs) -> Result<(), String> {
    RULES
        .set(ros.clone())
        .map_err(|_| "the remap rules are already installed".to_string())
}

/// `name` as the node in namespace `ns` called `node` uses it after `rules`
/// (absolute). An invalid result (a rule whose `to` is no ROS name) is an error.
pub fn resolve_with(rules: &RosArgs, ns: &str, node: &str, name: &Name) -> Result<Name, String> {
    let text = name.to_string();
    let out = rules.resolve_name(node, ns, node, &text);
    Name::parse(&out).map_err(|e| format!("{text} remapped to {out:?}: {e:?}"))
}

/// `name` as `node` uses it after this process's rules ([`install`]). Without
/// rules the name is returned unchanged (relative names stay relative).
pub fn resolve(node: &Node, name: &Name) -> Result<Name, String> {
    match RULES.get() {
        Some(rules) if rules.has_name_remaps() => {
            let fqn = node.fully_qualified_name();
            let ns = node.namespace();
            let base = fqn.rsplit_once('/').map_or(fqn.as_str(), |(_, b)| b);
            let r = resolve_with(rules, ns, base, name)?;
            if r != resolve_with(&RosArgs::default(), ns, base, name)? {
                tracing::info!("{fqn}: {name} remapped to {r}");
            }
            Ok(r)
        }
        _ => Ok(name.clone()),
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::ros::args::split;

    fn rules(args: &[&str]) -> RosArgs {
        let mut argv = vec!["x", "--ros-args"];
        argv.extend_from_slice(args);
        split(argv.iter().map(std::ffi::OsString::from)).unwrap().1
    }

    fn r(rules: &RosArgs, ns: &str, node: &str, ns_name: &str, base: &str) -> String {
        resolve_with(rules, ns, node, &Name::new(ns_name, base).unwrap())
            .unwrap()
            .to_string()
    }

    #[test]
    fn relative_absolute_and_private_names_are_remapped() {
        let rs = rules(&[
            "-r",
            "imc/estimated_state:=state",
            "-r",
            "/formation/status:=/team_a/status",
            "-r",
            "~/load_mission:=/ops/load",
        ]);
        // Relative: under the node's namespace, both sides.
        assert_eq!(
            r(&rs, "/lauv_1", "imc_bridge", "imc", "estimated_state"),
            "/lauv_1/state"
        );
        // Absolute.
        assert_eq!(
            r(
                &rs,
                "/formation",
                "formation_coordinator",
                "/formation",
                "status"
            ),
            "/team_a/status"
        );
        // The same relative name of another namespace's node: its own expansion
        // matches too (rules are relative to each node).
        assert_eq!(
            r(&rs, "/lauv_2", "imc_bridge", "imc", "estimated_state"),
            "/lauv_2/state"
        );
        // `~`: the node's own name.
        assert_eq!(
            r(
                &rs,
                "/",
                "formation_coordinator",
                "/formation_coordinator",
                "load_mission"
            ),
            "/ops/load"
        );
        // No rule: expanded, unchanged.
        assert_eq!(
            r(&rs, "/lauv_1", "imc_bridge", "imc", "vehicle_state"),
            "/lauv_1/imc/vehicle_state"
        );
    }

    #[test]
    fn node_prefixed_rules_apply_to_that_node_only_and_the_first_rule_wins() {
        let rs = rules(&[
            "-r",
            "team_view:/formation/status:=/replay/status",
            "-r",
            "/formation/status:=/a",
            "-r",
            "/formation/status:=/b",
        ]);
        assert_eq!(
            r(&rs, "/", "team_view", "/formation", "status"),
            "/replay/status"
        );
        assert_eq!(
            r(&rs, "/lauv_1", "imc_bridge", "/formation", "status"),
            "/a"
        );
    }

    #[test]
    fn without_rules_names_stay_as_given() {
        let rs = RosArgs::default();
        assert_eq!(
            r(&rs, "/lauv_1", "imc_bridge", "imc", "fix"),
            "/lauv_1/imc/fix"
        );
    }
}
