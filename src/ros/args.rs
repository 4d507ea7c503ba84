//! The ROS 2 command-line convention (`--ros-args ... --`), parsed without a ROS
//! installation: name remapping (`-r from:=to`, `-r __ns:=/x`, `-r __node:=y`,
//! `-r node:from:=to`), parameter assignment (`-p name:=value`), parameter files
//! (`--params-file FILE`, the `node: ros__parameters:` YAML with `*` / `**`
//! wildcards) and `--log-level`.
//!
//! Pure: [`split`] separates the ROS arguments from the executable's own
//! (which clap then parses), [`RosArgs`] resolves node names, topic names and
//! parameters. File reading is passed in. Precedence of parameters, lowest
//! first: the executable's defaults, its own YAML configuration, every
//! `--params-file` in command-line order (within a file, entries in file order),
//! then every `-p` in command-line order; the last assignment of a name wins.

use std::ffi::OsString;
use std::path::{Path, PathBuf};

use ros2_client::ParameterValue;

/// A malformed or unsupported ROS argument.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RosArgsError {
    /// An argument after `--ros-args` that ROS does not define.
    #[error(
        "unknown ROS argument {0:?} (known: -r/--remap, -p/--param, --params-file, --log-level; end the ROS arguments with --)"
    )]
    Unknown(String),
    /// A ROS argument that ROS defines but these executables do not implement.
    #[error("ROS argument {0:?} is not supported by this executable")]
    Unsupported(String),
    /// A flag given without its value.
    #[error("ROS argument {0} needs a value")]
    MissingValue(String),
    /// An argument that is not valid UTF-8.
    #[error("ROS argument {0:?} is not valid UTF-8")]
    NotUtf8(String),
    /// A remap rule that is not `[node:]from:=to` with valid names.
    #[error("remap rule {rule:?}: {reason}")]
    Remap {
        /// The rule as given.
        rule: String,
        /// Why it is rejected.
        reason: String,
    },
    /// A parameter assignment that is not `name:=value` with a valid value.
    #[error("parameter {rule:?}: {reason}")]
    Param {
        /// The assignment as given.
        rule: String,
        /// Why it is rejected.
        reason: String,
    },
    /// A parameter file that cannot be read or is not in the ROS format.
    #[error("parameter file {path}: {reason}")]
    ParamsFile {
        /// The file.
        path: String,
        /// Why it is rejected.
        reason: String,
    },
    /// A `--log-level` value that is not `[logger:=]level`.
    #[error("log level {value:?}: {reason}")]
    LogLevel {
        /// The value as given.
        value: String,
        /// Why it is rejected.
        reason: String,
    },
}

/// What a remap rule replaces.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RemapKind {
    /// `__ns:=/x`: the node's namespace (always absolute).
    Namespace(String),
    /// `__node:=y` (or `__name:=y`): the node's name.
    NodeName(String),
    /// `from:=to`: a topic or service name.
    Name {
        /// Name to match (as written: relative, absolute or `~`).
        from: String,
        /// Replacement (as written).
        to: String,
    },
}

/// One `-r` rule.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Remap {
    /// `node:` prefix: the rule applies to the node of that (default) name only.
    pub node: Option<String>,
    /// What it replaces.
    pub kind: RemapKind,
}

/// One `-p` assignment or one parameter of a file.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamAssign {
    /// Parameter name (dotted for nested YAML keys).
    pub name: String,
    /// Its value.
    pub value: ParameterValue,
}

/// The severity given by `--log-level` (ROS names; `fatal` logs as `error`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogSeverity {
    /// DEBUG.
    Debug,
    /// INFO.
    Info,
    /// WARN.
    Warn,
    /// ERROR.
    Error,
    /// FATAL (there is no such level in `tracing`: shown as error).
    Fatal,
}

impl LogSeverity {
    fn parse(s: &str) -> Option<LogSeverity> {
        Some(match s.to_ascii_lowercase().as_str() {
            "debug" => LogSeverity::Debug,
            "info" => LogSeverity::Info,
            "warn" | "warning" => LogSeverity::Warn,
            "error" => LogSeverity::Error,
            "fatal" => LogSeverity::Fatal,
            _ => return None,
        })
    }

    /// The `tracing` level name.
    pub fn tracing_level(self) -> &'static str {
        match self {
            LogSeverity::Debug => "debug",
            LogSeverity::Info => "info",
            LogSeverity::Warn => "warn",
            LogSeverity::Error | LogSeverity::Fatal => "error",
        }
    }
}

/// The ROS arguments of one command line, in the order given.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RosArgs {
    /// `-r` rules.
    pub remaps: Vec<Remap>,
    /// `-p` assignments.
    pub params: Vec<ParamAssign>,
    /// `--params-file` paths.
    pub params_files: Vec<PathBuf>,
    /// `--log-level LEVEL`: the default level.
    pub log_level: Option<LogSeverity>,
    /// `--log-level target:=LEVEL`: per-logger levels (logger = `tracing` target).
    pub logger_levels: Vec<(String, LogSeverity)>,
}

/// Splits `argv` (program name first) into the executable's own arguments and
/// the ROS arguments: each `--ros-args` opens a ROS section, which a `--` or the
/// end of the line closes. The program name stays first of the own arguments.
pub fn split<I>(argv: I) -> Result<(Vec<OsString>, RosArgs), RosArgsError>
where
    I: IntoIterator<Item = OsString>,
{
    let mut own = Vec::new();
    let mut ros = RosArgs::default();
    let mut it = argv.into_iter();
    own.extend(it.next());
    let mut in_ros = false;
    while let Some(arg) = it.next() {
        if !in_ros {
            if arg == "--ros-args" {
                in_ros = true;
            } else {
                own.push(arg);
            }
            continue;
        }
        let a = utf8(arg)?;
        let mut value = |flag: &str| -> Result<String, RosArgsError> {
            match it.next() {
                Some(v) if v != "--" && v != "--ros-args" => utf8(v),
                _ => Err(RosArgsError::MissingValue(flag.to_string())),
            }
        };
        match a.as_str() {
            "--" => in_ros = false,
            "--ros-args" => {}
            "-r" | "--remap" => {
                let v = value(&a)?;
                ros.remaps.push(parse_remap(&v)?);
            }
            "-p" | "--param" => {
                let v = value(&a)?;
                ros.params.push(parse_param(&v)?);
            }
            "--params-file" => ros.params_files.push(PathBuf::from(value(&a)?)),
            "--log-level" => {
                let v = value(&a)?;
                ros.parse_log_level(&v)?;
            }
            "-e"
            | "--enclave"
            | "--log-config-file"
            | "--enable-rosout-logs"
            | "--disable-rosout-logs"
            | "--enable-stdout-logs"
            | "--disable-stdout-logs"
            | "--enable-external-lib-logs"
            | "--disable-external-lib-logs" => {
                return Err(RosArgsError::Unsupported(a));
            }
            _ => return Err(RosArgsError::Unknown(a)),
        }
    }
    Ok((own, ros))
}

fn utf8(s: OsString) -> Result<String, RosArgsError> {
    s.into_string()
        .map_err(|s| RosArgsError::NotUtf8(s.to_string_lossy().into_owned()))
}

/// A name token: letters, digits, `_`, not starting with a digit.
fn valid_token(t: &str) -> bool {
    !t.is_empty()
        && !t.starts_with(|c: char| c.is_ascii_digit())
        && t.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// A ROS topic/service name: absolute (`/a/b`), relative (`a/b`) or private
/// (`~`, `~/a`); tokens as [`valid_token`], no empty token, no trailing `/`.
fn valid_name(n: &str) -> bool {
    let rest = if n == "~" {
        return true;
    } else if let Some(r) = n.strip_prefix("~/") {
        r
    } else if let Some(r) = n.strip_prefix('/') {
        r
    } else {
        n
    };
    !rest.is_empty() && rest.split('/').all(valid_token)
}

/// An absolute namespace: `/` or `/a/b` with valid tokens.
fn valid_namespace(n: &str) -> bool {
    n == "/" || (n.starts_with('/') && n[1..].split('/').all(valid_token))
}

fn parse_remap(rule: &str) -> Result<Remap, RosArgsError> {
    let err = |reason: &str| RosArgsError::Remap {
        rule: rule.to_string(),
        reason: reason.to_string(),
    };
    let (lhs, to) = rule
        .split_once(":=")
        .ok_or_else(|| err("expected from:=to"))?;
    let (node, from) = match lhs.split_once(':') {
        Some((node, from)) => {
            if !valid_token(node) {
                return Err(err("the node prefix is not a valid node name"));
            }
            (Some(node.to_string()), from)
        }
        None => (None, lhs),
    };
    let kind = match from {
        "__ns" => {
            if !valid_namespace(to) {
                return Err(err(
                    "__ns needs an absolute namespace like /lauv_1 (tokens: letters, digits, _)",
                ));
            }
            RemapKind::Namespace(to.to_string())
        }
        "__node" | "__name" => {
            if !valid_token(to) {
                return Err(err(
                    "__node needs a node name (letters, digits, _, not starting with a digit)",
                ));
            }
            RemapKind::NodeName(to.to_string())
        }
        f if f.starts_with("__") => return Err(err("unknown special name (known: __ns, __node)")),
        f => {
            if !valid_name(f) {
                return Err(err("the name to match is not a valid ROS name"));
            }
            if !valid_name(to) {
                return Err(err("the replacement is not a valid ROS name"));
            }
            RemapKind::Name {
                from: f.to_string(),
                to: to.to_string(),
            }
        }
    };
    Ok(Remap { node, kind })
}

/// A parameter name: dot-separated tokens.
fn valid_param_name(n: &str) -> bool {
    !n.is_empty() && n.split('.').all(valid_token)
}

fn parse_param(rule: &str) -> Result<ParamAssign, RosArgsError> {
    let err = |reason: String| RosArgsError::Param {
        rule: rule.to_string(),
        reason,
    };
    let (name, text) = rule
        .split_once(":=")
        .ok_or_else(|| err("expected name:=value".into()))?;
    if !valid_param_name(name) {
        return Err(err(
            "not a parameter name (dot-separated tokens of letters, digits, _)".into(),
        ));
    }
    if text.is_empty() {
        return Err(err("no value after :=".into()));
    }
    let yaml: serde_yaml::Value =
        serde_yaml::from_str(text).map_err(|e| err(format!("value is not YAML: {e}")))?;
    let value = yaml_value(&yaml).map_err(err)?;
    Ok(ParamAssign {
        name: name.to_string(),
        value,
    })
}

/// Converts a YAML scalar or list to a parameter value, the way ROS types them
/// (`3` integer, `3.0` double, `true` bool, anything else a string; lists of one
/// type). Maps are not values (files flatten them into dotted names).
fn yaml_value(v: &serde_yaml::Value) -> Result<ParameterValue, String> {
    use serde_yaml::Value as Y;
    Ok(match v {
        Y::Bool(b) => ParameterValue::Boolean(*b),
        Y::Number(n) => match n.as_i64() {
            Some(i) => ParameterValue::Integer(i),
            None => match n.as_f64() {
                Some(f) if n.is_f64() => ParameterValue::Double(f),
                _ => return Err(format!("{n} does not fit a 64-bit integer")),
            },
        },
        Y::String(s) => ParameterValue::String(s.clone()),
        Y::Sequence(items) => return list_value(items),
        Y::Null => return Err("no value (null)".into()),
        Y::Mapping(_) => return Err("a map is not a parameter value".into()),
        Y::Tagged(_) => return Err("YAML tags are not parameter values".into()),
    })
}

fn list_value(items: &[serde_yaml::Value]) -> Result<ParameterValue, String> {
    let values = items
        .iter()
        .map(yaml_value)
        .collect::<Result<Vec<_>, _>>()?;
    let Some(first) = values.first() else {
        return Err("the type of an empty list is unknown".into());
    };
    let mixed = || Err("a list mixes value types".to_string());
    macro_rules! collect {
        ($variant:ident, $array:ident) => {{
            let mut out = Vec::with_capacity(values.len());
            for v in &values {
                match v {
                    ParameterValue::$variant(x) => out.push(x.clone()),
                    _ => return mixed(),
                }
            }
            ParameterValue::$array(out)
        }};
    }
    Ok(match first {
        ParameterValue::Boolean(_) => collect!(Boolean, BooleanArray),
        ParameterValue::Integer(_) => collect!(Integer, IntegerArray),
        ParameterValue::Double(_) => collect!(Double, DoubleArray),
        ParameterValue::String(_) => collect!(String, StringArray),
        _ => return Err("lists of lists are not parameter values".into()),
    })
}

impl RosArgs {
    fn parse_log_level(&mut self, v: &str) -> Result<(), RosArgsError> {
        let err = |reason: &str| RosArgsError::LogLevel {
            value: v.to_string(),
            reason: reason.to_string(),
        };
        let bad_level = "levels: debug, info, warn, error, fatal";
        match v.split_once(":=") {
            Some((logger, level)) => {
                let ok = !logger.is_empty()
                    && logger
                        .split("::")
                        .all(|t| valid_token(t) || t.split('.').all(valid_token));
                if !ok {
                    return Err(err("the logger name is not a valid name"));
                }
                let l = LogSeverity::parse(level).ok_or_else(|| err(bad_level))?;
                self.logger_levels.push((logger.to_string(), l));
            }
            None => self.log_level = Some(LogSeverity::parse(v).ok_or_else(|| err(bad_level))?),
        }
        Ok(())
    }

    /// True when no ROS argument was given.
    pub fn is_empty(&self) -> bool {
        *self == RosArgs::default()
    }

    /// A `tracing_subscriber::EnvFilter` directive string for `--log-level`, if
    /// given (it replaces `RUST_LOG`): the level (default info when only loggers
    /// are named), the DDS stack (`rustdds`, ROS's "external libraries") kept at
    /// error unless named, then each `logger:=level` (`a.b` = target `a::b`).
    pub fn log_filter(&self) -> Option<String> {
        if self.log_level.is_none() && self.logger_levels.is_empty() {
            return None;
        }
        let level = self.log_level.unwrap_or(LogSeverity::Info);
        let mut parts = vec![level.tracing_level().to_string()];
        if !self
            .logger_levels
            .iter()
            .any(|(t, _)| t.starts_with("rustdds"))
        {
            parts.push("rustdds=error".into());
        }
        parts.extend(
            self.logger_levels
                .iter()
                .map(|(t, l)| format!("{}={}", t.replace('.', "::"), l.tracing_level())),
        );
        Some(parts.join(","))
    }

    fn applies(rule: &Remap, default_node: &str) -> bool {
        rule.node.as_deref().is_none_or(|n| n == default_node)
    }

    /// The node's namespace and name after `__ns` / `__node` rules (the last
    /// matching rule wins; a `node:` prefix matches the default node name).
    pub fn node_name(&self, default_ns: &str, default_node: &str) -> (String, String) {
        let mut ns = default_ns.to_string();
        let mut node = default_node.to_string();
        for r in self
            .remaps
            .iter()
            .filter(|r| Self::applies(r, default_node))
        {
            match &r.kind {
                RemapKind::Namespace(n) => ns = n.clone(),
                RemapKind::NodeName(n) => node = n.clone(),
                RemapKind::Name { .. } => {}
            }
        }
        (ns, node)
    }

    /// The fully qualified node name after remapping: `/lauv_1/imc_bridge`.
    pub fn node_fqn(&self, default_ns: &str, default_node: &str) -> String {
        let (ns, node) = self.node_name(default_ns, default_node);
        join(&ns, &node)
    }

    /// Resolves a topic or service name of the node `default_node` (with the
    /// final namespace `ns` and final name `node`): expands it to an absolute
    /// name, then applies the first matching `from:=to` rule (`from` expanded the
    /// same way), as ROS does. Invalid names are returned expanded, unremapped.
    pub fn resolve_name(&self, default_node: &str, ns: &str, node: &str, name: &str) -> String {
        let expanded = expand(ns, node, name);
        for r in self
            .remaps
            .iter()
            .filter(|r| Self::applies(r, default_node))
        {
            if let RemapKind::Name { from, to } = &r.kind
                && expand(ns, node, from) == expanded
            {
                return expand(ns, node, to);
            }
        }
        expanded
    }

    /// True when some `from:=to` rule is given.
    pub fn has_name_remaps(&self) -> bool {
        self.remaps
            .iter()
            .any(|r| matches!(r.kind, RemapKind::Name { .. }))
    }

    /// The parameters for the node `node_fqn`, in precedence order (apply them
    /// one after another): every `--params-file` entry whose node key matches,
    /// then every `-p`. `read` reads a file's text.
    pub fn parameters(
        &self,
        node_fqn: &str,
        read: impl Fn(&Path) -> std::io::Result<String>,
    ) -> Result<Vec<ParamAssign>, RosArgsError> {
        let mut out = Vec::new();
        for path in &self.params_files {
            let shown = path.display().to_string();
            let text = read(path).map_err(|e| RosArgsError::ParamsFile {
                path: shown.clone(),
                reason: e.to_string(),
            })?;
            out.extend(params_file(&text, node_fqn).map_err(|reason| {
                RosArgsError::ParamsFile {
                    path: shown.clone(),
                    reason,
                }
            })?);
        }
        out.extend(self.params.iter().cloned());
        Ok(out)
    }
}

fn join(ns: &str, node: &str) -> String {
    if ns == "/" {
        format!("/{node}")
    } else {
        format!("{ns}/{node}")
    }
}

/// Expands a name to an absolute one: `~` is the node's own name, a relative
/// name is under the namespace.
fn expand(ns: &str, node: &str, name: &str) -> String {
    if name == "~" {
        join(ns, node)
    } else if let Some(rest) = name.strip_prefix("~/") {
        format!("{}/{rest}", join(ns, node))
    } else if name.starts_with('/') {
        name.to_string()
    } else if ns == "/" {
        format!("/{name}")
    } else {
        format!("{ns}/{name}")
    }
}

/// Does the node key of a parameter file (`/a/b`, `b` = `/b`, with `*` for one
/// token and `**` for any number of them) match the fully qualified node name?
///
/// Dynamic programming over (key token, name token): O(key tokens x name
/// tokens), so a file with a long key of many `**` cannot stall the start-up
/// (backtracking over each `**` would be exponential in the key length).
pub fn node_key_matches(key: &str, node_fqn: &str) -> bool {
    let key = key.strip_prefix('/').unwrap_or(key);
    let fqn = node_fqn.strip_prefix('/').unwrap_or(node_fqn);
    let n: Vec<&str> = fqn.split('/').collect();
    // reach[j]: the key tokens seen so far match the first j name tokens.
    let mut reach = vec![false; n.len() + 1];
    reach[0] = true;
    for t in key.split('/') {
        let mut next = vec![false; n.len() + 1];
        if t == "**" {
            // Any number of tokens: reachable from any shorter reachable prefix.
            let mut any = false;
            for (j, r) in reach.iter().enumerate() {
                any |= *r;
                next[j] = any;
            }
        } else {
            for (j, token) in n.iter().enumerate() {
                next[j + 1] = reach[j] && (t == "*" || t == *token);
            }
        }
        if !next.contains(&true) {
            return false;
        }
        reach = next;
    }
    reach[n.len()]
}

/// The parameters a ROS parameter file gives the node `node_fqn`, entries in file
/// order. Format: `node_key: { ros__parameters: { name: value, group: { name:
/// value } } }`; nested maps give dotted names.
pub fn params_file(text: &str, node_fqn: &str) -> Result<Vec<ParamAssign>, String> {
    use serde_yaml::Value as Y;
    let doc: Y = serde_yaml::from_str(text).map_err(|e| e.to_string())?;
    let Y::Mapping(nodes) = doc else {
        return Err("expected a map of node names".into());
    };
    let mut out = Vec::new();
    for (key, body) in &nodes {
        let Y::String(key) = key else {
            return Err(format!("node key {key:?} is not a string"));
        };
        let key_ok = key
            .trim_start_matches('/')
            .split('/')
            .all(|t| t == "*" || t == "**" || valid_token(t));
        if !key_ok {
            return Err(format!("{key:?} is not a node name (wildcards: *, **)"));
        }
        let Some(Y::Mapping(body)) = Some(body) else {
            return Err(format!("{key}: expected `ros__parameters:`"));
        };
        let mut params = None;
        for (k, v) in body {
            match k.as_str() {
                Some("ros__parameters") => params = Some(v),
                other => {
                    return Err(format!(
                        "{key}: unexpected key {other:?} (only ros__parameters)"
                    ));
                }
            }
        }
        let Some(params) = params else {
            return Err(format!("{key}: expected `ros__parameters:`"));
        };
        let mut found = Vec::new();
        flatten("", params, &mut found).map_err(|e| format!("{key}: {e}"))?;
        if node_key_matches(key, node_fqn) {
            out.extend(found);
        }
    }
    Ok(out)
}

fn flatten(prefix: &str, v: &serde_yaml::Value, out: &mut Vec<ParamAssign>) -> Result<(), String> {
    let serde_yaml::Value::Mapping(map) = v else {
        return Err("ros__parameters must be a map".into());
    };
    for (k, v) in map {
        let Some(k) = k.as_str() else {
            return Err(format!("parameter name {k:?} is not a string"));
        };
        let name = if prefix.is_empty() {
            k.to_string()
        } else {
            format!("{prefix}.{k}")
        };
        if !valid_param_name(&name) {
            return Err(format!("{name:?} is not a parameter name"));
        }
        if v.is_mapping() {
            flatten(&name, v, out)?;
        } else {
            let value = yaml_value(v).map_err(|e| format!("{name}: {e}"))?;
            out.push(ParamAssign { name, value });
        }
    }
    Ok(())
}

/// The last value given to each name (what [`RosArgs::parameters`] amounts to),
/// names in first-seen order.
pub fn last_wins(params: Vec<ParamAssign>) -> Vec<ParamAssign> {
    let mut out: Vec<ParamAssign> = Vec::new();
    for p in params {
        match out.iter_mut().find(|q| q.name == p.name) {
            Some(q) => q.value = p.value,
            None => out.push(p),
        }
    }
    out
}

/// A parameter value as command-line flag values (`--name=VALUE`): a scalar
/// as written, a list one value per element (the flag repeated). Empty for a
/// `false` boolean (a switch that is off is simply not given).
pub fn flag_texts(v: &ParameterValue) -> Vec<String> {
    fn each<T: ToString>(xs: &[T]) -> Vec<String> {
        xs.iter().map(T::to_string).collect()
    }
    match v {
        ParameterValue::Boolean(true) => vec![String::new()],
        ParameterValue::Boolean(false) | ParameterValue::NotSet => vec![],
        ParameterValue::Integer(i) => vec![i.to_string()],
        ParameterValue::Double(d) => vec![d.to_string()],
        ParameterValue::String(s) => vec![s.clone()],
        ParameterValue::ByteArray(b) => each(b),
        ParameterValue::BooleanArray(b) => each(b),
        ParameterValue::IntegerArray(b) => each(b),
        ParameterValue::DoubleArray(b) => each(b),
        ParameterValue::StringArray(b) => each(b),
    }
}

/// Turns parameters into the executable's own long flags and appends them to
/// `own` (`imc_id` -> `--imc-id=VALUE`, a `true` switch -> `--raw`, a list -> the
/// flag once per element). `flags`
/// lists the long flags (without `--`) and whether each is a switch (takes no
/// value). Parameters that are no flag are returned for the caller to apply
/// (or to reject). A switch parameter must be a boolean.
pub fn append_flags(
    own: &mut Vec<OsString>,
    params: Vec<ParamAssign>,
    flags: &[(String, bool)],
) -> Result<Vec<ParamAssign>, RosArgsError> {
    let mut rest = Vec::new();
    for p in last_wins(params) {
        let flag = p.name.replace('_', "-");
        match flags.iter().find(|(f, _)| *f == flag) {
            Some((_, switch)) => {
                if *switch && !matches!(p.value, ParameterValue::Boolean(_)) {
                    return Err(RosArgsError::Param {
                        rule: p.name,
                        reason: "expected true or false".into(),
                    });
                }
                for t in flag_texts(&p.value) {
                    if *switch {
                        own.push(format!("--{flag}").into());
                    } else {
                        own.push(format!("--{flag}={t}").into());
                    }
                }
            }
            None => rest.push(p),
        }
    }
    Ok(rest)
}

/// The long flags of a clap command: `(name, is_switch)`, for [`append_flags`].
pub fn clap_flags(cmd: &clap::Command) -> Vec<(String, bool)> {
    cmd.get_arguments()
        .filter_map(|a| {
            let long = a.get_long()?;
            let switch = !a.get_action().takes_values();
            Some((long.to_string(), switch))
        })
        .filter(|(l, _)| l != "help" && l != "version")
        .collect()
}

/// The value of `--flag VALUE` or `--flag=VALUE` among `own` (the last one), to
/// learn a node's namespace before clap parses the line.
pub fn flag_value(own: &[OsString], flag: &str) -> Option<String> {
    let long = format!("--{flag}");
    let eq = format!("--{flag}=");
    let mut found = None;
    let mut it = own.iter().skip(1);
    while let Some(a) = it.next() {
        let a = a.to_str()?;
        if a == "--" {
            break;
        }
        if a == long {
            found = it.next().and_then(|v| v.to_str()).map(str::to_string);
        } else if let Some(v) = a.strip_prefix(&eq) {
            found = Some(v.to_string());
        }
    }
    found
}

/// Overlays dotted parameters onto a serialisable configuration: `a.b := v`
/// sets `a: { b: v }`. The caller deserialises the result back (with
/// `deny_unknown_fields`, so an unknown name is an error naming it).
pub fn overlay(
    mut config: serde_yaml::Value,
    params: &[ParamAssign],
) -> Result<serde_yaml::Value, RosArgsError> {
    use serde_yaml::Value as Y;
    for p in params {
        let err = |reason: &str| RosArgsError::Param {
            rule: p.name.clone(),
            reason: reason.to_string(),
        };
        let mut node = &mut config;
        let parts: Vec<&str> = p.name.split('.').collect();
        for (i, part) in parts.iter().enumerate() {
            if node.is_null() {
                *node = Y::Mapping(Default::default());
            }
            let Y::Mapping(map) = node else {
                return Err(err("a parent of this name is not a group"));
            };
            let key = Y::String((*part).to_string());
            if i + 1 == parts.len() {
                map.insert(key, to_yaml(&p.value));
                break;
            }
            node = map.entry(key).or_insert(Y::Null);
        }
    }
    Ok(config)
}

fn to_yaml(v: &ParameterValue) -> serde_yaml::Value {
    use serde_yaml::Value as Y;
    let seq = |v: Vec<Y>| Y::Sequence(v);
    match v {
        ParameterValue::NotSet => Y::Null,
        ParameterValue::Boolean(b) => Y::Bool(*b),
        ParameterValue::Integer(i) => Y::Number((*i).into()),
        ParameterValue::Double(d) => Y::Number((*d).into()),
        ParameterValue::String(s) => Y::String(s.clone()),
        ParameterValue::ByteArray(b) => seq(b.iter().map(|x| Y::Number((*x).into())).collect()),
        ParameterValue::BooleanArray(b) => seq(b.iter().map(|x| Y::Bool(*x)).collect()),
        ParameterValue::IntegerArray(b) => seq(b.iter().map(|x| Y::Number((*x).into())).collect()),
        ParameterValue::DoubleArray(b) => seq(b.iter().map(|x| Y::Number((*x).into())).collect()),
        ParameterValue::StringArray(b) => seq(b.iter().map(|x| Y::String(x.clone())).collect()),
    }
}

/// An executable's command line after its `--ros-args` hook: the arguments for
/// clap (ROS parameters that are flags of the executable appended as
/// `--flag=value`), the final node name, and the parameters that are no flag.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeArgs {
    /// The executable's own arguments, for clap's `parse_from`.
    pub argv: Vec<OsString>,
    /// The ROS arguments as given.
    pub ros: RosArgs,
    /// The node's namespace after `__ns`.
    pub namespace: String,
    /// The node's name after `__node`.
    pub node: String,
    /// Parameters that are no flag of the executable (last value of each name),
    /// for the executable to apply to its configuration or reject.
    pub extra: Vec<ParamAssign>,
}

impl NodeArgs {
    /// The hook: splits `argv`, resolves the node name from `default_ns` (given
    /// the own arguments, e.g. from `--name`) and `default_node`, collects the
    /// node's parameters (files read with `read`) and turns those named like a
    /// long flag of `cmd` into that flag. A flag given both ways is an error.
    pub fn resolve<I>(
        argv: I,
        cmd: &clap::Command,
        default_ns: impl FnOnce(&[OsString]) -> String,
        default_node: &str,
        read: impl Fn(&Path) -> std::io::Result<String>,
    ) -> Result<NodeArgs, RosArgsError>
    where
        I: IntoIterator<Item = OsString>,
    {
        let (mut own, ros) = split(argv)?;
        let (namespace, node) = ros.node_name(&default_ns(&own), default_node);
        let params = ros.parameters(&join(&namespace, &node), read)?;
        let flags = clap_flags(cmd);
        for p in &params {
            let flag = p.name.replace('_', "-");
            let given = own.iter().skip(1).any(|a| {
                a.to_str().is_some_and(|a| {
                    a == format!("--{flag}") || a.starts_with(&format!("--{flag}="))
                })
            });
            if given && flags.iter().any(|(f, _)| *f == flag) {
                return Err(RosArgsError::Param {
                    rule: p.name.clone(),
                    reason: format!("given both as a ROS parameter and as --{flag}"),
                });
            }
        }
        let extra = append_flags(&mut own, params, &flags)?;
        Ok(NodeArgs {
            argv: own,
            ros,
            namespace,
            node,
            extra,
        })
    }

    /// [`NodeArgs::resolve`] on this process's command line, files read from disk.
    pub fn from_env(
        cmd: &clap::Command,
        default_ns: impl FnOnce(&[OsString]) -> String,
        default_node: &str,
    ) -> Result<NodeArgs, RosArgsError> {
        NodeArgs::resolve(
            std::env::args_os(),
            cmd,
            default_ns,
            default_node,
            |p: &Path| std::fs::read_to_string(p),
        )
    }

    /// Refuses what an executable with a fixed node name and fixed topic names
    /// cannot honour: `__ns` / `__node` changing the name, topic remaps, and
    /// parameters that are no flag. `why` says why the name is fixed.
    pub fn require_plain(&self, ns: &str, node: &str, why: &str) -> Result<(), RosArgsError> {
        self.require_fixed_name(ns, node, why)?;
        self.require_no_topic_remaps()
    }

    /// Refuses `__ns` / `__node` changing the node's name and parameters that
    /// are no flag; topic remaps are allowed (see [`crate::ros::remap`]).
    pub fn require_fixed_name(&self, ns: &str, node: &str, why: &str) -> Result<(), RosArgsError> {
        if self.namespace != ns || self.node != node {
            return Err(RosArgsError::Remap {
                rule: format!(
                    "{} -> {}",
                    join(ns, node),
                    join(&self.namespace, &self.node)
                ),
                reason: format!("this node's name is fixed: {why}"),
            });
        }
        match self.extra.first() {
            Some(p) => Err(RosArgsError::Param {
                rule: p.name.clone(),
                reason: format!("not a parameter of {} (see --help)", join(ns, node)),
            }),
            None => Ok(()),
        }
    }

    /// Refuses topic remaps (`-r from:=to`), which this executable does not apply.
    pub fn require_no_topic_remaps(&self) -> Result<(), RosArgsError> {
        let rule = self.ros.remaps.iter().find_map(|r| match &r.kind {
            RemapKind::Name { from, to } => Some(format!("{from}:={to}")),
            _ => None,
        });
        match rule {
            Some(rule) => Err(RosArgsError::Remap {
                rule,
                reason: "topic remapping is not supported by this executable".into(),
            }),
            None => Ok(()),
        }
    }
}

/// The whole hook of an executable whose node name is fixed (`ns`/`node`;
/// `why` says why): parameters may only set its flags, topic and service remaps
/// (`-r from:=to`) are installed for its nodes ([`crate::ros::remap`]). Returns
/// its parsed arguments (clap exits on its own errors) and the ROS arguments.
pub fn parse_fixed<C: clap::Parser>(
    ns: &str,
    node: &str,
    why: &str,
) -> Result<(C, RosArgs), RosArgsError> {
    let args = NodeArgs::from_env(&C::command(), |_| ns.to_string(), node)?;
    args.require_fixed_name(ns, node, why)?;
    install_remaps(&args.ros)?;
    Ok((C::parse_from(args.argv), args.ros))
}

/// Installs the process's `-r from:=to` rules (once per process).
pub fn install_remaps(ros: &RosArgs) -> Result<(), RosArgsError> {
    crate::ros::remap::install(ros).map_err(|reason| RosArgsError::Remap {
        rule: "-r".into(),
        reason,
    })
}

#[cfg(test)]
mod tests;
