//! The six `rcl_interfaces` parameter services of a node (list, get, get types,
//! describe, set, set atomically), answered from a [`ParamTable`]. A set that
//! the table accepts is handed to the node's `apply` hook (which makes it take
//! effect) before it is stored; a refused one changes nothing and its reason
//! goes back to the caller.

use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;

use ros2_client::parameters::raw;
use ros2_client::rcl_interfaces as rcl;
use ros2_client::{Message, Name, Node, ParameterValue, ServiceMapping, ServiceTypeName};
use tokio::task::JoinHandle;

use crate::ros::params::ParamTable;
use crate::ros::qos;

/// Makes an accepted parameter value take effect; `Err(reason)` refuses it.
pub type ApplyHook = Arc<dyn Fn(&str, &ParameterValue) -> Result<(), String> + Send + Sync>;

fn lock(t: &Mutex<ParamTable>) -> std::sync::MutexGuard<'_, ParamTable> {
    // Values only: a panic elsewhere cannot leave the table half-written.
    t.lock().unwrap_or_else(PoisonError::into_inner)
}

fn set_one(
    table: &Mutex<ParamTable>,
    apply: &ApplyHook,
    p: raw::Parameter,
) -> raw::SetParametersResult {
    let value = ParameterValue::from(p.value);
    let mut t = lock(table);
    let result = t
        .check(&p.name, &value)
        .and_then(|v| apply(&p.name, &v).map(|()| v))
        .map(|v| {
            t.store(&p.name, v);
        });
    match result {
        Ok(()) => raw::SetParametersResult {
            successful: true,
            reason: String::new(),
        },
        Err(reason) => raw::SetParametersResult {
            successful: false,
            reason,
        },
    }
}

fn set_all(
    table: &Mutex<ParamTable>,
    apply: &ApplyHook,
    ps: Vec<raw::Parameter>,
) -> raw::SetParametersResult {
    let mut t = lock(table);
    let mut checked = Vec::new();
    for p in ps {
        match t.check(&p.name, &ParameterValue::from(p.value)) {
            Ok(v) => checked.push((p.name, v)),
            Err(reason) => {
                return raw::SetParametersResult {
                    successful: false,
                    reason,
                };
            }
        }
    }
    for (name, v) in checked {
        if let Err(reason) = apply(&name, &v) {
            return raw::SetParametersResult {
                successful: false,
                reason,
            };
        }
        t.store(&name, v);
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

/// Creates the parameter services of `node` (created with
/// `start_parameter_services(false)`) and spawns their loops.
pub fn spawn(
    node: &mut Node,
    table: Arc<Mutex<ParamTable>>,
    apply: ApplyHook,
) -> Result<Vec<JoinHandle<()>>, String> {
    let fqn = node.fully_qualified_name();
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
    let (t, a) = (table.clone(), apply.clone());
    tasks.push(spawn_server(
        node,
        &fqn,
        "set_parameters",
        "SetParameters",
        move |r: rcl::SetParametersRequest| rcl::SetParametersResponse {
            results: r
                .parameter
                .into_iter()
                .map(|p| set_one(&t, &a, p))
                .collect(),
        },
    )?);
    tasks.push(spawn_server(
        node,
        &fqn,
        "set_parameters_atomically",
        "SetParametersAtomically",
        move |r: rcl::SetParametersRequest| rcl::SetParametersAtomicallyResponse {
            result: set_all(&table, &apply, r.parameter),
        },
    )?);
    Ok(tasks)
}
