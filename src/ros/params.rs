//! Declared ROS parameters of a node: each with its type, description, range
//! and whether it may change at run time (and if not, why). Pure: answers the
//! `rcl_interfaces` parameter services' questions (list, get, get types,
//! describe) and decides whether a `set_parameters` request is acceptable; the
//! node applies an accepted change to its running loops.
//!
//! ros2-client's own parameter store describes every parameter as
//! "(description missing, not implemented)" and has no ranges, so the nodes serve
//! the services from this table instead (`start_parameter_services(false)`).

use ros2_client::ParameterValue;
use ros2_client::parameters::raw;
use ros2_client::rcl_interfaces::ListParametersResult;

/// A numeric range (inclusive bounds, as `rcl_interfaces` ranges are).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Range {
    /// No range.
    None,
    /// Integer bounds.
    Integer {
        /// Smallest allowed.
        from: i64,
        /// Largest allowed.
        to: i64,
    },
    /// Floating-point bounds.
    Float {
        /// Smallest allowed.
        from: f64,
        /// Largest allowed.
        to: f64,
    },
}

/// One declared parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamSpec {
    /// Dotted name, e.g. `watchdog.timeout_s`.
    pub name: String,
    /// What it is (shown by `ros2 param describe`).
    pub description: String,
    /// Allowed values.
    pub range: Range,
    /// `Some(reason)`: fixed after start-up, for this reason.
    pub read_only: Option<String>,
    /// Current value (its type is the parameter's type).
    pub value: ParameterValue,
}

impl ParamSpec {
    /// A parameter that may change at run time.
    pub fn dynamic(name: &str, description: &str, value: ParameterValue, range: Range) -> Self {
        ParamSpec {
            name: name.into(),
            description: description.into(),
            range,
            read_only: None,
            value,
        }
    }

    /// A parameter fixed at start-up (`why`: the reason a set is refused).
    pub fn fixed(name: &str, description: &str, value: ParameterValue, why: &str) -> Self {
        ParamSpec {
            name: name.into(),
            description: description.into(),
            range: Range::None,
            read_only: Some(why.into()),
            value,
        }
    }
}

/// The parameters of one node.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ParamTable {
    specs: Vec<ParamSpec>,
}

fn type_of(v: &ParameterValue) -> u8 {
    raw::ParameterValue::from(v.clone()).ptype
}

impl ParamTable {
    /// A table of these parameters (names unique; a later duplicate is dropped).
    pub fn new(specs: Vec<ParamSpec>) -> ParamTable {
        let mut t = ParamTable::default();
        for s in specs {
            if t.spec(&s.name).is_none() {
                t.specs.push(s);
            }
        }
        t
    }

    /// The declared parameter `name`.
    pub fn spec(&self, name: &str) -> Option<&ParamSpec> {
        self.specs.iter().find(|s| s.name == name)
    }

    /// Every declared name, in declaration order.
    pub fn names(&self) -> Vec<String> {
        self.specs.iter().map(|s| s.name.clone()).collect()
    }

    /// `list_parameters`: names under any of `prefixes` (all when empty), at
    /// most `depth` dots below the prefix (0: any depth), and their prefixes.
    pub fn list(&self, prefixes: &[String], depth: u64) -> ListParametersResult {
        let within = |rest: &str| depth == 0 || (rest.matches('.').count() as u64) < depth;
        let mut out = ListParametersResult {
            names: vec![],
            prefixes: vec![],
        };
        for s in &self.specs {
            let n = s.name.as_str();
            let hit = if prefixes.is_empty() {
                within(n)
            } else {
                prefixes.iter().any(|p| {
                    n == p
                        || n.strip_prefix(p.as_str())
                            .and_then(|r| r.strip_prefix('.'))
                            .is_some_and(within)
                })
            };
            if hit {
                out.names.push(n.to_string());
                if let Some((prefix, _)) = n.rsplit_once('.')
                    && !out.prefixes.iter().any(|p| p == prefix)
                {
                    out.prefixes.push(prefix.to_string());
                }
            }
        }
        out
    }

    /// `get_parameters`: the values (NOT_SET for an unknown name).
    pub fn get(&self, names: &[String]) -> Vec<raw::ParameterValue> {
        names
            .iter()
            .map(|n| {
                self.spec(n)
                    .map_or(ParameterValue::NotSet, |s| s.value.clone())
                    .into()
            })
            .collect()
    }

    /// `get_parameter_types`: the types (NOT_SET for an unknown name).
    pub fn types(&self, names: &[String]) -> Vec<u8> {
        names
            .iter()
            .map(|n| self.spec(n).map_or(0, |s| type_of(&s.value)))
            .collect()
    }

    /// `describe_parameters`: type, description, range, read-only (and why, in
    /// `additional_constraints`). An unknown name gets type NOT_SET.
    pub fn describe(&self, names: &[String]) -> Vec<raw::ParameterDescriptor> {
        names
            .iter()
            .map(|n| match self.spec(n) {
                Some(s) => {
                    let (integer_range, floating_point_range) = match s.range {
                        Range::None => (vec![], vec![]),
                        Range::Integer { from, to } => (
                            vec![raw::IntegerRange {
                                from_value: from,
                                to_value: to,
                                step: 0,
                            }],
                            vec![],
                        ),
                        Range::Float { from, to } => (
                            vec![],
                            vec![raw::FloatingPointRange {
                                from_value: from,
                                to_value: to,
                                step: 0.0,
                            }],
                        ),
                    };
                    raw::ParameterDescriptor {
                        name: s.name.clone(),
                        r#type: type_of(&s.value),
                        description: s.description.clone(),
                        additional_constraints: match &s.read_only {
                            Some(why) => format!("read-only: {why}"),
                            None => "may be set at run time".into(),
                        },
                        read_only: s.read_only.is_some(),
                        dynamic_typing: false,
                        floating_point_range,
                        integer_range,
                    }
                }
                None => raw::ParameterDescriptor {
                    name: n.clone(),
                    r#type: 0,
                    description: "not a parameter of this node".into(),
                    additional_constraints: String::new(),
                    read_only: true,
                    dynamic_typing: false,
                    floating_point_range: vec![],
                    integer_range: vec![],
                },
            })
            .collect()
    }

    /// Whether `name := value` may be set now: declared, not read-only, same
    /// type (an integer is accepted for a double), within range. Returns the
    /// value as it would be stored.
    pub fn check(&self, name: &str, value: &ParameterValue) -> Result<ParameterValue, String> {
        let s = self
            .spec(name)
            .ok_or_else(|| format!("{name}: not a parameter of this node"))?;
        if let Some(why) = &s.read_only {
            return Err(format!("{name} is read-only: {why}"));
        }
        let value = match (&s.value, value) {
            (ParameterValue::Double(_), ParameterValue::Integer(i)) => {
                ParameterValue::Double(*i as f64)
            }
            (old, new) if type_of(old) == type_of(new) => new.clone(),
            (old, new) => {
                return Err(format!(
                    "{name}: expected type {}, got type {}",
                    type_of(old),
                    type_of(new)
                ));
            }
        };
        match (s.range, &value) {
            (Range::Integer { from, to }, ParameterValue::Integer(i))
                if !(from..=to).contains(i) =>
            {
                Err(format!("{name}: {i} outside [{from}, {to}]"))
            }
            (Range::Float { from, to }, ParameterValue::Double(d))
                if !(d.is_finite() && (from..=to).contains(d)) =>
            {
                Err(format!("{name}: {d} outside [{from}, {to}]"))
            }
            _ => Ok(value),
        }
    }

    /// Stores a value that [`ParamTable::check`] accepted (`false` if `name` is
    /// not declared).
    pub fn store(&mut self, name: &str, value: ParameterValue) -> bool {
        match self.specs.iter_mut().find(|s| s.name == name) {
            Some(s) => {
                s.value = value;
                true
            }
            None => false,
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn table() -> ParamTable {
        ParamTable::new(vec![
            ParamSpec::fixed(
                "link",
                "IMC link URL",
                ParameterValue::String("tcp://127.0.0.1:6006".into()),
                "the link is opened at start-up",
            ),
            ParamSpec::dynamic(
                "watchdog.timeout_s",
                "park after this long",
                ParameterValue::Double(5.0),
                Range::Float {
                    from: 0.1,
                    to: 3600.0,
                },
            ),
            ParamSpec::dynamic(
                "limits.max_maneuvers",
                "most maneuvers",
                ParameterValue::Integer(500),
                Range::Integer { from: 1, to: 10000 },
            ),
            ParamSpec::dynamic(
                "watchdog.enabled",
                "on/off",
                ParameterValue::Boolean(true),
                Range::None,
            ),
        ])
    }

    fn s(v: &[&str]) -> Vec<String> {
        v.iter().map(|x| x.to_string()).collect()
    }

    #[test]
    fn list_by_prefix_and_depth() {
        let t = table();
        let all = t.list(&[], 0);
        assert_eq!(all.names.len(), 4);
        assert_eq!(all.prefixes, s(&["watchdog", "limits"]));
        assert_eq!(t.list(&[], 1).names, s(&["link"]));
        assert_eq!(
            t.list(&s(&["watchdog"]), 0).names,
            s(&["watchdog.timeout_s", "watchdog.enabled"])
        );
        assert!(t.list(&s(&["watch"]), 0).names.is_empty());
    }

    #[test]
    fn get_types_and_describe() {
        let t = table();
        let v = t.get(&s(&["watchdog.timeout_s", "nope"]));
        assert_eq!((v[0].ptype, v[0].double_value), (3, 5.0));
        assert_eq!(v[1].ptype, 0);
        assert_eq!(t.types(&s(&["link", "limits.max_maneuvers"])), vec![4, 2]);
        let d = t.describe(&s(&[
            "link",
            "watchdog.timeout_s",
            "limits.max_maneuvers",
            "x",
        ]));
        assert!(d[0].read_only && d[0].additional_constraints.contains("start-up"));
        assert_eq!(d[0].description, "IMC link URL");
        assert!(!d[1].read_only);
        assert_eq!(d[1].floating_point_range[0].to_value, 3600.0);
        assert_eq!(d[2].integer_range[0].from_value, 1);
        assert_eq!(d[3].r#type, 0);
    }

    #[test]
    fn set_rules() {
        let mut t = table();
        assert_eq!(
            t.check("watchdog.timeout_s", &ParameterValue::Integer(2)),
            Ok(ParameterValue::Double(2.0))
        );
        assert!(
            t.check("watchdog.timeout_s", &ParameterValue::Double(0.0))
                .is_err()
        );
        assert!(
            t.check("watchdog.timeout_s", &ParameterValue::Double(f64::NAN))
                .is_err()
        );
        assert!(
            t.check("watchdog.timeout_s", &ParameterValue::String("1".into()))
                .is_err()
        );
        assert!(
            t.check("limits.max_maneuvers", &ParameterValue::Integer(0))
                .is_err()
        );
        assert!(
            t.check("limits.max_maneuvers", &ParameterValue::Double(3.0))
                .is_err()
        );
        let e = t
            .check("link", &ParameterValue::String("tcp://x:1".into()))
            .unwrap_err();
        assert!(e.contains("read-only"), "{e}");
        assert!(t.check("nope", &ParameterValue::Boolean(true)).is_err());
        assert!(t.store("watchdog.enabled", ParameterValue::Boolean(false)));
        assert!(!t.get(&s(&["watchdog.enabled"]))[0].boolean_value);
        assert!(!t.store("nope", ParameterValue::Boolean(false)));
    }
}
