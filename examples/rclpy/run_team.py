#!/usr/bin/env python3
"""Drive a formation team from a stock rclpy script, using only the
coordinator's ROS services and topics (namespace /formation).

    run_team.py --mission config/missions/demo.yaml              # run to the end
    run_team.py --mission config/missions/demo.yaml --run-for 20 # abort after 20 s

Needs rclpy, std_srvs and imc_ros_msgs (launch_scripts/setup_rclpy.sh puts them
in .venv-ros) and a running team: formation_coordinator (without --autostart)
and one imc_bridge per vehicle, e.g. launch_scripts/sim_team.sh.

Steps: load_mission, wait until every member's link is up, prepare, wait until
the team is in formation (PREPARED), start, print /formation/status once a
second until the mission is done (or abort it after --run-for seconds, or on
Ctrl-C). Exits 0 when the mission ended as asked, 1 otherwise.
"""

import argparse
import sys
import time

import rclpy
from rclpy.signals import SignalHandlerOptions
from imc_ros_msgs.msg import FormationStatus
from imc_ros_msgs.srv import LoadMission
from std_srvs.srv import Trigger

PHASES = {getattr(FormationStatus, n): n[len("PHASE_"):].lower()
          for n in dir(FormationStatus) if n.startswith("PHASE_")}
ACTIVE = (FormationStatus.PHASE_PREPARING, FormationStatus.PHASE_PREPARED,
          FormationStatus.PHASE_RUNNING)


class Operator:
    def __init__(self, node):
        self.node = node
        self.status = None
        node.create_subscription(FormationStatus, "/formation/status", self._on_status, 10)

    def _on_status(self, msg):
        self.status = msg

    def call(self, srv_type, name, request, timeout=30.0):
        client = self.node.create_client(srv_type, f"/formation/{name}")
        if not client.wait_for_service(timeout_sec=timeout):
            raise RuntimeError(f"/formation/{name} is not available (is the coordinator running?)")
        future = client.call_async(request)
        rclpy.spin_until_future_complete(self.node, future, timeout_sec=timeout)
        if future.result() is None:
            raise RuntimeError(f"/formation/{name} did not answer within {timeout} s")
        return future.result()

    def trigger(self, name):
        resp = self.call(Trigger, name, Trigger.Request())
        print(f"{name}: {resp.message}", flush=True)
        if not resp.success:
            raise RuntimeError(f"{name} refused: {resp.message}")

    def wait_for(self, what, pred, timeout):
        """Spins until pred(status) holds; prints the status once a second."""
        deadline = time.monotonic() + timeout
        last_print = 0.0
        while time.monotonic() < deadline:
            rclpy.spin_once(self.node, timeout_sec=0.1)
            s = self.status
            if s is not None and time.monotonic() - last_print >= 1.0:
                last_print = time.monotonic()
                print(describe(s), flush=True)
            if s is not None and pred(s):
                return s
        raise RuntimeError(f"timed out after {timeout:.0f} s waiting for {what}")


def describe(s):
    members = ", ".join(
        f"{m.name} {m.progress:.0f}% err {m.error:.1f} m{'' if m.link_ok else ' LINK DOWN'}"
        for m in s.members)
    return f"[{PHASES.get(s.phase, s.phase)}] {s.mission_id} team {s.team_progress:.1f}%: {members}"


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--mission", required=True, help="mission YAML file (config/missions/)")
    p.add_argument("--run-for", type=float, metavar="S",
                   help="abort the mission this many seconds after it started")
    p.add_argument("--timeout", type=float, default=300.0, metavar="S",
                   help="give up waiting for any one step after this long (default 300)")
    args = p.parse_args()
    with open(args.mission, encoding="utf-8") as f:
        mission_yaml = f.read()

    # No rclpy signal handler: Ctrl-C raises KeyboardInterrupt, so the script
    # can still abort the team before it exits.
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node("run_team")
    op = Operator(node)
    try:
        return drive(op, mission_yaml, args)
    except KeyboardInterrupt:
        if op.status is not None and op.status.phase in ACTIVE:
            print("interrupted: aborting the mission", file=sys.stderr)
            op.trigger("abort")
        return 1
    except RuntimeError as e:
        print(f"run_team.py: {e}", file=sys.stderr)
        return 1
    finally:
        node.destroy_node()
        rclpy.shutdown()


def drive(op, mission_yaml, args):
    resp = op.call(LoadMission, "load_mission", LoadMission.Request(mission_yaml=mission_yaml))
    if not resp.success:
        print("mission rejected:\n  " + "\n  ".join(resp.errors), file=sys.stderr)
        return 1
    print(f"mission {args.mission} loaded", flush=True)
    op.wait_for("every member's link",
                lambda s: s.phase == FormationStatus.PHASE_LOADED and s.members
                and all(m.link_ok for m in s.members), args.timeout)
    op.trigger("prepare")
    s = op.wait_for("the team in formation",
                    lambda s: s.phase in (FormationStatus.PHASE_PREPARED, FormationStatus.PHASE_ABORTED),
                    args.timeout)
    if s.phase != FormationStatus.PHASE_PREPARED:
        print("the mission was aborted while getting in formation", file=sys.stderr)
        return 1
    op.trigger("start")
    op.wait_for("running", lambda s: s.phase != FormationStatus.PHASE_PREPARED, args.timeout)
    started = time.monotonic()
    limit = args.timeout if args.run_for is None else args.run_for
    s = op.wait_for("the end of the mission",
                    lambda s: s.phase != FormationStatus.PHASE_RUNNING
                    or (args.run_for is not None and time.monotonic() - started >= args.run_for),
                    limit + 1.0)
    asked = s.phase == FormationStatus.PHASE_RUNNING  # --run-for is over
    if asked:
        op.trigger("abort")
        s = op.wait_for("aborted", lambda s: s.phase == FormationStatus.PHASE_ABORTED, 60.0)
    print(f"mission over: {describe(s)}", flush=True)
    return 0 if asked or s.phase == FormationStatus.PHASE_DONE else 1


if __name__ == "__main__":
    sys.exit(main())
