//! The audit trail: one JSON line per command a bridge receives (format in
//! `docs/ros-interface.md`, "Audit trail").
//!
//! A command is recorded once, when the bridge is done with it: rejected (and why),
//! dropped (a stale replay), or forwarded with its outcome. The line is appended to the
//! journal file (if configured) and published on `/<v>/imc/audit` (`std_msgs/String`), so
//! a bag of the team keeps it.

use std::collections::HashMap;
use std::io::Write;
use std::path::Path;

use serde::Serialize;

use super::requests::{Client, Source, participant_of};

/// What the bridge did with a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Disposition {
    /// Sent to the vehicle; see `outcome`.
    Forwarded,
    /// Refused before anything was sent (invalid, over a limit, duplicate id, link down).
    Rejected,
    /// Dropped without a reply (a replay of the coordinator's DDS history).
    Dropped,
}

/// How a forwarded command ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ForwardOutcome {
    /// The vehicle replied SUCCESS (Abort: handed to the link, it has no reply).
    Success,
    /// The vehicle replied FAILURE.
    Failure,
    /// No final reply in time.
    Timeout,
    /// The link failed while it was in flight.
    Link,
}

/// One audit line.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AuditRecord {
    /// When the bridge was done with the command, s since the Unix epoch (its clock).
    pub time: f64,
    /// When the command arrived, s since the Unix epoch.
    pub received: f64,
    /// The vehicle (ROS name).
    pub vehicle: String,
    /// Interface it came in on.
    pub source: Source,
    /// DDS writer GUID of the sender (32 hex digits; empty: the bridge itself).
    pub client_guid: String,
    /// DDS participant of the sender (GUID prefix, 24 hex digits).
    pub participant: String,
    /// Fully qualified names of the ROS nodes of that participant, from the ROS graph
    /// (`ros_discovery_info`); empty if not (yet) known.
    pub nodes: Vec<String>,
    /// The sender's `client` name (topic requests).
    pub client: String,
    /// The sender's own request id (topic requests).
    pub client_request_id: Option<u16>,
    /// The IMC request id the bridge used (forwarded PlanControl).
    pub imc_request_id: Option<u16>,
    /// `START`, `STOP`, `LOAD`, `GET` (PlanControl) or `ABORT`.
    pub op: String,
    /// The request's plan id.
    pub plan_id: String,
    /// What the bridge did.
    pub action: Disposition,
    /// Why it was rejected or dropped (empty when forwarded).
    pub reason: String,
    /// How a forwarded command ended.
    pub outcome: Option<ForwardOutcome>,
    /// The vehicle's reply text (forwarded) .
    pub info: String,
}

impl AuditRecord {
    /// The record of a command of `client` to `vehicle` that arrived at `received` (s since
    /// the epoch), as rejected until the caller says how it ended; `nodes` are the ROS
    /// nodes of the sender's participant (from the [`Graph`]).
    pub fn arrived(
        vehicle: &str,
        client: &Client,
        nodes: Vec<String>,
        op: String,
        plan_id: &str,
        received: f64,
    ) -> AuditRecord {
        AuditRecord {
            time: received,
            received,
            vehicle: vehicle.to_string(),
            source: client.source,
            client_guid: client.guid.clone(),
            participant: participant_of(&client.guid),
            nodes,
            client: client.name.clone(),
            client_request_id: client.own_request_id,
            imc_request_id: None,
            op,
            plan_id: plan_id.to_string(),
            action: Disposition::Rejected,
            reason: String::new(),
            outcome: None,
            info: String::new(),
        }
    }

    /// The JSON line (no newline).
    pub fn to_line(&self) -> String {
        // Plain data: serialisation cannot fail; keep a line anyway if it ever does.
        serde_json::to_string(self).unwrap_or_else(|e| format!("{{\"error\":\"{e}\"}}"))
    }
}

/// The IMC name of a PlanControl op.
pub fn op_name(op: u8) -> String {
    match op {
        0 => "START".into(),
        1 => "STOP".into(),
        2 => "LOAD".into(),
        3 => "GET".into(),
        n => format!("op {n}"),
    }
}

/// Most participants whose node names are kept.
pub const MAX_PARTICIPANTS: usize = 1024;

/// Participant (GUID prefix hex) -> its ROS nodes, from `ros_discovery_info`.
#[derive(Debug, Default, Clone)]
pub struct Graph {
    nodes: HashMap<String, Vec<String>>,
}

impl Graph {
    /// A participant announced its nodes (an empty list: it has none now).
    pub fn update(&mut self, participant: String, nodes: Vec<String>) {
        if self.nodes.len() >= MAX_PARTICIPANTS && !self.nodes.contains_key(&participant) {
            return;
        }
        if nodes.is_empty() {
            self.nodes.remove(&participant);
        } else {
            self.nodes.insert(participant, nodes);
        }
    }

    /// The nodes of `participant`, if known.
    pub fn nodes(&self, participant: &str) -> Vec<String> {
        self.nodes.get(participant).cloned().unwrap_or_default()
    }
}

/// The journal file (JSON Lines, appended).
#[derive(Debug)]
pub struct AuditJournal {
    file: Option<std::fs::File>,
}

impl AuditJournal {
    /// Opens (creates) `path` for appending; `None`: no file.
    pub fn open(path: Option<&Path>) -> std::io::Result<AuditJournal> {
        let file = match path {
            Some(p) => Some(
                std::fs::OpenOptions::new()
                    .create(true)
                    .append(true)
                    .open(p)?,
            ),
            None => None,
        };
        Ok(AuditJournal { file })
    }

    /// Appends one line (written through at once: an audit must survive a crash).
    pub fn append(&mut self, line: &str) -> std::io::Result<()> {
        if let Some(f) = self.file.as_mut() {
            f.write_all(format!("{line}\n").as_bytes())?;
            f.flush()?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn record() -> AuditRecord {
        AuditRecord {
            time: 1_765_500_001.25,
            received: 1_765_500_001.0,
            vehicle: "lauv_1".into(),
            source: Source::Topic,
            client_guid: "01".repeat(16),
            participant: "01".repeat(12),
            nodes: vec!["/formation/formation_coordinator".into()],
            client: "formation_coordinator".into(),
            client_request_id: Some(3),
            imc_request_id: Some(17),
            op: op_name(0),
            plan_id: "formation_lauv_1".into(),
            action: Disposition::Forwarded,
            reason: String::new(),
            outcome: Some(ForwardOutcome::Success),
            info: "plan started".into(),
        }
    }

    #[test]
    fn a_record_starts_as_the_clients_rejected_command() {
        let client = Client {
            source: Source::Topic,
            guid: "01".repeat(16),
            name: "formation_coordinator".into(),
            own_request_id: Some(3),
        };
        let nodes = vec!["/formation/formation_coordinator".to_string()];
        let r = AuditRecord::arrived(
            "lauv_1",
            &client,
            nodes,
            op_name(0),
            "formation_lauv_1",
            1_765_500_001.0,
        );
        let expected = AuditRecord {
            time: 1_765_500_001.0,
            imc_request_id: None,
            action: Disposition::Rejected,
            outcome: None,
            info: String::new(),
            ..record()
        };
        assert_eq!(r, expected);
    }

    #[test]
    fn a_line_has_every_documented_field() {
        let v: serde_json::Value = serde_json::from_str(&record().to_line()).unwrap();
        for k in [
            "time",
            "received",
            "vehicle",
            "source",
            "client_guid",
            "participant",
            "nodes",
            "client",
            "client_request_id",
            "imc_request_id",
            "op",
            "plan_id",
            "action",
            "reason",
            "outcome",
            "info",
        ] {
            assert!(v.get(k).is_some(), "{k}");
        }
        assert_eq!(v["source"], "topic");
        assert_eq!(v["action"], "forwarded");
        assert_eq!(v["outcome"], "success");
        assert_eq!(v["op"], "START");
        assert_eq!(v.as_object().unwrap().len(), 16);
    }

    #[test]
    fn the_journal_appends_lines() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("audit.jsonl");
        std::fs::write(&path, "{\"earlier\":1}\n").unwrap();
        let mut j = AuditJournal::open(Some(&path)).unwrap();
        j.append(&record().to_line()).unwrap();
        let mut r = record();
        r.action = Disposition::Rejected;
        r.reason = "speed over the limit".into();
        r.outcome = None;
        j.append(&r.to_line()).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3);
        let last: serde_json::Value = serde_json::from_str(lines[2]).unwrap();
        assert_eq!(last["action"], "rejected");
        assert!(last["outcome"].is_null());
        // No file configured: nothing to write, no error.
        AuditJournal::open(None).unwrap().append("x").unwrap();
    }

    #[test]
    fn graph_names_participants_and_is_bounded() {
        let mut g = Graph::default();
        g.update("aa".into(), vec!["/lauv_1/operator".into()]);
        assert_eq!(g.nodes("aa"), vec!["/lauv_1/operator".to_string()]);
        assert!(g.nodes("bb").is_empty());
        g.update("aa".into(), vec![]);
        assert!(g.nodes("aa").is_empty());
        for i in 0..(MAX_PARTICIPANTS + 5) {
            g.update(format!("p{i}"), vec!["/n".into()]);
        }
        assert_eq!(g.nodes.len(), MAX_PARTICIPANTS);
    }
}
