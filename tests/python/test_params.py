"""imc_bridge started the ROS way (--ros-args -r __ns:= -p ... --params-file in
the ROS format) and its declared parameters seen from rclpy: listed, read,
described (description, range, read-only), set (accepted and refused), set
atomically (all or nothing); the same for formation_coordinator (every flag a
parameter, the run-time ones take effect); every accepted change announced on
/parameter_events, and no refused one."""

import os
import time

from harness import Processes, close_module, free_port, wait_until

VEHICLE = "lauv_pp"
NODE = f"/{VEHICLE}/imc_bridge"
COORD = "/formation/formation_coordinator"
CTX = {}

PARAMS_FILE = f"""
/**:
  ros__parameters:
    watchdog:
      timeout_s: 2.5
/{VEHICLE}/imc_bridge:
  ros__parameters:
    limits:
      max_depth_m: 20.0
    request_timeout_s: 7
/other_vehicle/imc_bridge:
  ros__parameters:
    limits:
      max_depth_m: 99.0
"""


def _events_qos():
    # rclcpp's parameter events QoS: Reliable, Volatile, KeepLast(1000).
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    return QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


def setup_module():
    import rclpy
    from rcl_interfaces.msg import ParameterEvent
    port = free_port()
    CTX["port"] = port
    procs = Processes("test_params_")
    CTX["procs"] = procs
    procs.start_sim("lauv-pp-1", "0x00D3", port)
    path = os.path.join(procs.dir, "params.yaml")
    with open(path, "w", encoding="utf-8") as f:
        f.write(PARAMS_FILE)
    time.sleep(0.5)
    procs.start("imc_bridge", [
        "--localhost-only", "--ros-args",
        "-r", f"__ns:=/{VEHICLE}", "-p", f"link:=tcp://127.0.0.1:{port}", "-p", "imc_id:=16402",
        "--params-file", path, "-p", "limits.max_maneuvers:=50"],
        rust_log="warn,rustdds=error,imc_ros2::ros::bridge::node=info")
    procs.start("formation_coordinator", [
        "--localhost", "--ros-args", "-p", "rate:=8.0", "-p", "reply_timeout:=20.0"])
    # rclpy joins when both are up (harness.READY_LINES); the tests' parameter events
    # all come later.
    procs.wait_up({"imc_bridge": 1, "formation_coordinator": 1})
    rclpy.init()
    CTX["node"] = rclpy.create_node("rclpy_params_peer")
    CTX["events"] = []
    CTX["node"].create_subscription(ParameterEvent, "/parameter_events", CTX["events"].append,
                                    _events_qos())


def teardown_module():
    close_module(CTX, "procs")


def _tail(node):
    procs = CTX.get("procs")
    if procs is None:
        return ""
    return procs.log_tail("formation_coordinator" if node == COORD else "imc_bridge")


def _call(srv_type, service, request, timeout=30.0, node=NODE):
    import rclpy
    name = f"{node}/{service}"
    client = CTX["node"].create_client(srv_type, name)
    assert client.wait_for_service(timeout_sec=60.0), f"service {name} not available" + _tail(node)
    future = client.call_async(request)
    rclpy.spin_until_future_complete(CTX["node"], future, timeout_sec=timeout)
    assert future.done(), f"{name} did not answer within {timeout} s" + _tail(node)
    return future.result()


def _get(names, node=NODE):
    from rcl_interfaces.srv import GetParameters
    return _call(GetParameters, "get_parameters", GetParameters.Request(names=names), node=node).values


def _param(name, value):
    from rcl_interfaces.msg import Parameter
    from rclpy.parameter import Parameter as P
    return Parameter(name=name, value=P(name, value=value).get_parameter_value())


def _set(name, value, node=NODE):
    from rcl_interfaces.srv import SetParameters
    return _call(SetParameters, "set_parameters",
                 SetParameters.Request(parameters=[_param(name, value)]), node=node).results[0]


def _set_atomically(pairs, node=NODE):
    from rcl_interfaces.srv import SetParametersAtomically
    req = SetParametersAtomically.Request(parameters=[_param(n, v) for n, v in pairs])
    return _call(SetParametersAtomically, "set_parameters_atomically", req, node=node).result


def _spin(t):
    import rclpy
    rclpy.spin_once(CTX["node"], timeout_sec=t)


def _changed(node, name):
    """The values of `name` in every /parameter_events change announced by `node`."""
    from rclpy.parameter import parameter_value_to_python
    return [parameter_value_to_python(p.value) for e in CTX["events"] if e.node == node
            for p in e.changed_parameters if p.name == name]


def test_bridge_started_the_ros_way_is_in_the_graph():
    def found():
        rclpy_names = CTX["node"].get_node_names_and_namespaces()
        return (("imc_bridge", f"/{VEHICLE}") in rclpy_names) and rclpy_names
    import rclpy
    got = wait_until(found, 30.0, spin=lambda t: rclpy.spin_once(CTX["node"], timeout_sec=t))
    assert got, f"/{VEHICLE}/imc_bridge not in the graph: {CTX['node'].get_node_names_and_namespaces()}"


def test_parameters_are_listed():
    from rcl_interfaces.srv import ListParameters
    names = _call(ListParameters, "list_parameters", ListParameters.Request()).result.names
    for n in ["link", "imc_id", "request_timeout_s", "watchdog.timeout_s", "limits.max_depth_m",
              "limits.max_maneuvers", "link.rx_timeout_s", "watchdog.status_topic"]:
        assert n in names, f"{n} not listed: {names}"
    only = _call(ListParameters, "list_parameters",
                 ListParameters.Request(prefixes=["watchdog"])).result.names
    assert only and all(n.startswith("watchdog.") for n in only), only


def test_values_come_from_ros_args_and_the_params_file():
    v = _get(["link", "imc_id", "watchdog.timeout_s", "limits.max_depth_m", "request_timeout_s",
              "limits.max_maneuvers", "nonexistent"])
    assert v[0].string_value == f"tcp://127.0.0.1:{CTX['port']}", v[0]
    assert v[1].integer_value == 16402, v[1]
    assert v[2].double_value == 2.5, "the /** entry of the params file"
    assert v[3].double_value == 20.0, "this node's entry, not /other_vehicle's"
    assert v[4].double_value == 7.0, "an integer in the file for a double parameter"
    assert v[5].integer_value == 50, "-p after --params-file"
    assert v[6].type == 0, "unknown names are NOT_SET"


def test_descriptions_ranges_and_read_only():
    from rcl_interfaces.srv import DescribeParameters
    d = _call(DescribeParameters, "describe_parameters",
              DescribeParameters.Request(names=["link", "watchdog.timeout_s", "limits.max_maneuvers"])).descriptors
    assert d[0].read_only and d[0].type == 4 and "URL" in d[0].description, d[0]
    assert not d[1].read_only and d[1].type == 3 and d[1].description, d[1]
    assert d[1].floating_point_range and d[1].floating_point_range[0].from_value > 0.0, d[1]
    assert d[2].integer_range and d[2].integer_range[0].from_value == 1, d[2]


def test_set_accepted_takes_the_new_value():
    # Tightening is accepted (the params file started it at 2.5 s).
    r = _set("watchdog.timeout_s", 2.0)
    assert r.successful, r.reason
    assert _get(["watchdog.timeout_s"])[0].double_value == 2.0
    r = _set("limits.max_depth_m", 12.0)
    assert r.successful, r.reason
    assert _get(["limits.max_depth_m"])[0].double_value == 12.0


def test_set_refused_changes_nothing():
    r = _set("link", "tcp://127.0.0.1:1")
    assert not r.successful and "read-only" in r.reason, r
    r = _set("watchdog.timeout_s", -1.0)
    assert not r.successful and "outside" in r.reason, r
    r = _set("watchdog.timeout_s", "soon")
    assert not r.successful and "type" in r.reason, r
    r = _set("limits.max_speed_mps", 0.5)
    assert not r.successful and "watchdog.speed_mps" in r.reason, r
    # Loosening the safety envelope at run time is refused, whoever asks.
    r = _set("limits.max_speed_mps", 100.0)
    assert not r.successful and "start-up" in r.reason, r
    r = _set("watchdog.timeout_s", 60.0)
    assert not r.successful and "start-up" in r.reason, r
    r = _set("watchdog.enabled", False)
    assert not r.successful and "watchdog" in r.reason, r
    r = _set("no_such_parameter", 1)
    assert not r.successful, r
    v = _get(["link", "watchdog.timeout_s", "limits.max_speed_mps"])
    assert v[0].string_value == f"tcp://127.0.0.1:{CTX['port']}"
    assert v[1].double_value in (2.5, 2.0)
    assert v[2].double_value == 3.0


def test_accepted_changes_are_announced_and_refused_ones_not():
    # Sets above: watchdog.timeout_s 2.0 and limits.max_depth_m 12.0 accepted;
    # link, the loosening ones and the bad types refused.
    assert wait_until(lambda: 2.0 in _changed(NODE, "watchdog.timeout_s")
                      and 12.0 in _changed(NODE, "limits.max_depth_m"), 20.0, spin=_spin), \
        f"no ParameterEvent for the accepted sets: {CTX['events'][-5:]}"
    r = _set("limits.max_text_len", 200)
    assert r.successful, r.reason
    assert wait_until(lambda: 200 in _changed(NODE, "limits.max_text_len"), 20.0, spin=_spin)
    for refused in ("link", "watchdog.enabled", "limits.max_speed_mps", "no_such_parameter"):
        assert not _changed(NODE, refused), f"{refused}: refused, but announced"
    infos = CTX["node"].get_publishers_info_by_topic("/parameter_events")
    from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
    ours = [i for i in infos if i.node_name == "imc_bridge" and i.node_namespace == f"/{VEHICLE}"]
    assert any(i.qos_profile.reliability == ReliabilityPolicy.RELIABLE
               and i.qos_profile.durability == DurabilityPolicy.VOLATILE for i in ours), infos


def test_set_atomically_is_all_or_nothing():
    before = _get(["watchdog.timeout_s", "limits.max_depth_m"])
    # Each is valid for the table; the second loosens a limit, so the bridge
    # refuses the whole request and the first must not be applied either.
    r = _set_atomically([("watchdog.timeout_s", 1.5), ("limits.max_speed_mps", 100.0)])
    assert not r.successful and "start-up" in r.reason, r
    after = _get(["watchdog.timeout_s", "limits.max_depth_m"])
    assert after[0].double_value == before[0].double_value, (before, after)
    r = _set_atomically([("watchdog.timeout_s", 1.5), ("limits.max_depth_m", 10.0)])
    assert r.successful, r.reason
    v = _get(["watchdog.timeout_s", "limits.max_depth_m"])
    assert (v[0].double_value, v[1].double_value) == (1.5, 10.0), v
    # One event holding both changes.
    assert wait_until(lambda: any(
        e.node == NODE and {p.name for p in e.changed_parameters} == {"watchdog.timeout_s", "limits.max_depth_m"}
        for e in CTX["events"]), 20.0, spin=_spin), CTX["events"][-3:]
    assert _changed(NODE, "watchdog.timeout_s").count(1.5) == 1, "the refused atomic set was announced"


def _coord_log():
    return CTX["procs"].log_tail("formation_coordinator", lines=400)


def test_coordinator_flags_are_declared_parameters():
    from rcl_interfaces.srv import DescribeParameters, ListParameters
    names = _call(ListParameters, "list_parameters", ListParameters.Request(), node=COORD).result.names
    for n in ["rate", "reply_timeout", "telemetry_timeout", "trail", "frame_prefix", "mission",
              "autostart", "time_limit", "summary", "ready_timeout", "prepare_timeout", "simulate",
              "bridges", "watchdog_timeout", "domain_id", "localhost"]:
        assert n in names, f"{n} not listed: {names}"
    v = _get(["rate", "reply_timeout", "telemetry_timeout", "localhost", "mission"], node=COORD)
    assert v[0].double_value == 8.0 and v[1].double_value == 20.0, "-p rate / reply_timeout"
    assert v[2].double_value == 3.0 and v[3].bool_value is True and v[4].string_value == "", v
    d = _call(DescribeParameters, "describe_parameters",
              DescribeParameters.Request(names=["rate", "mission"]), node=COORD).descriptors
    assert not d[0].read_only and d[0].type == 3 and "Hz" in d[0].description, d[0]
    assert d[0].floating_point_range and d[0].floating_point_range[0].to_value == 100.0, d[0]
    assert d[1].read_only and "restart" in d[1].additional_constraints, d[1]


def test_coordinator_set_takes_effect_or_is_refused():
    r = _set("rate", 5.0, node=COORD)
    assert r.successful, r.reason
    assert _get(["rate"], node=COORD)[0].double_value == 5.0
    # The loop runs at the new rate (it says so when it takes the change in).
    assert wait_until(lambda: "/formation/status now at 5 Hz" in _coord_log(), 20.0, spin=_spin), \
        _coord_log()[-2000:]
    assert wait_until(lambda: 5.0 in _changed(COORD, "rate"), 20.0, spin=_spin), CTX["events"][-3:]
    r = _set("rate", 1000.0, node=COORD)
    assert not r.successful and "outside" in r.reason, r
    r = _set("mission", "other.yaml", node=COORD)
    assert not r.successful and "read-only" in r.reason, r
    r = _set_atomically([("trail", 60.0), ("simulate", True)], node=COORD)
    assert not r.successful and "read-only" in r.reason, r
    v = _get(["rate", "trail", "simulate"], node=COORD)
    assert (v[0].double_value, v[1].double_value, v[2].bool_value) == (5.0, 600.0, False), v
    assert 1000.0 not in _changed(COORD, "rate") and not _changed(COORD, "trail")
