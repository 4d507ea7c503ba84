"""A tiny test runner (no pytest needed): test modules define `test_*` functions;
`run.py` calls them in order and prints "N passed, N failed" as its last line.

Shared helpers: paths, building messages from JSON, the CDR padding walker, and
the rigs the live modules start: a simulated three-vehicle team (`Team`: lauv_sim
--team, one imc_bridge for the three, formation_coordinator, all separate
processes on loopback) and the processes' logs.
"""

import fcntl
import importlib
import math
import os
import random
import re
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import traceback

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
TARGET = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))


def cargo_bin(name, example=False):
    """Path of a binary built by launch_scripts/test_rclpy.sh (debug profile)."""
    sub = os.path.join("debug", "examples") if example else "debug"
    return os.path.join(TARGET, sub, name)


def ros_class(ros_type):
    """'pkg/msg/Name', 'pkg/srv/Name_Request' or 'pkg/action/Name_Goal' -> the rclpy class."""
    pkg, kind, name = ros_type.split("/")
    module = importlib.import_module(f"{pkg}.{kind}")
    if kind == "srv" and ("_Request" in name or "_Response" in name):
        service, part = name.rsplit("_", 1)
        return getattr(getattr(module, service), part)
    if kind == "action":
        action, part = name.rsplit("_", 1)
        return getattr(getattr(module, action), part)
    return getattr(module, name)


EMPTY_MEMBER = "structure_needs_at_least_one_member"


def _nested_class(slot_type):
    return ros_class("/".join(slot_type.namespaces + [slot_type.name]))


def set_fields(msg, values):
    """Fills an rclpy message from a dict (as serde_json writes the Rust value).
    Every field of the message must be in `values` and vice versa."""
    from rosidl_parser.definition import AbstractNestedType, NamespacedType

    fields = list(msg.get_fields_and_field_types().keys())
    if not fields and set(values) == {EMPTY_MEMBER}:
        return msg  # an empty ROS structure: one placeholder byte on the wire
    if set(fields) != set(values.keys()):
        raise AssertionError(
            f"{type(msg).__name__}: field sets differ: ROS {sorted(fields)} vs Rust {sorted(values)}"
        )
    for name, slot in zip(fields, msg.SLOT_TYPES):
        value = values[name]
        if isinstance(slot, NamespacedType):
            set_fields(getattr(msg, name), value)
        elif isinstance(slot, AbstractNestedType) and isinstance(slot.value_type, NamespacedType):
            cls = _nested_class(slot.value_type)
            items = []
            for v in value:
                item = cls()
                set_fields(item, v)
                items.append(item)
            setattr(msg, name, items)
        elif getattr(slot, "typename", None) == "octet" and isinstance(value, int):
            setattr(msg, name, bytes([value]))  # ROS `byte` is bytes of length 1 in rclpy
        else:
            setattr(msg, name, value)
    return msg


_BASIC_SIZES = {
    "boolean": 1, "octet": 1, "char": 1, "uint8": 1, "int8": 1,
    "uint16": 2, "int16": 2, "uint32": 4, "int32": 4, "float": 4,
    "uint64": 8, "int64": 8, "double": 8,
}


class CdrWalker:
    """Walks an XCDR1 sample of `msg` (its own serialisation) and records which
    byte offsets are alignment padding. Fast CDR leaves padding uninitialised,
    so byte equality is defined on the non-padding bytes."""

    def __init__(self, data):
        self.data = data
        self.pos = 4  # after the encapsulation header; alignment is relative to it
        self.padding = set()

    def align(self, n):
        pad = (-(self.pos - 4)) % n
        self.padding.update(range(self.pos, self.pos + pad))
        self.pos += pad

    def u32(self):
        self.align(4)
        v = int.from_bytes(self.data[self.pos:self.pos + 4], "little")
        self.pos += 4
        return v

    def walk_slot(self, slot, value):
        from rosidl_parser.definition import (AbstractSequence, AbstractString, AbstractWString,
                                              Array, BasicType, NamespacedType)
        if isinstance(slot, BasicType):
            size = _BASIC_SIZES[slot.typename]
            self.align(size)
            self.pos += size
        elif isinstance(slot, AbstractWString):
            raise AssertionError("wstring not supported")
        elif isinstance(slot, AbstractString):
            n = self.u32()
            self.pos += n
        elif isinstance(slot, NamespacedType):
            self.walk_msg(value)
        elif isinstance(slot, Array):
            for v in value:
                self.walk_slot(slot.value_type, v)
        elif isinstance(slot, AbstractSequence):
            n = self.u32()
            if n != len(value):
                raise AssertionError(f"sequence length {n} != {len(value)}")
            for v in value:
                self.walk_slot(slot.value_type, v)
        else:
            raise AssertionError(f"unsupported slot {slot}")

    def walk_msg(self, msg):
        if not msg.get_fields_and_field_types():
            self.pos += 1  # the placeholder byte of an empty structure
            return
        for name, slot in zip(msg.get_fields_and_field_types().keys(), msg.SLOT_TYPES):
            self.walk_slot(slot, getattr(msg, name))


def compare_cdr(ours, theirs, msg):
    """None if `ours` (Rust) equals `theirs` (rclpy) on every non-padding byte
    and our padding is zero; else a description of the first difference.

    rclpy may end a sample with up to 3 bytes of padding to a 4-byte boundary
    (it does for empty structures); those bytes are padding too."""
    walker = CdrWalker(theirs)
    walker.walk_msg(msg)
    end = walker.pos
    tail = len(theirs) - end
    if tail < 0 or tail > 3 or (tail and len(theirs) % 4):
        return f"walker ended at {end}, rclpy sample has {len(theirs)} bytes"
    if len(ours) != end:
        return f"length {len(ours)} (Rust) != {end} (rclpy, without end padding)"
    for i, (a, b) in enumerate(zip(ours, theirs)):
        if i in walker.padding:
            if a != 0:
                return f"padding byte {i} is {a:#04x} in Rust"
        elif a != b:
            return (f"byte {i}: Rust {a:#04x} != rclpy {b:#04x}; "
                    f"Rust ...{ours[max(0, i - 8):i + 8].hex()} rclpy ...{theirs[max(0, i - 8):i + 8].hex()}")
    return None


def short(x, n=400):
    s = str(x)
    return s if len(s) <= n else s[:n] + "..."


# DDS discovery between rclpy (Fast DDS 2.14) and our RustDDS processes loses
# endpoints for good when both start at the same time. Captures on lo (2026-12-18)
# show where: Fast DDS requests our first SEDP announcements (the DATA(w) of a
# participant's earliest endpoints), gets them and acknowledges them, and yet never
# reports those endpoints (so whole nodes, or the coordinator, stay unseen). Probe
# set-ups (test_coordinator's, 20-30 each): 3-5 in 20 lost endpoints when rclpy and
# the team started together, 4 in 30 when the team started 1 s after rclpy, 1 in 20
# after 3 s; none when rclpy joined a team that was up (0 in 20 three seconds after
# the start, 0 in 30 with the wait below).
#
# So a module starts its processes first and waits until each has logged that its
# nodes are up (READY_LINES: the line comes after a node's last DDS endpoint is
# created), then JOIN_SETTLE_S more for the announcements to go out; only then does
# it start rclpy.
READY_LINES = {
    "imc_bridge": re.compile(r"imc_bridge /\S+: started"),
    "formation_coordinator": re.compile(r"formation_coordinator up: "),
}
JOIN_SETTLE_S = 1.0

# How long a set-up then waits for discovery. When it works it takes 0.05-0.5 s.
# When it did not (before the wait above), a minute did not help. If a set-up still
# fails, run.py starts the module again, fresh (new processes, new domain), up to
# SETUP_ATTEMPTS times; a module with a failed test is run once more, whole
# (run.FAILED_RERUNS).
DISCOVERY_WAIT_S = 20.0


def wait_until(pred, timeout, interval=0.05, spin=None):
    """Polls `pred` (spinning `spin(interval)` if given) until true or timeout."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if spin is not None:
            spin(interval)
        v = pred()
        if v:
            return v
        if spin is None:
            time.sleep(interval)
    return pred()


def free_port():
    """A TCP port free on 127.0.0.1 now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def east_of(lat, lon, metres):
    """The point `metres` east of (lat, lon) (spherical, for start positions)."""
    return lat, lon + math.degrees(metres / (6371000.0 * math.cos(math.radians(lat))))


# The demo mission (config/missions/demo.yaml): the master's lead-in point X;
# the slaves sit 30 m east and west of it, each heading north (for A).
DEMO_X = (41.1850, -8.7062)
DEMO_VEHICLES = ["lauv_1", "lauv_2", "lauv_3"]
DEMO_OFFSETS_EAST = [0.0, 30.0, -30.0]


class Processes:
    """Child processes of one module, each logging to <folder>/<name>.log."""

    def __init__(self, prefix):
        self._tmp = tempfile.TemporaryDirectory(prefix=prefix)
        self.dir = self._tmp.name
        self.procs = []
        self.logs = {}

    def start(self, name, args, rust_log="info,rustdds=error,ros2_client=error"):
        log = open(os.path.join(self.dir, f"{name}.log"), "w", encoding="utf-8")
        self.logs[name] = log.name
        # $RCLPY_RUST_LOG, for diagnosis, replaces every process's log filter.
        env = dict(os.environ, RUST_LOG=os.environ.get("RCLPY_RUST_LOG", rust_log))
        p = subprocess.Popen([cargo_bin(name)] + args, env=env, stdout=log, stderr=subprocess.STDOUT)
        self.procs.append(p)
        return p

    def start_sim(self, name, imc_id, port, start=None):
        """One lauv_sim on TCP `port` (no UDP, no announces), optionally at start=(lat, lon)."""
        args = ["--name", name, "--imc-id", imc_id, "--tcp-port", str(port), "--no-udp",
                "--discovery-port", "0", "--boot-time", "0.5"]
        if start is not None:
            args += ["--lat", str(start[0]), "--lon", str(start[1])]
        return self.start("lauv_sim", args, rust_log="warn,rustdds=error")

    def wait_up(self, expected, timeout=30.0):
        """Waits until each process in `expected` (name -> count) has logged its
        readiness line that many times (READY_LINES: each is logged once a node's DDS
        endpoints exist), then JOIN_SETTLE_S more. Raises AssertionError, with the
        logs' tails, if a process is not up within `timeout` s or has exited."""
        deadline = time.monotonic() + timeout
        while True:
            missing = {}
            for name, count in expected.items():
                try:
                    with open(self.logs[name], encoding="utf-8", errors="replace") as f:
                        seen = len(READY_LINES[name].findall(f.read()))
                except OSError:
                    seen = 0
                if seen < count:
                    missing[name] = f"{seen} of {count}"
            if not missing:
                time.sleep(JOIN_SETTLE_S)
                return
            dead = [p.args[0] for p in self.procs if p.poll() is not None]
            if dead or time.monotonic() > deadline:
                tails = "".join(self.log_tail(n) for n in missing)
                raise AssertionError(f"not up: {missing}; exited: {dead}{tails}")
            time.sleep(0.05)

    def log_tail(self, name="formation_coordinator", lines=30):
        try:
            with open(self.logs[name], encoding="utf-8", errors="replace") as f:
                return f"\n--- last lines of {name}.log ---\n" + "".join(f.readlines()[-lines:])
        except (KeyError, OSError):
            return ""

    def stop(self):
        """Last started first (the coordinator before the bridges, the sims last), each
        waited for: the next module's team never meets this one's processes."""
        for p in reversed(self.procs):
            if p.poll() is None:
                p.terminate()
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        self.procs.clear()
        keep = os.environ.get("RCLPY_KEEP_LOGS")
        if keep:
            # For diagnosis: every module's process logs, kept under $RCLPY_KEEP_LOGS.
            shutil.copytree(self.dir, os.path.join(keep, os.path.basename(self.dir)))
        self._tmp.cleanup()


def close_module(ctx, rig="team", clients=()):
    """The teardown of a live module: its action `clients` and its node destroyed,
    rclpy shut down, then its processes (`ctx[rig]`: a Team or Processes) stopped,
    last started first."""
    import rclpy
    for name in clients:
        if name in ctx:
            ctx[name].destroy()
    node = ctx.get("node")
    if node is not None:
        node.destroy_node()
    if rclpy.ok():
        rclpy.shutdown()
    procs = ctx.get(rig)
    if procs is not None:
        procs.stop()


def team_files(folder, sim_prefix, bridge_header=(), vehicles=DEMO_VEHICLES,
               offsets_east=DEMO_OFFSETS_EAST, origin=DEMO_X):
    """The lauv_sim --team file and the imc_bridge --vehicles file of a team on
    free ports; `bridge_header`: lines before `vehicles:` (e.g. a `bridge:` block)."""
    ports = [free_port() for _ in vehicles]
    sims = ["vehicles:"]
    bridges = list(bridge_header) + ["vehicles:"]
    for i, (name, east, port) in enumerate(zip(vehicles, offsets_east, ports)):
        lat, lon = east_of(origin[0], origin[1], east)
        sims += [
            f"  - name: {sim_prefix}-{i + 1}",
            f"    imc_id: {0xD1 + i}",
            f"    lat_deg: {lat:.7f}",
            f"    lon_deg: {lon:.7f}",
            "    heading_deg: 0.0",
            f"    tcp_port: {port}",
            "    udp_port: null",
            "    announce_ports: []",
            "    boot_time_s: 0.5",
        ]
        bridges += [
            f"  - name: {name}",
            f"    link: tcp://127.0.0.1:{port}",
            f"    bridge_imc_id: {0x4001 + i}",
            f"    vehicle_imc_id: {0xD1 + i}",
        ]
    team = os.path.join(folder, "team.yaml")
    bridges_file = os.path.join(folder, "vehicles.yaml")
    with open(team, "w", encoding="utf-8") as f:
        f.write("\n".join(sims) + "\n")
    with open(bridges_file, "w", encoding="utf-8") as f:
        f.write("\n".join(bridges) + "\n")
    return team, bridges_file


class Team(Processes):
    """The simulated demo team: lauv_sim --team, imc_bridge --vehicles (one
    process, three nodes) and formation_coordinator with `coordinator_args`."""

    def __init__(self, prefix, sim_prefix, coordinator_args, bridge_header=()):
        super().__init__(prefix)
        self.vehicles = list(DEMO_VEHICLES)
        team, bridges = team_files(self.dir, sim_prefix, bridge_header)
        self.start("lauv_sim", ["--team", team])
        self.start("imc_bridge", ["--vehicles", bridges, "--localhost-only"])
        self.start("formation_coordinator", ["--localhost"] + list(coordinator_args))
        self.wait_up({"imc_bridge": len(self.vehicles), "formation_coordinator": 1})


def lease_domain():
    """An exclusive DDS domain (1-99) for one module, from the Rust tests' pool and
    leased the same way (tests/dds_domain/mod.rs): a flock on
    $TMPDIR/imc_ros2-dds-domains/<id>.lock. Returns (id, the open lock file: closing
    it ends the lease). Domains up to 99 keep every DDS port below 32768, out of
    Linux's ephemeral range, where a TCP connection of the rig could take a port a
    participant needs (100-199, used before, sit inside it)."""
    folder = os.path.join(os.environ.get("TMPDIR", "/tmp"), "imc_ros2-dds-domains")
    os.makedirs(folder, exist_ok=True)
    ids = list(range(1, 100))
    random.shuffle(ids)
    for i in ids:
        f = open(os.path.join(folder, f"{i}.lock"), "w")
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return i, f
        except OSError:
            f.close()
    raise RuntimeError("every DDS domain 1-99 is leased")


def run_modules(module_names):
    """Each module on a DDS domain of its own (its rclpy context and every process
    it starts): a module never meets the previous one's participants, whatever
    they left in flight."""
    passed = failed = 0
    for mod_name in module_names:
        domain, lease = lease_domain()
        os.environ["ROS_DOMAIN_ID"] = str(domain)
        try:
            p, f = _run_module(mod_name)
        finally:
            lease.close()
        passed += p
        failed += f
    return passed, failed


def _run_module(mod_name):
    """Set-up, every test, teardown of one module: (passed, failed)."""
    passed = failed = 0
    mod = importlib.import_module(mod_name)
    tests = [(n, f) for n, f in vars(mod).items() if n.startswith("test_") and callable(f)]
    setup = getattr(mod, "setup_module", None)
    teardown = getattr(mod, "teardown_module", None)
    try:
        if setup:
            setup()
    except Exception:
        traceback.print_exc()
        print(f"FAIL {mod_name}: setup failed, {len(tests)} tests not run")
        # What the set-up started is stopped all the same.
        if teardown:
            try:
                teardown()
            except Exception:
                traceback.print_exc()
        return 0, len(tests)
    try:
        for name, fn in tests:
            t0 = time.monotonic()
            try:
                fn()
                passed += 1
                print(f"ok   {mod_name}.{name} ({time.monotonic() - t0:.1f} s)", flush=True)
            except Exception:
                failed += 1
                print(f"FAIL {mod_name}.{name}", flush=True)
                traceback.print_exc()
    finally:
        if teardown:
            try:
                teardown()
            except Exception:
                traceback.print_exc()
    return passed, failed
