//! The frame conversion against the motion-capture decoder's (the other direction, written
//! apart), and the settings' checks.

use super::*;
use crate::mocap::MocapSource;
use controller::so3::{rot_x, rot_y, rot_z, Vec3};

#[test]
fn euler_and_quaternion_in_ned_are_the_inverse_of_the_mocap_decoder() {
    for (phi, theta, psi) in [
        (0.1, -0.2, 0.3),
        (-0.7, 0.4, 2.9),
        (0.0, 0.0, -3.1),
        (0.3, 1.2, 0.0),
    ] {
        let r_nwu = rot_z(psi) * rot_y(theta) * rot_x(phi);
        let e = frd_euler([phi, theta, psi]);
        let q = quaternion(e);
        assert!((q.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-12);
        // an ATT_POS_MOCAP with this quaternion, decoded by the receiver's conversion
        let pose = crate::mocap::MocapPose {
            t_usec: 0,
            position: Vec3::new(1.0, 2.0, 3.0),
            attitude: None,
            source: MocapSource::AttPosMocap,
        };
        let mut m = crate::mocap::att_pos_mocap_of(&pose);
        m.q = [q[0] as f32, q[1] as f32, q[2] as f32, q[3] as f32];
        let p = ned([1.0, 2.0, 3.0]);
        (m.x, m.y, m.z) = (p[0] as f32, p[1] as f32, p[2] as f32);
        let back = crate::mocap::pose_from_att_pos_mocap(&m).unwrap();
        let d = (back.attitude.unwrap() - r_nwu).abs().max();
        assert!(d < 1e-6, "{phi} {theta} {psi}: {d}");
        assert!((back.position - Vec3::new(1.0, 2.0, 3.0)).norm() < 1e-6);
    }
    assert_eq!(ned([1.0, 2.0, 3.0]), [1.0, -2.0, -3.0]);
    // the yaw stays in (-pi, pi]
    assert_eq!(
        frd_euler([0.0, 0.0, std::f64::consts::PI])[2],
        std::f64::consts::PI
    );
}

#[test]
fn settings_are_checked_alone_and_against_the_control_rate() {
    let d = TelemetryConfig::default();
    assert!(d.validate(50.0).is_ok());
    for (c, says) in [
        (
            TelemetryConfig {
                address: "nowhere".into(),
                ..d.clone()
            },
            "address",
        ),
        (
            TelemetryConfig {
                system_id: 0,
                ..d.clone()
            },
            "system_id",
        ),
        (
            TelemetryConfig {
                heartbeat_hz: 0.0,
                ..d.clone()
            },
            "heartbeat_hz",
        ),
        (
            TelemetryConfig {
                attitude_hz: f64::NAN,
                ..d.clone()
            },
            "attitude_hz",
        ),
        (
            TelemetryConfig {
                attitude_hz: 40.0,
                ..d.clone()
            },
            "control rate",
        ),
    ] {
        let e = c.validate(25.0).unwrap_err().to_string();
        assert!(e.contains(says), "{e}");
    }
}
