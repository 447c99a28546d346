//! MAVLink 2 telemetry and the parameter protocol for ground stations (QGroundControl,
//! Mission Planner, MAVProxy), over UDP, off by default (`[telemetry]`).
//!
//! What the vehicle sends:
//! - HEARTBEAT (`heartbeat_hz`): the state in the standard fields;
//! - ATTITUDE and ATTITUDE_QUATERNION (`attitude_hz`);
//! - LOCAL_POSITION_NED with a position source, DISTANCE_SENSOR (the lidar) and, with the
//!   flow module, OPTICAL_FLOW_RAD (`position_hz`);
//! - SYS_STATUS (the battery from the board's 0x81) and EXTENDED_SYS_STATE (the landed state)
//!   (`status_hz`);
//! - STATUSTEXT for every note and mode change of the log (pre-arm refusals with their code,
//!   failsafes, calibration, landing), and for every parameter refused.
//!
//! The flight core's frames are this project's (world NWU, body FLU); MAVLink's are NED and
//! FRD. Both are turned by pi about x, `T = diag(1, -1, -1)`: positions and velocities
//! `(x, -y, -z)`, body rates `(p, -q, -r)`, ZYX Euler angles `(roll, -pitch, -yaw)`, and
//! quaternions `(w, x, -y, -z)`, as `crate::mocap` converts the other way.
//!
//! The socket is non-blocking: a datagram that cannot go now is dropped and counted, and the
//! loop never waits on the link. At most [`MAX_RX_PER_TICK`] datagrams are read per tick and
//! [`PARAMS_PER_TICK`] parameters sent.
//!
//! Departures from PX4 and ArduPilot:
//! - HEARTBEAT's type is `MAV_TYPE_GENERIC` with `MAV_AUTOPILOT_GENERIC`: MAVLink has no
//!   bicopter, and QGroundControl's generic firmware plugin gives the parameter editor and
//!   the instruments.
//! - `custom_mode` is the flight log's mode code: 0 disarmed, 1 armed, 2 failsafe, 3 landed.
//! - LOCAL_POSITION_NED is sent only with a position source, since without one the position
//!   is not estimated. Its z comes from the altitude filter.

use crate::board::Message;
use crate::config::PositionSource;
use crate::error::{refuse, Error, Result};
use crate::flight::{LandedDetector, LandedState, Mode, Tick};
use crate::mission::Mission;
use crate::params::Params;
use mavlink::dialects::common::*;
use mavlink::MavHeader;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::net::{SocketAddr, UdpSocket};

/// Datagrams read from the ground station per tick, at most.
pub const MAX_RX_PER_TICK: usize = 16;
/// MAVLink frames handled per tick, at most (a datagram may hold many); the rest of a
/// datagram is dropped and counted.
pub const MAX_FRAMES_PER_TICK: usize = 32;
/// Parameters sent per tick while a list is requested (1000 per second at 50 Hz).
pub const PARAMS_PER_TICK: usize = 20;
/// STATUSTEXT's text length.
const TEXT: usize = 50;
/// The most chunks of one long STATUSTEXT.
const TEXT_CHUNKS: usize = 20;

/// The `[telemetry]` section.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TelemetryConfig {
    /// Send telemetry (off by default).
    pub enabled: bool,
    /// The ground station's address (`host:port`; QGroundControl listens on 14550).
    pub address: String,
    /// The local address to bind (`host:port`; requests from the ground station arrive
    /// here). PX4's is 14556; port 0 lets the system choose.
    pub bind: String,
    /// This vehicle's MAVLink system id, 1..=255.
    pub system_id: u8,
    /// Its component id, 1..=255 (1: MAV_COMP_ID_AUTOPILOT1).
    pub component_id: u8,
    /// HEARTBEAT rate (Hz), in [0.2, 10].
    pub heartbeat_hz: f64,
    /// ATTITUDE and ATTITUDE_QUATERNION rate (Hz), in [0, 50] (0: off).
    pub attitude_hz: f64,
    /// LOCAL_POSITION_NED, DISTANCE_SENSOR and OPTICAL_FLOW_RAD rate (Hz), in [0, 50].
    pub position_hz: f64,
    /// SYS_STATUS and EXTENDED_SYS_STATE rate (Hz), in [0, 50].
    pub status_hz: f64,
}

impl Default for TelemetryConfig {
    fn default() -> Self {
        Self {
            enabled: false,
            address: "127.0.0.1:14550".into(),
            bind: "0.0.0.0:14556".into(),
            system_id: 1,
            component_id: 1,
            heartbeat_hz: 1.0,
            attitude_hz: 10.0,
            position_hz: 10.0,
            status_hz: 2.0,
        }
    }
}

impl TelemetryConfig {
    /// Checks every field and the rates against the control rate (`control_hz`): a stream
    /// cannot be faster than the loop that sends it.
    pub fn validate(&self, control_hz: f64) -> Result<()> {
        for (name, a) in [("address", &self.address), ("bind", &self.bind)] {
            a.parse::<SocketAddr>().map_err(|_| {
                Error::Setting(format!(
                    "[telemetry] {name} = {a:?}: expected host:port, e.g. 127.0.0.1:14550"
                ))
            })?;
        }
        if self.system_id == 0 || self.component_id == 0 {
            refuse!("[telemetry] system_id and component_id must be in 1..=255 (0 is MAVLink's broadcast)");
        }
        crate::config::range(
            "[telemetry] heartbeat_hz",
            self.heartbeat_hz,
            0.2,
            10.0,
            "Hz",
        )?;
        for (name, hz) in [
            ("attitude_hz", self.attitude_hz),
            ("position_hz", self.position_hz),
            ("status_hz", self.status_hz),
        ] {
            crate::config::range(&format!("[telemetry] {name}"), hz, 0.0, 50.0, "Hz")?;
        }
        for (name, hz) in [
            ("heartbeat_hz", self.heartbeat_hz),
            ("attitude_hz", self.attitude_hz),
            ("position_hz", self.position_hz),
            ("status_hz", self.status_hz),
        ] {
            if hz > control_hz {
                refuse!("[telemetry] {name} = {hz} Hz is above the control rate ({control_hz} Hz) that sends it");
            }
        }
        Ok(())
    }
}

/// NWU / FLU to NED / FRD: a vector.
pub fn ned(v: [f64; 3]) -> [f64; 3] {
    [v[0], -v[1], -v[2]]
}

/// ZYX Euler angles of the FLU body in NWU to those of the FRD body in NED, the yaw in
/// (-pi, pi].
pub fn frd_euler(e: [f64; 3]) -> [f64; 3] {
    let mut yaw = -e[2];
    if yaw <= -std::f64::consts::PI {
        yaw += 2.0 * std::f64::consts::PI;
    }
    [e[0], -e[1], yaw]
}

/// The quaternion `(w, x, y, z)` of ZYX Euler angles (roll, pitch, yaw).
pub fn quaternion(e: [f64; 3]) -> [f64; 4] {
    let (sr, cr) = (e[0] / 2.0).sin_cos();
    let (sp, cp) = (e[1] / 2.0).sin_cos();
    let (sy, cy) = (e[2] / 2.0).sin_cos();
    [
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    ]
}

/// Counters of the link.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TelemetryCounters {
    /// Datagrams sent.
    pub sent: u64,
    /// Datagrams dropped (the socket would have blocked, or failed).
    pub dropped: u64,
    /// MAVLink frames received from the ground station.
    pub received: u64,
    /// Parameter sets accepted.
    pub params_set: u64,
    /// Parameter sets refused.
    pub params_refused: u64,
    /// Frames beyond a tick's budget, dropped (the station retries).
    pub frames_dropped: u64,
}

/// The flow module's motion, integrated between OPTICAL_FLOW_RAD messages.
#[derive(Default)]
struct FlowSum {
    x: f64,
    y: f64,
    dt: f64,
    quality: u32,
    frames: u32,
    range_m: f32,
}

/// The telemetry link.
pub struct Telemetry {
    cfg: TelemetryConfig,
    socket: UdpSocket,
    gcs: SocketAddr,
    /// The ground station that last spoke to us, if not `gcs`.
    peer: Option<SocketAddr>,
    seq: u8,
    /// The id of the last long STATUSTEXT (its chunks share it; 0 is a text of one message).
    text_id: u16,
    next: [f64; 4],
    battery_mv: Option<u16>,
    flow: FlowSum,
    flow_scale: Option<(f64, f64)>,
    params: Params,
    queue: VecDeque<usize>,
    counters: TelemetryCounters,
    buf: Vec<u8>,
    landed: LandedDetector,
}

impl Telemetry {
    /// Opens the link of `cfg` (validated) with the parameter table `params`; `flow` is the
    /// flow module's rate (Hz) and counts per degree when it is the position source.
    pub fn open(cfg: &TelemetryConfig, params: Params, flow: Option<(f64, f64)>) -> Result<Self> {
        let socket = UdpSocket::bind(&cfg.bind).map_err(Error::port(format!(
            "cannot bind the telemetry socket {} ([telemetry] bind)",
            cfg.bind
        )))?;
        socket
            .set_nonblocking(true)
            .map_err(Error::port("telemetry socket"))?;
        let gcs = cfg
            .address
            .parse()
            .map_err(|_| Error::Setting(format!("[telemetry] address = {:?}", cfg.address)))?;
        Ok(Self {
            cfg: cfg.clone(),
            socket,
            gcs,
            peer: None,
            seq: 0,
            text_id: 0,
            next: [0.0; 4],
            battery_mv: None,
            flow: FlowSum {
                range_m: -1.0,
                ..FlowSum::default()
            },
            flow_scale: flow,
            params,
            queue: VecDeque::new(),
            counters: TelemetryCounters::default(),
            buf: Vec::with_capacity(512),
            landed: LandedDetector::default(),
        })
    }

    /// The local address (its port, when `bind` let the system choose).
    pub fn local_addr(&self) -> Option<SocketAddr> {
        self.socket.local_addr().ok()
    }

    /// Parameters waiting to be sent (at most the table's size).
    pub fn queued_params(&self) -> usize {
        self.queue.len()
    }

    /// The counters.
    pub fn counters(&self) -> TelemetryCounters {
        self.counters
    }

    /// A message from the board: the battery of its status.
    pub fn on_board(&mut self, m: &Message) {
        if let Message::Status { battery_mv, .. } = *m {
            self.battery_mv = Some(battery_mv);
        }
    }

    /// A reading of the flow module, integrated for OPTICAL_FLOW_RAD.
    pub fn on_flow(&mut self, m: &crate::msp::Message) {
        let Some((rate_hz, cpd)) = self.flow_scale else {
            return;
        };
        match m {
            crate::msp::Message::OpticalFlow(f) => {
                let dt = 1.0 / rate_hz;
                if let Ok(r) = crate::msp::flow_rates_body(f, dt, cpd) {
                    self.flow.x += r[0] * dt;
                    self.flow.y += r[1] * dt;
                    self.flow.dt += dt;
                    self.flow.quality += f.quality as u32;
                    self.flow.frames += 1;
                }
            }
            crate::msp::Message::Rangefinder(r) => {
                self.flow.range_m = if r.distance_mm > 0 {
                    r.distance_mm as f32 * 1e-3
                } else {
                    -1.0
                };
            }
        }
    }

    fn send(&mut self, msg: &MavMessage) {
        self.buf.clear();
        let header = MavHeader {
            system_id: self.cfg.system_id,
            component_id: self.cfg.component_id,
            sequence: self.seq,
        };
        self.seq = self.seq.wrapping_add(1);
        // writing into a Vec cannot fail
        let _ = mavlink::write_v2_msg(&mut self.buf, header, msg);
        let to = [Some(self.gcs), self.peer.filter(|p| *p != self.gcs)];
        for a in to.into_iter().flatten() {
            match self.socket.send_to(&self.buf, a) {
                Ok(_) => self.counters.sent += 1,
                Err(_) => self.counters.dropped += 1,
            }
        }
    }

    /// STATUSTEXT: a text of at most 50 bytes in one message (`id` 0); a longer one in
    /// chunks of 50 bytes with one nonzero `id` and `chunk_seq` 0, 1, ..., which a ground
    /// station joins until a chunk shorter than 50 bytes (one without text ends a text of a
    /// multiple of 50 bytes), as PX4 and ArduPilot send them. Characters outside printable
    /// ASCII go as `?`: QGroundControl counts a chunk's characters, not its bytes, to find
    /// the last. A text beyond [`TEXT_CHUNKS`] chunks is cut, ending in `...`.
    pub fn text(&mut self, severity: MavSeverity, text: &str) {
        let mut ascii: Vec<u8> = text
            .chars()
            .map(|c| {
                if c == ' ' || c.is_ascii_graphic() {
                    c as u8
                } else {
                    b'?'
                }
            })
            .collect();
        if ascii.len() >= TEXT * TEXT_CHUNKS {
            ascii.truncate(TEXT * TEXT_CHUNKS - 4);
            ascii.extend_from_slice(b"...");
        }
        let id = if ascii.len() <= TEXT {
            0
        } else {
            self.text_id = self.text_id.checked_add(1).unwrap_or(1);
            self.text_id
        };
        // a long text ends with a chunk shorter than TEXT: an empty one after a full last
        let chunks = if id == 0 { 1 } else { ascii.len() / TEXT + 1 };
        for (seq, chunk) in (0u8..).zip(0..chunks) {
            let part = ascii.get(chunk * TEXT..).unwrap_or(&[]);
            let part = &part[..part.len().min(TEXT)];
            let mut t = [0u8; TEXT];
            t[..part.len()].copy_from_slice(part);
            self.send(&MavMessage::STATUSTEXT(STATUSTEXT_DATA {
                severity,
                text: t.into(),
                id,
                chunk_seq: seq,
            }));
        }
    }

    fn due(&mut self, i: usize, t: f64, hz: f64) -> bool {
        if hz <= 0.0 || t < self.next[i] {
            return false;
        }
        let p = 1.0 / hz;
        self.next[i] = if self.next[i] + p > t {
            self.next[i] + p
        } else {
            t + p
        };
        true
    }

    /// The tick at `t`: what arrived from the ground station handled (a parameter set is
    /// taken only while `tick.mode` is disarmed), the streams that are due sent, and the
    /// log's `event` of the tick as a STATUSTEXT. Returns the new configuration when a
    /// parameter set was accepted, for the caller to rebuild its core with.
    pub fn tick(
        &mut self,
        t: f64,
        tick: &Tick,
        event: &str,
        source: PositionSource,
    ) -> Option<(crate::config::Config, Option<Mission>)> {
        let changed = self.receive(tick.mode);
        if !event.is_empty() {
            let sev = severity(tick);
            // a pre-arm refusal with its code, as PX4's "Preflight Fail" texts
            let text = match &tick.note {
                Some(
                    crate::flight::Note::ArmRefused(r) | crate::flight::Note::CalibrationRefused(r),
                ) => format!("PREARM {}: {event}", r.code()),
                _ => event.to_string(),
            };
            self.text(sev, &text);
        }
        let ms = (t * 1e3).round().clamp(0.0, u32::MAX as f64) as u32;
        let landed = mav_landed(self.landed.update(tick));
        if self.due(0, t, self.cfg.heartbeat_hz) {
            self.send(&heartbeat(tick));
        }
        if self.due(1, t, self.cfg.attitude_hz) {
            let e = frd_euler(tick.euler);
            let w = ned(tick.rates);
            self.send(&MavMessage::ATTITUDE(ATTITUDE_DATA {
                time_boot_ms: ms,
                roll: e[0] as f32,
                pitch: e[1] as f32,
                yaw: e[2] as f32,
                rollspeed: w[0] as f32,
                pitchspeed: w[1] as f32,
                yawspeed: w[2] as f32,
            }));
            let q = quaternion(e);
            self.send(&MavMessage::ATTITUDE_QUATERNION(ATTITUDE_QUATERNION_DATA {
                time_boot_ms: ms,
                q1: q[0] as f32,
                q2: q[1] as f32,
                q3: q[2] as f32,
                q4: q[3] as f32,
                rollspeed: w[0] as f32,
                pitchspeed: w[1] as f32,
                yawspeed: w[2] as f32,
                // no display offset
                repr_offset_q: [0.0; 4],
            }));
        }
        if self.due(2, t, self.cfg.position_hz) {
            self.send_position(tick, ms, source);
        }
        if self.due(3, t, self.cfg.status_hz) {
            self.send(&self.sys_status(tick));
            self.send(&MavMessage::EXTENDED_SYS_STATE(EXTENDED_SYS_STATE_DATA {
                vtol_state: MavVtolState::MAV_VTOL_STATE_UNDEFINED,
                landed_state: landed,
            }));
        }
        for _ in 0..PARAMS_PER_TICK {
            let Some(i) = self.queue.pop_front() else {
                break;
            };
            self.send_param(i);
        }
        changed
    }

    fn send_position(&mut self, tick: &Tick, ms: u32, source: PositionSource) {
        if let Some(p) = &tick.position {
            let x = ned([p.xy[0], p.xy[1], tick.z]);
            let v = ned([p.v_xy[0], p.v_xy[1], tick.v_z]);
            self.send(&MavMessage::LOCAL_POSITION_NED(LOCAL_POSITION_NED_DATA {
                time_boot_ms: ms,
                x: x[0] as f32,
                y: x[1] as f32,
                z: x[2] as f32,
                vx: v[0] as f32,
                vy: v[1] as f32,
                vz: v[2] as f32,
            }));
        }
        if tick.lidar_h >= 0.0 {
            // TFmini-S: 0.1 to 12 m
            self.send(&MavMessage::DISTANCE_SENSOR(DISTANCE_SENSOR_DATA {
                time_boot_ms: ms,
                min_distance: 10,
                max_distance: 1200,
                current_distance: (tick.lidar_h * 100.0).round().clamp(0.0, 65535.0) as u16,
                mavtype: MavDistanceSensor::MAV_DISTANCE_SENSOR_LASER,
                id: 0,
                orientation: MavSensorOrientation::MAV_SENSOR_ROTATION_PITCH_270,
                covariance: 255,
                // TFmini-S: a 2 deg cone; the quality is unknown (0)
                horizontal_fov: 2f32.to_radians(),
                vertical_fov: 2f32.to_radians(),
                ..Default::default()
            }));
        }
        if source == PositionSource::Flow && self.flow.frames > 0 {
            let f = std::mem::take(&mut self.flow);
            self.send(&MavMessage::OPTICAL_FLOW_RAD(OPTICAL_FLOW_RAD_DATA {
                time_usec: ms as u64 * 1000,
                integration_time_us: (f.dt * 1e6).round() as u32,
                // FLU to FRD: y reversed
                integrated_x: f.x as f32,
                integrated_y: -f.y as f32,
                distance: f.range_m,
                quality: (f.quality / f.frames).min(255) as u8,
                ..Default::default()
            }));
            self.flow.range_m = f.range_m;
        }
    }

    fn sys_status(&self, tick: &Tick) -> MavMessage {
        use MavSysStatusSensor as S;
        let stale_s = self.params.running().failsafe.stale_s;
        let stale = tick.ages.map(|a| a > stale_s);
        let mut present = S::MAV_SYS_STATUS_SENSOR_3D_GYRO
            | S::MAV_SYS_STATUS_SENSOR_3D_ACCEL
            | S::MAV_SYS_STATUS_SENSOR_3D_MAG
            | S::MAV_SYS_STATUS_SENSOR_LASER_POSITION
            | S::MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS
            | S::MAV_SYS_STATUS_SENSOR_ATTITUDE_STABILIZATION
            | S::MAV_SYS_STATUS_SENSOR_Z_ALTITUDE_CONTROL
            | S::MAV_SYS_STATUS_PREARM_CHECK;
        if tick.position.is_some() {
            present |= S::MAV_SYS_STATUS_SENSOR_XY_POSITION_CONTROL;
        }
        // no geofence, so none breached (MAVProxy reads a clear bit as a breach)
        let mut health = present | S::MAV_SYS_STATUS_GEOFENCE;
        if stale[0] {
            health &= !(S::MAV_SYS_STATUS_SENSOR_3D_GYRO
                | S::MAV_SYS_STATUS_SENSOR_3D_ACCEL
                | S::MAV_SYS_STATUS_SENSOR_3D_MAG);
        }
        if stale[1] {
            health &= !S::MAV_SYS_STATUS_SENSOR_LASER_POSITION;
        }
        if stale[2] || matches!(tick.mode, Mode::Failsafe(_)) {
            health &= !S::MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS;
        }
        if tick.prearm != 0 {
            health &= !S::MAV_SYS_STATUS_PREARM_CHECK;
        }
        MavMessage::SYS_STATUS(SYS_STATUS_DATA {
            onboard_control_sensors_present: present,
            onboard_control_sensors_enabled: present,
            onboard_control_sensors_health: health,
            voltage_battery: self.battery_mv.unwrap_or(u16::MAX),
            current_battery: -1,
            battery_remaining: -1,
            ..Default::default()
        })
    }
}

fn heartbeat(tick: &Tick) -> MavMessage {
    let armed = tick.mode == Mode::Armed;
    let mut base = MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
        | MavModeFlag::MAV_MODE_FLAG_STABILIZE_ENABLED;
    if armed {
        base |= MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED;
    }
    let system_status = match tick.mode {
        Mode::Failsafe(_) => MavState::MAV_STATE_CRITICAL,
        Mode::Armed => MavState::MAV_STATE_ACTIVE,
        _ if tick.prearm == 1 => MavState::MAV_STATE_CALIBRATING,
        _ => MavState::MAV_STATE_STANDBY,
    };
    MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        custom_mode: tick.mode.code() as u32,
        mavtype: MavType::MAV_TYPE_GENERIC,
        autopilot: MavAutopilot::MAV_AUTOPILOT_GENERIC,
        base_mode: base,
        system_status,
        mavlink_version: 3,
    })
}

/// MAVLink's name of the core's landed state.
fn mav_landed(l: LandedState) -> MavLandedState {
    match l {
        LandedState::Undefined => MavLandedState::MAV_LANDED_STATE_UNDEFINED,
        LandedState::OnGround => MavLandedState::MAV_LANDED_STATE_ON_GROUND,
        LandedState::Takeoff => MavLandedState::MAV_LANDED_STATE_TAKEOFF,
        LandedState::InAir => MavLandedState::MAV_LANDED_STATE_IN_AIR,
        LandedState::Landing => MavLandedState::MAV_LANDED_STATE_LANDING,
    }
}

/// A tick's severity, from its mode and note: a failsafe (the mode's, or the source's or
/// the tilt limit's descent) critical, a refusal or a stuck module a warning, the rest info.
fn severity(tick: &Tick) -> MavSeverity {
    use crate::flight::Note as N;
    match (tick.mode, &tick.note) {
        (Mode::Failsafe(_), _) | (_, Some(N::PositionLost { .. } | N::TiltLimit { .. })) => {
            MavSeverity::MAV_SEVERITY_CRITICAL
        }
        (
            _,
            Some(
                N::ArmRefused(_)
                | N::ArmRefusedUnhealthy(_)
                | N::CalibrationRefused(_)
                | N::FlowRateMismatch { .. }
                | N::FlowStuck { .. },
            ),
        ) => MavSeverity::MAV_SEVERITY_WARNING,
        _ => MavSeverity::MAV_SEVERITY_INFO,
    }
}

mod uplink;
pub use uplink::RxBudget;

#[cfg(test)]
mod tests;
