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
        covariance: UNKNOWN_COVARIANCE,
    }
}

/// A pose covariance not given: NaN first (MAVLink's convention for "unknown").
const UNKNOWN_COVARIANCE: [f32; 21] = {
    let mut c = [0.0; 21];
    c[0] = f32::NAN;
    c
};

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
        covariance: UNKNOWN_COVARIANCE,
        reset_counter: 0,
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
    decode_datagram_signed(bytes, out, None)
}

/// [`decode_datagram_ids`], taking with a `verifier` only the frames signed with its key
/// (the others dropped and counted in it).
pub fn decode_datagram_signed(
    bytes: &[u8],
    out: &mut Vec<PoseFrom>,
    mut verifier: Option<&mut Verifier>,
) -> DatagramStats {
    let mut c = links::Counters::default();
    let mut ignored = 0;
    links::scan_slice(&MAVLINK2, bytes, &mut c, |found| {
        let links::Found::Frame(f) = found else {
            return;
        };
        if let Some(v) = verifier.as_deref_mut() {
            if v.check(&f) != Verdict::Accepted {
                return;
            }
        }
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

mod receiver;
mod signing;
pub use receiver::{MocapCounters, MocapReceiver, MocapTrust, Sender, SourcePin};
pub use signing::{KeyError, SigningCounters, SigningKey, Verdict, Verifier, MAX_STREAMS};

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

    /// The header of the tests' frames (the receiver's tests use it too).
    pub(super) fn hdr() -> MavHeader {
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
            ..Default::default()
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
            ..Default::default()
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
            ..Default::default()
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
            ..Default::default()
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
            ..Default::default()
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
}
