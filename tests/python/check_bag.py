#!/usr/bin/env python3
"""Open a rosbag2 bag (MCAP storage) with two independent Python readers and
decode every message:

* rosbags (pip `rosbags`): reads metadata.yaml and the MCAP file; standard
  types are decoded with rosbags' own ROS 2 Jazzy definitions (so a wrong
  hand-written schema in the bag shows up), other types with the schema
  stored in the bag.
* mcap-ros2-support (pip `mcap-ros2-support`): decodes with the schemas in
  the MCAP file only.

Usage: check_bag.py BAG_DIR

Set-up (what CI runs):
  python3.11 -m venv .venv-bag && .venv-bag/bin/pip install rosbags mcap-ros2-support
  IMC_BAG_PYTHON=.venv-bag/bin/python cargo test --test bag_roundtrip --test bag_record

Exit status 0 when both readers decode every message and agree on the
counts in metadata.yaml; 1 otherwise (the reason is printed).
"""

import sys
from collections import Counter
from pathlib import Path


def check_rosbags(bag: Path) -> Counter:
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore, get_types_from_msg

    store = get_typestore(Stores.ROS2_JAZZY)
    counts: Counter = Counter()
    with Reader(bag) as reader:
        extra = {}
        for conn in reader.connections:
            if conn.msgtype not in store.types:
                extra.update(get_types_from_msg(conn.msgdef.data, conn.msgtype))
        store.register(extra)
        for conn, _stamp, raw in reader.messages():
            msg = store.deserialize_cdr(raw, conn.msgtype)
            # Round trip: the bytes must be exactly what a ROS peer sends.
            again = store.serialize_cdr(msg, conn.msgtype)
            if bytes(again) != bytes(raw):
                raise SystemExit(
                    f"rosbags: {conn.topic} ({conn.msgtype}) re-serialises differently"
                )
            counts[conn.topic] += 1
        expected = {c.topic: c.msgcount for c in reader.connections}
        if dict(counts) != {k: v for k, v in expected.items() if v}:
            raise SystemExit(f"rosbags: decoded {dict(counts)}, metadata says {expected}")
        if sum(counts.values()) != reader.message_count:
            raise SystemExit("rosbags: message_count disagrees with decoded messages")
    return counts


def check_mcap_ros2(bag: Path) -> Counter:
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    counts: Counter = Counter()
    files = sorted(bag.glob("*.mcap")) if bag.is_dir() else [bag]
    if not files:
        raise SystemExit(f"mcap-ros2-support: no .mcap file in {bag}")
    for path in files:
        with open(path, "rb") as f:
            reader = make_reader(f, decoder_factories=[DecoderFactory()])
            header = reader.get_header()
            if header.profile != "ros2":
                raise SystemExit(f"mcap: profile {header.profile!r}, expected 'ros2'")
            for schema, channel, _message, decoded in reader.iter_decoded_messages():
                if schema.encoding != "ros2msg" or channel.message_encoding != "cdr":
                    raise SystemExit(f"mcap: {channel.topic} is not ros2msg/cdr")
                if "offered_qos_profiles" not in channel.metadata:
                    raise SystemExit(f"mcap: {channel.topic} has no offered_qos_profiles")
                if decoded is None:
                    raise SystemExit(f"mcap: {channel.topic} did not decode")
                counts[channel.topic] += 1
    return counts


def main() -> int:
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    bag = Path(sys.argv[1])
    a = check_rosbags(bag)
    b = check_mcap_ros2(bag)
    if a != b:
        print(f"readers disagree: rosbags {dict(a)} mcap {dict(b)}", file=sys.stderr)
        return 1
    for topic, n in sorted(a.items()):
        print(f"  {topic}: {n}")
    print(f"ok: {sum(a.values())} messages on {len(a)} topics decoded by rosbags and mcap-ros2-support")
    return 0


if __name__ == "__main__":
    sys.exit(main())
