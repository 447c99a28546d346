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

/// A datagram of 40 requests and 3 parameter sets: one tick handles 32 frames, sends at
/// most 20 parameters, and the next ticks the rest of the reads it took; of 3 sets in one
/// datagram one is taken.
#[test]
fn a_flood_from_the_station_is_bounded_per_tick() {
    use mavlink::dialects::common::{MavMessage, PARAM_REQUEST_READ_DATA, PARAM_SET_DATA};
    let station = UdpSocket::bind("127.0.0.1:0").unwrap();
    station.set_nonblocking(true).unwrap();
    let cfg = TelemetryConfig {
        enabled: true,
        address: station.local_addr().unwrap().to_string(),
        bind: "127.0.0.1:0".into(),
        ..TelemetryConfig::default()
    };
    let config = crate::config::Config::default();
    let params = Params::new(config.clone(), None).unwrap();
    let mut tel = Telemetry::open(&cfg, params, None).unwrap();
    let mut flood = Vec::new();
    let header = MavHeader {
        system_id: 255,
        component_id: 190,
        sequence: 0,
    };
    for i in 0..40 {
        let m = MavMessage::PARAM_REQUEST_READ(PARAM_REQUEST_READ_DATA {
            param_index: i,
            target_system: 1,
            target_component: 1,
            param_id: [0u8; 16].into(),
        });
        mavlink::write_v2_msg(&mut flood, header, &m).unwrap();
    }
    let reads = flood.len();
    for v in [0.3f32, 0.4, 0.6] {
        let mut id = [0u8; 16];
        id[..7].copy_from_slice(b"EST_K_P");
        let m = MavMessage::PARAM_SET(PARAM_SET_DATA {
            param_value: v,
            target_system: 1,
            target_component: 1,
            param_id: id.into(),
            param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
        });
        mavlink::write_v2_msg(&mut flood, header, &m).unwrap();
    }
    assert!(flood.len() < 1500);
    station.send_to(&flood, tel.local_addr().unwrap()).unwrap();
    std::thread::sleep(std::time::Duration::from_millis(50));
    let tick = crate::flight::FlightCore::new(config).unwrap().tick(0.0);
    let count_values = |s: &UdpSocket| {
        let (mut n, mut buf) = (0, [0u8; 2048]);
        while let Ok(k) = s.recv(&mut buf) {
            // MAVLink 2: msgid in bytes 7..10; PARAM_VALUE is 22
            n += usize::from(k >= 10 && buf[0] == 0xFD && buf[7..10] == [22, 0, 0]);
        }
        n
    };
    tel.tick(0.0, &tick, "", PositionSource::None);
    let c = tel.counters();
    assert_eq!(c.frames_dropped, 43 - MAX_FRAMES_PER_TICK as u64);
    assert_eq!(
        c.params_set + c.params_refused,
        0,
        "the sets came after the 32nd frame"
    );
    std::thread::sleep(std::time::Duration::from_millis(20));
    let first = count_values(&station);
    assert!(first <= PARAMS_PER_TICK, "{first} parameters in one tick");
    // the reads it took are answered over the next ticks
    let mut total = first;
    for k in 1..5 {
        tel.tick(0.02 * k as f64, &tick, "", PositionSource::None);
        std::thread::sleep(std::time::Duration::from_millis(20));
        total += count_values(&station);
    }
    assert_eq!(total, MAX_FRAMES_PER_TICK);
    // three sets in one datagram: one is taken (the station retries the others)
    station
        .send_to(&flood[reads..], tel.local_addr().unwrap())
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(50));
    tel.tick(0.2, &tick, "", PositionSource::None);
    assert_eq!(tel.counters().params_set, 1);
    // the same read over and over, tick after tick: queued once, answered once per tick,
    // and the queue never grows past the table
    let mut same = Vec::new();
    for _ in 0..MAX_FRAMES_PER_TICK {
        let m = MavMessage::PARAM_REQUEST_READ(PARAM_REQUEST_READ_DATA {
            param_index: 7,
            target_system: 1,
            target_component: 1,
            param_id: [0u8; 16].into(),
        });
        mavlink::write_v2_msg(&mut same, header, &m).unwrap();
    }
    std::thread::sleep(std::time::Duration::from_millis(20));
    count_values(&station);
    for k in 0..5 {
        station.send_to(&same, tel.local_addr().unwrap()).unwrap();
        std::thread::sleep(std::time::Duration::from_millis(20));
        tel.tick(0.22 + 0.02 * k as f64, &tick, "", PositionSource::None);
        assert!(tel.queued_params() == 0, "{} queued", tel.queued_params());
        std::thread::sleep(std::time::Duration::from_millis(20));
        assert_eq!(count_values(&station), 1, "tick {k}");
    }
}

/// Texts of 1 to 2 STATUSTEXT lengths, one with a character outside ASCII at the 50-byte
/// boundary, one too long: a ground station that joins the chunks of one id until a short
/// chunk (QGroundControl, MAVProxy) reads each text whole, the character as `?`, the long
/// one cut with `...`; a text that fits is one message of id 0.
#[test]
fn long_texts_go_in_chunks_that_a_station_joins() {
    use mavlink::dialects::common::MavMessage;
    use mavlink::Message as _;
    let station = UdpSocket::bind("127.0.0.1:0").unwrap();
    station
        .set_read_timeout(Some(std::time::Duration::from_millis(200)))
        .unwrap();
    let cfg = TelemetryConfig {
        enabled: true,
        address: station.local_addr().unwrap().to_string(),
        bind: "127.0.0.1:0".into(),
        ..TelemetryConfig::default()
    };
    let params = Params::new(crate::config::Config::default(), None).unwrap();
    let mut tel = Telemetry::open(&cfg, params, None).unwrap();
    let texts = [
        "PREARM 2: calibration refused".to_string(),
        "x".repeat(50),
        "parameter EST_K_P refused: k_p = -1 must be in [0.01, 10] (the estimator's gain)"
            .to_string(),
        "y".repeat(100),
        format!("{}\u{b0} tilt", "z".repeat(49)),
        "w".repeat(5000),
    ];
    for t in &texts {
        tel.text(MavSeverity::MAV_SEVERITY_INFO, t);
    }
    let (mut got, mut open, mut ids) = (Vec::new(), Vec::<u8>::new(), Vec::new());
    let mut seq = 0u8;
    let mut buf = [0u8; 512];
    while got.len() < texts.len() {
        let n = station.recv(&mut buf).expect("a STATUSTEXT");
        let mut msg = None;
        links::scan_slice(
            &crate::mocap::MAVLINK2,
            &buf[..n],
            &mut links::Counters::default(),
            |found| {
                if let links::Found::Frame(f) = found {
                    msg = MavMessage::parse(mavlink::MavlinkVersion::V2, f.msgid, f.payload).ok();
                }
            },
        );
        let Some(MavMessage::STATUSTEXT(s)) = msg else {
            continue;
        };
        let bytes = s.text.as_slice();
        let len = bytes.iter().position(|b| *b == 0).unwrap_or(bytes.len());
        if s.id == 0 {
            assert!(open.is_empty() && s.chunk_seq == 0);
            got.push(String::from_utf8(bytes[..len].to_vec()).unwrap());
            continue;
        }
        assert_eq!(s.chunk_seq, seq, "chunks in order");
        if seq == 0 {
            ids.push(s.id);
        }
        open.extend_from_slice(&bytes[..len]);
        seq += 1;
        if len < 50 {
            got.push(String::from_utf8(std::mem::take(&mut open)).unwrap());
            seq = 0;
        }
    }
    assert_eq!(got[..4], texts[..4]);
    assert_eq!(got[4], format!("{}? tilt", "z".repeat(49)));
    assert_eq!(got[5].len(), 999);
    assert!(got[5].ends_with("w..."));
    assert_eq!(ids, [1, 2, 3, 4], "one nonzero id per long text");
}
