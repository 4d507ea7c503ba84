//! A registry of ros2msg definitions and the schema text rosbag2 stores for a
//! type: its own definition, then each dependency (transitively, once) after
//! a separator line and `MSG: pkg/Type`.

use std::collections::BTreeMap;

use super::BagError;
use super::msgdef::{DEPENDENCY_SEPARATOR, MAX_NESTING, dependencies, full_type_name};
use super::{own_defs, std_defs};

/// Message definitions by full type name (`pkg/msg/Type`).
#[derive(Debug, Clone, Default)]
pub struct SchemaRegistry {
    definitions: BTreeMap<String, String>,
}

impl SchemaRegistry {
    /// An empty registry.
    pub fn empty() -> SchemaRegistry {
        SchemaRegistry::default()
    }

    /// The standard types the project publishes and every `imc_ros_msgs` type.
    pub fn with_known_types() -> SchemaRegistry {
        let mut registry = SchemaRegistry::empty();
        for (name, text) in std_defs::STANDARD_TYPES.iter().chain(own_defs::OWN_TYPES) {
            registry
                .definitions
                .insert((*name).to_string(), (*text).to_string());
        }
        registry
    }

    /// Adds (or replaces) the `.msg` text of `type_name` (`pkg/Type` or
    /// `pkg/msg/Type`).
    pub fn register(&mut self, type_name: &str, msg_text: &str) -> Result<(), BagError> {
        let full = full_type_name(type_name)?;
        // Parse now so a bad definition is reported where it is added.
        dependencies(&full, msg_text)?;
        self.definitions.insert(full, msg_text.to_string());
        Ok(())
    }

    /// Whether `type_name` is known.
    pub fn contains(&self, type_name: &str) -> bool {
        full_type_name(type_name).is_ok_and(|full| self.definitions.contains_key(&full))
    }

    /// Full names of every known type.
    pub fn type_names(&self) -> impl Iterator<Item = &str> {
        self.definitions.keys().map(String::as_str)
    }

    /// The schema text of `type_name` as rosbag2 writes it into an MCAP
    /// schema record (encoding `ros2msg`).
    pub fn schema_text(&self, type_name: &str) -> Result<String, BagError> {
        let root = full_type_name(type_name)?;
        let mut order: Vec<String> = Vec::new();
        self.collect(&root, 0, &mut order)?;
        let mut text = String::new();
        for (index, name) in order.iter().enumerate() {
            let body = self
                .definitions
                .get(name)
                .ok_or_else(|| BagError::UnknownType(name.clone()))?;
            if index > 0 {
                text.push_str(DEPENDENCY_SEPARATOR);
                text.push('\n');
                text.push_str("MSG: ");
                text.push_str(&short_name(name));
                text.push('\n');
            }
            text.push_str(body);
            if !body.ends_with('\n') {
                text.push('\n');
            }
        }
        Ok(text)
    }

    /// Depth-first, each type once, the root first.
    fn collect(&self, name: &str, depth: usize, order: &mut Vec<String>) -> Result<(), BagError> {
        if depth > MAX_NESTING {
            return Err(BagError::TooDeep(name.to_string()));
        }
        if order.iter().any(|n| n == name) {
            return Ok(());
        }
        let body = self
            .definitions
            .get(name)
            .ok_or_else(|| BagError::UnknownType(name.to_string()))?;
        order.push(name.to_string());
        for dep in dependencies(name, body)? {
            self.collect(&dep, depth + 1, order)?;
        }
        Ok(())
    }
}

/// `pkg/msg/Type` -> `pkg/Type`, the form of rosbag2's `MSG:` lines.
fn short_name(full: &str) -> String {
    full.replacen("/msg/", "/", 1)
}

impl SchemaRegistry {
    /// The `.msg` text registered for `type_name` (its own, without
    /// dependencies).
    pub fn definition(&self, type_name: &str) -> Option<&str> {
        let full = full_type_name(type_name).ok()?;
        self.definitions.get(&full).map(String::as_str)
    }
}
