"""The ROS 2 actions from a real rclpy ActionClient: /<v>/execute_plan on a bridge and
/formation/run_mission on the coordinator, against a simulated three-vehicle team
(lauv_sim --team, imc_bridge --vehicles, formation_coordinator, separate processes on
loopback). For each action: the goal is accepted, feedback comes at >= 1 Hz, the
result arrives, a cancel mid-way is answered and ends the goal CANCELED, and a second
goal while one runs is rejected (the documented rule for both). The README's action
script (examples/rclpy/run_mission_action.py) runs a short mission to the end.

execute_plan goals go to lauv_3, which the short missions (lauv_1 + lauv_2) leave
alone. Every wait is for a condition, with generous timeouts."""

import json
import math
import os
import subprocess
import sys
import time

from harness import DEMO_X as X
from harness import DISCOVERY_WAIT_S, ROOT, Team, close_module, wait_until


SCRIPT = os.path.join(ROOT, "examples", "rclpy", "run_mission_action.py")
PLAN_VEHICLE = "lauv_3"
CTX = {}

# Two vehicles, a 40 m straight track from A (20 m north of lauv_1's start, so the
# lead-in point X is where the team already is): about half a minute of mission.
SHORT_MISSION = """\
name: actions_short
team:
  - { name: lauv_1, role: master }
  - { name: lauv_2, role: slave, east: 30.0, north: 0.0 }
waypoints:
  - { lat: 41.18518, lon: -8.7062 }
  - { lat: 41.18554, lon: -8.7062 }
speed: 1.5
depth: 0.0
speed_limits: { min: 0.5, max: 2.0 }
constraints:
  epsilon: { percent: 20 }
  d_min: 5.0
  master_wait_max: 30.0
  master_waits_per_slave: 1
  resume_fraction: 0.5
  infeasible_violations: 5
  infeasible_duration: 60.0
  link_timeout: 10.0
method:
  kind: stop_and_wait
  progress_source: geometric
  wait_behaviour: station_keeping
  tc1_check: position_error
  lead_in: 20.0
"""


def _log_tail(name="formation_coordinator", lines=30):
    team = CTX.get("team")
    return team.log_tail(name, lines) if team is not None else ""


def _spin(t):
    import rclpy
    rclpy.spin_once(CTX["node"], timeout_sec=t)


def _latched():
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    return QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


def setup_module():
    import rclpy
    from rclpy.action import ActionClient
    from imc_ros_msgs.action import ExecutePlan, RunMission
    from imc_ros_msgs.msg import FormationStatus, PlanControlState
    from std_msgs.msg import String
    # The demo team, bridge watchdog 5 s, an idle coordinator.
    CTX["team"] = Team("test_actions_", "lauv-act", [],
                       bridge_header=("bridge:", "  watchdog:", "    timeout_s: 5.0"))
    CTX["dir"] = CTX["team"].dir
    rclpy.init()
    node = rclpy.create_node("rclpy_action_test")
    CTX["node"] = node
    CTX["status"] = []
    CTX["audit"] = []
    CTX["pcs"] = []
    node.create_subscription(FormationStatus, "/formation/status", CTX["status"].append, 10)
    node.create_subscription(String, f"/{PLAN_VEHICLE}/imc/audit", CTX["audit"].append, 50)
    node.create_subscription(PlanControlState, f"/{PLAN_VEHICLE}/imc/plan_control_state",
                             CTX["pcs"].append, _latched())
    CTX["plan"] = ActionClient(node, ExecutePlan, f"/{PLAN_VEHICLE}/execute_plan")
    CTX["mission"] = ActionClient(node, RunMission, "/formation/run_mission")
    for name in ("plan", "mission"):
        assert CTX[name].wait_for_server(timeout_sec=DISCOVERY_WAIT_S), \
            f"{name}: action server not discovered" + _log_tail()
    ok = wait_until(lambda: CTX["status"] and CTX["pcs"], DISCOVERY_WAIT_S, spin=_spin)
    assert ok, "no coordinator status or no lauv_3 plan state" + _log_tail()


def teardown_module():
    close_module(CTX, "team", clients=("plan", "mission"))


def _send(client, goal, feedback, timeout=30.0):
    """Sends a goal; returns its handle (accepted or not). feedback gets (time, msg)."""
    import rclpy
    future = client.send_goal_async(
        goal, feedback_callback=lambda m: feedback.append((time.monotonic(), m.feedback)))
    rclpy.spin_until_future_complete(CTX["node"], future, timeout_sec=timeout)
    assert future.done(), "no answer to the goal" + _log_tail()
    return future.result()


def _result(handle, timeout):
    import rclpy
    future = handle.get_result_async()
    rclpy.spin_until_future_complete(CTX["node"], future, timeout_sec=timeout)
    assert future.done(), f"no result within {timeout} s" + _log_tail()
    return future.result()


def _cancel(handle):
    import rclpy
    future = handle.cancel_goal_async()
    rclpy.spin_until_future_complete(CTX["node"], future, timeout_sec=30.0)
    assert future.done(), "the cancel was not answered" + _log_tail()
    return future.result()


def _rate_ok(feedback):
    """Feedback came at >= 1 Hz on average while the goal ran (the servers send 2 Hz)."""
    times = [t for t, _ in feedback]
    assert len(times) >= 3, f"only {len(times)} feedback messages"
    rate = (len(times) - 1) / (times[-1] - times[0])
    assert rate >= 1.0, f"feedback at {rate:.2f} Hz"


def _goto_plan(plan_id, north_m):
    """A one-Goto plan for lauv_3 (it starts 30 m west of X): north_m metres north."""
    from imc_ros_msgs.msg import Maneuver, PlanManeuver, PlanSpecification
    lon = X[1] - math.degrees(30.0 / (6371000.0 * math.cos(math.radians(X[0]))))
    lat = X[0] + math.degrees(north_m / 6371000.0)
    m = Maneuver(maneuver_type=Maneuver.GOTO)
    g = m.goto_maneuver
    g.timeout, g.lat, g.lon, g.z, g.z_units = 600, math.radians(lat), math.radians(lon), 0.0, 1
    g.speed, g.speed_units, g.roll, g.pitch, g.yaw = 1.5, 0, -1.0, -1.0, -1.0
    return PlanSpecification(plan_id=plan_id, start_man_id="goto_1",
                             maneuvers=[PlanManeuver(maneuver_id="goto_1", data=m)])


def _audit(pred):
    records = [json.loads(s.data) for s in CTX["audit"]]
    return [r for r in records if pred(r)]


def test_execute_plan_runs_a_plan_with_feedback_and_rejects_a_second_goal():
    from action_msgs.msg import GoalStatus
    from imc_ros_msgs.action import ExecutePlan
    feedback = []
    handle = _send(CTX["plan"], ExecutePlan.Goal(plan_specification=[_goto_plan("action_goto", 25.0)]),
                   feedback)
    assert handle.accepted, "the goal was rejected" + _log_tail("imc_bridge")
    uuid = bytes(handle.goal_id.uuid).hex()
    # A second goal while the first runs is rejected (documented: no preemption).
    assert wait_until(lambda: feedback, 30.0, spin=_spin), "no feedback" + _log_tail("imc_bridge")
    second = _send(CTX["plan"], ExecutePlan.Goal(plan_id="another"), [])
    assert not second.accepted, "a second goal on the same vehicle was accepted"
    r = _result(handle, 180.0)
    assert r.status == GoalStatus.STATUS_SUCCEEDED, (r.status, r.result)
    assert r.result.outcome == ExecutePlan.Result.OUTCOME_SUCCEEDED, r.result
    assert r.result.plan_id == "action_goto" and r.result.request_id > 0, r.result
    _rate_ok(feedback)
    executing = [f for _, f in feedback if f.state == 3 and f.plan_id == "action_goto"]
    assert executing and any(f.man_id == "goto_1" and f.man_type == 450 for f in executing), \
        [(f.state, f.plan_id, f.man_id) for _, f in feedback[-5:]]
    assert any(f.progress >= 0.0 for f in executing), [f.progress for f in executing]
    # The goal went through the bridge's single entry point: audited with the goal's
    # UUID and our DDS GUID, under the IMC id the bridge allocated; the second goal's
    # rejection is audited too.
    mine = f"execute_plan/{uuid}"
    assert wait_until(lambda: _audit(lambda a: a["client"] == mine and a["source"] == "action"
                                     and a["action"] == "forwarded"), 10.0, spin=_spin), \
        [s.data for s in CTX["audit"][-5:]]
    rec = _audit(lambda a: a["client"] == mine and a["action"] == "forwarded")[0]
    assert rec["op"] == "START" and rec["imc_request_id"] == r.result.request_id, rec
    assert len(rec["client_guid"]) == 32 and rec["outcome"] == "success", rec
    assert _audit(lambda a: a["source"] == "action" and a["action"] == "rejected"
                  and "still running" in a["reason"]), [s.data for s in CTX["audit"][-5:]]


def test_execute_plan_cancel_stops_the_plan():
    from action_msgs.msg import GoalStatus
    from imc_ros_msgs.action import ExecutePlan
    from imc_ros_msgs.msg import PlanControlState
    feedback = []
    handle = _send(CTX["plan"], ExecutePlan.Goal(plan_specification=[_goto_plan("action_long", 400.0)]),
                   feedback)
    assert handle.accepted
    assert wait_until(lambda: any(f.state == PlanControlState.STATE_EXECUTING and f.plan_id == "action_long"
                                  for _, f in feedback), 60.0, spin=_spin), \
        [(f.state, f.plan_id) for _, f in feedback[-5:]]
    resp = _cancel(handle)
    assert resp.return_code == 0, resp  # ERROR_NONE: canceling
    assert [bytes(g.goal_id.uuid) for g in resp.goals_canceling] == [bytes(handle.goal_id.uuid)], resp
    r = _result(handle, 60.0)
    assert r.status == GoalStatus.STATUS_CANCELED, (r.status, r.result)
    assert r.result.outcome == ExecutePlan.Result.OUTCOME_CANCELED, r.result
    assert "STOP confirmed" in r.result.info, r.result
    # The vehicle stopped the plan.
    assert wait_until(lambda: CTX["pcs"][-1].state != PlanControlState.STATE_EXECUTING, 30.0, spin=_spin), \
        CTX["pcs"][-1]
    # A cancel of a goal that is over is answered and changes nothing.
    again = _cancel(handle)
    assert again.return_code != 0 and not again.goals_canceling, again


def test_run_mission_with_an_invalid_mission_ends_rejected_with_its_errors():
    from action_msgs.msg import GoalStatus
    from imc_ros_msgs.action import RunMission
    handle = _send(CTX["mission"], RunMission.Goal(mission_yaml=SHORT_MISSION.replace("speed: 1.5", "speed: 9.0")),
                   [])
    assert handle.accepted
    r = _result(handle, 30.0)
    assert r.status == GoalStatus.STATUS_ABORTED and r.result.outcome == "rejected", r.result
    assert any("`speed`" in e for e in r.result.errors), r.result.errors
    assert not r.result.success


def test_run_mission_rejects_a_second_goal_and_cancel_aborts_the_team():
    from action_msgs.msg import GoalStatus
    from imc_ros_msgs.action import RunMission
    from imc_ros_msgs.msg import FormationStatus
    feedback = []
    handle = _send(CTX["mission"], RunMission.Goal(mission_yaml=SHORT_MISSION), feedback)
    assert handle.accepted, "mission goal rejected" + _log_tail()
    assert wait_until(lambda: len(feedback) >= 4, 60.0, spin=_spin), "no feedback" + _log_tail()
    _rate_ok(feedback)
    f = feedback[-1][1]
    assert [m.name for m in f.members] == ["lauv_1", "lauv_2"], f.members
    second = _send(CTX["mission"], RunMission.Goal(mission_yaml=SHORT_MISSION), [])
    assert not second.accepted, "a second mission goal was accepted"
    resp = _cancel(handle)
    assert resp.return_code == 0 and len(resp.goals_canceling) == 1, resp
    r = _result(handle, 60.0)
    assert r.status == GoalStatus.STATUS_CANCELED, (r.status, r.result)
    assert r.result.outcome == "canceled" and not r.result.success, r.result
    summary = json.loads(r.result.summary_json)
    assert summary["mission"] == "actions_short" and summary["outcome"] == "aborted", summary
    n = len(CTX["status"])
    assert wait_until(lambda: any(s.phase == FormationStatus.PHASE_ABORTED for s in CTX["status"][n:]),
                      30.0, spin=_spin), "the team was not aborted" + _log_tail()


def test_the_readme_action_script_runs_a_mission_to_the_end():
    from imc_ros_msgs.msg import FormationStatus
    path = os.path.join(CTX["dir"], "short.yaml")
    with open(path, "w", encoding="utf-8") as f:
        f.write(SHORT_MISSION)
    out_path = os.path.join(CTX["dir"], "run_mission_action.out")
    n_status = len(CTX["status"])
    with open(out_path, "w", encoding="utf-8") as out_file:
        proc = subprocess.Popen([sys.executable, SCRIPT, path], stdout=out_file,
                                stderr=subprocess.STDOUT, cwd=ROOT)
        deadline = time.monotonic() + 400.0
        while proc.poll() is None and time.monotonic() < deadline:
            _spin(0.2)
        if proc.poll() is None:
            proc.kill()
        proc.wait()
    with open(out_path, encoding="utf-8", errors="replace") as f:
        out = f.read()
    assert proc.returncode == 0, f"run_mission_action.py exited {proc.returncode}:\n{out}" + _log_tail()
    assert "result: completed success=True" in out, out
    assert "summary: mission actions_short, outcome done" in out, out
    times = [float(line.split("t=")[1].split()[0]) for line in out.splitlines()
             if line.startswith("feedback t=")]
    _rate_ok([(t, None) for t in times])
    phases = [s.phase for s in CTX["status"][n_status:]]
    for p in (FormationStatus.PHASE_RUNNING, FormationStatus.PHASE_DONE):
        assert p in phases, phases[-20:]
