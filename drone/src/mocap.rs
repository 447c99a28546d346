//! Lab motion capture over UDP as MAVLink v2 (common dialect, docs/position-sensors.md):
//! `ATT_POS_MOCAP` (#138: `time_usec`, quaternion `q = (w, x, y, z)` body FRD to local NED,
//! `x, y, z` NED metres) and `VISION_POSITION_ESTIMATE` (#102: `usec`, `x, y, z` NED metres,
//! `roll, pitch, yaw` rad, ZYX Euler angles of the FRD body in NED).
//!
//! Conversion to this project's frames (world NWU, body FLU): both are the MAVLink frames
//! turned by pi about their x axis, `T = diag(1, -1, -1)`, so
//! `p_nwu = T p_ned = (x, -y, -z)` and `R_flu->nwu = T R_frd->ned T`. For Euler angles,
//! `T Rz(a) T = Rz(-a)`, `T Ry(a) T = Ry(-a)`, `T Rx(a) T = Rx(a)`: `(roll, -pitch, -yaw)`.
//! As quaternions `T` conjugation is `(w, x, y, z) -> (w, x, -y, -z)`.
//!
//! A datagram may hold several frames and garbage: [`decode_datagram`] scans it for MAVLink
//! v2 frames (`links::mavlink`: `0xFD`, the X.25 checksum with each message's CRC_EXTRA),
//! skips other messages and validates the poses ([`MocapError`]). MAVLink v1 frames are not
//! accepted.

#![forbid(unsafe_code)]

use controller::nalgebra::{Quaternion, Rotation3, UnitQuaternion};
use controller::so3::{Mat3, Vec3};
use mavlink::dialects::common::{MavMessage, ATT_POS_MOCAP_DATA, VISION_POSITION_ESTIMATE_DATA};
use mavlink::{MavHeader, Message};
use std::net::{SocketAddr, ToSocketAddrs, UdpSocket};

/// Largest accepted |position| per axis (m): a lab volume is tens of metres at most.
pub const MAX_POSITION_M: f64 = 100.0;
/// Accepted deviation of the quaternion norm from 1 (f32 senders normalise to ~1e-7).
pub const QUAT_NORM_TOL: f64 = 1e-3;
/// MAVLink v2 start byte.
pub use links::mavlink::STX_V2;

/// Which message a pose came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MocapSource {
    /// ATT_POS_MOCAP (#138).
    AttPosMocap,
    /// VISION_POSITION_ESTIMATE (#102).
    VisionPositionEstimate,
}

/// A pose in this project's frames.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MocapPose {
    /// Sender's timestamp (us).
    pub t_usec: u64,
    /// Position (m, NWU world).
    pub position: Vec3,
    /// Attitude, body FLU to world NWU, when the message carries one.
    pub attitude: Option<Mat3>,
    /// The message it came from.
    pub source: MocapSource,
}

/// Why a pose is rejected.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MocapError {
    /// A field is NaN or infinite.
    NonFinite {
        /// The MAVLink field.
        field: &'static str,
    },
    /// A position component beyond [`MAX_POSITION_M`].
    PositionOutOfBounds {
        /// The MAVLink field.
        field: &'static str,
        /// Its value (m).
        value: f64,
    },
    /// The quaternion's norm is not 1 within [`QUAT_NORM_TOL`].
    QuaternionNotUnit {
        /// Its norm.
        norm: f64,
    },
}

impl core::fmt::Display for MocapError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            MocapError::NonFinite { field } => write!(f, "mocap field `{field}` is not finite"),
            MocapError::PositionOutOfBounds { field, value } => write!(
                f,
                "mocap position `{field}` = {value} m is beyond +/-{MAX_POSITION_M} m"
            ),
            MocapError::QuaternionNotUnit { norm } => write!(
                f,
                "mocap quaternion has norm {norm}, not 1 within {QUAT_NORM_TOL}"
            ),
        }
    }
}

impl std::error::Error for MocapError {}

fn finite(field: &'static str, v: f32) -> Result<f64, MocapError> {
    if v.is_finite() {
        Ok(v as f64)
    } else {
        Err(MocapError::NonFinite { field })
    }
}

fn position(x: f32, y: f32, z: f32) -> Result<Vec3, MocapError> {
    let mut p = [0.0; 3];
    for (i, (name, v)) in [("x", x), ("y", y), ("z", z)].into_iter().enumerate() {
        let v = finite(name, v)?;
        if v.abs() > MAX_POSITION_M {
            return Err(MocapError::PositionOutOfBounds {
                field: name,
                value: v,
            });
        }
        p[i] = v;
    }
    Ok(Vec3::new(p[0], -p[1], -p[2]))
}

/// `T R T` with `T = diag(1, -1, -1)`: FRD/NED <-> FLU/NWU (its own inverse).
pub fn flip_frames(r: &Mat3) -> Mat3 {
    let t = Mat3::from_diagonal(&Vec3::new(1.0, -1.0, -1.0));
    t * r * t
}

/// The pose of an ATT_POS_MOCAP message.
pub fn pose_from_att_pos_mocap(m: &ATT_POS_MOCAP_DATA) -> Result<MocapPose, MocapError> {
    let names = ["q[0]", "q[1]", "q[2]", "q[3]"];
    let mut q = [0.0; 4];
    for i in 0..4 {
        q[i] = finite(names[i], m.q[i])?;
    }
    let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    if (norm - 1.0).abs() > QUAT_NORM_TOL {
        return Err(MocapError::QuaternionNotUnit { norm });
    }
    let position = position(m.x, m.y, m.z)?;
    let uq = UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]));
    let r_ned = uq.to_rotation_matrix().into_inner();
    Ok(MocapPose {
        t_usec: m.time_usec,
        position,
        attitude: Some(flip_frames(&r_ned)),
        source: MocapSource::AttPosMocap,
    })
}

/// The pose of a VISION_POSITION_ESTIMATE message.
pub fn pose_from_vision(m: &VISION_POSITION_ESTIMATE_DATA) -> Result<MocapPose, MocapError> {
    let position = position(m.x, m.y, m.z)?;
    let roll = finite("roll", m.roll)?;
    let pitch = finite("pitch", m.pitch)?;
    let yaw = finite("yaw", m.yaw)?;
    let e = controller::so3::Euler {
        phi: roll,
        theta: -pitch,
        psi: -yaw,
    };
    Ok(MocapPose {
        t_usec: m.usec,
        position,
        attitude: Some(e.to_rotation()),
        source: MocapSource::VisionPositionEstimate,
    })
}

/// MAVLink ATT_POS_MOCAP fields of a pose (NWU/FLU -> NED/FRD; quaternion `w >= 0`). A pose
/// without attitude is sent with the identity quaternion.
pub fn att_pos_mocap_of(pose: &MocapPose) -> ATT_POS_MOCAP_DATA {
    let r_ned = flip_frames(&pose.attitude.unwrap_or_else(Mat3::identity));
    let uq = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r_ned));
    let mut q = [uq.w, uq.i, uq.j, uq.k];
    if q[0] < 0.0 {
        q = q.map(|v| -v);
    }
    ATT_POS_MOCAP_DATA {
        time_usec: pose.t_usec,
        q: q.map(|v| v as f32),
        x: pose.position[0] as f32,
        y: -pose.position[1] as f32,
        z: -pose.position[2] as f32,
    }
}

/// MAVLink VISION_POSITION_ESTIMATE fields of a pose.
pub fn vision_of(pose: &MocapPose) -> VISION_POSITION_ESTIMATE_DATA {
    let e = controller::so3::Euler::from_rotation(&pose.attitude.unwrap_or_else(Mat3::identity));
    VISION_POSITION_ESTIMATE_DATA {
        usec: pose.t_usec,
        x: pose.position[0] as f32,
        y: -pose.position[1] as f32,
        z: -pose.position[2] as f32,
        roll: e.phi as f32,
        pitch: -e.theta as f32,
        yaw: -e.psi as f32,
    }
}

/// One MAVLink v2 frame (unsigned) of a message.
pub fn encode(header: MavHeader, msg: &MavMessage) -> Vec<u8> {
    let mut out = Vec::with_capacity(64);
    // writing into a Vec cannot fail
    let _ = mavlink::write_v2_msg(&mut out, header, msg);
    out
}

/// A pose as an ATT_POS_MOCAP frame (what the simulator sends).
pub fn encode_pose(pose: &MocapPose, header: MavHeader) -> Vec<u8> {
    let msg = match pose.source {
        MocapSource::AttPosMocap => MavMessage::ATT_POS_MOCAP(att_pos_mocap_of(pose)),
        MocapSource::VisionPositionEstimate => {
            MavMessage::VISION_POSITION_ESTIMATE(vision_of(pose))
        }
    };
    encode(header, &msg)
}

/// What [`decode_datagram`] found besides poses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DatagramStats {
    /// Frames with a good checksum.
    pub frames: u64,
    /// Candidate frames with a bad checksum (or truncated).
    pub bad_crc: u64,
    /// Good frames of other messages, or that the dialect could not parse.
    pub ignored: u64,
    /// Bytes skipped outside frames.
    pub skipped: u64,
}

/// The MAVLink v2 codec over the common dialect's CRC_EXTRA table.
pub const MAVLINK2: links::mavlink::Mavlink2 = links::mavlink::Mavlink2 {
    crc_extra: |msgid| Some(MavMessage::extra_crc(msgid)),
};

/// Scans one datagram; appends one result per pose message (valid pose or why not) to
/// `out`. The framing is the link layer's (`links::mavlink`, scanned as a whole datagram:
/// a candidate cut off by the end counts as a bad CRC and the search goes on inside it);
/// the work is bounded by one frame's checksum per byte.
pub fn decode_datagram(
    bytes: &[u8],
    out: &mut Vec<Result<MocapPose, MocapError>>,
) -> DatagramStats {
    let mut with_ids = Vec::new();
    let st = decode_datagram_ids(bytes, &mut with_ids);
    out.extend(with_ids.into_iter().map(|(_, p)| p));
    st
}

/// A decoded pose message with its frame's MAVLink (system, component) ids.
pub type PoseFrom = ((u8, u8), Result<MocapPose, MocapError>);

/// [`decode_datagram`], each pose with its frame's MAVLink system and component ids.
pub fn decode_datagram_ids(bytes: &[u8], out: &mut Vec<PoseFrom>) -> DatagramStats {
    let mut c = links::Counters::default();
    let mut ignored = 0;
    links::scan_slice(&MAVLINK2, bytes, &mut c, |found| {
        let links::Found::Frame(f) = found else {
            return;
        };
        let ids = (f.system_id, f.component_id);
        match MavMessage::parse(mavlink::MavlinkVersion::V2, f.msgid, f.payload) {
            Ok(MavMessage::ATT_POS_MOCAP(m)) => out.push((ids, pose_from_att_pos_mocap(&m))),
            Ok(MavMessage::VISION_POSITION_ESTIMATE(m)) => out.push((ids, pose_from_vision(&m))),
            _ => ignored += 1,
        }
    });
    DatagramStats {
        frames: c.frames,
        bad_crc: c.rejected(),
        ignored,
        skipped: c.skipped,
    }
}

/// Who may send poses: an address (an IP, or an IP and port) and MAVLink ids, each
/// optional. What is not pinned is latched from the first valid pose, so one sender is
/// trusted for the whole flight either way (as a flight controller takes one ground
/// station); the others are rejected and counted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SourcePin {
    /// The sender's IP address.
    pub ip: Option<std::net::IpAddr>,
    /// The sender's UDP port.
    pub port: Option<u16>,
    /// The MAVLink system id.
    pub system_id: Option<u8>,
    /// The MAVLink component id.
    pub component_id: Option<u8>,
}

/// The sender of one pose: its address and MAVLink ids.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sender {
    /// Where the datagram came from.
    pub addr: SocketAddr,
    /// The frame's system id.
    pub system_id: u8,
    /// The frame's component id.
    pub component_id: u8,
}

impl std::fmt::Display for Sender {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} (sysid {}, compid {})",
            self.addr, self.system_id, self.component_id
        )
    }
}

impl SourcePin {
    fn admits(&self, s: &Sender) -> bool {
        self.ip.is_none_or(|ip| ip == s.addr.ip())
            && self.port.is_none_or(|p| p == s.addr.port())
            && self.system_id.is_none_or(|id| id == s.system_id)
            && self.component_id.is_none_or(|id| id == s.component_id)
    }
}

/// What the receiver counted besides the datagrams' framing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MocapCounters {
    /// Datagrams read.
    pub datagrams: u64,
    /// Poses accepted (from the trusted sender, new).
    pub accepted: u64,
    /// Poses rejected by validation (non-finite, out of range, not a rotation).
    pub rejected: u64,
    /// Valid poses from another sender than the trusted one.
    pub foreign: u64,
    /// Poses repeating the trusted sender's previous timestamp (a replayed datagram).
    pub duplicates: u64,
    /// Poses whose timestamp stepped back (the sender's clock was reset): accepted, since
    /// poses are ordered by arrival.
    pub clock_resets: u64,
}

/// Which poses are taken, apart from the socket: one trusted sender ([`SourcePin`], the rest
/// latched from the first valid pose), each new pose in arrival order.
#[derive(Clone, Copy, Debug, Default)]
pub struct MocapTrust {
    pin: SourcePin,
    trusted: Option<Sender>,
    last_t_usec: Option<u64>,
    /// Counters (the datagram count is the receiver's).
    pub counters: MocapCounters,
    /// The first sender rejected as foreign.
    pub first_foreign: Option<Sender>,
}

impl MocapTrust {
    /// Trusting the senders `pin` admits (the first of them to send a valid pose).
    pub fn new(pin: SourcePin) -> Self {
        Self {
            pin,
            ..Default::default()
        }
    }

    /// The sender trusted, once there is one.
    pub fn trusted(&self) -> Option<Sender> {
        self.trusted
    }

    /// A valid pose from `sender`: `Some` if it is taken (the trusted sender's, not a
    /// repeat of its previous timestamp); counted either way.
    pub fn offer(&mut self, sender: Sender, p: MocapPose) -> Option<MocapPose> {
        let trusted = match self.trusted {
            Some(t) => t == sender,
            None if self.pin.admits(&sender) => {
                self.trusted = Some(sender);
                true
            }
            None => false,
        };
        if !trusted {
            self.counters.foreign += 1;
            self.first_foreign.get_or_insert(sender);
            return None;
        }
        match self.last_t_usec {
            Some(t) if p.t_usec == t => {
                self.counters.duplicates += 1;
                return None;
            }
            Some(t) if p.t_usec < t => self.counters.clock_resets += 1,
            _ => {}
        }
        self.last_t_usec = Some(p.t_usec);
        self.counters.accepted += 1;
        Some(p)
    }
}

/// A nonblocking receiver: drains the socket on each [`MocapReceiver::poll`] and keeps the
/// last valid pose that arrived from the trusted sender ([`MocapTrust`]). Poses are ordered
/// by their arrival, not by the sender's clock: a timestamp far ahead cannot shut the
/// stream out, and a sender whose clock steps back (a restarted server) goes on being
/// used. The flight core dates each pose at the tick that takes it, with the flight clock.
#[derive(Debug)]
pub struct MocapReceiver {
    socket: UdpSocket,
    buf: Vec<u8>,
    newest: Option<MocapPose>,
    trust: MocapTrust,
    /// Counters.
    pub counters: MocapCounters,
    /// The last rejection.
    pub last_error: Option<MocapError>,
    /// The first sender rejected as foreign.
    pub first_foreign: Option<Sender>,
    /// Totals over every datagram.
    pub stats: DatagramStats,
}

impl MocapReceiver {
    /// Binds a nonblocking socket on `addr` (e.g. `0.0.0.0:14550`), trusting the first
    /// sender of a valid pose.
    pub fn bind<A: ToSocketAddrs>(addr: A) -> std::io::Result<Self> {
        Self::from_socket(UdpSocket::bind(addr)?, SourcePin::default())
    }

    /// Wraps a socket, making it nonblocking, with the senders `pin` admits.
    pub fn from_socket(socket: UdpSocket, pin: SourcePin) -> std::io::Result<Self> {
        socket.set_nonblocking(true)?;
        Ok(Self {
            socket,
            buf: vec![0u8; 65_536],
            newest: None,
            trust: MocapTrust::new(pin),
            counters: MocapCounters::default(),
            last_error: None,
            first_foreign: None,
            stats: DatagramStats::default(),
        })
    }

    /// The last valid pose from the trusted sender (what the last [`MocapReceiver::poll`]
    /// returned).
    pub fn newest(&self) -> Option<MocapPose> {
        self.newest
    }

    /// The sender trusted (pinned and latched at its first valid pose), once there is one.
    pub fn trusted(&self) -> Option<Sender> {
        self.trust.trusted()
    }

    /// The local address.
    pub fn local_addr(&self) -> std::io::Result<SocketAddr> {
        self.socket.local_addr()
    }

    /// Reads every pending datagram (at most `max_datagrams`, to bound the call) and returns
    /// the last valid pose from the trusted sender so far, or an I/O error other than
    /// "would block".
    pub fn poll(&mut self, max_datagrams: usize) -> std::io::Result<Option<MocapPose>> {
        let mut poses = Vec::new();
        for _ in 0..max_datagrams {
            let (n, addr) = match self.socket.recv_from(&mut self.buf) {
                Ok(r) => r,
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => break,
                Err(e) => return Err(e),
            };
            self.counters.datagrams += 1;
            poses.clear();
            let st = decode_datagram_ids(&self.buf[..n], &mut poses);
            self.stats.frames += st.frames;
            self.stats.bad_crc += st.bad_crc;
            self.stats.ignored += st.ignored;
            self.stats.skipped += st.skipped;
            for ((system_id, component_id), p) in poses.drain(..) {
                let sender = Sender {
                    addr,
                    system_id,
                    component_id,
                };
                match p {
                    Ok(p) => {
                        if let Some(p) = self.trust.offer(sender, p) {
                            self.newest = Some(p);
                        }
                    }
                    Err(e) => {
                        self.counters.rejected += 1;
                        self.last_error = Some(e);
                    }
                }
            }
        }
        let t = self.trust.counters;
        (self.counters.accepted, self.counters.foreign) = (t.accepted, t.foreign);
        (self.counters.duplicates, self.counters.clock_resets) = (t.duplicates, t.clock_resets);
        self.first_foreign = self.trust.first_foreign;
        Ok(self.newest)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use controller::so3::{rot_x, rot_y, rot_z, Euler};

    /// CRC-16/MCRF4XX (MAVLink's X.25 variant: poly 0x1021 reflected = 0x8408, init 0xFFFF,
    /// no final XOR), written from MAVLink's `crc_accumulate` description, independent of the
    /// crate.
    fn x25(data: &[u8]) -> u16 {
        let mut crc: u16 = 0xFFFF;
        for &b in data {
            let mut tmp = b ^ (crc as u8);
            tmp ^= tmp << 4;
            crc = (crc >> 8) ^ ((tmp as u16) << 8) ^ ((tmp as u16) << 3) ^ ((tmp as u16) >> 4);
        }
        crc
    }

    fn hdr() -> MavHeader {
        MavHeader {
            system_id: 1,
            component_id: 197,
            sequence: 7,
        }
    }

    #[test]
    fn x25_check_value() {
        // CRC-16/MCRF4XX catalogue check value
        assert_eq!(x25(b"123456789"), 0x6F91);
    }

    #[test]
    fn att_pos_mocap_exact_bytes_and_checksum() {
        let m = ATT_POS_MOCAP_DATA {
            time_usec: 0x0102_0304_0506_0708,
            q: [1.0, 0.0, 0.0, 0.0],
            x: 1.5,
            y: -2.0,
            z: -0.75,
        };
        let b = encode(hdr(), &MavMessage::ATT_POS_MOCAP(m.clone()));
        let mut payload = Vec::new();
        payload.extend_from_slice(&0x0102_0304_0506_0708u64.to_le_bytes());
        for v in [1.0f32, 0.0, 0.0, 0.0, 1.5, -2.0, -0.75] {
            payload.extend_from_slice(&v.to_le_bytes());
        }
        assert_eq!(payload.len(), 36);
        let mut want = vec![0xFD, 36, 0, 0, 7, 1, 197, 138, 0, 0];
        want.extend_from_slice(&payload);
        let mut crc_in = want[1..].to_vec();
        crc_in.push(109); // CRC_EXTRA of ATT_POS_MOCAP
        want.extend_from_slice(&x25(&crc_in).to_le_bytes());
        assert_eq!(b, want);
        let mut out = Vec::new();
        let st = decode_datagram(&b, &mut out);
        assert_eq!(st.frames, 1);
        let p = out[0].unwrap();
        assert_eq!(p.t_usec, 0x0102_0304_0506_0708);
        assert_eq!(p.position, Vec3::new(1.5, 2.0, 0.75));
        assert!((p.attitude.unwrap() - Mat3::identity()).norm() < 1e-12);
    }

    /// Senders that fill the MAVLink 2 extension (ATT_POS_MOCAP `covariance[21]`, NaN when
    /// unknown) send 120 payload bytes; the crate's dialect lacks the field, and the pose
    /// still decodes (CRC_EXTRA does not cover extensions).
    #[test]
    fn att_pos_mocap_with_covariance_extension_decodes() {
        let mut payload = Vec::new();
        payload.extend_from_slice(&5u64.to_le_bytes());
        for v in [1.0f32, 0.0, 0.0, 0.0, 0.25, 0.5, -2.0] {
            payload.extend_from_slice(&v.to_le_bytes());
        }
        for _ in 0..21 {
            payload.extend_from_slice(&f32::NAN.to_le_bytes());
        }
        assert_eq!(payload.len(), 120);
        let mut f = vec![0xFD, 120, 0, 0, 1, 1, 197, 138, 0, 0];
        f.extend_from_slice(&payload);
        let mut crc_in = f[1..].to_vec();
        crc_in.push(109);
        f.extend_from_slice(&x25(&crc_in).to_le_bytes());
        let mut out = Vec::new();
        let st = decode_datagram(&f, &mut out);
        assert_eq!(st.frames, 1);
        let p = out[0].unwrap();
        assert_eq!((p.t_usec, p.position), (5, Vec3::new(0.25, -0.5, 2.0)));
    }

    #[test]
    fn vision_exact_bytes_with_trailing_zero_truncation() {
        // MAVLink 2 drops trailing zero bytes of the payload: yaw 0 is cut
        let m = VISION_POSITION_ESTIMATE_DATA {
            usec: 42,
            x: 0.5,
            y: 0.25,
            z: -1.0,
            roll: 0.1,
            pitch: -0.2,
            yaw: 0.0,
        };
        let b = encode(hdr(), &MavMessage::VISION_POSITION_ESTIMATE(m.clone()));
        let mut payload = Vec::new();
        payload.extend_from_slice(&42u64.to_le_bytes());
        for v in [0.5f32, 0.25, -1.0, 0.1, -0.2] {
            payload.extend_from_slice(&v.to_le_bytes());
        }
        let mut want = vec![0xFD, payload.len() as u8, 0, 0, 7, 1, 197, 102, 0, 0];
        want.extend_from_slice(&payload);
        let mut crc_in = want[1..].to_vec();
        crc_in.push(158); // CRC_EXTRA of VISION_POSITION_ESTIMATE
        want.extend_from_slice(&x25(&crc_in).to_le_bytes());
        assert_eq!(b, want);
        let mut out = Vec::new();
        decode_datagram(&b, &mut out);
        let p = out[0].unwrap();
        assert_eq!(p.source, MocapSource::VisionPositionEstimate);
        let e = Euler::from_rotation(&p.attitude.unwrap());
        assert!((e.phi - 0.1f32 as f64).abs() < 1e-9);
        assert!((e.theta - 0.2f32 as f64).abs() < 1e-9);
        assert!(e.psi.abs() < 1e-9);
    }

    #[test]
    fn ned_frd_to_nwu_flu_with_known_rotations() {
        // yaw +90 deg in NED: nose east. In NWU east is -y, so R e1 = (0, -1, 0).
        let h = std::f32::consts::FRAC_1_SQRT_2;
        let m = ATT_POS_MOCAP_DATA {
            time_usec: 1,
            q: [h, 0.0, 0.0, h],
            x: 1.0,
            y: 2.0,
            z: -3.0,
        };
        let p = pose_from_att_pos_mocap(&m).unwrap();
        let r = p.attitude.unwrap();
        assert!((r * Vec3::x() - Vec3::new(0.0, -1.0, 0.0)).norm() < 1e-6);
        assert!((r - rot_z(-std::f64::consts::FRAC_PI_2)).norm() < 1e-6);
        // 3 m above ground in NED is z = -3; east 2 m is y_nwu = -2
        assert_eq!(p.position, Vec3::new(1.0, -2.0, 3.0));
        // pitch up 30 deg in NED/FRD (nose up): in FLU nose up is a negative rotation about
        // y-left... R e1 must point up: z component +sin 30
        let v = VISION_POSITION_ESTIMATE_DATA {
            usec: 1,
            x: 0.0,
            y: 0.0,
            z: 0.0,
            roll: 0.0,
            pitch: 30f32.to_radians(),
            yaw: 0.0,
        };
        let r = pose_from_vision(&v).unwrap().attitude.unwrap();
        assert!(((r * Vec3::x())[2] - 0.5).abs() < 1e-6);
        assert!((r - rot_y(-30f64.to_radians())).norm() < 1e-6);
        // the two messages agree on a general rotation, and round-trip
        let r0 = rot_z(0.7) * rot_y(-0.3) * rot_x(0.2);
        let pose = MocapPose {
            t_usec: 99,
            position: Vec3::new(0.1, -0.2, 1.3),
            attitude: Some(r0),
            source: MocapSource::AttPosMocap,
        };
        let a = pose_from_att_pos_mocap(&att_pos_mocap_of(&pose)).unwrap();
        let b = pose_from_vision(&vision_of(&pose)).unwrap();
        assert!((a.attitude.unwrap() - r0).norm() < 1e-6);
        assert!((b.attitude.unwrap() - r0).norm() < 1e-6);
        assert!((a.position - pose.position).norm() < 1e-6);
        assert!((b.position - pose.position).norm() < 1e-6);
    }

    #[test]
    fn invalid_poses_are_rejected_with_the_field() {
        let good = ATT_POS_MOCAP_DATA {
            time_usec: 1,
            q: [1.0, 0.0, 0.0, 0.0],
            x: 0.0,
            y: 0.0,
            z: 0.0,
        };
        let e = pose_from_att_pos_mocap(&ATT_POS_MOCAP_DATA {
            x: f32::NAN,
            ..good.clone()
        });
        assert_eq!(e, Err(MocapError::NonFinite { field: "x" }));
        let e = pose_from_att_pos_mocap(&ATT_POS_MOCAP_DATA {
            z: 1e6,
            ..good.clone()
        });
        assert!(matches!(
            e,
            Err(MocapError::PositionOutOfBounds { field: "z", .. })
        ));
        let e = pose_from_att_pos_mocap(&ATT_POS_MOCAP_DATA {
            q: [0.9, 0.0, 0.0, 0.0],
            ..good.clone()
        })
        .unwrap_err();
        assert!(matches!(e, MocapError::QuaternionNotUnit { norm } if (norm - 0.9).abs() < 1e-6));
        assert!(e.to_string().contains("norm"));
        let e = pose_from_att_pos_mocap(&ATT_POS_MOCAP_DATA {
            q: [f32::INFINITY, 0.0, 0.0, 0.0],
            ..good
        });
        assert_eq!(e, Err(MocapError::NonFinite { field: "q[0]" }));
    }

    #[test]
    fn datagram_with_garbage_several_frames_bad_crc_and_other_messages() {
        let pose = |t| MocapPose {
            t_usec: t,
            position: Vec3::new(t as f64 * 0.01, 0.0, 1.0),
            attitude: Some(Mat3::identity()),
            source: MocapSource::AttPosMocap,
        };
        let f1 = encode_pose(&pose(10), hdr());
        let f2 = encode_pose(&pose(20), hdr());
        let mut bad = f2.clone();
        bad[15] ^= 0x40;
        let hb = encode(
            hdr(),
            &MavMessage::HEARTBEAT(mavlink::dialects::common::HEARTBEAT_DATA::default()),
        );
        let mut d = vec![0x00, 0xFD, 0x01, 0x55];
        d.extend_from_slice(&f1);
        d.extend_from_slice(&[0xFD, 0xFD]);
        d.extend_from_slice(&bad);
        d.extend_from_slice(&hb);
        d.extend_from_slice(&f2);
        d.extend_from_slice(&f1[..20]); // truncated tail
        let mut out = Vec::new();
        let st = decode_datagram(&d, &mut out);
        let ts: Vec<u64> = out.iter().map(|p| p.unwrap().t_usec).collect();
        assert_eq!(ts, vec![10, 20]);
        assert_eq!(st.frames, 3);
        assert_eq!(st.ignored, 1);
        assert!(st.bad_crc >= 2, "{st:?}");
        // pure garbage: no panic, nothing found
        let mut x: u64 = 0x2545_F491_4F6C_DD1D;
        let g: Vec<u8> = (0..65_000)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                (x >> 56) as u8
            })
            .collect();
        let mut out = Vec::new();
        decode_datagram(&g, &mut out);
        assert!(out.is_empty());
    }

    #[test]
    fn udp_loopback_newest_pose_and_rejections() {
        let mut rx = MocapReceiver::bind("127.0.0.1:0").unwrap();
        let tx = UdpSocket::bind("127.0.0.1:0").unwrap();
        let to = rx.local_addr().unwrap();
        assert_eq!(rx.poll(16).unwrap(), None);
        let pose = |t| MocapPose {
            t_usec: t,
            position: Vec3::new(0.0, t as f64 * 1e-3, 1.0),
            attitude: Some(rot_z(0.3)),
            source: MocapSource::AttPosMocap,
        };
        for t in [100u64, 300, 200] {
            tx.send_to(&encode_pose(&pose(t), hdr()), to).unwrap();
        }
        let bad = MavMessage::ATT_POS_MOCAP(ATT_POS_MOCAP_DATA {
            time_usec: 400,
            q: [0.5, 0.0, 0.0, 0.0],
            x: 0.0,
            y: 0.0,
            z: 0.0,
        });
        tx.send_to(&encode(hdr(), &bad), to).unwrap();
        let mut got = None;
        for _ in 0..200 {
            got = rx.poll(16).unwrap();
            if rx.counters.datagrams == 4 {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        assert_eq!(rx.counters.datagrams, 4);
        // the last to arrive, not the largest timestamp
        let p = got.unwrap();
        assert_eq!(p.t_usec, 200);
        assert!((p.position[1] - 0.2).abs() < 1e-6);
        assert!((p.attitude.unwrap() - rot_z(0.3)).norm() < 1e-6);
        assert_eq!(rx.counters.rejected, 1);
        assert_eq!(rx.counters.clock_resets, 1);
        assert!(matches!(
            rx.last_error,
            Some(MocapError::QuaternionNotUnit { .. })
        ));
    }

    /// A pose at `t_usec`, `x` m north.
    fn at(t_usec: u64, x: f64) -> MocapPose {
        MocapPose {
            t_usec,
            position: Vec3::new(x, 0.0, 1.0),
            attitude: Some(Mat3::identity()),
            source: MocapSource::AttPosMocap,
        }
    }

    /// Polls `rx` until `n` datagrams in all have arrived.
    fn poll_until(rx: &mut MocapReceiver, n: u64) -> Option<MocapPose> {
        let mut got = None;
        for _ in 0..400 {
            got = rx.poll(64).unwrap();
            if rx.counters.datagrams >= n {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        assert_eq!(rx.counters.datagrams, n, "datagrams lost on loopback");
        got
    }

    /// One pose with a timestamp at the end of time, or a sender whose clock steps back 10 s,
    /// does not shut the stream out: poses are taken in arrival order (before, the largest
    /// timestamp won for the rest of the flight).
    #[test]
    fn a_timestamp_far_ahead_or_a_clock_reset_does_not_shut_the_stream_out() {
        let mut rx = MocapReceiver::bind("127.0.0.1:0").unwrap();
        let tx = UdpSocket::bind("127.0.0.1:0").unwrap();
        let to = rx.local_addr().unwrap();
        let ts = [
            10_000_000u64,
            10_010_000,
            u64::MAX,
            10_020_000,
            30_000,
            40_000,
        ];
        for (k, t) in ts.iter().enumerate() {
            tx.send_to(&encode_pose(&at(*t, k as f64), hdr()), to)
                .unwrap();
            let p = poll_until(&mut rx, k as u64 + 1).unwrap();
            assert_eq!(p.t_usec, *t, "pose {k} not taken");
        }
        assert_eq!(rx.counters.accepted, 6);
        assert_eq!(rx.counters.clock_resets, 2);
    }

    /// A second sender is rejected and counted, whatever its timestamps: the first sender of
    /// a valid pose is trusted for the flight (before, a second sender's ramp moved the
    /// vehicle). A pinned system id rejects another from the same address.
    #[test]
    fn only_the_trusted_sender_is_taken() {
        let mut rx = MocapReceiver::bind("127.0.0.1:0").unwrap();
        let to = rx.local_addr().unwrap();
        let (a, b) = (
            UdpSocket::bind("127.0.0.1:0").unwrap(),
            UdpSocket::bind("127.0.0.1:0").unwrap(),
        );
        a.send_to(&encode_pose(&at(100, 0.0), hdr()), to).unwrap();
        poll_until(&mut rx, 1);
        assert_eq!(rx.trusted().unwrap().addr, a.local_addr().unwrap());
        for k in 1..=20u64 {
            b.send_to(
                &encode_pose(&at(100 + k * 1000, k as f64 * 0.05), hdr()),
                to,
            )
            .unwrap();
        }
        let p = poll_until(&mut rx, 21).unwrap();
        assert_eq!((p.t_usec, p.position.x), (100, 0.0));
        assert_eq!((rx.counters.accepted, rx.counters.foreign), (1, 20));
        assert_eq!(rx.first_foreign.unwrap().addr, b.local_addr().unwrap());
        // pinned to system 1: system 2 on the trusted address is foreign too
        let pin = SourcePin {
            system_id: Some(1),
            ..Default::default()
        };
        let mut rx =
            MocapReceiver::from_socket(UdpSocket::bind("127.0.0.1:0").unwrap(), pin).unwrap();
        let to = rx.local_addr().unwrap();
        let other = MavHeader {
            system_id: 2,
            ..hdr()
        };
        a.send_to(&encode_pose(&at(50, 9.0), other), to).unwrap();
        a.send_to(&encode_pose(&at(60, 1.0), hdr()), to).unwrap();
        let p = poll_until(&mut rx, 2).unwrap();
        assert_eq!(p.position.x, 1.0);
        assert_eq!((rx.counters.accepted, rx.counters.foreign), (1, 1));
    }

    /// A datagram sent twice is taken once and counted.
    #[test]
    fn a_repeated_pose_is_taken_once() {
        let mut rx = MocapReceiver::bind("127.0.0.1:0").unwrap();
        let tx = UdpSocket::bind("127.0.0.1:0").unwrap();
        let to = rx.local_addr().unwrap();
        let d = encode_pose(&at(777, 0.5), hdr());
        tx.send_to(&d, to).unwrap();
        tx.send_to(&d, to).unwrap();
        poll_until(&mut rx, 2);
        assert_eq!((rx.counters.accepted, rx.counters.duplicates), (1, 1));
    }
}
