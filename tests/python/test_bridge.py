"""lauv_sim + imc_bridge (the real binaries) seen from a real rclpy: the graph
lists the bridge's topics and services with the right types, telemetry arrives
with correct values, plan_control and the Trigger services work."""

import math
import time

from harness import Processes, close_module, free_port, wait_until

VEHICLE = "lauv_py"
START = (41.185, -8.7062)
CTX = {}


def dune_displace(lat, lon, hae, n, e, d):
    """DUNE's WGS84::displace (radians, metres), written from the protocol notes."""
    a, b = 6378137.0, 6356752.3142
    e2, ep2 = 0.00669437999013, 0.00673949674228

    def nrad(phi):
        return a / math.sqrt(1.0 - e2 * math.sin(phi) ** 2)

    nn = nrad(lat)
    x = (nn + hae) * math.cos(lat) * math.cos(lon)
    y = (nn + hae) * math.cos(lat) * math.sin(lon)
    z = ((1.0 - e2) * nn + hae) * math.sin(lat)
    psi = math.atan2(z, math.hypot(x, y))
    x += -math.sin(lon) * e - math.cos(lon) * math.sin(psi) * n - math.cos(lon) * math.cos(psi) * d
    y += math.cos(lon) * e - math.sin(lon) * math.sin(psi) * n - math.sin(lon) * math.cos(psi) * d
    z += math.cos(psi) * n - math.sin(psi) * d
    p = math.hypot(x, y)
    lon2 = math.atan2(y, x)
    theta = math.atan2(a * z, p * b)
    lat2 = math.atan2(z + ep2 * b * math.sin(theta) ** 3, p - e2 * a * math.cos(theta) ** 3)
    h2 = p / math.cos(lat2) - nrad(lat2)
    return lat2, lon2, h2


def metres(lat1, lon1, lat2, lon2):
    """Small distances between two points in degrees (local flat approximation)."""
    dn = math.radians(lat2 - lat1) * 6371000.0
    de = math.radians(lon2 - lon1) * 6371000.0 * math.cos(math.radians(lat1))
    return math.hypot(dn, de)


def setup_module():
    import rclpy
    port = free_port()
    procs = Processes("test_bridge_")
    CTX["procs"] = procs
    procs.start_sim("lauv-py-1", "0x00D1", port, start=START)
    time.sleep(0.5)
    procs.start("imc_bridge", ["--name", VEHICLE, "--link", f"tcp://127.0.0.1:{port}",
                               "--imc-id", "0x4011", "--localhost-only"],
                rust_log="warn,rustdds=error,imc_ros2::ros::bridge::node=info")
    procs.wait_up({"imc_bridge": 1})  # rclpy joins when the bridge is up (harness.READY_LINES)
    rclpy.init()
    CTX["node"] = rclpy.create_node("rclpy_test_peer")


def teardown_module():
    close_module(CTX, "procs")


def _spin(t):
    import rclpy
    rclpy.spin_once(CTX["node"], timeout_sec=t)


def _collect(msg_type, topic, qos=10):
    got = []
    CTX["node"].create_subscription(msg_type, topic, got.append, qos)
    return got


def _latched():
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    return QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


def _call(srv_type, name, request, timeout=40.0):
    import rclpy
    client = CTX["node"].create_client(srv_type, name)
    assert client.wait_for_service(timeout_sec=20.0), f"service {name} not available"
    future = client.call_async(request)
    rclpy.spin_until_future_complete(CTX["node"], future, timeout_sec=timeout)
    assert future.done(), f"{name} did not answer within {timeout} s"
    return future.result()


def test_graph_lists_the_bridge_with_the_right_types():
    ns = f"/{VEHICLE}"
    want_topics = {
        f"{ns}/imc/estimated_state": "imc_ros_msgs/msg/EstimatedState",
        f"{ns}/imc/vehicle_state": "imc_ros_msgs/msg/VehicleState",
        f"{ns}/imc/plan_control_state": "imc_ros_msgs/msg/PlanControlState",
        f"{ns}/imc/plan_control_reply": "imc_ros_msgs/msg/PlanControl",
        f"{ns}/imc/plan_control_request": "imc_ros_msgs/msg/PlanControl",
        f"{ns}/fix": "sensor_msgs/msg/NavSatFix",
        f"{ns}/odom": "nav_msgs/msg/Odometry",
        f"{ns}/link": "imc_ros_msgs/msg/LinkState",
        "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
        "/formation/events": "imc_ros_msgs/msg/FormationEvent",
    }
    want_services = {
        f"{ns}/plan_control": "imc_ros_msgs/srv/PlanControl",
        f"{ns}/abort": "std_srvs/srv/Trigger",
        f"{ns}/stop_plan": "std_srvs/srv/Trigger",
    }
    node = CTX["node"]

    def complete():
        topics = dict(node.get_topic_names_and_types())
        services = dict(node.get_service_names_and_types())
        ok_t = all(want in topics.get(t, []) for t, want in want_topics.items())
        ok_s = all(want in services.get(s, []) for s, want in want_services.items())
        # Node names travel separately (ros_discovery_info) and may come later.
        ok_n = ("imc_bridge", ns) in node.get_node_names_and_namespaces()
        return ok_t and ok_s and ok_n

    wait_until(complete, 30.0, spin=_spin)
    topics = dict(node.get_topic_names_and_types())
    services = dict(node.get_service_names_and_types())
    for t, want in want_topics.items():
        assert want in topics.get(t, []), f"{t}: {topics.get(t)} (want {want})"
    for s, want in want_services.items():
        assert want in services.get(s, []), f"{s}: {services.get(s)} (want {want})"
    names = node.get_node_names_and_namespaces()
    assert ("imc_bridge", ns) in names, names
    pubs = node.get_publishers_info_by_topic(f"{ns}/imc/vehicle_state")
    assert pubs, "no publisher info for vehicle_state"
    from rclpy.qos import DurabilityPolicy
    assert pubs[0].qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL


def test_telemetry_arrives_with_correct_values():
    from imc_ros_msgs.msg import EstimatedState, LinkState, VehicleState
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import NavSatFix
    ns = f"/{VEHICLE}"
    es = _collect(EstimatedState, f"{ns}/imc/estimated_state")
    fix = _collect(NavSatFix, f"{ns}/fix")
    odom = _collect(Odometry, f"{ns}/odom")
    vs = _collect(VehicleState, f"{ns}/imc/vehicle_state", _latched())
    link = _collect(LinkState, f"{ns}/link", _latched())
    assert wait_until(lambda: len(es) >= 10 and fix and odom, 30.0, spin=_spin), \
        f"got {len(es)} EstimatedState, {len(fix)} fixes, {len(odom)} odometries"
    assert wait_until(lambda: any(v.op_mode == VehicleState.OP_MODE_SERVICE for v in vs), 20.0, spin=_spin), \
        f"VehicleState: {[v.op_mode for v in vs]}"
    assert wait_until(lambda: any(l.up for l in link), 10.0, spin=_spin)
    up = [l for l in link if l.up][-1]
    assert up.connected and up.vehicle_imc_id == 0x00D1 and up.bridge_imc_id == 0x4011

    stamps = {(m.header.stamp.sec, m.header.stamp.nanosec): m for m in es}
    checked = 0
    for f in fix:
        m = stamps.get((f.header.stamp.sec, f.header.stamp.nanosec))
        if m is None:
            continue
        lat, lon, h = dune_displace(m.lat, m.lon, m.height, m.x, m.y, m.z)
        # The bridge's absolute position is DUNE's displace, to the millimetre.
        assert metres(math.degrees(lat), math.degrees(lon), m.latitude, m.longitude) < 1e-3
        assert abs(h - m.absolute_height) < 1e-3
        assert metres(m.latitude, m.longitude, f.latitude, f.longitude) < 1e-6
        assert abs(f.altitude - m.absolute_height) < 1e-6
        # An idle simulator sits at its start position.
        assert metres(START[0], START[1], f.latitude, f.longitude) < 50.0
        assert f.header.frame_id == f"{VEHICLE}/base_link"
        checked += 1
    assert checked >= 3, f"only {checked} fixes matched an EstimatedState"

    checked = 0
    for o in odom:
        m = stamps.get((o.header.stamp.sec, o.header.stamp.nanosec))
        if m is None:
            continue
        assert o.header.frame_id == f"{VEHICLE}/odom" and o.child_frame_id == f"{VEHICLE}/base_link"
        p = o.pose.pose.position
        # ENU from NED (the reference does not move while idle).
        assert (p.x, p.y, p.z) == (m.y, m.x, -m.z), (p, m)
        q = o.pose.pose.orientation
        yaw_enu = math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))
        diff = (yaw_enu - (math.pi / 2 - m.psi) + math.pi) % (2 * math.pi) - math.pi
        assert abs(diff) < 1e-6, (yaw_enu, m.psi)
        assert abs(o.twist.twist.linear.x - m.u) < 1e-6 and abs(o.twist.twist.linear.y + m.v) < 1e-6
        checked += 1
    assert checked >= 3, f"only {checked} odometries matched an EstimatedState"


def test_plan_control_and_trigger_services():
    from imc_ros_msgs.msg import Goto, Maneuver, PlanControl, PlanControlState
    from imc_ros_msgs.srv import PlanControl as PlanControlSrv
    from std_srvs.srv import Trigger
    ns = f"/{VEHICLE}"
    pcs = _collect(PlanControlState, f"{ns}/imc/plan_control_state", _latched())
    assert wait_until(lambda: any(s.state == PlanControlState.STATE_READY for s in pcs), 20.0, spin=_spin)

    lat, lon, _ = dune_displace(math.radians(START[0]), math.radians(START[1]), 0.0, 150.0, 0.0, 0.0)
    goto = Goto(timeout=600, lat=lat, lon=lon, z=0.0, z_units=Goto.Z_UNITS_DEPTH, speed=1.5,
                speed_units=Goto.SPEED_UNITS_METERS_PS, roll=-1.0, pitch=-1.0, yaw=-1.0)
    req = PlanControlSrv.Request(op=PlanControl.OP_START, plan_id="from_rclpy",
                                 maneuver=[Maneuver(maneuver_type=Maneuver.GOTO, goto_maneuver=goto)])
    resp = _call(PlanControlSrv, f"{ns}/plan_control", req)
    assert resp.success, resp
    assert resp.error == PlanControlSrv.Response.ERROR_NONE and resp.type == PlanControl.TYPE_SUCCESS
    assert resp.replies and resp.info
    assert wait_until(lambda: any(s.state == PlanControlState.STATE_EXECUTING and s.plan_id == "from_rclpy"
                                  for s in pcs), 20.0, spin=_spin)

    # Invalid: too fast. Rejected by the bridge with the field named.
    bad = PlanControlSrv.Request(op=PlanControl.OP_START, plan_id="too_fast",
                                 maneuver=[Maneuver(maneuver_type=Maneuver.GOTO, goto_maneuver=Goto(
                                     lat=lat, lon=lon, speed=30.0, roll=-1.0, pitch=-1.0, yaw=-1.0))])
    resp = _call(PlanControlSrv, f"{ns}/plan_control", bad)
    assert not resp.success and resp.error == PlanControlSrv.Response.ERROR_REJECTED, resp
    assert "speed" in resp.info

    resp = _call(Trigger, f"{ns}/stop_plan", Trigger.Request())
    assert resp.success, resp
    assert wait_until(lambda: pcs[-1].state == PlanControlState.STATE_READY, 20.0, spin=_spin)
    resp = _call(Trigger, f"{ns}/abort", Trigger.Request())
    assert resp.success, resp
