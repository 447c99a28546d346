//! No accepted setting cuts the motors in the air: random flight configurations and
//! missions that the flight binary accepts (every setting in its range, checked together
//! and against the mission before a port opens) are flown in lockstep SIL on the realistic
//! vehicle, half of them with the position source cut mid-flight (the failsafe's landing).
//! Across every run the board never sees the motors stop with the vehicle's true altitude
//! above 0.1 m (`SAFE_CUT_HEIGHT_M`), except at the run's end, when the harness stops the
//! flight program. Drawn settings the binary refuses are redrawn: only accepted ones count.

use drone::config::{Config, PositionSource};
use sil::{run, SilPosition};
mod common;
use common::*;

/// xorshift64*: the draws are the same on every machine.
struct Draw(u64);

impl Draw {
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn within(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// A drawn configuration the flight binary accepts, its mission file and whether the
/// source is cut: each setting drawn over (a little beyond) its documented range.
fn accepted(d: &mut Draw) -> (Config, std::path::PathBuf, PositionSource) {
    let missions = ["hold.toml", "square.toml", "figure-eight.toml"];
    loop {
        let mut cfg = Config::load(&drone_dir().join("flight.toml")).unwrap();
        let source = if d.unit() < 0.5 {
            PositionSource::Flow
        } else {
            PositionSource::Mocap
        };
        let mission = drone_dir()
            .join("missions")
            .join(missions[(d.unit() * 3.0) as usize % 3]);
        cfg.position.source = source;
        cfg.position.mission = Some(mission.clone());
        cfg.failsafe.stale_s = d.within(0.01, 1.0);
        cfg.failsafe.max_tilt_deg = d.within(0.0, 90.0);
        cfg.failsafe.arm_max_tilt_deg = d.within(0.0, 45.0);
        cfg.position.failsafe.timeout_s = d.within(0.05, 3.0);
        cfg.position.failsafe.descent_rate = d.within(0.05, 1.5);
        cfg.position.failsafe.landed_z = d.within(0.0, 0.5);
        cfg.position.gains.tilt_max = d.within(0.05, 0.8);
        cfg.position.gains.xy_error_max = d.within(0.0, 3.0);
        if cfg.validate().is_err() {
            continue;
        }
        let Ok(m) = drone::mission::load(&mission, cfg.vehicle.g, &cfg.position.gains) else {
            continue;
        };
        if drone::flight::checked_core_config(&cfg, Some(m)).is_err() {
            continue;
        }
        return (cfg, mission, source);
    }
}

#[test]
fn no_accepted_configuration_cuts_the_motors_in_the_air() {
    let dir = tempfile::tempdir().unwrap();
    let mut d = Draw(0x5EED_1234_ABCD_0001);
    let duration = 75.0;
    let mut flew = 0;
    for k in 0..8 {
        let (cfg, _, source) = accepted(&mut d);
        let cut_at = (k % 2 == 1).then(|| d.within(12.0, 30.0));
        let out = dir.path().join(format!("run{k}"));
        let what = format!(
            "run {k}: {source:?}, mission {:?}, cut at {cut_at:?}, [failsafe] {:?}, [position.failsafe] {:?}, tilt_max {}, xy_error_max {}",
            cfg.position.mission.as_ref().unwrap().file_name().unwrap(),
            cfg.failsafe,
            cfg.position.failsafe,
            cfg.position.gains.tilt_max,
            cfg.position.gains.xy_error_max
        );
        let position = SilPosition {
            cut_at,
            ..SilPosition::new(source)
        };
        let r = realistic_lockstep(cfg, duration, 100 + k, &out, Some(position));
        let s = run(&r).unwrap();
        assert!(
            matches!(s.flight_exit, Some(0) | Some(3)),
            "{what}: exit {:?}: {}",
            s.flight_exit,
            s.flight_stderr
        );
        let truth = out.join("truth.csv");
        let (z, armed) = (numbers(&truth, "z"), numbers(&truth, "armed"));
        let t_end = z.last().unwrap().0;
        let mut highest = 0.0f64;
        for w in armed.windows(2).zip(z.windows(2)) {
            let ((_, a0), (_, a1)) = (w.0[0], w.0[1]);
            let (t, zv) = w.1[1];
            highest = highest.max(zv);
            if a0 == 1.0 && a1 == 0.0 && t < t_end - 0.05 {
                assert!(
                    zv <= 0.1,
                    "{what}: motors stopped at {t} s, {zv:.3} m up\n{}",
                    s.flight_stderr
                );
            }
        }
        flew += (highest > 0.3) as usize;
        eprintln!("{what}: flew to {highest:.2} m, exit {:?}", s.flight_exit);
    }
    assert!(flew >= 6, "only {flew} of 8 runs flew");
}
