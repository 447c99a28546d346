//! The flight core's saved state (`FlightCore::set_state`, what the controller FMU's
//! `fmi2DeSerializeFMUstate` restores): a state saved mid-flight by a flow-position core,
//! with numbers the input chooses overwritten (the position filter, the failsafe, the
//! stuck-module detector, the counters, the inbox). No panic; a refused state changes
//! nothing; an accepted one ticks on without a panic and only ever commands finite
//! thrusts and tilts within the vehicle's limits.
#![no_main]
use controller::flat::PositionReference;
use controller::flight::flow::{OpticalFlow, Rangefinder};
use controller::flight::{
    BoardEvent, CoreConfig, FlightCore, FlowMessage, ImuReading, Mission, PositionConfig,
    Source, CORE_STATE_LEN,
};
use controller::params::Params;
use controller::position::PositionGains;
use controller::so3::Vec3;
use libfuzzer_sys::fuzz_target;

fn feed(c: &mut FlightCore, k: usize) -> controller::flight::Tick {
    let t = k as f64 * 0.02;
    for i in 0..4 {
        let w = 0.01 * (3.0 * (t + 0.005 * i as f64)).sin();
        c.on_imu(&ImuReading {
            acc: Vec3::new(0.02 * w, -0.01, 9.8),
            gyro: Vec3::new(w, -w, 0.002),
            mag: Vec3::new(0.4, 0.01, -0.1),
        });
    }
    c.on_lidar(Ok(0.3));
    for _ in 0..2 {
        c.on_flow(FlowMessage::OpticalFlow(OpticalFlow {
            quality: 200,
            motion_x: (k % 3) as i32 - 1,
            motion_y: 1,
        }));
        c.on_flow(FlowMessage::Rangefinder(Rangefinder {
            quality: 255,
            distance_mm: 300,
        }));
    }
    c.on_board(BoardEvent::Heartbeat);
    c.set_auto_arm(true);
    c.tick(t)
}

/// A flow core flown 300 ticks (armed, tracking) and its state then; built once.
fn flown() -> &'static (FlightCore, [f64; CORE_STATE_LEN]) {
    static F: std::sync::OnceLock<(FlightCore, [f64; CORE_STATE_LEN])> =
        std::sync::OnceLock::new();
    F.get_or_init(|| {
        let cfg = CoreConfig {
            position: Some(PositionConfig {
                source: Source::Flow {
                    rate_hz: 100.0,
                    counts_per_deg: 10.5,
                },
                mission: Mission::from_reference(PositionReference::Hold {
                    x: Vec3::new(0.0, 0.0, 0.6),
                    psi: 0.0,
                }),
                filter: Default::default(),
                gains: PositionGains::DEFAULT,
                failsafe: Default::default(),
                shaping: Default::default(),
                acc_compensation: true,
                start_xy: [0.0, 0.0],
            }),
            ..Default::default()
        };
        let mut c = FlightCore::new(cfg).unwrap();
        for k in 1..=300 {
            feed(&mut c, k);
        }
        let s = c.state();
        (c, s)
    })
}

fuzz_target!(|data: &[u8]| {
    let (core, saved) = flown();
    let mut s = *saved;
    // edits of 10 bytes: where (2 bytes, modulo the length) and the number (8 bytes)
    for e in data.chunks_exact(10) {
        let at = u16::from_le_bytes([e[0], e[1]]) as usize % CORE_STATE_LEN;
        s[at] = f64::from_le_bytes(e[2..10].try_into().unwrap());
    }
    let mut c = core.clone();
    if c.set_state(&s).is_err() {
        // refused: nothing changed
        assert_eq!(c.state(), *saved);
        return;
    }
    let p = Params::PAPER;
    for k in 301..=340 {
        let tk = feed(&mut c, k);
        if tk.command.armed {
            let a = tk.command.actuators;
            for f in [a.f_l, a.f_r] {
                assert!(f.is_finite() && (0.0..=p.f_max + 1e-9).contains(&f), "thrust {f}");
            }
            for b in [a.beta_l, a.beta_r] {
                assert!(b.is_finite() && b.abs() <= p.beta_max + 1e-9, "tilt {b}");
            }
        }
    }
});
