"""Runs the rclpy test suite: `python tests/python/run.py [module ...]`.
Exits non-zero on failure; the last line is "N passed, N failed"."""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from harness import run_modules  # noqa: E402

# Every module, in this order; each on a DDS domain of its own (harness.run_modules).
# test_viz once timed out in its set-up right after test_actions when the modules
# shared one domain (2026-12-18); with a domain per module it passes after it.
DEFAULT = ["test_cdr", "test_bridge", "test_params", "test_coordinator", "test_actions",
           "test_viz"]

if __name__ == "__main__":
    mods = sys.argv[1:] or [m for m in DEFAULT
                            if os.path.exists(os.path.join(os.path.dirname(__file__), m + ".py"))]
    passed, failed = run_modules(mods)
    print(f"{passed} passed, {failed} failed")
    sys.exit(1 if failed or not passed else 0)
