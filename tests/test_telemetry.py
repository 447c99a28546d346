"""The flight binary's MAVLink telemetry and parameters, with pymavlink as the ground station
on SIL flights (`bicopter-sil --telemetry`): the messages against the truth and the flight
logs after the NED / FRD conversion, the state in HEARTBEAT, STATUSTEXT for a pre-arm
refusal and a failsafe, and the parameter protocol (the whole list; a set refused while
armed, accepted and persisted while disarmed, a bad value refused by name)."""
import csv
import math
import os
import socket
import subprocess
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

    def close(self):
        self.stop = True
        self.thread.join()
        self.sock.close()


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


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
    landed = [m.landed_state for m in gcs.of("EXTENDED_SYS_STATE")]
    assert landed[0] == mavlink2.MAV_LANDED_STATE_ON_GROUND
    for state in (mavlink2.MAV_LANDED_STATE_IN_AIR, mavlink2.MAV_LANDED_STATE_LANDING):
        assert state in landed, state
    assert landed[-1] == mavlink2.MAV_LANDED_STATE_ON_GROUND
    # STATUSTEXT: the pre-arm refusal with its code, the failsafe, the landing
    texts = [(m.severity, m.text) for m in gcs.of("STATUSTEXT")]
    print("\n".join(t for _, t in texts))
    assert any(t.startswith("PREARM 2: calibration refused") for _, t in texts), texts
    assert any(s == mavlink2.MAV_SEVERITY_CRITICAL and "POSITION FAILSAFE" in t for s, t in texts), texts
    assert any("LANDED after the failsafe" in t for _, t in texts), texts


def param_id(m):
    return m.param_id.rstrip("\x00") if isinstance(m.param_id, str) else m.param_id.decode().rstrip("\x00")


def test_parameters_from_a_ground_station(tmp_path):
    """Real time: the list, a set while disarmed (persisted in the overlay next to the
    flight program's configuration), a bad value refused by name, a set while armed refused."""
    gcs = Station()
    out = tmp_path / "params"
    proc = subprocess.Popen([SIL, "--config", CONFIG, "--duration", "14", "--arm-at", "5",
                             "--telemetry", f"127.0.0.1:{gcs.port}", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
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
        refusal = gcs.wait(lambda m: m.get_type() == "STATUSTEXT" and "EST_K_P" in m.text)[0]
        assert "refused" in refusal.text and refusal.severity == mavlink2.MAV_SEVERITY_WARNING
        # armed: refused
        gcs.wait(lambda m: m.get_type() == "HEARTBEAT" and m.base_mode & mavlink2.MAV_MODE_FLAG_SAFETY_ARMED)
        gcs.send(mavlink2.MAVLink_param_set_message(1, 1, b"EST_K_B", 0.03, mavlink2.MAV_PARAM_TYPE_REAL32))
        armed = gcs.wait(lambda m: m.get_type() == "STATUSTEXT" and "EST_K_B" in m.text and "armed" in m.text)
        assert armed
        assert "k_b = 0.02" in overlay.read_text()
        proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
        gcs.close()
    assert proc.returncode == 0, proc.stderr.read()

