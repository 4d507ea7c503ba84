"""imc_bridge started the ROS way (--ros-args -r __ns:= -p ... --params-file in
the ROS format) and its declared parameters seen from rclpy: listed, read,
described (description, range, read-only), set (accepted and refused)."""

import os
import socket
import subprocess
import tempfile
import time

from harness import cargo_bin, wait_until

VEHICLE = "lauv_pp"
NODE = f"/{VEHICLE}/imc_bridge"
PROCS = []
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


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def setup_module():
    import rclpy
    port = _free_port()
    CTX["port"] = port
    env = dict(os.environ, RUST_LOG="warn,rustdds=error")
    PROCS.append(subprocess.Popen(
        [cargo_bin("lauv_sim"), "--name", "lauv-pp-1", "--imc-id", "0x00D3", "--tcp-port", str(port),
         "--no-udp", "--discovery-port", "0", "--boot-time", "0.5"],
        env=env))
    fd, path = tempfile.mkstemp(suffix=".yaml")
    with os.fdopen(fd, "w") as f:
        f.write(PARAMS_FILE)
    CTX["file"] = path
    time.sleep(0.5)
    PROCS.append(subprocess.Popen(
        [cargo_bin("imc_bridge"), "--localhost-only", "--ros-args",
         "-r", f"__ns:=/{VEHICLE}", "-p", f"link:=tcp://127.0.0.1:{port}", "-p", "imc_id:=16402",
         "--params-file", path, "-p", "limits.max_maneuvers:=50"],
        env=env))
    rclpy.init()
    CTX["node"] = rclpy.create_node("rclpy_params_peer")


def teardown_module():
    import rclpy
    node = CTX.get("node")
    if node is not None:
        node.destroy_node()
    if rclpy.ok():
        rclpy.shutdown()
    for p in PROCS:
        p.terminate()
    for p in PROCS:
        try:
            p.wait(timeout=5)
        except subprocess.TimeoutExpired:
            p.kill()
    if "file" in CTX:
        os.unlink(CTX["file"])


def _call(srv_type, service, request, timeout=30.0):
    import rclpy
    name = f"{NODE}/{service}"
    client = CTX["node"].create_client(srv_type, name)
    assert client.wait_for_service(timeout_sec=30.0), f"service {name} not available"
    future = client.call_async(request)
    rclpy.spin_until_future_complete(CTX["node"], future, timeout_sec=timeout)
    assert future.done(), f"{name} did not answer within {timeout} s"
    return future.result()


def _get(names):
    from rcl_interfaces.srv import GetParameters
    return _call(GetParameters, "get_parameters", GetParameters.Request(names=names)).values


def _set(name, value):
    from rcl_interfaces.msg import Parameter
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter as P
    p = Parameter(name=name, value=P(name, value=value).get_parameter_value())
    return _call(SetParameters, "set_parameters", SetParameters.Request(parameters=[p])).results[0]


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
