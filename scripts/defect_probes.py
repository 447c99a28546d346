#!/usr/bin/env python3
"""Replays the defects the hardening work fixed on two builds side by side and prints
a Markdown table: what each build does with the same bad input.

    git worktree add --detach /tmp/old 4a9a7e6 && (cd /tmp/old && cargo build --release --workspace)
    cargo build --release --workspace
    scripts/defect_probes.py --old /tmp/old [--new .]

Each probe is the reproduction of one defect, run as a user would (the CLI, a
config file, the FMU through ctypes), each in its own process under a timeout and a memory
limit, in a scratch folder. A probe reports the exit status (or "timeout" / "killed") and the
first line that matters; the verdict column says whether the build has the defect. The
regression tests of the classes are in the test suite; this script shows each defect on the
build before them (4a9a7e6, main before the hardening) and gone on this one.
"""
import argparse
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import textwrap
import xml.etree.ElementTree as ET

TIMEOUT_S = 15
MEM_LIMIT = 4 << 30


def limit_memory():
    resource.setrlimit(resource.RLIMIT_AS, (MEM_LIMIT, MEM_LIMIT))


def run(cmd, cwd, timeout=TIMEOUT_S, stdin=None):
    """(status, output): status is the exit code, 'timeout' or 'killed (signal N)'."""
    try:
        p = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout,
                           preexec_fn=limit_memory, input=stdin,
                           env={**os.environ, "RUST_BACKTRACE": "0"})
    except subprocess.TimeoutExpired as e:
        out = ""
        for part in (e.stdout, e.stderr):
            if part:
                out += part.decode(errors="replace") if isinstance(part, bytes) else part
        return "timeout", out
    if p.returncode < 0:
        return f"killed (signal {-p.returncode})", p.stdout + p.stderr
    return p.returncode, p.stdout + p.stderr


def gist(text, pattern=None, width=90):
    """The line of `text` matching `pattern` (or the last non-empty line), shortened."""
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    if pattern:
        hit = [ln for ln in lines if re.search(pattern, ln)]
        lines = hit or lines
    line = lines[-1] if lines else ""
    return line if len(line) <= width else line[: width - 3] + "..."


class Build:
    def __init__(self, root):
        self.root = os.path.abspath(root)
        self.bin = os.path.join(self.root, "target", "release")

    def exe(self, name):
        return os.path.join(self.bin, name)


# ---------------------------------------------------------------------------------- probes
# Each probe takes (build, scratch dir) and returns (defect present?, what happened).

FLIGHT_TOML = """
[vehicle]
m = 4.7
J = [0.366, 0.171, 0.391]
k_R = [6.0, 7.0, 6.0]
k_Omega = [2.5, 2.0, 2.5]
k_z = 2.5
k_v = 1.9
control_rate_hz = 50.0
[estimator]
k_p = 0.5
k_b = 0.015
lowpass_hz = [10.0, 40.0, 10.0]
[esc]
table = [[0.0, 1100.0], [2.0, 1200.0], [6.0, 1330.0], [12.0, 1460.0], [20.0, 1600.0], [28.0, 1750.0], [34.3, 1900.0]]
stop_us = 1000
[servos]
offset = [512.0, 512.0]
sign = [1.0, -1.0]
[failsafe]
stale_ms = 100.0
max_tilt_deg = 45.0
arm_max_tilt_deg = 10.0
[mission]
z_d = 0.6
"""


# The flight configuration's keys the build under test may spell the core's way (`stale_s`
# in s, one key per low-pass cut-off, `lidar_offset_m`): (regular expression, replacement).
RENAMED = [
    (r"stale_ms = ([0-9.e+-]+|inf|nan)",
     lambda m: f"stale_s = {float(m.group(1)) / 1000.0}"),
    (r"lowpass_hz = \[([^,]+), ([^,]+), ([^\]]+)\]",
     lambda m: f"acc_cutoff_hz = {m.group(1)}\ngyro_cutoff_hz = {m.group(2)}\nmag_cutoff_hz = {m.group(3)}"),
    (r"ground_offset_m", lambda m: "lidar_offset_m"),
]


def in_dialect(b, text):
    """`text` in the build's spelling of the flight configuration."""
    with open(os.path.join(b.root, "drone", "flight.toml")) as f:
        if "stale_ms" in f.read():
            return text
    for pattern, repl in RENAMED:
        text = re.sub(pattern, repl, text)
    return text


def flight_config(b, d, edit, field):
    """bicopter-flight on a config with one field changed. Fixed: the error names the field
    before any device is opened (the devices do not exist here)."""
    text = FLIGHT_TOML
    for old, new in edit:
        text = text.replace(old, new) if old in text else text + new
    text = in_dialect(b, text)
    if in_dialect(b, "stale_ms = 1") != "stale_ms = 1":
        field = {"stale_ms": "stale_s", "ground_offset_m": "lidar_offset_m"}.get(field, field)
    path = os.path.join(d, "flight.toml")
    with open(path, "w") as f:
        f.write(text)
    st, out = run([b.exe("bicopter-flight"), "--config", path, "--duration", "1",
                   "--imu", "stream:/nonexistent", "--lidar", "/nonexistent",
                   "--board", "/nonexistent", "--log", os.path.join(d, "f.csv")], d)
    named = field in out and st not in (0, 101)
    return not named, f"exit {st}: {gist(out, field if named else 'panick|rror')}"


def sim(b, d, args, name="track"):
    return run([b.exe("bicopter-sim"), name, "--out-dir", os.path.join(d, "out")] + args, d)


def params_file(d, **changes):
    text = "\n".join(f"{k} = {v}" for k, v in changes.items())
    path = os.path.join(d, "params.toml")
    with open(path, "w") as f:
        f.write(text + "\n")
    return path


def probe_sim_duration(b, d):
    st, out = sim(b, d, ["--duration", "1e300"], "stabilise-geometric")
    size = sum(os.path.getsize(os.path.join(r, f)) for r, _, fs in os.walk(d) for f in fs)
    when = f"timeout after {TIMEOUT_S} s" if st == "timeout" else f"exit {st}"
    return st == "timeout", f"{when}, {size / 1e6:.1f} MB written: {gist(out)}"


def probe_sim_rate(b, d):
    st, out = sim(b, d, ["--rate", "1e9", "--duration", "10"], "stabilise-geometric")
    size = sum(os.path.getsize(os.path.join(r, f)) for r, _, fs in os.walk(d) for f in fs)
    when = f"timeout after {TIMEOUT_S} s" if st == "timeout" else f"exit {st}"
    return st == "timeout" or st == 0, f"{when}, {size / 1e6:.1f} MB written: {gist(out)}"


def probe_params(field, value):
    def probe(b, d):
        p = params_file(d, **{field: value})
        st, out = sim(b, d, ["--params", p, "--duration", "2"], "stabilise-geometric")
        named = st not in (0, 101) and field in out
        return not named, f"exit {st}: {gist(out, field if named else None)}"
    return probe


def probe_motor_tau_inf(b, d):
    st, out = sim(b, d, ["--motor-tau", "inf", "--duration", "2"], "hover-drift")
    named = st not in (0, 101) and "motor" in out
    return not named, f"exit {st}: {gist(out, 'motor' if named else None)}"


def probe_truncate(b, d):
    out_dir = os.path.join(d, "out")
    sim(b, d, ["--duration", "1"])
    log = os.path.join(out_dir, "track.csv")
    before = os.path.getsize(log) if os.path.exists(log) else -1
    st, out = sim(b, d, ["--duration", "0"])
    after = os.path.getsize(log) if os.path.exists(log) else -1
    return after != before, f"exit {st}; track.csv {before} -> {after} bytes"


def probe_sil_killed(b, d):
    # a flight program that outlives the run, ignores the stop signal and then fails
    st, out = run([b.exe("bicopter-sil"), "--duration", "2", "--out", os.path.join(d, "sil"),
                   "--", "/bin/sh", "-c", "trap '' INT; sleep 4; exit 5"], d, timeout=30)
    return st == 0, f"exit {st}: {gist(out, 'xit|rror|fail')}"


def plant_xml(b):
    md = os.path.join(b.root, "modelDescription", "BicopterPlant.xml")
    root = ET.parse(md).getroot()
    vrs = {v.get("name"): int(v.get("valueReference")) for v in root.iter("ScalarVariable")}
    return root.get("guid"), vrs


FMI = r'''
import ctypes as C, struct, sys
lib, guid, vrs, case = sys.argv[1], sys.argv[2].encode(), eval(sys.argv[3]), sys.argv[4]
LOGGER = C.CFUNCTYPE(None, C.c_void_p, C.c_char_p, C.c_int, C.c_char_p, C.c_char_p, C.c_char_p)
class CB(C.Structure):
    _fields_ = [("logger", LOGGER), ("a", C.c_void_p), ("f", C.c_void_p), ("s", C.c_void_p), ("e", C.c_void_p)]
msgs = []
logger = LOGGER(lambda e, n, st, cat, fmt, m: msgs.append((m or b"").decode()))
cb = CB(logger, None, None, None, None)
d = C.CDLL(lib)
d.fmi2Instantiate.restype = C.c_void_p
d.fmi2Instantiate.argtypes = [C.c_char_p, C.c_int, C.c_char_p, C.c_char_p, C.POINTER(CB), C.c_int, C.c_int]
for f in ["fmi2FreeInstance", "fmi2EnterInitializationMode", "fmi2ExitInitializationMode"]:
    getattr(d, f).argtypes = [C.c_void_p]
d.fmi2FreeInstance.restype = None
d.fmi2SetupExperiment.argtypes = [C.c_void_p, C.c_int, C.c_double, C.c_double, C.c_int, C.c_double]
d.fmi2DoStep.argtypes = [C.c_void_p, C.c_double, C.c_double, C.c_int]
d.fmi2SetReal.argtypes = d.fmi2GetReal.argtypes = [C.c_void_p, C.POINTER(C.c_uint), C.c_size_t, C.POINTER(C.c_double)]
d.fmi2GetFMUstate.argtypes = [C.c_void_p, C.POINTER(C.c_void_p)]
d.fmi2SerializedFMUstateSize.argtypes = [C.c_void_p, C.c_void_p, C.POINTER(C.c_size_t)]
d.fmi2SerializeFMUstate.argtypes = [C.c_void_p, C.c_void_p, C.c_char_p, C.c_size_t]
d.fmi2DeSerializeFMUstate.argtypes = [C.c_void_p, C.c_char_p, C.c_size_t, C.POINTER(C.c_void_p)]
def inst():
    return d.fmi2Instantiate(b"p", 1, guid, b"file:///tmp", C.byref(cb), 0, 0)
def setr(i, name, x):
    d.fmi2SetReal(i, (C.c_uint * 1)(vrs[name]), 1, (C.c_double * 1)(x))
def getr(i, name):
    v = (C.c_double * 1)()
    d.fmi2GetReal(i, (C.c_uint * 1)(vrs[name]), 1, v)
    return v[0]
def init(i, **params):
    d.fmi2SetupExperiment(i, 0, 0.0, 0.0, 0, 0.0)
    for k, v in params.items():
        setr(i, k, v)
    d.fmi2EnterInitializationMode(i)
    d.fmi2ExitInitializationMode(i)
last = lambda: (msgs[-1] if msgs else "")[:80]
if case == "stale":
    # free then instantiate until the allocator hands back the freed address (at most 50)
    for _ in range(50):
        a = inst(); d.fmi2FreeInstance(a)
        b = inst()
        if a == b:
            break
        d.fmi2FreeInstance(b)
    init(b)
    st = d.fmi2DoStep(a, 0.0, 0.01, 1)
    print(f"RESULT reused={a == b} doStep(freed)={st} {last()}")
elif case == "bigstep":
    a = inst(); init(a)
    print(f"RESULT doStep(1e6 s)={d.fmi2DoStep(a, 0.0, 1e6, 1)} {last()}")
elif case == "hmax":
    a = inst(); init(a, h_max=1e-300)
    print(f"RESULT doStep(0.02 s, h_max 1e-300)={d.fmi2DoStep(a, 0.0, 0.02, 1)} {last()}")
elif case == "state":
    a = inst(); init(a, **{"xi0[3]": 0.123456789})
    s = C.c_void_p(); d.fmi2GetFMUstate(a, C.byref(s))
    n = C.c_size_t(); d.fmi2SerializedFMUstateSize(a, s, C.byref(n))
    buf = C.create_string_buffer(n.value); d.fmi2SerializeFMUstate(a, s, buf, n.value)
    raw = buf.raw
    key = struct.pack("<d", 0.123456789)
    k = raw.find(key)
    if k < 0:
        sys.exit("xi0[3] not found in the serialised state")
    bad = raw[:k] + struct.pack("<d", float("nan")) + raw[k + 8:]
    out = C.c_void_p()
    st = d.fmi2DeSerializeFMUstate(a, bad, len(bad), C.byref(out))
    print(f"RESULT deserialize(z = NaN)={st} {last()}")
elif case == "initmode":
    a = inst()
    d.fmi2SetupExperiment(a, 0, 0.0, 0.0, 0, 0.0)
    setr(a, "phi0", 0.5)
    d.fmi2EnterInitializationMode(a)
    print(f"RESULT R[3,2] in Initialization Mode={getr(a, 'R[3,2]'):.4f} (sin 0.5 = 0.4794)")
'''


def returned_ok(line):
    """Whether the probed FMI call (`name(args)=STATUS`) returned fmi2OK."""
    return re.search(r"\)=0\b", line) is not None


def fmu_probe(case, defect):
    def probe(b, d):
        guid, vrs = plant_xml(b)
        lib = os.path.join(b.bin, "libbicopter_plant_fmu.so")
        st, out = run([sys.executable, "-c", FMI, lib, guid, repr(vrs), case], d)
        line = gist(out, "^RESULT").removeprefix("RESULT ")
        return (st == "timeout" or (st == 0 and defect(line))), f"{st if st != 0 else ''} {line}".strip()
    return probe


def so3_project(b, d):
    """controller::so3::project on a finite matrix with one entry of 1e18."""
    crate = os.path.join(d, "probe")
    os.makedirs(os.path.join(crate, "src"))
    with open(os.path.join(crate, "Cargo.toml"), "w") as f:
        f.write(textwrap.dedent(f"""
            [package]
            name = "probe"
            version = "0.0.0"
            edition = "2021"
            [dependencies]
            controller = {{ path = "{os.path.join(b.root, 'controller')}" }}
            [workspace]
            """))
    with open(os.path.join(crate, "src", "main.rs"), "w") as f:
        f.write(textwrap.dedent("""
            fn main() {
                let mut m = controller::so3::Mat3::identity();
                m[(0, 1)] = 1e18;
                let r = controller::so3::project(&m);
                println!("returned, det {:.3}", r.determinant());
            }
            """))
    target = os.path.join(tempfile.gettempdir(), "defect-probe-target")
    st, out = run(["cargo", "build", "--release", "--quiet", "--target-dir", target], crate,
                  timeout=600)
    if st != 0:
        return None, f"probe did not build: {gist(out)}"
    st, out = run([os.path.join(target, "release", "probe")], crate)
    return st == "timeout", f"{st}: {gist(out)}"


def gimbal_log(b, d, edit=None):
    """A short rig log from `gimbal_rig run --fast`, rows changed by `edit`."""
    log = os.path.join(d, "rig.csv")
    st, out = run([b.exe("gimbal_rig"), "run", "--fast", "--duration", "8", "--freq", "1",
                   "--out", log], d, timeout=60)
    if st != 0:
        return None
    if edit:
        with open(log) as f:
            lines = f.read().splitlines()
        head = [i for i, ln in enumerate(lines) if ln.startswith("t,")][0]
        cols = lines[head].split(",")
        lines = lines[: head + 1] + [edit(cols, ln) for ln in lines[head + 1:]]
        with open(log, "w") as f:
            f.write("\n".join(lines) + "\n")
    return log


def probe_report_late_t(b, d):
    # one sample, at t = 3008 s: the chart's span is tiny against t
    log = gimbal_log(b, d, lambda cols, line: line)
    if log is None:
        return None, "no log"
    with open(log) as f:
        lines = f.read().splitlines()
    head = [i for i, ln in enumerate(lines) if ln.startswith("t,")][0]
    ti = lines[head].split(",").index("t")
    last = lines[-1].split(",")
    last[ti] = repr(float(last[ti]) + 3000.0)
    with open(log, "w") as f:
        f.write("\n".join(lines[: head + 1] + [",".join(last)]) + "\n")
    st, out = run([b.exe("gimbal_rig"), "report", log, "--warmup", "0",
                   "--out", os.path.join(d, "rep")], d)
    return st not in (0, 1), f"{st}: {gist(out, 'memory|panick|rror|report')}"


def probe_lowpass(b, d):
    log = gimbal_log(b, d)
    if log is None:
        return None, "no log"
    # the settings block, in the log's comment or its sidecar
    for name in os.listdir(d):
        path = os.path.join(d, name)
        if not os.path.isfile(path):
            continue
        with open(path) as f:
            text = f.read()
        with open(path, "w") as f:
            text = re.sub(r"lowpass_hz\s*=\s*\[[^\]]*\]", "lowpass_hz = [-5.0, 0.0, 1e308]", text)
            text = re.sub(r'"lowpass_hz":\[[^\]]*\]', '"lowpass_hz":[-5.0,0.0,1e308]', text)
            # a version 2 log names the three cut-offs
            text = re.sub(r"acc_cutoff_hz\s*=\s*[0-9.]+", "acc_cutoff_hz = -5.0", text)
            f.write(re.sub(r'"acc_cutoff_hz":[0-9.]+', '"acc_cutoff_hz":-5.0', text))
    st, out = run([b.exe("gimbal_rig"), "tune", log, "--out", os.path.join(d, "g.toml")], d,
                  timeout=120)
    word = "lowpass|cutoff"
    named = st not in (0, 101) and re.search(word, out) is not None
    return not named, f"exit {st}: {gist(out, word if named else None)}"


PROBES = [
    ("1 unbounded", "`gimbal_rig report` on a one-sample log at t = 3008 s (4 GiB limit)", probe_report_late_t),
    ("1 unbounded", "plant `fmi2DoStep` of 1e6 s", fmu_probe("bigstep", returned_ok)),
    ("1 unbounded", "plant `h_max = 1e-300`, one 20 ms step", fmu_probe("hmax", returned_ok)),
    ("1 unbounded", "`so3::project`, one entry 1e18", so3_project),
    ("1 unbounded", "`bicopter-sim --duration 1e300`", probe_sim_duration),
    ("1 unbounded", "`bicopter-sim --rate 1e9`", probe_sim_rate),
    ("2 panics", "`bicopter-flight`, `control_rate_hz = 1e-300`",
     lambda b, d: flight_config(b, d, [("control_rate_hz = 50.0", "control_rate_hz = 1e-300")], "control_rate_hz")),
    ("3 validation", "drone `[lidar] ground_offset_m = 5`",
     lambda b, d: flight_config(b, d, [("[mission]", "[lidar]\nground_offset_m = 5.0\n[mission]")], "ground_offset_m")),
    ("3 validation", "drone `[estimator] vertical_omega = -4`",
     lambda b, d: flight_config(b, d, [("k_b = 0.015", "k_b = 0.015\nvertical_omega = -4.0")], "vertical_omega")),
    ("3 validation", "drone `[failsafe] stale_ms = inf`",
     lambda b, d: flight_config(b, d, [("stale_ms = 100.0", "stale_ms = inf")], "stale_ms")),
    ("3 validation", "drone servo `offset = [2000, 512]`",
     lambda b, d: flight_config(b, d, [("offset = [512.0, 512.0]", "offset = [2000.0, 512.0]")], "offset")),
    ("3 validation", "params `c_t = 1e-300`", probe_params("c_t", "1e-300")),
    ("3 validation", "`--motor-tau inf`", probe_motor_tau_inf),
    ("3 validation", "log cut-offs `[-5, 0, 1e308]` Hz", probe_lowpass),
    ("4 write before validate", "`bicopter-sim track` then `--duration 0`", probe_truncate),
    ("5 exit 0 with garbage", "`bicopter-sil`, flight program exits 5 after the run", probe_sil_killed),
    ("7 FMU", "stale handle after free + instantiate",
     fmu_probe("stale", lambda s: "doStep(freed)=0" in s)),
    ("7 FMU", "deserialised state with a NaN value (`xi0[3]`)", fmu_probe("state", returned_ok)),
    ("7 FMU", "plant outputs in Initialization Mode, `phi0 = 0.5`",
     fmu_probe("initmode", lambda s: "=-0.4794" not in s and "=0.4794" not in s)),
]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old", required=True, help="checkout built with `cargo build --release --workspace` (main before the hardening)")
    ap.add_argument("--new", default=os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                    help="this checkout, built the same way (default)")
    ap.add_argument("--only", help="run the probes whose description contains this text")
    a = ap.parse_args()
    builds = [("old", Build(a.old)), ("new", Build(a.new))]
    for label, b in builds:
        for exe in ["bicopter-sim", "bicopter-flight", "bicopter-sil", "gimbal_rig"]:
            if not os.path.exists(b.exe(exe)):
                sys.exit(f"{label}: {b.exe(exe)} is missing: run `cargo build --release --workspace` in {b.root}")
    print("| class | input | old build | new build |")
    print("|---|---|---|---|")
    failures = 0
    for cls, what, probe in PROBES:
        if a.only and a.only not in what:
            continue
        cells = []
        for label, b in builds:
            d = tempfile.mkdtemp(prefix=f"probe-{label}-")
            try:
                defect, text = probe(b, d)
            finally:
                shutil.rmtree(d, ignore_errors=True)
            mark = {True: "defect", False: "ok", None: "n/a"}[defect]
            cells.append(f"{mark}: {text}".replace("|", "/"))
            if label == "new" and defect is not False:
                failures += 1
        print(f"| {cls} | {what} | {cells[0]} | {cells[1]} |", flush=True)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
