//! The position-estimation block of the controller FMU's saved state (references 3 and 4
//! in estimator mode): its layout, save, checks and restore.

use super::PosEst;
use controller::estimation::position::{PositionFilter, POSITION_STATE_LEN};
use controller::position::{Failsafe, FailsafeConfig, FailsafeState};
use controller::so3::Vec3;

/// Numbers of a serialised [`PosEst`]: the filter's state, `t_ready` (flag, value),
/// `last_flow_t` (flag, value: `-inf` before the first sample), the failsafe before and after
/// the last tick (4 each: kind 0 tracking / 1 descending `t0, z0, psi` / 2 landed `t`), the
/// linear acceleration for the next commit (flag, 3), and the one the committed estimator
/// holds (flag, 3: an evaluation after the last commit may have changed the first).
pub(super) const POS_EST_LEN: usize = POSITION_STATE_LEN + 2 + 2 + 4 + 4 + 4 + 4;

fn save_failsafe(f: &Failsafe, out: &mut Vec<f64>) {
    out.extend_from_slice(&match f.state() {
        FailsafeState::Tracking => [0.0, 0.0, 0.0, 0.0],
        FailsafeState::Descending { t0, z0, psi } => [1.0, t0, z0, psi],
        FailsafeState::Landed { t } => [2.0, t, 0.0, 0.0],
    });
}

fn failsafe_of(d: &[f64]) -> Result<FailsafeState, String> {
    Ok(match d[0] {
        0.0 => FailsafeState::Tracking,
        1.0 => FailsafeState::Descending {
            t0: d[1],
            z0: d[2],
            psi: d[3],
        },
        2.0 => FailsafeState::Landed { t: d[1] },
        k => return Err(format!("controller state: failsafe kind {k} (0, 1 or 2)")),
    })
}

pub(super) fn save_pos_est(pe: &PosEst, est_lin_acc: Option<Vec3>, out: &mut Vec<f64>) {
    out.extend_from_slice(&pe.filter.state());
    out.extend_from_slice(&[pe.t_ready.is_some() as u8 as f64, pe.t_ready.unwrap_or(0.0)]);
    let lf = pe.last_flow_t.is_finite();
    out.extend_from_slice(&[lf as u8 as f64, if lf { pe.last_flow_t } else { 0.0 }]);
    save_failsafe(&pe.failsafe_before, out);
    save_failsafe(&pe.failsafe, out);
    for a in [pe.lin_acc, est_lin_acc] {
        out.push(a.is_some() as u8 as f64);
        out.extend(a.unwrap_or_default().iter());
    }
}

pub(super) fn validate_pos_est(d: &[f64]) -> Result<(), String> {
    if d.len() != POS_EST_LEN {
        return Err("controller state: position estimation block malformed".into());
    }
    let f: &[f64; POSITION_STATE_LEN] = d[..POSITION_STATE_LEN].try_into().expect("length");
    PositionFilter::validate_state(f).map_err(|e| format!("controller {e}"))?;
    let r = &d[POSITION_STATE_LEN..];
    if !d.iter().all(|x| x.is_finite())
        || ![r[0], r[2], r[12], r[16]]
            .iter()
            .all(|x| *x == 0.0 || *x == 1.0)
    {
        return Err("controller state: position estimation flags malformed".into());
    }
    let mut probe = Failsafe::new(FailsafeConfig::default());
    for at in [4, 8] {
        probe
            .restore(failsafe_of(&r[at..at + 4])?)
            .map_err(|e| format!("controller {e}"))?;
    }
    Ok(())
}

/// Restores a [`PosEst`]; returns the committed estimator's linear acceleration.
pub(super) fn load_pos_est(pe: &mut PosEst, d: &[f64]) -> Result<Option<Vec3>, String> {
    validate_pos_est(d)?;
    let f: &[f64; POSITION_STATE_LEN] = d[..POSITION_STATE_LEN].try_into().expect("length");
    pe.filter
        .set_state(f)
        .map_err(|e| format!("controller {e}"))?;
    let r = &d[POSITION_STATE_LEN..];
    pe.t_ready = (r[0] == 1.0).then_some(r[1]);
    pe.last_flow_t = if r[2] == 1.0 { r[3] } else { f64::NEG_INFINITY };
    pe.failsafe_before
        .restore(failsafe_of(&r[4..8])?)
        .map_err(|e| format!("controller {e}"))?;
    pe.failsafe
        .restore(failsafe_of(&r[8..12])?)
        .map_err(|e| format!("controller {e}"))?;
    pe.lin_acc = (r[12] == 1.0).then(|| Vec3::new(r[13], r[14], r[15]));
    Ok((r[16] == 1.0).then(|| Vec3::new(r[17], r[18], r[19])))
}
