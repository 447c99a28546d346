//! `docs/parameters.md`: every parameter set's table ([`controller::field::Field`] rows),
//! rendered from the tables the code checks against, with the defaults of each set.

use controller::estimation::calibration::CalibrationConfig;
use controller::estimation::filter::EstimatorConfig;
use controller::estimation::position::PositionFilterConfig;
use controller::field::{Field, Interval, Num};
use controller::flat::ShapingConfig;
use controller::flight::{CoreConfig, HealthConfig};
use controller::params::Params;
use controller::position::{FailsafeConfig, PositionGains};
use controller::reference::Trajectory;
use std::fmt::Write;
use vehicle::flow::FlowConfig;
use vehicle::mocap::MocapConfig;
use vehicle::profile::Realistic;

/// One parameter set: its title, where it is set, its rows and their defaults.
struct Set {
    title: &'static str,
    set_in: &'static str,
    rows: &'static [Field],
    defaults: Vec<Option<f64>>,
}

fn sets() -> Vec<Set> {
    let some = |v: &[f64]| v.iter().map(|x| Some(*x)).collect::<Vec<_>>();
    let h = HealthConfig::default();
    let core = CoreConfig::default();
    let z_d = match core.reference {
        Trajectory::Paper(p) => p.z_d,
        Trajectory::Hover { z_d, .. } | Trajectory::Step { z_d, .. } => z_d,
    };
    // the source's settings as the simulated vehicle's modules have them (the flight
    // configuration's defaults are the same, `drone/flight.toml`)
    let (flow, mocap) = (FlowConfig::default(), MocapConfig::default());
    let core_defaults = vec![
        Some(h.stale_s),
        Some(h.max_tilt_deg),
        Some(h.arm_max_tilt_deg),
        Some(z_d),
        Some(core.lidar_offset_m),
        Some(0.0),
        Some(0.0),
        Some(flow.rate_hz),
        Some(flow.counts_per_deg),
        Some(mocap.latency_s),
    ];
    vec![
        Set {
            title: "Vehicle and attitude gains (`Params`)",
            set_in: "flight configuration `[vehicle]`; `bicopter-sim --params`; FMU parameters of the same names; campaign columns",
            rows: &Params::FIELDS,
            defaults: some(&Params::PAPER.values()),
        },
        Set {
            title: "Attitude estimator (`EstimatorConfig`)",
            set_in: "flight configuration `[estimator]` and FMU parameters of the same names (a cut-off of 0: no low-pass); campaign columns `k_p`, `k_b`",
            rows: &EstimatorConfig::FIELDS,
            defaults: EstimatorConfig::default().values().to_vec(),
        },
        Set {
            title: "Pre-arm calibration (`CalibrationConfig`)",
            set_in: "flight configuration `[calibration]`; FMU `calibration.duration_s` (0: off)",
            rows: &CalibrationConfig::FIELDS,
            defaults: some(&CalibrationConfig::default().values()),
        },
        Set {
            title: "Flight core (`CoreConfig`, `HealthConfig`)",
            set_in: "flight configuration `[failsafe]`, `[mission] z_d`, `[lidar] lidar_offset_m`, `[position]`; FMU `z_d`, `start_x`, `start_y`, `flow_rate_hz`, `flow_counts_per_deg`",
            rows: &CoreConfig::FIELDS,
            defaults: core_defaults,
        },
        Set {
            title: "Position law (`PositionGains`)",
            set_in: "flight configuration `[position.gains]`; FMU `position.gains.*`",
            rows: &PositionGains::FIELDS,
            defaults: some(&PositionGains::DEFAULT.values()),
        },
        Set {
            title: "Position filter (`PositionFilterConfig`)",
            set_in: "flight configuration `[position.filter]`",
            rows: &PositionFilterConfig::FIELDS,
            defaults: some(&PositionFilterConfig::default().values()),
        },
        Set {
            title: "Position-source failsafe and thrust shortfall (`FailsafeConfig`)",
            set_in: "flight configuration `[position.failsafe]`; FMU `position.failsafe.*`",
            rows: &FailsafeConfig::FIELDS,
            defaults: some(&FailsafeConfig::default().values()),
        },
        Set {
            title: "Setpoint shaping (`ShapingConfig`; the switch `enabled`, default true)",
            set_in: "flight configuration `[position.shaping]`; FMU `position.shaping.*`; `bicopter-sim --raw-setpoints` turns it off",
            rows: &ShapingConfig::FIELDS,
            defaults: some(&ShapingConfig::default().values()),
        },
        Set {
            title: "Realistic unit (`Realistic`)",
            set_in: "`bicopter-sim --profile realistic`, SIL; plant FMU `realistic.*` (profile 1); campaign columns",
            rows: &Realistic::FIELDS,
            defaults: some(&Realistic::default().values()),
        },
    ]
}

/// Checks every set's defaults against its own rows (an absent default, a cut-off that is
/// off, is skipped), and that no set names a row twice.
pub fn check_defaults() -> Result<(), String> {
    for set in sets() {
        for (i, (f, d)) in set.rows.iter().zip(&set.defaults).enumerate() {
            if let Some(x) = d {
                f.check(*x).map_err(|e| format!("{}: {e}", set.title))?;
            }
            if set.rows[..i].iter().any(|g| g.name == f.name) {
                return Err(format!("{}: `{}` twice", set.title, f.name));
            }
        }
    }
    Ok(())
}

/// The whole of `docs/parameters.md`.
pub fn markdown() -> String {
    let mut s = String::from(
        "# Parameters\n\n\
         Generated by `bicopter-sim parameters` from the tables the code checks against \
         (`controller::field::Field` rows); `sim/tests/parameters.rs` fails when this file \
         and the tables differ. Each set's `validate` checks every value against its row \
         (finite, in the range; `(` and `)` exclude an end), then the rules that tie fields \
         together (docs/hardening.md, \"Settings that must agree\"). A vector's components \
         are rows of their own (`k_R[1]`).\n",
    );
    for set in sets() {
        assert_eq!(set.rows.len(), set.defaults.len(), "{}", set.title);
        let _ = write!(
            s,
            "\n## {}\n\nSet in: {}.\n\n| name | default | range | meaning |\n|---|---|---|---|\n",
            set.title, set.set_in
        );
        for (f, d) in set.rows.iter().zip(&set.defaults) {
            let d = d.map_or("none".to_string(), |x| Num(x).to_string());
            let _ = writeln!(
                s,
                "| `{}` | {d} | {} | {} |",
                f.name,
                Interval(&f.range()),
                f.doc.replace('|', "\\|")
            );
        }
    }
    s
}
