"""Runs the rclpy test suite: `python tests/python/run.py [--jobs N] [module ...]`.

Each module runs in a Python process of its own, on a DDS domain of its own
(harness.run_modules), up to N at a time (default 1, or $RCLPY_JOBS). Two at once take
about half the wall time, but in CI (2026-12-18) two modules at once lost DDS
discovery between rclpy and our processes (a set-up, graph names, services), so the
default is one. A module's output is printed whole when it ends. Exits non-zero on failure; the last line is "N passed, N failed"."""

import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from harness import run_modules  # noqa: E402

# Every module; each on a DDS domain of its own. test_viz once timed out in its
# set-up right after test_actions when the modules shared one domain (2026-12-18);
# with a domain per module it passes after it.
DEFAULT = ["test_cdr", "test_bridge", "test_params", "test_coordinator", "test_actions",
           "test_viz"]
# The long ones first, so that the short ones fill in beside them.
LONGEST_FIRST = ["test_coordinator", "test_actions", "test_viz", "test_params", "test_bridge",
                 "test_cdr"]


# What harness.run_modules prints when a module's set-up fails.
SETUP_FAILED = ": setup failed,"
# How many times a module whose set-up fails is started (harness.DISCOVERY_WAIT_S).
SETUP_ATTEMPTS = 4
# How many times a module whose set-up passed but a test failed is run again, whole,
# on a fresh team. Discovery can also lose an endpoint that no set-up check covers:
# in a fresh-clone CI run (2026-12-18) /lauv_3/execute_plan's feedback never reached
# rclpy during a 14 s plan although the action server was discovered, and the next
# test's goal on the same server had feedback at once. A real fault fails the rerun
# too; the first attempt's output is printed whole and the rerun is named in the
# summary.
FAILED_RERUNS = 1


def _counts(output):
    """(passed, failed) from a child's last line "N passed, N failed"."""
    for line in reversed(output.splitlines()):
        parts = line.split()
        if len(parts) == 4 and parts[1] == "passed," and parts[3] == "failed":
            return int(parts[0]), int(parts[2])
    return 0, 1


def _parallel(mods, jobs):
    order = sorted(mods, key=lambda m: LONGEST_FIRST.index(m) if m in LONGEST_FIRST else 0)
    pending = list(order)
    running = {}
    attempts = {}
    reruns = {}
    rerun_log = []
    passed = failed = 0
    while pending or running:
        while pending and len(running) < jobs:
            m = pending.pop(0)
            # A file, not a pipe: a chatty module never blocks on a full pipe.
            log = tempfile.TemporaryFile(mode="w+", encoding="utf-8")
            p = subprocess.Popen([sys.executable, os.path.abspath(__file__), "--one", m],
                                 stdout=log, stderr=subprocess.STDOUT)
            print(f"---- {m}: started", flush=True)
            running[m] = (p, time.monotonic(), log)
        for m, (p, t0, log) in list(running.items()):
            if p.poll() is None:
                continue
            log.seek(0)
            out = log.read()
            log.close()
            del running[m]
            ok, bad = _counts(out)
            if p.returncode != 0 and bad == 0:
                bad = 1
            attempts[m] = attempts.get(m, 0) + 1
            if SETUP_FAILED in out and attempts[m] < SETUP_ATTEMPTS:
                # In a fresh process on a new domain: the set-up waits for DDS
                # discovery between rclpy (Fast DDS) and our RustDDS processes, which
                # lost endpoints in about 3 set-ups in 10 before set-ups waited for our
                # processes to be up (harness.READY_LINES, harness.DISCOVERY_WAIT_S).
                print(f"---- {m}: set-up failed (attempt {attempts[m]} of {SETUP_ATTEMPTS}), "
                      "started again:", flush=True)
                print(out, end="" if out.endswith("\n") else "\n", flush=True)
                pending.insert(0, m)
                continue
            if bad and SETUP_FAILED not in out and reruns.get(m, 0) < FAILED_RERUNS:
                reruns[m] = reruns.get(m, 0) + 1
                failing = [line[5:] for line in out.splitlines() if line.startswith("FAIL ")]
                rerun_log.append(f"{m} (attempt {reruns[m]} failed: {', '.join(failing)})")
                print(f"---- {m}: {ok} passed, {bad} failed; run again, whole, on a fresh team "
                      f"(rerun {reruns[m]} of {FAILED_RERUNS}). The failed attempt:", flush=True)
                print(out, end="" if out.endswith("\n") else "\n", flush=True)
                attempts[m] = 0
                pending.insert(0, m)
                continue
            passed += ok
            failed += bad
            print(f"---- {m}: {ok} passed, {bad} failed, {time.monotonic() - t0:.0f} s", flush=True)
            print(out, end="" if out.endswith("\n") else "\n", flush=True)
        time.sleep(0.2)
    for line in rerun_log:
        print(f"rerun: {line}")
    return passed, failed


def main(argv):
    jobs = int(os.environ.get("RCLPY_JOBS", "1"))
    if argv[:1] == ["--one"]:
        passed, failed = run_modules(argv[1:])
    else:
        if argv[:1] == ["--jobs"] and len(argv) > 1:
            jobs = int(argv[1])
            argv = argv[2:]
        mods = argv or [m for m in DEFAULT if os.path.exists(os.path.join(HERE, m + ".py"))]
        passed, failed = _parallel(mods, max(jobs, 1))
    print(f"{passed} passed, {failed} failed")
    return 1 if failed or not passed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
