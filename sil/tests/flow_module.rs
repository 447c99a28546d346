//! The simulated flow module (`vehicle::flow`) through the flight binary's MSP v2 codec:
//! model -> MSP bytes -> parser -> decode -> INAV scaling -> inverse.

use controller::so3::Vec3;
use drone::msp::{body_velocity_from_flow, flow_rates_body, Message, Parser};
use sil::msp_frames;

/// vehicle flow model -> MSP bytes -> parser -> decode -> INAV scaling -> inverse: the
/// true body velocity comes back within the quantisation of one count, at several
/// attitudes and body rates (no noise).
#[test]
fn model_encode_decode_inverse_recovers_body_velocity() {
    use controller::so3::{rot_x, rot_y, rot_z, Mat3};
    use vehicle::flow::{FlowConfig, FlowSensor, FlowTruth};
    let cfg = FlowConfig::ideal();
    let mut sensor = FlowSensor::new(cfg, 0).unwrap();
    let dt_us = 10_000u32;
    let dt = dt_us as f64 * 1e-6;
    let attitudes: [Mat3; 5] = [
        Mat3::identity(),
        rot_x(0.3),
        rot_y(-0.4),
        rot_z(2.0) * rot_y(0.25) * rot_x(-0.2),
        rot_z(-1.0) * rot_x(0.5),
    ];
    let mut checked = 0;
    for (k, r) in attitudes.iter().enumerate() {
        for omega in [
            Vec3::zeros(),
            Vec3::new(0.5, -0.3, 0.2),
            Vec3::new(-1.2, 0.8, -0.5),
        ] {
            for v_world in [Vec3::new(0.8, -0.4, 0.1), Vec3::new(-0.3, 1.1, -0.2)] {
                let truth = FlowTruth {
                    r: *r,
                    omega,
                    v_world,
                    height_m: 1.0 + 0.3 * k as f64,
                };
                let reading = sensor.reading(0, dt_us, &truth);
                assert!(reading.flow_quality > 0, "{truth:?}");
                let bytes = msp_frames(&reading);
                let mut p = Parser::default();
                let mut frames: Vec<drone::msp::Frame> = Vec::new();
                p.feed_into(&bytes, &mut frames);
                assert_eq!(frames.len(), 2);
                let (Ok(Message::OpticalFlow(f)), Ok(Message::Rangefinder(rf))) =
                    (frames[0].decode(), frames[1].decode())
                else {
                    panic!("{frames:?}")
                };
                let range = rf.distance_m().unwrap();
                let rate = flow_rates_body(&f, dt, cfg.counts_per_deg).unwrap();
                let v = body_velocity_from_flow(rate, omega, range);
                let v_true = r.transpose() * v_world;
                // half a count of flow times the range, plus the 0.5 mm range rounding
                let step = (0.5 / cfg.counts_per_deg / dt).to_radians();
                let rate_max = (v_true[0].hypot(v_true[1])) / range + omega.norm();
                let tol = step * range + 0.0005 * rate_max + 1e-9;
                assert!((v[0] - v_true[0]).abs() <= tol, "{v:?} {v_true:?} {tol}");
                assert!((v[1] - v_true[1]).abs() <= tol, "{v:?} {v_true:?} {tol}");
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 30);
}
