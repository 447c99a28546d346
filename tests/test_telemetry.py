"""The flight binary's MAVLink telemetry and parameters, with pymavlink as the ground station
on SIL flights (`bicopter-sil --telemetry`): the messages against the truth and the flight
logs after the NED / FRD conversion, the state in HEARTBEAT, STATUSTEXT for a pre-arm
refusal and a failsafe, and the parameter protocol (the whole list; a set refused while
armed, accepted and persisted while disarmed, a bad value refused by name)."""
import contextlib
import csv
import math
import re
import os
import socket
import subprocess
import sys
import threading
import time

import pytest
from pymavlink.dialects.v20 import common as mavlink2

from bicopter_tools import ROOT

SIL = os.path.join(ROOT, "target", "release", "bicopter-sil")
CONFIG = os.path.join(ROOT, "drone", "flight.toml")


class Station:
    """A ground station on a loopback UDP port: every datagram kept with its arrival, the
    messages parsed by pymavlink; `send` answers the vehicle where it last spoke from."""

    def __init__(self):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.2)
        self.port = self.sock.getsockname()[1]
        self.mav = mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)
        self.msgs, self.vehicle, self.stop = [], None, False
        self.lock = threading.Lock()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        parser = mavlink2.MAVLink(None)
        while not self.stop:
            try:
                data, addr = self.sock.recvfrom(4096)
            except socket.timeout:
                continue
            self.vehicle = addr
            for m in parser.parse_buffer(data) or []:
                with self.lock:
                    self.msgs.append(m)

    def of(self, kind):
        with self.lock:
            return [m for m in self.msgs if m.get_type() == kind]

    def send(self, msg):
        self.sock.sendto(msg.pack(self.mav), self.vehicle)

    def wait(self, pred, timeout=20.0):
        t0 = time.time()
        while time.time() - t0 < timeout:
            with self.lock:
                hit = [m for m in self.msgs if pred(m)]
            if hit:
                return hit
            time.sleep(0.02)
        raise AssertionError("no such message within the timeout")

    def texts(self):
        """The STATUSTEXTs as (severity, text), joined the way QGroundControl and MAVProxy
        join a long text: the chunks of one nonzero id in chunk_seq order, up to the first
        shorter than 50 bytes; a text of id 0 is whole."""
        whole, chunks = [], {}
        for m in self.of("STATUSTEXT"):
            if m.id == 0:
                whole.append((m.severity, m.text))
                continue
            part = chunks.setdefault(m.id, [])
            part.append((m.chunk_seq, m.text))
            if len(m.text.encode()) < 50:
                assert [c for c, _ in part] == list(range(len(part))), part
                whole.append((m.severity, "".join(t for _, t in part)))
        return whole

    def wait_text(self, pred, timeout=20.0):
        t0 = time.time()
        while time.time() - t0 < timeout:
            hit = [t for s, t in self.texts() if pred(s, t)]
            if hit:
                return hit
            time.sleep(0.02)
        raise AssertionError(f"no such text within the timeout: {self.texts()}")

    def close(self):
        self.stop = True
        self.thread.join()
        self.sock.close()


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def landed_runs(gcs):
    """The EXTENDED_SYS_STATE landed states as received, and their runs (each change once)."""
    landed = [m.landed_state for m in gcs.of("EXTENDED_SYS_STATE")]
    return landed, [s for i, s in enumerate(landed) if i == 0 or landed[i - 1] != s]


# one flight: each landed state in its turn, none coming back
FLIGHT_ORDER = [mavlink2.MAV_LANDED_STATE_ON_GROUND, mavlink2.MAV_LANDED_STATE_TAKEOFF,
                mavlink2.MAV_LANDED_STATE_IN_AIR, mavlink2.MAV_LANDED_STATE_LANDING,
                mavlink2.MAV_LANDED_STATE_ON_GROUND]


def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def test_a_lockstep_flight_seen_from_a_ground_station(tmp_path):
    """Take-off, hold, figure-eight with the flow module, then the position source cut: the
    failsafe's descent lands. Someone rocks the vehicle during its first calibration."""
    gcs = Station()
    out = tmp_path / "flight"
    duration = 40.0
    try:
        r = subprocess.run([SIL, "--lockstep", "--config", CONFIG, "--position", "flow",
                            "--mission", os.path.join(ROOT, "drone", "missions", "figure-eight.toml"),
                            "--rock", "0.3,1.5", "--position-cut-at", "30", "--duration", str(duration),
                            "--telemetry", f"127.0.0.1:{gcs.port}", "--out", str(out)],
                           capture_output=True, text=True, timeout=300)
        time.sleep(0.5)
    finally:
        gcs.close()
    assert r.returncode == 3, r.stderr  # the failsafe's exit code
    truth = rows(out / "truth.csv")
    log = [x for x in rows(out / "flight.csv") if x["roll"] != ""]
    # HEARTBEAT at 1 Hz of the flight's clock, arming and landing in base_mode
    hb = gcs.of("HEARTBEAT")
    assert abs(len(hb) - duration) <= 2, len(hb)
    armed = [bool(m.base_mode & mavlink2.MAV_MODE_FLAG_SAFETY_ARMED) for m in hb]
    first = armed.index(True)
    assert not any(armed[:first]) and not all(armed[first:]), armed
    assert hb[0].system_status == mavlink2.MAV_STATE_CALIBRATING
    assert any(m.system_status == mavlink2.MAV_STATE_ACTIVE for m in hb)
    # ATTITUDE: the estimate of the flight log in NED / FRD (roll, -pitch, -yaw) to f32
    # rounding, and within 0.5 deg of the truth in NWU / FLU in the air: take-off, hold,
    # figure-eight and the failsafe's descent
    by_t = {round(float(x["t"]), 2): x for x in truth}
    est = {round(float(x["t"]), 2): x for x in log}
    att = gcs.of("ATTITUDE")
    assert len(att) > 0.9 * duration * 10
    worst = {"take-off and hold": 0.0, "figure-eight": 0.0, "descent": 0.0}
    for m in att:
        t = round(m.time_boot_ms / 1000, 2)
        e = est[t]
        assert abs(m.roll - float(e["roll"])) < 1e-5 and abs(m.pitch + float(e["pitch"])) < 1e-5
        assert abs(wrap(m.yaw + float(e["yaw"]))) < 1e-5
        x = by_t[t]
        if float(x["z"]) < 0.05:
            continue  # on the ground
        d = max(abs(m.roll - float(x["phi"])), abs(m.pitch + float(x["theta"])),
                abs(wrap(m.yaw + float(x["psi"]))))
        part = "take-off and hold" if t < 13.0 else "figure-eight" if t < 30.0 else "descent"
        worst[part] = max(worst[part], d)
    print("ATTITUDE against the truth, worst:",
          ", ".join(f"{k} {math.degrees(v):.3f} deg" for k, v in worst.items()))
    assert all(math.degrees(v) < 0.5 for v in worst.values()), worst
    assert min(worst.values()) > 0.0  # every part was seen in the air
    # ATTITUDE_QUATERNION: the same attitude
    for m in gcs.of("ATTITUDE_QUATERNION")[::10]:
        assert abs(m.q1 ** 2 + m.q2 ** 2 + m.q3 ** 2 + m.q4 ** 2 - 1) < 1e-5
    # LOCAL_POSITION_NED: the flight log's estimate, y and z reversed, within 1 cm
    pos = gcs.of("LOCAL_POSITION_NED")
    assert len(pos) > 0.9 * duration * 10
    for m in pos:
        x = est[round(m.time_boot_ms / 1000, 2)]
        assert abs(m.x - float(x["x_est"])) < 0.01 and abs(m.y + float(x["y_est"])) < 0.01
        assert abs(m.z + float(x["z_est"])) < 0.01 and abs(m.vx - float(x["vx_est"])) < 0.01
    # DISTANCE_SENSOR (the lidar, cm) and OPTICAL_FLOW_RAD (the flow module)
    ds = gcs.of("DISTANCE_SENSOR")
    assert ds and all(m.orientation == mavlink2.MAV_SENSOR_ROTATION_PITCH_270 for m in ds)
    assert max(m.current_distance for m in ds) > 50
    flow = gcs.of("OPTICAL_FLOW_RAD")
    assert len(flow) > 0.5 * duration * 10 and all(m.integration_time_us > 0 for m in flow)
    # SYS_STATUS with the board's battery; EXTENDED_SYS_STATE through the flight
    ss = gcs.of("SYS_STATUS")
    assert ss and all(m.voltage_battery == 22200 for m in ss[5:])
    landed, runs = landed_runs(gcs)
    assert landed[0] == mavlink2.MAV_LANDED_STATE_ON_GROUND
    for state in (mavlink2.MAV_LANDED_STATE_IN_AIR, mavlink2.MAV_LANDED_STATE_LANDING):
        assert state in landed, state
    assert landed[-1] == mavlink2.MAV_LANDED_STATE_ON_GROUND
    # each state in its turn, none coming back (no flicker at the lidar's noise)
    assert runs == [s for s in FLIGHT_ORDER if s in runs], runs
    # STATUSTEXT: the pre-arm refusal with its code, the failsafe, the landing
    texts = gcs.texts()
    print("\n".join(t for _, t in texts))
    assert any(t.startswith("PREARM 2: calibration refused") for _, t in texts), texts
    assert any(s == mavlink2.MAV_SEVERITY_CRITICAL and "POSITION FAILSAFE" in t for s, t in texts), texts
    assert any("LANDED after the failsafe" in t for _, t in texts), texts


def param_id(m):
    return m.param_id.rstrip("\x00") if isinstance(m.param_id, str) else m.param_id.decode().rstrip("\x00")


@contextlib.contextmanager
def real_time_sil(gcs, out, duration, arm_at):
    """The SIL in real time with its telemetry to `gcs`, the pilot arming at `arm_at` s: at
    the end of the block it must exit cleanly (waited for up to 60 s); killed if the block
    failed first; `gcs` closed either way."""
    proc = subprocess.Popen([SIL, "--config", CONFIG, "--duration", str(duration), "--arm-at", str(arm_at),
                             "--telemetry", f"127.0.0.1:{gcs.port}", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        yield proc
        proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
        gcs.close()
    assert proc.returncode == 0, proc.stderr.read()


def test_parameters_from_a_ground_station(tmp_path):
    """Real time: the list, a set while disarmed (persisted in the overlay next to the
    flight program's configuration), a bad value refused by name, a set while armed refused."""
    gcs = Station()
    out = tmp_path / "params"
    with real_time_sil(gcs, out, 14, 5):
        gcs.wait(lambda m: m.get_type() == "HEARTBEAT")
        # what a ground station asks first: the autopilot's version and capabilities; an
        # unsupported command is answered, not left to time out
        gcs.send(mavlink2.MAVLink_command_long_message(1, 1, mavlink2.MAV_CMD_REQUEST_MESSAGE, 0,
                                                       mavlink2.MAVLINK_MSG_ID_AUTOPILOT_VERSION, 0, 0, 0, 0, 0, 0))
        v = gcs.wait(lambda m: m.get_type() == "AUTOPILOT_VERSION")[0]
        assert v.capabilities & mavlink2.MAV_PROTOCOL_CAPABILITY_MAVLINK2
        assert v.capabilities & mavlink2.MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_C_CAST
        gcs.send(mavlink2.MAVLink_command_long_message(1, 1, mavlink2.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 0, 1))
        acks = gcs.wait(lambda m: m.get_type() == "COMMAND_ACK" and m.command == mavlink2.MAV_CMD_NAV_TAKEOFF)
        assert acks[0].result == mavlink2.MAV_RESULT_UNSUPPORTED
        gcs.send(mavlink2.MAVLink_param_request_list_message(1, 1))
        first = gcs.wait(lambda m: m.get_type() == "PARAM_VALUE")[0]
        count = first.param_count
        t0 = time.time()
        while len({m.param_index for m in gcs.of("PARAM_VALUE")}) < count and time.time() - t0 < 10:
            time.sleep(0.05)
        values = {param_id(m): m for m in gcs.of("PARAM_VALUE")}
        assert len(values) == count and count > 100, (len(values), count)
        assert {m.param_index for m in values.values()} == set(range(count))
        assert abs(values["EST_K_B"].param_value - 0.015) < 1e-7
        assert values["ESC_STOP_US"].param_type == mavlink2.MAV_PARAM_TYPE_INT32
        # disarmed: a set is taken and persisted
        gcs.send(mavlink2.MAVLink_param_set_message(1, 1, b"EST_K_B", 0.02, mavlink2.MAV_PARAM_TYPE_REAL32))
        gcs.wait(lambda m: m.get_type() == "PARAM_VALUE" and param_id(m) == "EST_K_B"
                 and abs(m.param_value - 0.02) < 1e-7)
        overlay = out / "config.params.toml"
        assert "k_b = 0.02" in overlay.read_text()
        # a bad value: refused by name, the value held is sent back
        gcs.send(mavlink2.MAVLink_param_set_message(1, 1, b"EST_K_P", -1.0, mavlink2.MAV_PARAM_TYPE_REAL32))
        refusal = gcs.wait_text(lambda s, t: "EST_K_P" in t and s == mavlink2.MAV_SEVERITY_WARNING)[0]
        assert "refused" in refusal and "k_p" in refusal, refusal
        # armed: refused
        gcs.wait(lambda m: m.get_type() == "HEARTBEAT" and m.base_mode & mavlink2.MAV_MODE_FLAG_SAFETY_ARMED)
        gcs.send(mavlink2.MAVLink_param_set_message(1, 1, b"EST_K_B", 0.03, mavlink2.MAV_PARAM_TYPE_REAL32))
        gcs.wait_text(lambda s, t: "EST_K_B" in t and "armed (disarm first)" in t)
        assert "k_b = 0.02" in overlay.read_text()


def test_parameters_loaded_the_way_qgroundcontrol_loads_them(tmp_path):
    """Real time, disarmed: QGroundControl's parameter manager (ParameterManager.cc) takes
    the list from PARAM_REQUEST_LIST, then asks again by index, ten at a time, for every
    index it lost; it reads one parameter by name (index -1) and sets integers by value in
    the float field when AUTOPILOT_VERSION declares PARAM_ENCODE_C_CAST. Here every ninth
    value of the stream is thrown away, as a lossy radio would."""
    gcs = Station()
    out = tmp_path / "qgc"
    with real_time_sil(gcs, out, 30, 1000):
        gcs.wait(lambda m: m.get_type() == "HEARTBEAT")
        gcs.send(mavlink2.MAVLink_param_request_list_message(1, 1))
        count = gcs.wait(lambda m: m.get_type() == "PARAM_VALUE")[0].param_count
        t0 = time.time()
        while len({m.param_index for m in gcs.of("PARAM_VALUE")}) < count and time.time() - t0 < 10:
            time.sleep(0.05)
        kept = {m.param_index: param_id(m) for m in gcs.of("PARAM_VALUE") if m.param_index % 9 != 0}
        lost = sorted(set(range(count)) - set(kept))
        assert len(lost) >= count // 9, (len(lost), count)
        # the re-requests, a batch of ten at a time, each batch waited for before the next
        n_before = len(gcs.of("PARAM_VALUE"))
        rounds = 0
        while lost and rounds < 20:
            rounds += 1
            batch = lost[:10]
            for i in batch:
                gcs.send(mavlink2.MAVLink_param_request_read_message(1, 1, b"", i))
            t0 = time.time()
            while time.time() - t0 < 3.0:
                got = {m.param_index: param_id(m) for m in gcs.of("PARAM_VALUE")[n_before:]}
                if all(i in got for i in batch):
                    break
                time.sleep(0.02)
            for i in batch:
                if i in got:
                    kept[i] = got[i]
            lost = sorted(set(range(count)) - set(kept))
        assert not lost, f"indices never answered: {lost}"
        assert rounds <= (count // 9) // 10 + 2, rounds
        # an index answers with the name the list gave it: the list is one list
        listed = {m.param_index: param_id(m) for m in gcs.of("PARAM_VALUE")[:n_before]}
        assert all(kept[i] == listed[i] for i in kept if i in listed)
        assert len(set(kept.values())) == count
        # a read by name (index -1), as the editor refreshes one value
        gcs.send(mavlink2.MAVLink_param_request_read_message(1, 1, b"EST_K_P", -1))
        kp = gcs.wait(lambda m: m.get_type() == "PARAM_VALUE" and param_id(m) == "EST_K_P")[-1]
        assert abs(kp.param_value - 0.5) < 1e-7 and kept[kp.param_index] == "EST_K_P"
        # an integer set by its value (C cast), echoed as INT32; it is read at the next start
        gcs.send(mavlink2.MAVLink_param_set_message(1, 1, b"POS_MOCAP_SYSID", 7.0, mavlink2.MAV_PARAM_TYPE_INT32))
        echo = gcs.wait(lambda m: m.get_type() == "PARAM_VALUE" and param_id(m) == "POS_MOCAP_SYSID"
                        and m.param_value == 7.0)[0]
        assert echo.param_type == mavlink2.MAV_PARAM_TYPE_INT32
        gcs.wait_text(lambda s, t: t == "parameter POS_MOCAP_SYSID set; it takes effect at the next start")
        assert "mocap_sysid = 7" in (out / "config.params.toml").read_text()
        # a fraction is no integer: refused by name, the value held sent back
        n = len(gcs.of("PARAM_VALUE"))
        gcs.send(mavlink2.MAVLink_param_set_message(1, 1, b"POS_MOCAP_SYSID", 7.5, mavlink2.MAV_PARAM_TYPE_INT32))
        gcs.wait_text(lambda s, t: "POS_MOCAP_SYSID" in t and "refused" in t and "whole number" in t)
        held = gcs.wait(lambda m: m.get_type() == "PARAM_VALUE" and param_id(m) == "POS_MOCAP_SYSID")
        assert len(gcs.of("PARAM_VALUE")) > n and held[-1].param_value == 7.0


def test_a_mission_landing_reads_landing_all_the_way_down(tmp_path):
    """A mission that lands (take-off to 0.6 m, hold, a 4 s descent), lockstep, motion
    capture: EXTENDED_SYS_STATE says LANDING through the whole descent, not only its last
    centimetres, and each landed state comes in its turn."""
    mission = tmp_path / "land.toml"
    mission.write_text("[mission]\ntakeoff_z = 0.6\ntakeoff_time = 3.0\nhold = 3.0\nland_time = 4.0\n")
    gcs = Station()
    out = tmp_path / "flight"
    try:
        r = subprocess.run([SIL, "--lockstep", "--config", CONFIG, "--position", "mocap",
                            "--mission", str(mission), "--duration", "25",
                            "--telemetry", f"127.0.0.1:{gcs.port}", "--out", str(out)],
                           capture_output=True, text=True, timeout=300)
        time.sleep(0.5)
    finally:
        gcs.close()
    assert r.returncode == 0, r.stderr
    assert "LANDED: mission complete" in r.stderr, r.stderr
    landed, runs = landed_runs(gcs)
    assert runs == FLIGHT_ORDER, runs
    # 2 Hz over the 4 s descent (the height rule alone gave at most one, below 5 cm)
    n = landed.count(mavlink2.MAV_LANDED_STATE_LANDING)
    assert 7 <= n <= 9, n


def test_mavproxy_fetches_and_sets_parameters(tmp_path):
    """Real time, disarmed: MAVProxy itself (mavproxy.py, as a pilot starts it, its commands
    typed on its console) as the ground station. It tries MAVLink FTP for the parameters,
    gets a NAK and takes the stream at once; it sets a gain, shows a refusal whole (a text
    longer than one STATUSTEXT, joined from its chunks), and the set is in the overlay."""
    mavproxy = os.path.join(os.path.dirname(sys.executable), "mavproxy.py")
    probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    probe.bind(("127.0.0.1", 0))
    port = probe.getsockname()[1]
    probe.close()
    out = tmp_path / "sil"
    sil = subprocess.Popen([SIL, "--config", CONFIG, "--duration", "40", "--arm-at", "1000",
                            "--telemetry", f"127.0.0.1:{port}", "--out", str(out)],
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    gcs = subprocess.Popen([sys.executable, mavproxy, f"--master=udpin:127.0.0.1:{port}"],
                           cwd=tmp_path, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True, bufsize=1)
    lines, lock = [], threading.Lock()

    def read():
        for line in gcs.stdout:
            with lock:
                # without its prompts ("MAV> ", "Mode(0)> ")
                lines.append(re.sub(r"^(\S+> )+", "", line.rstrip("\n")))

    reader = threading.Thread(target=read, daemon=True)
    reader.start()

    def expect(pred, timeout=25.0):
        t0 = time.time()
        while time.time() - t0 < timeout:
            with lock:
                hit = [ln for ln in lines if pred(ln)]
            if hit:
                return hit
            time.sleep(0.05)
        raise AssertionError("MAVProxy did not show it; its console:\n" + "\n".join(lines))

    def command(text):
        gcs.stdin.write(text + "\n")
        gcs.stdin.flush()

    try:
        got = expect(lambda ln: ln.startswith("Received ") and ln.endswith(" parameters"))[0]
        count = int(got.split()[1])
        # the list is written to mav.parm after the line above
        expect(lambda ln: ln.startswith(f"Saved {count} parameters to"))
        assert count > 100, got
        saved = (tmp_path / "mav.parm").read_text().split("\n")
        assert len([s for s in saved if s.strip()]) == count
        saved = {s.split()[0]: float(s.split()[1]) for s in saved if s.strip()}
        assert abs(saved["EST_K_B"] - 0.015) < 1e-6 and saved["EST_K_P"] == 0.5, saved
        command("param set EST_K_B 0.02")
        expect(lambda ln: "parameter EST_K_B set" in ln)
        command("param set EST_K_P -1")
        refusal = expect(lambda ln: "parameter EST_K_P" in ln and "refused" in ln)[0]
        text = refusal.split("AP: ", 1)[1]
        assert len(text) > 50 and text.rstrip().endswith("rad/s"), refusal
        command("param show EST_K_*")
        expect(lambda ln: ln.split()[:1] == ["EST_K_B"] and abs(float(ln.split()[1]) - 0.02) < 1e-6)
        expect(lambda ln: ln.split()[:1] == ["EST_K_P"] and float(ln.split()[1]) == 0.5)
        assert "k_b = 0.02" in (out / "config.params.toml").read_text()
        with lock:
            console = "\n".join(lines)
        assert "timed out" not in console and "fence breach" not in console, console
    finally:
        for p in (gcs, sil):
            if p.poll() is None:
                p.kill()
            p.wait(timeout=10)
