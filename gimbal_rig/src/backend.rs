//! Opening the rig: hardware (a serial port and an I2C bus) or the simulated rig (servos on
//! a pseudo-terminal, or in process in simulated time), with fault injection.

use crate::bus::{Bus, BusConfig, DynPort, StdPort};
use crate::error::{refuse, Result, RigError};
use crate::gimbal::Gimbal;
use crate::simrig::{SimConfig, SimRig};
use crate::simservo::{self, Faults, LoopbackPort};
use imu::{AxisMap, DynI2c, Lsm9ds1};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

/// Where the servos and the IMU are.
#[derive(Clone, Debug, Default)]
pub struct BackendOptions {
    /// Servo serial port (hardware).
    pub port: Option<String>,
    /// Baud rate.
    pub baud: u32,
    /// I2C bus (hardware).
    pub i2c: Option<String>,
    /// TX and RX joined: drop the echo.
    pub echo: bool,
    /// Simulated time (no pty, no sleeping).
    pub fast: bool,
    /// Simulator settings file.
    pub sim: Option<PathBuf>,
    /// Gyro bias of the simulated IMU (overrides the file).
    pub sim_gyro_bias: Option<[f64; 3]>,
    /// Fault specifications.
    pub faults: Vec<String>,
    /// Magnetometer axes.
    pub mag_axes: String,
    /// IMU mounting.
    pub imu_axes: String,
}

/// Applies one parsed fault to a servo's fault settings.
pub type FaultSetter = Box<dyn Fn(&mut Faults)>;

/// Parses "silent:2@5", "garbage:1@3.5", "overload:2@10", "noise:1/7". `ID` is a servo ID
/// in [0, 253], `T` a simulated time in [0, 1e6] s (finite), `N` (every N-th reply is
/// preceded by noise) an integer in [1, 1000000]. Anything else is an error naming the
/// spec and the range; a fault never silently does nothing.
pub fn parse_fault(s: &str) -> Result<(u8, FaultSetter)> {
    let bad = || {
        RigError::Setting(format!(
            "--fault {s:?}: expected silent:ID@T, garbage:ID@T, overload:ID@T or noise:ID/N"
        ))
    };
    let id_of = |id: &str| -> Result<u8> {
        let id: u8 = id.trim().parse().map_err(|_| {
            RigError::Setting(format!(
                "--fault {s:?}: servo ID {id:?} must be an integer in [0, 253]"
            ))
        })?;
        if id > 253 {
            refuse!("--fault {s:?}: servo ID {id} must be an integer in [0, 253]");
        }
        Ok(id)
    };
    let (kind, rest) = s.split_once(':').ok_or_else(bad)?;
    if kind == "noise" {
        let (id, n) = rest.split_once('/').ok_or_else(bad)?;
        let id = id_of(id)?;
        let n: u32 = n.trim().parse().map_err(|_| {
            RigError::Setting(format!(
                "--fault {s:?}: N = {n:?} must be an integer in [1, 1000000]"
            ))
        })?;
        if !(1..=1_000_000).contains(&n) {
            refuse!("--fault {s:?}: N = {n} must be an integer in [1, 1000000]");
        }
        return Ok((id, Box::new(move |f| f.noise_every = Some(n))));
    }
    if !matches!(kind, "silent" | "garbage" | "overload") {
        return Err(bad());
    }
    let (id, t) = rest.split_once('@').ok_or_else(bad)?;
    let id = id_of(id)?;
    let t: f64 = t
        .trim()
        .parse()
        .map_err(|_| RigError::Setting(format!("--fault {s:?}: T = {t:?} is not a number")))?;
    let t = crate::limits::closed(&format!("--fault {s:?}: T"), t, crate::limits::FAULT_T)?;
    Ok((
        id,
        match kind {
            "silent" => Box::new(move |f| f.silent_after = Some(t)),
            "garbage" => Box::new(move |f| f.garbage_after = Some(t)),
            _ => Box::new(move |f| f.overload_after = Some(t)),
        },
    ))
}

/// An open rig.
pub struct Rig {
    /// The servo bus.
    pub bus: Bus<DynPort>,
    /// The IMU.
    pub imu: Lsm9ds1<DynI2c>,
    /// The simulated rig, if simulated.
    pub sim: Option<SimRig>,
    stop_sim: Option<Arc<AtomicBool>>,
    _slave: Option<serialport::TTYPort>,
    /// "hardware", "sim" or "sim-fast".
    pub backend: String,
    /// The servo port's name.
    pub port: String,
    /// The I2C bus's name.
    pub i2c: String,
    /// The simulator's settings.
    pub sim_cfg: Option<SimConfig>,
}

impl Drop for Rig {
    fn drop(&mut self) {
        if let Some(s) = &self.stop_sim {
            s.store(true, Ordering::Relaxed);
        }
    }
}

/// Reads a TOML file into `T`, naming the file on errors.
pub fn load_toml<T: serde::de::DeserializeOwned>(path: &PathBuf, what: &str) -> Result<T> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| RigError::file(format!("cannot read {what} file {}", path.display()), e))?;
    toml::from_str(&text)
        .map_err(|e| RigError::file(format!("in {what} file {}", path.display()), e))
}

/// The gimbal geometry from a TOML file, or the default.
pub fn load_gimbal(path: Option<&PathBuf>) -> Result<Gimbal> {
    let g = match path {
        Some(p) => load_toml(p, "gimbal")?,
        None => Gimbal::default(),
    };
    g.validate().map_err(RigError::Setting)?;
    Ok(g)
}

/// How long the real-time simulated rig waits for a servo's reply before a retry: its
/// servos are a thread behind a pseudo-terminal, which a loaded host may not schedule for
/// 100 ms and more (the hardware's bus keeps `BusConfig::default`'s 20 ms).
pub const SIM_PTY_TIMEOUT: Duration = Duration::from_millis(500);

/// Opens the rig the options describe.
pub fn open_rig(b: &BackendOptions, gimbal: &Gimbal) -> Result<Rig> {
    let imu_cfg = imu::Config {
        mag_axes: AxisMap::parse(&b.mag_axes)
            .map_err(|e| RigError::Setting(format!("--mag-axes: {e}")))?,
        body_axes: AxisMap::parse(&b.imu_axes)
            .map_err(|e| RigError::Setting(format!("--imu-axes: {e}")))?,
        ..imu::Config::default()
    };
    let bus_cfg = BusConfig {
        discard_echo: b.echo,
        ..BusConfig::default()
    };
    match (&b.port, &b.i2c) {
        (Some(port), Some(i2c)) => {
            if b.fast || !b.faults.is_empty() || b.sim.is_some() {
                refuse!("--fast, --fault and --sim apply to the simulated rig, not to --port/--i2c hardware");
            }
            let sp = serialport::new(port, b.baud)
                .timeout(Duration::from_millis(2))
                .open()
                .map_err(|e| {
                    RigError::file(
                        format!(
                        "cannot open servo port {port} (plugged in? permission: dialout group?)"
                    ),
                        e,
                    )
                })?;
            let bus = Bus::new(Box::new(StdPort(sp)) as DynPort, bus_cfg)?;
            let imu = Lsm9ds1::new(imu::linux::open_dyn(i2c)?, imu_cfg)?;
            Ok(Rig {
                bus,
                imu,
                sim: None,
                stop_sim: None,
                _slave: None,
                backend: "hardware".into(),
                port: port.clone(),
                i2c: i2c.clone(),
                sim_cfg: None,
            })
        }
        (None, None) => {
            let mut cfg: SimConfig = match &b.sim {
                Some(p) => load_toml(p, "simulator")?,
                None => SimConfig::default(),
            };
            if let Some(bias) = b.sim_gyro_bias {
                cfg.noise.gyro_bias = bias;
            }
            cfg.validate()?;
            let rig = SimRig::new(2.max(gimbal.outer.id.max(gimbal.inner.id)), !b.fast);
            {
                let mut bus = rig.bus.lock().unwrap_or_else(|e| e.into_inner());
                for f in &b.faults {
                    let (id, apply) = parse_fault(f)?;
                    let s = bus.servo_mut(id).ok_or_else(|| {
                        RigError::Setting(format!("--fault {f:?}: no simulated servo {id}"))
                    })?;
                    apply(&mut s.faults);
                }
            }
            // the simulated part's physical magnetometer mapping is the part's default
            let dev = rig.imu(*gimbal, &cfg, imu::G0);
            let imu = Lsm9ds1::new(DynI2c::new(dev), imu_cfg)?;
            if b.fast {
                let port = LoopbackPort::new(rig.bus.clone(), false);
                let bus = Bus::new(Box::new(port) as DynPort, bus_cfg)?;
                Ok(Rig {
                    bus,
                    imu,
                    sim: Some(rig),
                    stop_sim: None,
                    _slave: None,
                    backend: "sim-fast".into(),
                    port: "in-process".into(),
                    i2c: "sim".into(),
                    sim_cfg: Some(cfg),
                })
            } else {
                let (path, slave, stop, _h) =
                    simservo::spawn_pty(rig.bus.clone()).map_err(|e| {
                        RigError::file(
                            "cannot create a pseudo-terminal for the simulated servos",
                            e,
                        )
                    })?;
                let sp = serialport::new(&path, b.baud)
                    .timeout(Duration::from_millis(2))
                    .open()
                    .map_err(|e| {
                        RigError::file(format!("cannot open the simulated servo pty {path}"), e)
                    })?;
                // the simulated servos are a thread of this process: on a loaded host it is
                // late, not gone, so its replies get SIM_PTY_TIMEOUT (late replies show as
                // overruns); a real servo keeps the bus's default
                let bus_cfg = BusConfig {
                    timeout: SIM_PTY_TIMEOUT,
                    ..bus_cfg
                };
                let bus = Bus::new(Box::new(StdPort(sp)) as DynPort, bus_cfg)?;
                Ok(Rig {
                    bus,
                    imu,
                    sim: Some(rig),
                    stop_sim: Some(stop),
                    _slave: Some(slave),
                    backend: "sim".into(),
                    port: path,
                    i2c: "sim".into(),
                    sim_cfg: Some(cfg),
                })
            }
        }
        _ => refuse!("give both --port and --i2c for hardware, or neither for the simulated rig"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fault_specs_that_would_do_nothing_are_rejected() {
        for bad in [
            "noise:1/0",
            "silent:1@nan",
            "silent:1@inf",
            "garbage:1@-1",
            "overload:254@1",
            "noise:1/x",
            "stall:1@1",
            "silent:1",
        ] {
            assert!(parse_fault(bad).is_err(), "{bad} accepted");
        }
        let e = parse_fault("noise:1/0").err().unwrap().to_string();
        assert!(e.contains("[1, 1000000]"), "{e}");
        let e = parse_fault("silent:1@nan").err().unwrap().to_string();
        assert!(e.contains("[0, 1000000]"), "{e}");
        let (id, f) = parse_fault("noise:2/7").unwrap();
        let mut faults = Faults::default();
        f(&mut faults);
        assert_eq!((id, faults.noise_every), (2, Some(7)));
        let (_, f) = parse_fault("silent:1@2.5").unwrap();
        f(&mut faults);
        assert_eq!(faults.silent_after, Some(2.5));
    }
}
