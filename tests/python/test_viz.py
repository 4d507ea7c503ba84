"""The team as RViz / Foxglove see it, from a real rclpy: a simulated
three-vehicle team (lauv_sim --team, one imc_bridge process for the three, and
formation_coordinator with the demo mission, all separate processes on loopback).

* The TF tree is complete and consistent: map -> <v>/odom and map -> formation
  on /tf_static (Reliable + TransientLocal), <v>/odom -> <v>/base_link on /tf
  equal to the odom message of the same stamp; composed, it puts every vehicle
  where its NavSatFix says (< 1 cm horizontally).
* /formation/markers holds the vehicles, names, targets with epsilon, d_min,
  paths, waypoints, lead-in points and trails for a running mission.
* Every topic and frame the shipped RViz config and Foxglove layout name exists.

Every wait is for a condition, with generous timeouts."""

import json
import math
import os

from harness import DEMO_VEHICLES, DISCOVERY_WAIT_S, ROOT, Team, close_module, wait_until

MISSION = os.path.join(ROOT, "config", "missions", "demo.yaml")
RVIZ = os.path.join(ROOT, "config", "imc_ros2.rviz")
FOXGLOVE = os.path.join(ROOT, "config", "foxglove_layout.json")
VEHICLES = DEMO_VEHICLES
CTX = {}

# WGS-84
A = 6378137.0
E2 = 0.00669437999013


def _ecef(lat_deg, lon_deg, h):
    lat, lon = math.radians(lat_deg), math.radians(lon_deg)
    n = A / math.sqrt(1.0 - E2 * math.sin(lat) ** 2)
    return ((n + h) * math.cos(lat) * math.cos(lon),
            (n + h) * math.cos(lat) * math.sin(lon),
            ((1.0 - E2) * n + h) * math.sin(lat))


def _enu(origin, lat_deg, lon_deg, h):
    """ENU (m) of a WGS-84 point seen from origin = (lat, lon, h)."""
    o = _ecef(*origin)
    p = _ecef(lat_deg, lon_deg, h)
    d = [p[i] - o[i] for i in range(3)]
    lat, lon = math.radians(origin[0]), math.radians(origin[1])
    sl, cl, so, co = math.sin(lat), math.cos(lat), math.sin(lon), math.cos(lon)
    return (-so * d[0] + co * d[1],
            -sl * co * d[0] - sl * so * d[1] + cl * d[2],
            cl * co * d[0] + cl * so * d[1] + sl * d[2])


def _qmul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def _rotate(q, v):
    x, y, z, _ = _qmul(_qmul(q, (v[0], v[1], v[2], 0.0)), (-q[0], -q[1], -q[2], q[3]))
    return (x, y, z)


def _apply(t, p):
    """TransformStamped t (parent <- child) applied to point p of the child."""
    r = t.transform.rotation
    v = _rotate((r.x, r.y, r.z, r.w), p)
    tr = t.transform.translation
    return (v[0] + tr.x, v[1] + tr.y, v[2] + tr.z)


def _stamp(h):
    return (h.stamp.sec, h.stamp.nanosec)


def _log_tail(name="formation_coordinator", lines=30):
    team = CTX.get("team")
    return team.log_tail(name, lines) if team else ""


def _qos(depth, latched):
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    return QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched
                      else DurabilityPolicy.VOLATILE)


def _spin(t):
    import rclpy
    rclpy.spin_once(CTX["node"], timeout_sec=t)


def _keep(store, limit=600):
    def cb(m):
        store.append(m)
        del store[:-limit]
    return cb


def setup_module():
    import rclpy
    from imc_ros_msgs.msg import FormationStatus
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import NavSatFix
    from tf2_msgs.msg import TFMessage
    from visualization_msgs.msg import MarkerArray
    CTX["team"] = Team("test_viz_", "lauv-viz", ["--mission", MISSION])
    rclpy.init()
    node = rclpy.create_node("rclpy_viz_test")
    CTX["node"] = node
    for k in ("tf", "tf_static", "origin", "markers", "status"):
        CTX[k] = []
    CTX["fix"] = {v: [] for v in VEHICLES}
    CTX["odom"] = {v: [] for v in VEHICLES}
    # tf2_ros's listener QoS: /tf_static depth 100 TransientLocal (one latched
    # message per publisher), /tf depth 100.
    node.create_subscription(TFMessage, "/tf_static", CTX["tf_static"].append, _qos(100, True))
    node.create_subscription(TFMessage, "/tf", _keep(CTX["tf"]), _qos(100, False))
    node.create_subscription(NavSatFix, "/map_origin", CTX["origin"].append, _qos(1, True))
    node.create_subscription(MarkerArray, "/formation/markers", _keep(CTX["markers"], 50), _qos(1, True))
    node.create_subscription(FormationStatus, "/formation/status", _keep(CTX["status"], 100), 10)
    for v in VEHICLES:
        node.create_subscription(NavSatFix, f"/{v}/fix", _keep(CTX["fix"][v]), 10)
        node.create_subscription(Odometry, f"/{v}/odom", _keep(CTX["odom"][v]), 10)
    ok = wait_until(lambda: CTX["status"] and all(CTX["fix"][v] for v in VEHICLES),
                    DISCOVERY_WAIT_S, spin=_spin)
    assert ok, "the coordinator's status or a vehicle's fix never arrived" + _log_tail("imc_bridge")


def teardown_module():
    close_module(CTX, "team")


def _statics():
    """child frame -> TransformStamped, from every /tf_static message."""
    out = {}
    for m in CTX["tf_static"]:
        for t in m.transforms:
            out[t.child_frame_id] = t
    return out


def test_tf_tree_is_complete_and_consistent_with_the_fixes():
    from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
    wanted = {f"{v}/odom" for v in VEHICLES} | {"formation"}
    got = wait_until(lambda: wanted <= set(_statics()) and CTX["origin"], 60.0, spin=_spin)
    assert got, f"static frames {sorted(_statics())}, map_origin {CTX['origin']}" + _log_tail()
    statics = _statics()
    assert all(statics[c].header.frame_id == "map" for c in wanted), statics
    # tf2_ros's static QoS on every /tf_static publisher (3 bridge nodes + coordinator),
    # each of whose one latched message holds all of its static transforms.
    infos = CTX["node"].get_publishers_info_by_topic("/tf_static")
    assert len(infos) >= 4, infos
    for i in infos:
        assert i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL, i
        assert i.qos_profile.reliability == ReliabilityPolicy.RELIABLE, i
    # One bridge process: one origin, so map -> <v>/odom is the identity.
    for v in VEHICLES:
        t = statics[f"{v}/odom"].transform
        assert abs(t.translation.x) + abs(t.translation.y) + abs(t.translation.z) < 1e-9, t
        assert abs(abs(t.rotation.w) - 1.0) < 1e-12, t
    o = CTX["origin"][-1]
    origin = (o.latitude, o.longitude, o.altitude)
    assert o.header.frame_id == "map", o.header

    # /tf: <v>/odom -> <v>/base_link with the stamps and poses of the odom messages,
    # paired with a fix of the same stamp that rests on GNSS. (Not just any fix: the
    # three topics reach rclpy through separate readers, so right after the first
    # GpsFix the newest /tf seen may still be one from before it, whose fix is
    # honestly dead-reckoned - a race that failed this test after other modules.)
    def matched(v):
        odoms = {_stamp(m.header): m for m in CTX["odom"][v]}
        fixes = {_stamp(m.header): m for m in CTX["fix"][v] if m.status.status == 0}
        for m in reversed(CTX["tf"]):
            for t in m.transforms:
                if t.child_frame_id == f"{v}/base_link":
                    s = _stamp(t.header)
                    if s in odoms and s in fixes:
                        return t, odoms[s], fixes[s]
        return None

    for v in VEHICLES:
        # lauv_sim stays at the surface and sends DUNE's simulated GpsFix (1 Hz,
        # valid): once the bridge has one, the fix says STATUS_FIX.
        assert wait_until(lambda v=v: CTX["fix"][v] and CTX["fix"][v][-1].status.status == 0, 30.0,
                          spin=_spin), f"{v}: never a GNSS fix: {CTX['fix'][v][-1:]}"
        got = wait_until(lambda v=v: matched(v), 30.0, spin=_spin)
        assert got, f"{v}: no /tf transform with the stamp of an odom and a GNSS fix message"
        t, odom, fix = got
        assert t.header.frame_id == f"{v}/odom" and odom.header.frame_id == f"{v}/odom", t.header
        assert odom.child_frame_id == f"{v}/base_link", odom.child_frame_id
        p = odom.pose.pose
        assert (t.transform.translation.x, t.transform.translation.y, t.transform.translation.z) == \
            (p.position.x, p.position.y, p.position.z), (t.transform, p)
        r = t.transform.rotation
        assert (r.x, r.y, r.z, r.w) == (p.orientation.x, p.orientation.y, p.orientation.z,
                                        p.orientation.w)
        # Compose map <- odom <- base_link and compare with the fix in map.
        in_map = _apply(statics[f"{v}/odom"], _apply(t, (0.0, 0.0, 0.0)))
        want = _enu(origin, fix.latitude, fix.longitude, fix.altitude)
        horizontal = math.hypot(in_map[0] - want[0], in_map[1] - want[1])
        assert horizontal < 0.01, f"{v}: {in_map} vs {want}: {horizontal} m"
        # Vertical: DUNE's displace rotates with the geocentric latitude (the fix's
        # height drifts ~0.33 m per 100 m north); the vehicles here are within
        # ~100 m of the origin.
        assert abs(in_map[2] - want[2]) < 0.5, (in_map, want)
        # Its transports forward no NavigationUncertainty (as DUNE's BackSeat
        # server): covariance unknown, and said so.
        assert fix.status.status == 0, f"{v}: {fix.status}"
        if fix.position_covariance_type == 0:
            assert list(fix.position_covariance) == [0.0] * 9, fix
        else:
            assert fix.position_covariance_type == 2, fix
            c = fix.position_covariance
            assert c[0] >= 0 and c[4] >= 0 and c[8] >= 0 and c[1] == c[2] == c[3] == 0, c
    # Every frame reaches map, and no frame has two parents.
    parents = {}
    for m in CTX["tf_static"] + CTX["tf"]:
        for t in m.transforms:
            parents.setdefault(t.child_frame_id, set()).add(t.header.frame_id)
    assert all(len(p) == 1 for p in parents.values()), parents
    for frame in parents:
        seen, f = set(), frame
        while f != "map":
            assert f not in seen and f in parents, f"{frame} does not reach map: {parents}"
            seen.add(f)
            f = next(iter(parents[f]))


def _trigger(name):
    import rclpy
    from std_srvs.srv import Trigger
    client = CTX["node"].create_client(Trigger, f"/formation/{name}")
    assert client.wait_for_service(timeout_sec=30.0), name + _log_tail()
    future = client.call_async(Trigger.Request())
    rclpy.spin_until_future_complete(CTX["node"], future, timeout_sec=60.0)
    assert future.done(), name + _log_tail()
    return future.result()


def _by_ns(array):
    out = {}
    for m in array.markers:
        out.setdefault(m.ns, []).append(m)
    return out


def test_markers_show_a_running_mission():
    from imc_ros_msgs.msg import FormationStatus
    from visualization_msgs.msg import Marker

    def phase(p):
        return wait_until(lambda: CTX["status"] and CTX["status"][-1].phase == p, 240.0, spin=_spin)

    assert wait_until(lambda: CTX["status"] and CTX["status"][-1].phase == FormationStatus.PHASE_LOADED
                      and all(m.link_ok for m in CTX["status"][-1].members), 90.0, spin=_spin), \
        f"mission not loaded with every link up: {CTX['status'][-1:]}" + _log_tail()
    r = _trigger("prepare")
    assert r.success, r.message
    assert phase(FormationStatus.PHASE_PREPARED), f"not prepared: {CTX['status'][-1:]}" + _log_tail()
    r = _trigger("start")
    assert r.success, r.message
    assert phase(FormationStatus.PHASE_RUNNING), f"not running: {CTX['status'][-1:]}" + _log_tail()
    n0 = len(CTX["markers"])

    def running_view():
        if len(CTX["markers"]) <= n0:
            return None
        a = CTX["markers"][-1]
        ns = _by_ns(a)
        names = [m.text for m in ns.get("names", [])]
        return a if len(names) == 3 and any("(running)" in t for t in names) else None

    a = wait_until(running_view, 60.0, spin=_spin)
    assert a, f"no running picture: {[m.text for m in CTX['markers'][-1].markers if m.text]}"
    # Published again and again (live part >= 2 Hz; counted loosely on a loaded machine).
    n1 = len(CTX["markers"])
    assert wait_until(lambda: len(CTX["markers"]) >= n1 + 3, 20.0, spin=_spin), "markers stopped"
    ns = _by_ns(a)
    assert a.markers[0].action == Marker.DELETEALL
    assert all(m.header.frame_id == "formation" for m in a.markers), {m.header.frame_id for m in a.markers}
    for key, n in [("vehicles", 3), ("names", 3), ("d_min", 3), ("paths", 3), ("waypoints", 3),
                   ("lead_in", 3), ("targets", 2), ("epsilon", 2)]:
        assert len(ns.get(key, [])) == n, f"{key}: {len(ns.get(key, []))} markers, want {n}"
    assert all(m.type == Marker.ARROW for m in ns["vehicles"])
    assert sorted(t.text.split(" ")[0] for t in ns["names"]) == VEHICLES, [t.text for t in ns["names"]]
    assert all(len(p.points) >= 3 for p in ns["paths"]), "lead-in X then at least two waypoints"
    # The master's first waypoint A is the origin of `formation`.
    master = [p for p in ns["paths"] if p.id == 0][0]
    assert math.hypot(master.points[1].x, master.points[1].y) < 1e-6, master.points[1]
    # Trails grow while the team runs.
    assert wait_until(lambda: len(_by_ns(CTX["markers"][-1]).get("trails", [])) == 3, 60.0, spin=_spin), \
        "no trail for every vehicle"
    # Running members are drawn in their behaviour's colour (not the idle grey).
    colours = {(round(m.color.r, 2), round(m.color.g, 2), round(m.color.b, 2)) for m in ns["vehicles"]}
    assert colours != {(0.6, 0.6, 0.6)}, colours
    _trigger("abort")


def _rviz_names():
    import yaml
    with open(RVIZ, encoding="utf-8") as f:
        cfg = yaml.safe_load(f)
    vm = cfg["Visualization Manager"]
    topics = [d["Topic"]["Value"] for d in vm["Displays"] if isinstance(d.get("Topic"), dict)]
    frames = [vm["Global Options"]["Fixed Frame"], vm["Views"]["Current"]["Target Frame"]]
    frames += [d["Reference Frame"] for d in vm["Displays"] if "Reference Frame" in d]
    return topics, frames


def _foxglove_names():
    with open(FOXGLOVE, encoding="utf-8") as f:
        cfg = json.load(f)
    topics, frames = [], []
    for panel in cfg["configById"].values():
        topics += list(panel.get("topics", {}))
        if "topicPath" in panel:
            topics.append(panel["topicPath"].split(".")[0])
        if "followTf" in panel:
            frames.append(panel["followTf"])
        frames += [layer["frameId"] for layer in panel.get("layers", {}).values() if "frameId" in layer]
        frames += [f.removeprefix("frame:") for f in panel.get("transforms", {})]
    return topics, frames


def test_rviz_and_foxglove_configs_name_only_live_topics_and_frames():
    rviz_topics, rviz_frames = _rviz_names()
    fox_topics, fox_frames = _foxglove_names()
    assert "/formation/markers" in rviz_topics and "/formation/markers" in fox_topics
    assert rviz_frames[0] == "map" and fox_frames[0] == "map"
    wanted = set(rviz_topics) | set(fox_topics)
    got = wait_until(lambda: wanted <= {n for n, _ in CTX["node"].get_topic_names_and_types()},
                     30.0, spin=_spin)
    live = {n for n, _ in CTX["node"].get_topic_names_and_types()}
    assert got, f"named but not in the graph: {sorted(wanted - live)}"
    # A publisher for each (not only our own subscriptions).
    for t in sorted(wanted):
        assert CTX["node"].count_publishers(t) > 0, f"{t}: no publisher"
    frames = {"map"}
    for m in CTX["tf_static"] + CTX["tf"]:
        for t in m.transforms:
            frames |= {t.header.frame_id, t.child_frame_id}
    missing = (set(rviz_frames) | set(fox_frames)) - frames
    assert not missing, f"frames named but not in TF: {missing} (TF has {sorted(frames)})"
