#!/usr/bin/env python3
"""Send a formation mission as a ROS 2 action (/formation/run_mission).

    run_mission_action.py config/missions/demo.yaml                 # run it to the end
    run_mission_action.py config/missions/demo.yaml --cancel-after 20

Prints the feedback (phase, team progress, each member) and the result (outcome,
summary). Exits 0 when the mission completed (or was canceled as asked).
"""
import argparse
import json
import time

import rclpy
from rclpy.action import ActionClient
from imc_ros_msgs.action import RunMission

ap = argparse.ArgumentParser()
ap.add_argument("mission")
ap.add_argument("--cancel-after", type=float, help="cancel the goal after S seconds")
args = ap.parse_args()

rclpy.init()
node = rclpy.create_node("run_mission_action")
client = ActionClient(node, RunMission, "/formation/run_mission")
if not client.wait_for_server(timeout_sec=30.0):
    raise SystemExit("/formation/run_mission not available (is the coordinator running?)")
t0 = time.monotonic()


def on_feedback(msg):
    f = msg.feedback
    members = ", ".join(f"{m.name} {m.progress:.0f}% err {m.error:.1f} m" for m in f.members)
    print(f"feedback t={time.monotonic() - t0:.1f} phase={f.phase} "
          f"team={f.team_progress:.1f}% [{members}]", flush=True)


with open(args.mission, encoding="utf-8") as f:
    goal = RunMission.Goal(mission_yaml=f.read())
sent = client.send_goal_async(goal, feedback_callback=on_feedback)
rclpy.spin_until_future_complete(node, sent, timeout_sec=30.0)
handle = sent.result()
if handle is None or not handle.accepted:
    raise SystemExit("goal rejected (another mission running?)")
result = handle.get_result_async()
while not result.done():
    rclpy.spin_once(node, timeout_sec=0.1)
    if args.cancel_after is not None and time.monotonic() - t0 > args.cancel_after:
        print("canceling", flush=True)
        rclpy.spin_until_future_complete(node, handle.cancel_goal_async(), timeout_sec=30.0)
        args.cancel_after = None
r = result.result().result
print(f"result: {r.outcome} success={r.success} errors={list(r.errors)}")
if r.summary_json:
    s = json.loads(r.summary_json)
    print(f"summary: mission {s['mission']}, outcome {s['outcome']}")
node.destroy_node()
rclpy.shutdown()
raise SystemExit(0 if r.success or r.outcome == "canceled" else 1)
