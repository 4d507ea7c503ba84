"""The operator's view of formation_coordinator from a real rclpy, using only
ROS services and topics: a simulated three-vehicle team (lauv_sim --team,
imc_bridge --vehicles, formation_coordinator without --autostart, all separate
processes on loopback) is loaded, prepared, started, watched and aborted; an
invalid mission is rejected with its errors listed and sends nothing; and the
README's example script (examples/rclpy/run_team.py) drives the same team.

Every wait is for a condition, with generous timeouts (a loaded 2-core machine
runs this next to cargo builds)."""

import os
import subprocess
import sys
import time

from harness import DEMO_VEHICLES, DISCOVERY_WAIT_S, ROOT, Team, close_module, wait_until

MISSION = os.path.join(ROOT, "config", "missions", "demo.yaml")
SCRIPT = os.path.join(ROOT, "examples", "rclpy", "run_team.py")
# The demo team (harness.Team): each sim starts at its lead-in point of demo.yaml.
VEHICLES = DEMO_VEHICLES
CTX = {}


def _log_tail(name="formation_coordinator", lines=30):
    team = CTX.get("team")
    return team.log_tail(name, lines) if team else ""


def setup_module():
    import rclpy
    from imc_ros_msgs.msg import FormationEvent, FormationStatus, PlanControl, PlanControlState
    team = Team("test_coordinator_", "lauv-py", [],
                bridge_header=["bridge:", "  watchdog:", "    timeout_s: 5.0"])
    CTX["team"] = team
    CTX["dir"] = team.dir
    rclpy.init()
    node = rclpy.create_node("rclpy_operator_test")
    CTX["node"] = node
    CTX["status"] = []
    CTX["events"] = []
    CTX["requests"] = {v: [] for v in VEHICLES}
    CTX["replies"] = {v: [] for v in VEHICLES}
    CTX["pcs"] = {v: [] for v in VEHICLES}
    node.create_subscription(FormationStatus, "/formation/status", CTX["status"].append, 10)
    node.create_subscription(FormationEvent, "/formation/events", CTX["events"].append, 50)
    for v in VEHICLES:
        # The coordinator's requests to the bridge, and the replies: both topics are
        # in every bag, and an operator can watch them like this.
        node.create_subscription(PlanControl, f"/{v}/imc/plan_control_request", CTX["requests"][v].append, 50)
        node.create_subscription(PlanControl, f"/{v}/imc/plan_control_reply", CTX["replies"][v].append, 50)
        node.create_subscription(PlanControlState, f"/{v}/imc/plan_control_state", CTX["pcs"][v].append,
                                 _latched())
    # Everything discovered: the coordinator's status, and every bridge's request
    # reader (our own plan_control subscriptions do not count: those are readers too).
    ok = wait_until(lambda: CTX["status"] and all(
        node.count_publishers(f"/{v}/imc/plan_control_state") > 0 for v in VEHICLES),
        DISCOVERY_WAIT_S, spin=_spin)
    assert ok, "the coordinator's status or a bridge was never discovered" + _log_tail()


def teardown_module():
    close_module(CTX, "team")


def _spin(t):
    import rclpy
    rclpy.spin_once(CTX["node"], timeout_sec=t)


def _latched():
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    return QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


def _call(srv_type, name, request, timeout=60.0):
    import rclpy
    client = CTX["node"].create_client(srv_type, name)
    assert client.wait_for_service(timeout_sec=30.0), f"service {name} not available" + _log_tail()
    future = client.call_async(request)
    rclpy.spin_until_future_complete(CTX["node"], future, timeout_sec=timeout)
    assert future.done(), f"{name} did not answer within {timeout} s" + _log_tail()
    return future.result()


def _trigger(name):
    from std_srvs.srv import Trigger
    return _call(Trigger, f"/formation/{name}", Trigger.Request())


def _status():
    return CTX["status"][-1] if CTX["status"] else None


def _wait_status(what, pred, timeout):
    """Waits for a status satisfying pred; returns it (fails with the last one)."""
    n0 = len(CTX["status"])

    def fresh():
        s = CTX["status"][n0:]
        return s[-1] if s and pred(s[-1]) else None

    got = wait_until(fresh, timeout, spin=_spin)
    assert got is not None, f"no status with {what} within {timeout} s; last: {_status()}" + _log_tail()
    return got


def _mission_text():
    with open(MISSION, encoding="utf-8") as f:
        return f.read()


def _requests_sent():
    return sum(len(r) for r in CTX["requests"].values())


def _own_gid(node, topic):
    """The DDS GUID (client_guid form: 32 hex digits) of `node`'s publisher on `topic`."""
    for info in node.get_publishers_info_by_topic(topic):
        if info.node_name == node.get_name():
            return bytes(list(info.endpoint_gid)[:16]).hex()
    return None


def _colliding_clients_during_the_mission(v):
    """Request identity (docs/ros-interface.md): two clients of their own (nodes
    collide_a, collide_b) publish GET requests on /<v>/imc/plan_control_request under
    the *same* request ids, which are also the coordinator's (it numbers from 1), and
    collide_a calls the /<v>/plan_control service meanwhile. Every reply goes to its own
    sender only (its request id, name and GUID), and the running mission is unharmed."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from imc_ros_msgs.msg import FormationEvent, FormationStatus, PlanControl
    from imc_ros_msgs.srv import PlanControl as PlanControlSrv
    topic = f"/{v}/imc/plan_control_request"
    ex = SingleThreadedExecutor()
    clients = {}
    for name in ("collide_a", "collide_b"):
        n = rclpy.create_node(name)
        got = []
        n.create_subscription(PlanControl, f"/{v}/imc/plan_control_reply", got.append, 50)
        clients[name] = {"node": n, "pub": n.create_publisher(PlanControl, topic, 50), "got": got}
        ex.add_node(n)
    ex.add_node(CTX["node"])

    def spin(t):
        ex.spin_once(timeout_sec=t)

    try:
        for name, c in clients.items():
            c["gid"] = wait_until(lambda c=c: _own_gid(c["node"], topic), 10.0, spin=spin)
            assert c["gid"], f"{name}: own publisher GID not in the graph"
            assert wait_until(lambda c=c: c["pub"].get_subscription_count() > 0, 30.0, spin=spin), \
                f"{name}: the bridge does not read {topic}"
        assert clients["collide_a"]["gid"] != clients["collide_b"]["gid"]
        coordinator_ids = {q.request_id for q in CTX["requests"][v]}
        ids = list(range(1, 9))
        assert coordinator_ids & set(ids), coordinator_ids  # the coordinator's own ids among them
        n_events = len(CTX["events"])
        n_replies = len(CTX["replies"][v])
        p0 = _status().team_progress
        service = clients["collide_a"]["node"].create_client(PlanControlSrv, f"/{v}/plan_control")
        assert service.wait_for_service(timeout_sec=30.0)
        calls = []
        for rid in ids:
            for name, c in clients.items():
                c["pub"].publish(PlanControl(
                    header=_header(c["node"]),
                    type=PlanControl.TYPE_REQUEST, op=PlanControl.OP_GET, request_id=rid, client=name))
            if rid % 3 == 1:
                calls.append(service.call_async(PlanControlSrv.Request(op=PlanControl.OP_GET)))
            wait_until(lambda: False, 0.3, spin=spin)

        def answered(c):
            finals = {r.request_id for r in c["got"] if r.client_guid == c["gid"]
                      and r.type in (PlanControl.TYPE_SUCCESS, PlanControl.TYPE_FAILURE)}
            return finals >= set(ids)

        assert wait_until(lambda: all(answered(c) for c in clients.values()) and all(f.done() for f in calls),
                          60.0, spin=spin), \
            {n: [(r.request_id, r.type, r.client, r.client_guid, r.info) for r in c["got"][-10:]]
             for n, c in clients.items()}
        for name, c in clients.items():
            mine = [r for r in c["got"] if r.client_guid == c["gid"]]
            # Each of our requests got the vehicle's own answer (a GET: the running plan, or
            # "no plan is running" between two plans), never a refusal by the bridge ...
            for rid in ids:
                finals = [r for r in mine if r.request_id == rid and r.type != PlanControl.TYPE_IN_PROGRESS]
                assert finals and "imc_bridge" not in finals[0].info, (name, rid, finals)
            # ... and everything carrying our GUID is ours: our ids, our name.
            assert all(r.request_id in ids and r.client == name for r in mine), \
                [(r.request_id, r.client) for r in mine]
        others = {c["gid"] for c in clients.values()}
        # The coordinator's replies never carry a client's GUID, and no reply routed to a
        # client carries the coordinator's name.
        for r in CTX["replies"][v][n_replies:]:
            if r.client == "formation_coordinator":
                assert r.client_guid not in others, r
            if r.client_guid in others:
                assert r.client in clients, r
        for f in calls:
            resp = f.result()
            assert resp.error == 0, resp  # the vehicle answered (ERROR_NONE)
        # The mission is unharmed: still running and advancing, no failed request, no fault,
        # no bridge parked its vehicle.
        moving = _wait_status("the team still advancing after the collisions",
                              lambda s: s.phase == FormationStatus.PHASE_RUNNING and s.team_progress > p0,
                              60.0)
        assert moving.phase == FormationStatus.PHASE_RUNNING
        bad = [e for e in CTX["events"][n_events:]
               if e.kind in (FormationEvent.FAULT, FormationEvent.COORDINATOR_LOST) or "failed" in e.text]
        assert not bad, [(e.kind, e.text) for e in bad]
    finally:
        ex.remove_node(CTX["node"])
        for c in clients.values():
            ex.remove_node(c["node"])
            c["node"].destroy_node()
        ex.shutdown()


def _header(node):
    from std_msgs.msg import Header
    return Header(stamp=node.get_clock().now().to_msg())


def test_an_invalid_mission_is_rejected_with_its_errors_and_sends_nothing():
    from imc_ros_msgs.msg import FormationStatus
    from imc_ros_msgs.srv import LoadMission
    # Two independent mistakes: a speed above the limits, a d_min above the offsets.
    text = (_mission_text()
            .replace("speed: 1.5", "speed: 9.0")
            .replace("d_min: 5.0", "d_min: 45.0"))
    assert text.count("9.0") and text.count("45.0")
    _wait_status("the idle coordinator", lambda s: s.phase == FormationStatus.PHASE_IDLE, 30.0)
    before = _requests_sent()
    resp = _call(LoadMission, "/formation/load_mission", LoadMission.Request(mission_yaml=text))
    assert not resp.success, resp
    assert resp.errors and all(e.strip() for e in resp.errors), resp.errors
    # Both come back, each once (not only the first the validation finds).
    assert len(resp.errors) == 2, resp.errors
    assert any("`speed`" in e and "9" in e for e in resp.errors), resp.errors
    assert any("`constraints.d_min`" in e and "45" in e for e in resp.errors), resp.errors
    # Garbage is rejected as well, with the parser's message.
    resp = _call(LoadMission, "/formation/load_mission", LoadMission.Request(mission_yaml="team: [1, 2"))
    assert not resp.success and resp.errors and "mission file" in resp.errors[0], resp.errors
    # Nothing changed: still idle, and no request went to any vehicle.
    s = _wait_status("a status after the rejections", lambda s: True, 10.0)
    assert s.phase == FormationStatus.PHASE_IDLE and s.mission_id == "" and not s.members, s
    wait_until(lambda: False, 1.0, spin=_spin)
    assert _requests_sent() == before, CTX["requests"]


def test_an_operator_loads_prepares_starts_watches_and_aborts():
    from imc_ros_msgs.msg import FormationEvent, FormationStatus, PlanControl, PlanControlState
    from imc_ros_msgs.srv import LoadMission
    resp = _call(LoadMission, "/formation/load_mission", LoadMission.Request(mission_yaml=_mission_text()))
    assert resp.success and not resp.errors, resp.errors
    s = _wait_status("the demo mission loaded and every link up",
                     lambda s: s.phase == FormationStatus.PHASE_LOADED and s.mission_id == "demo"
                     and [m.name for m in s.members] == VEHICLES and all(m.link_ok for m in s.members),
                     90.0)
    roles = [m.role for m in s.members]
    assert roles == [0, 1, 1], roles  # ROLE_MASTER, then the slaves

    r = _trigger("prepare")
    assert r.success, r.message
    _wait_status("the team in formation (prepared)", lambda s: s.phase == FormationStatus.PHASE_PREPARED,
                 240.0)

    n_requests = {v: len(CTX["requests"][v]) for v in VEHICLES}
    r = _trigger("start")
    assert r.success, r.message
    running = _wait_status("the mission running with a known progress",
                           lambda s: s.phase == FormationStatus.PHASE_RUNNING and s.team_progress >= 0.0,
                           60.0)
    # Every member got its START (the coordinator's channel through the bridge).
    for v in VEHICLES:
        assert wait_until(lambda v=v: any(q.op == PlanControl.OP_START and q.type == PlanControl.TYPE_REQUEST
                                          for q in CTX["requests"][v][n_requests[v]:]), 30.0, spin=_spin), \
            f"{v}: no START request seen"
    # Progress moves (the team advances along the track).
    p0 = running.team_progress
    moving = _wait_status("the team progress moving",
                          lambda s: s.phase == FormationStatus.PHASE_RUNNING and s.team_progress >= p0 + 3.0,
                          120.0)
    assert all(m.progress >= 0.0 for m in moving.members), moving.members

    # Two more clients send requests with colliding ids while the mission runs.
    _colliding_clients_during_the_mission("lauv_2")

    n_requests = {v: len(CTX["requests"][v]) for v in VEHICLES}
    n_events = len(CTX["events"])
    r = _trigger("abort")
    assert r.success, r.message
    _wait_status("the mission aborted", lambda s: s.phase == FormationStatus.PHASE_ABORTED, 30.0)
    # Every vehicle got a STOP request, and its vehicle acknowledged it.
    for v in VEHICLES:
        def stops(v=v):
            return [q for q in CTX["requests"][v][n_requests[v]:]
                    if q.op == PlanControl.OP_STOP and q.type == PlanControl.TYPE_REQUEST]
        assert wait_until(stops, 30.0, spin=_spin), f"{v}: no STOP request after abort" + _log_tail()
        ids = {q.request_id for q in stops()}
        assert wait_until(lambda v=v, ids=ids: any(
            r.request_id in ids and r.type == PlanControl.TYPE_SUCCESS for r in CTX["replies"][v]),
            30.0, spin=_spin), f"{v}: STOP {ids} not acknowledged: {CTX['replies'][v][-3:]}"
        assert wait_until(lambda v=v: CTX["pcs"][v] and CTX["pcs"][v][-1].state != PlanControlState.STATE_EXECUTING,
                          30.0, spin=_spin), f"{v}: still executing"
    # The events say so.
    assert wait_until(lambda: any(e.kind == FormationEvent.PHASE_CHANGE and "-> aborted" in e.text
                                  for e in CTX["events"][n_events:]), 20.0, spin=_spin), \
        [e.text for e in CTX["events"][n_events:]]


def test_the_readme_example_script_drives_the_team():
    from imc_ros_msgs.msg import FormationStatus
    n_status = len(CTX["status"])
    # The script is its own ROS node (process): it needs only the environment.
    out_path = os.path.join(CTX["dir"], "run_team.out")
    with open(out_path, "w", encoding="utf-8") as out_file:
        proc = subprocess.Popen(
            [sys.executable, SCRIPT, "--mission", MISSION, "--run-for", "8", "--timeout", "240"],
            stdout=out_file, stderr=subprocess.STDOUT, cwd=ROOT)
        deadline = time.monotonic() + 600.0
        while proc.poll() is None and time.monotonic() < deadline:
            _spin(0.2)  # keep our subscriptions drained meanwhile
        if proc.poll() is None:
            proc.kill()
        proc.wait()
    with open(out_path, encoding="utf-8", errors="replace") as f:
        out = f.read()
    assert proc.returncode == 0, f"run_team.py exited {proc.returncode}:\n{out}" + _log_tail()
    for line in ("loaded", "prepare: ", "start: ", "[running]", "abort: ", "mission over: [aborted]"):
        assert line in out, f"{line!r} not in the output:\n{out}"
    # The team really went through it: we saw the phases on the status topic.
    phases = [s.phase for s in CTX["status"][n_status:]]
    for p in (FormationStatus.PHASE_PREPARED, FormationStatus.PHASE_RUNNING, FormationStatus.PHASE_ABORTED):
        assert p in phases, phases[-20:]
