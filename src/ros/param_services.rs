//! The six `rcl_interfaces` parameter services of a node (list, get, get types,
//! describe, set, set atomically), answered from a [`ParamTable`], and the
//! node's `/parameter_events`. A set that the table accepts is handed to the
//! node's `apply` hook (which makes it take effect) before it is stored; a
//! refused one changes nothing and its reason goes back to the caller. Every
//! accepted change is announced on `/parameter_events` (rclcpp's QoS), and the
//! declared parameters are announced as new when the services start.

use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;

use ros2_client::parameters::raw;
use ros2_client::rcl_interfaces as rcl;
use ros2_client::{
    Message, MessageTypeName, Name, Node, ParameterValue, Publisher, QosProfile, ROSTime,
    ServiceMapping, ServiceTypeName,
};
use tokio::task::JoinHandle;

use crate::ros::params::ParamTable;
use crate::ros::qos;

/// Makes accepted parameter values take effect, all of them or none:
/// `Err(reason)` refuses the whole batch and must leave the node unchanged.
/// `set_parameters` hands it one value at a time, `set_parameters_atomically`
/// the whole request.
pub type ApplyHook = Arc<dyn Fn(&[(String, ParameterValue)]) -> Result<(), String> + Send + Sync>;

fn lock(t: &Mutex<ParamTable>) -> std::sync::MutexGuard<'_, ParamTable> {
    // Values only: a panic elsewhere cannot leave the table half-written.
    t.lock().unwrap_or_else(PoisonError::into_inner)
}

/// `/parameter_events` with the QoS rclcpp gives it (`rmw_qos_profile_parameter_events`:
/// Reliable, Volatile, KeepLast(1000)).
pub fn events_qos() -> QosProfile {
    qos::commands().history(ros2_client::qos::History::KeepLast { depth: 1000 })
}

/// The `ParameterEvent` announcing `table`'s parameters as new (a node's start).
pub fn started_event(table: &ParamTable, node_fqn: &str, stamp: ROSTime) -> raw::ParameterEvent {
    let names = table.names();
    let new_parameters = names
        .iter()
        .zip(table.get(&names))
        .map(|(name, value)| raw::Parameter {
            name: name.clone(),
            value,
        })
        .collect();
    raw::ParameterEvent {
        stamp: stamp.into(),
        node: node_fqn.to_string(),
        new_parameters,
        changed_parameters: vec![],
        deleted_parameters: vec![],
    }
}

/// The `ParameterEvent` of accepted changes (values as stored).
pub fn changed_event(
    changes: &[(String, ParameterValue)],
    node_fqn: &str,
    stamp: ROSTime,
) -> raw::ParameterEvent {
    raw::ParameterEvent {
        stamp: stamp.into(),
        node: node_fqn.to_string(),
        new_parameters: vec![],
        changed_parameters: changes
            .iter()
            .map(|(name, v)| raw::Parameter {
                name: name.clone(),
                value: v.clone().into(),
            })
            .collect(),
        deleted_parameters: vec![],
    }
}

/// Where accepted changes are announced.
struct Events {
    publisher: Publisher<raw::ParameterEvent>,
    node: String,
}

impl Events {
    fn publish(&self, event: raw::ParameterEvent) {
        if let Err(e) = self.publisher.publish(event) {
            tracing::warn!("{}: /parameter_events: {e:?}", self.node);
        }
    }
}

/// The stamp of an event: the wall clock (rclcpp stamps with the node's clock,
/// which is the wall clock without `use_sim_time`).
fn wall_clock() -> ROSTime {
    let since = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH);
    ROSTime::from_nanos(since.map_or(0, |d| i64::try_from(d.as_nanos()).unwrap_or(i64::MAX)))
}

fn refused(reason: String) -> raw::SetParametersResult {
    raw::SetParametersResult {
        successful: false,
        reason,
    }
}

/// Checks every parameter, applies them all through `apply` (all or none) and
/// stores them; any refusal changes nothing and names its reason. An empty
/// request succeeds and announces nothing.
fn set_all(
    table: &Mutex<ParamTable>,
    apply: &ApplyHook,
    events: Option<&Events>,
    ps: Vec<raw::Parameter>,
) -> raw::SetParametersResult {
    let mut t = lock(table);
    let mut checked = Vec::new();
    for p in ps {
        match t.check(&p.name, &ParameterValue::from(p.value)) {
            Ok(v) => checked.push((p.name, v)),
            Err(reason) => return refused(reason),
        }
    }
    if checked.is_empty() {
        return raw::SetParametersResult {
            successful: true,
            reason: String::new(),
        };
    }
    // The table is locked from the check to the store: no other set interleaves.
    if let Err(reason) = apply(&checked) {
        return refused(reason);
    }
    for (name, v) in &checked {
        t.store(name, v.clone());
    }
    if let Some(e) = events {
        e.publish(changed_event(&checked, &e.node, wall_clock()));
    }
    raw::SetParametersResult {
        successful: true,
        reason: String::new(),
    }
}

fn spawn_server<Req, Resp>(
    node: &mut Node,
    fqn: &str,
    service: &str,
    type_name: &str,
    answer: impl Fn(Req) -> Resp + Send + Sync + 'static,
) -> Result<JoinHandle<()>, String>
where
    Req: Message + Clone + Send + Sync + 'static,
    Resp: Message + Send + Sync + 'static,
{
    let name = Name::new(fqn, service).map_err(|e| format!("{fqn}/{service}: {e:?}"))?;
    let server = node
        .create_server::<Req, Resp>(
            ServiceMapping::Enhanced,
            &name,
            &ServiceTypeName::new("rcl_interfaces", type_name),
            qos::service(),
            qos::service(),
        )
        .map_err(|e| format!("{fqn}/{service}: {e:?}"))?;
    let what = format!("{fqn}/{service}");
    Ok(tokio::spawn(async move {
        loop {
            match server.async_receive_request().await {
                Ok((id, req)) => {
                    if let Err(e) = server.async_send_response(id, answer(req)).await {
                        tracing::warn!("{what}: response: {e:?}");
                    }
                }
                Err(e) => {
                    tracing::warn!("{what}: request: {e:?}");
                    tokio::time::sleep(Duration::from_millis(100)).await;
                }
            }
        }
    }))
}

fn events_publisher(node: &mut Node, fqn: &str) -> Result<Events, String> {
    let err = |e: &dyn std::fmt::Debug| format!("{fqn}: /parameter_events: {e:?}");
    let name = Name::new("/", "parameter_events").map_err(|e| err(&e))?;
    let topic = node
        .create_topic(
            &name,
            MessageTypeName::new("rcl_interfaces", "ParameterEvent"),
            &events_qos(),
        )
        .map_err(|e| err(&e))?;
    let publisher = node
        .create_publisher(&topic, Some(events_qos()))
        .map_err(|e| err(&e))?;
    Ok(Events {
        publisher,
        node: fqn.to_string(),
    })
}

/// Creates the parameter services of `node` (created with
/// `start_parameter_services(false)`) and its `/parameter_events` publisher,
/// announces the declared parameters as new, and spawns the services' loops.
pub fn spawn(
    node: &mut Node,
    table: Arc<Mutex<ParamTable>>,
    apply: ApplyHook,
) -> Result<Vec<JoinHandle<()>>, String> {
    let fqn = node.fully_qualified_name();
    let events = Arc::new(events_publisher(node, &fqn)?);
    // As rclcpp at declaration: a listener that joins later reads the values
    // with get_parameters instead.
    events.publish(started_event(&lock(&table), &fqn, wall_clock()));
    let t = table.clone();
    let mut tasks = vec![spawn_server(
        node,
        &fqn,
        "list_parameters",
        "ListParameters",
        move |r: rcl::ListParametersRequest| rcl::ListParametersResponse {
            result: lock(&t).list(&r.prefixes, r.depth),
        },
    )?];
    let t = table.clone();
    tasks.push(spawn_server(
        node,
        &fqn,
        "get_parameters",
        "GetParameters",
        move |r: rcl::GetParametersRequest| rcl::GetParametersResponse {
            values: lock(&t).get(&r.names),
        },
    )?);
    let t = table.clone();
    tasks.push(spawn_server(
        node,
        &fqn,
        "get_parameter_types",
        "GetParameterTypes",
        move |r: rcl::GetParameterTypesRequest| rcl::GetParameterTypesResponse {
            values: lock(&t).types(&r.names),
        },
    )?);
    let t = table.clone();
    tasks.push(spawn_server(
        node,
        &fqn,
        "describe_parameters",
        "DescribeParameters",
        move |r: rcl::DescribeParametersRequest| rcl::DescribeParametersResponse {
            values: lock(&t).describe(&r.names),
        },
    )?);
    let (t, a, e) = (table.clone(), apply.clone(), events.clone());
    tasks.push(spawn_server(
        node,
        &fqn,
        "set_parameters",
        "SetParameters",
        // Each parameter on its own: one may be accepted and the next refused.
        move |r: rcl::SetParametersRequest| rcl::SetParametersResponse {
            results: r
                .parameter
                .into_iter()
                .map(|p| set_all(&t, &a, Some(&e), vec![p]))
                .collect(),
        },
    )?);
    tasks.push(spawn_server(
        node,
        &fqn,
        "set_parameters_atomically",
        "SetParametersAtomically",
        move |r: rcl::SetParametersRequest| rcl::SetParametersAtomicallyResponse {
            result: set_all(&table, &apply, Some(&events), r.parameter),
        },
    )?);
    Ok(tasks)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::ros::params::{ParamSpec, Range};

    fn table() -> Mutex<ParamTable> {
        let spec = |name: &str, v: i64| {
            ParamSpec::dynamic(
                name,
                "a test parameter",
                ParameterValue::Integer(v),
                Range::Integer { from: 0, to: 100 },
            )
        };
        Mutex::new(ParamTable::new(vec![spec("a", 1), spec("b", 2)]))
    }

    fn p(name: &str, v: i64) -> raw::Parameter {
        raw::Parameter {
            name: name.into(),
            value: ParameterValue::Integer(v).into(),
        }
    }

    fn value(t: &Mutex<ParamTable>, name: &str) -> i64 {
        lock(t).get(&[name.to_string()])[0].int_value
    }

    /// Accepts `a`, refuses any batch holding `b` above 50 (a cross-check that
    /// only the node's hook knows), and records what it was handed.
    fn hook(seen: Arc<Mutex<Vec<Vec<String>>>>) -> ApplyHook {
        Arc::new(move |batch: &[(String, ParameterValue)]| {
            seen.lock()
                .unwrap()
                .push(batch.iter().map(|(n, _)| n.clone()).collect());
            match batch
                .iter()
                .find(|(n, v)| n == "b" && *v == ParameterValue::Integer(60))
            {
                Some(_) => Err("b: 60 breaks the cross-check".into()),
                None => Ok(()),
            }
        })
    }

    #[test]
    fn an_atomic_set_is_all_or_nothing() {
        let t = table();
        let seen = Arc::new(Mutex::new(vec![]));
        let h = hook(seen.clone());
        // The hook refuses b after a was fine: a must stay as it was.
        let r = set_all(&t, &h, None, vec![p("a", 5), p("b", 60)]);
        assert!(!r.successful && r.reason.contains("cross-check"), "{r:?}");
        assert_eq!((value(&t, "a"), value(&t, "b")), (1, 2));
        // The table refuses the second (out of range): the hook is not even asked.
        let r = set_all(&t, &h, None, vec![p("a", 5), p("b", 500)]);
        assert!(!r.successful && r.reason.contains("outside"), "{r:?}");
        assert_eq!(value(&t, "a"), 1);
        assert_eq!(seen.lock().unwrap().len(), 1);
        // All acceptable: the hook gets the whole batch at once, both are stored.
        let r = set_all(&t, &h, None, vec![p("a", 5), p("b", 7)]);
        assert!(r.successful, "{r:?}");
        assert_eq!((value(&t, "a"), value(&t, "b")), (5, 7));
        assert_eq!(seen.lock().unwrap().last().unwrap(), &["a", "b"]);
    }

    #[test]
    fn events_name_the_node_and_the_values() {
        let t = lock(&table()).clone();
        let start = started_event(&t, "/lauv_1/imc_bridge", ROSTime::from_nanos(1_000_000_000));
        assert_eq!(start.node, "/lauv_1/imc_bridge");
        let names: Vec<_> = start.new_parameters.iter().map(|p| &p.name).collect();
        assert_eq!(names, ["a", "b"]);
        assert_eq!(start.new_parameters[1].value.int_value, 2);
        assert!(start.changed_parameters.is_empty() && start.deleted_parameters.is_empty());
        let changed = changed_event(
            &[("a".into(), ParameterValue::Integer(9))],
            "/formation_coordinator",
            ROSTime::from_nanos(1_000_000_000),
        );
        assert!(changed.new_parameters.is_empty());
        assert_eq!(changed.changed_parameters.len(), 1);
        assert_eq!(changed.changed_parameters[0].value.int_value, 9);
    }
}
