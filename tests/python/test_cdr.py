"""The CDR bytes the Rust structs produce equal rclpy's own serialisation of the
same values, for every custom message and every standard type the bridge uses;
and rclpy's bytes decode to the same values in Rust."""

import json
import subprocess

from harness import cargo_bin, compare_cdr, ros_class, set_fields, short

SAMPLES = []


def setup_module():
    out = subprocess.run([cargo_bin("ros_cdr_samples", example=True)],
                         check=True, capture_output=True, text=True, timeout=60).stdout
    SAMPLES.extend(json.loads(line) for line in out.splitlines() if line.strip())
    assert len(SAMPLES) >= 20, f"only {len(SAMPLES)} samples"


def _expected(sample):
    return set_fields(ros_class(sample["type"])(), sample["value"])


def _normalised(msg):
    """The message as rclpy sees it after the wire: float32 fields rounded."""
    from rclpy.serialization import deserialize_message, serialize_message
    return deserialize_message(serialize_message(msg), type(msg))


def test_every_custom_interface_has_a_sample():
    import os
    from harness import ROOT
    names = set()
    for kind in ("msg", "srv", "action"):
        for f in os.listdir(os.path.join(ROOT, "msg", kind)):
            base = f.rsplit(".", 1)[0]
            if kind == "msg":
                names.add(f"imc_ros_msgs/msg/{base}")
            elif kind == "action":
                for part in ("Goal", "Result", "Feedback"):
                    names.add(f"imc_ros_msgs/action/{base}_{part}")
            else:
                names.add(f"imc_ros_msgs/srv/{base}_Request")
                names.add(f"imc_ros_msgs/srv/{base}_Response")
    have = {s["type"] for s in SAMPLES}
    missing = sorted(names - have)
    assert not missing, f"no Rust sample for {missing}"


def test_rust_bytes_equal_rclpy_serialisation():
    from rclpy.serialization import serialize_message
    failures = []
    for s in SAMPLES:
        msg = _expected(s)
        theirs = serialize_message(msg)
        ours = bytes.fromhex(s["cdr"])
        diff = compare_cdr(ours, theirs, msg)
        if diff:
            failures.append(f"{s['type']}: {diff}")
    assert not failures, "\n".join(failures)


def test_rclpy_decodes_rust_bytes_to_the_same_values():
    from rclpy.serialization import deserialize_message
    failures = []
    for s in SAMPLES:
        cls = ros_class(s["type"])
        got = deserialize_message(bytes.fromhex(s["cdr"]), cls)
        want = _normalised(_expected(s))
        if got != want:
            failures.append(f"{s['type']}: {short(got)} != {short(want)}")
    assert not failures, "\n".join(failures)


def test_rust_decodes_rclpy_bytes_to_the_same_values():
    from rclpy.serialization import serialize_message
    failures = []
    for s in SAMPLES:
        theirs = serialize_message(_expected(s)).hex()
        out = subprocess.run([cargo_bin("ros_cdr_samples", example=True), "--decode", s["type"], theirs],
                             capture_output=True, text=True, timeout=30)
        if out.returncode != 0:
            failures.append(f"{s['type']}: decode failed: {out.stderr.strip()}")
            continue
        back = _normalised(set_fields(ros_class(s["type"])(), json.loads(out.stdout)))
        want = _normalised(_expected(s))
        if back != want:
            failures.append(f"{s['type']}: {short(back)} != {short(want)}")
    assert not failures, "\n".join(failures)


def test_a_changed_field_is_detected():
    # The comparison must be able to fail: flip one value and expect a difference.
    from rclpy.serialization import serialize_message
    s = next(x for x in SAMPLES if x["type"] == "imc_ros_msgs/msg/EstimatedState")
    msg = _expected(s)
    msg.alt = msg.alt + 1.0
    assert compare_cdr(bytes.fromhex(s["cdr"]), serialize_message(msg), msg) is not None
