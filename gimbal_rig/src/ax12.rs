//! The AX-12A control table (ROBOTIS eManual, docs/hardware.md 1) and unit conversions.

use crate::bus::{Bus, DxlError, Port};

/// Model Number (2 bytes, read only): 12 for the AX-12A.
pub const MODEL_NUMBER: u8 = 0;
/// Firmware version.
pub const FIRMWARE: u8 = 2;
/// ID.
pub const ID: u8 = 3;
/// Baud rate: bps = 2 000 000 / (v + 1).
pub const BAUD_RATE: u8 = 4;
/// Return delay time in 2 us units.
pub const RETURN_DELAY: u8 = 5;
/// CW angle limit (2 bytes).
pub const CW_ANGLE_LIMIT: u8 = 6;
/// CCW angle limit (2 bytes).
pub const CCW_ANGLE_LIMIT: u8 = 8;
/// Temperature limit.
pub const TEMPERATURE_LIMIT: u8 = 11;
/// Max torque (2 bytes).
pub const MAX_TORQUE: u8 = 14;
/// Status return level: 0 PING only, 1 PING + READ, 2 all.
pub const STATUS_RETURN_LEVEL: u8 = 16;
/// Alarm shutdown mask.
pub const ALARM_SHUTDOWN: u8 = 18;
/// Torque enable.
pub const TORQUE_ENABLE: u8 = 24;
/// LED.
pub const LED: u8 = 25;
/// Goal position (2 bytes, 0..1023).
pub const GOAL_POSITION: u8 = 30;
/// Moving speed (2 bytes, 0.111 rpm per unit, 0 = maximum).
pub const MOVING_SPEED: u8 = 32;
/// Torque limit (2 bytes).
pub const TORQUE_LIMIT: u8 = 34;
/// Present position (2 bytes, read only).
pub const PRESENT_POSITION: u8 = 36;
/// Present speed (2 bytes; bit 10 = CW).
pub const PRESENT_SPEED: u8 = 38;
/// Present load (2 bytes; bit 10 = CW, 0.1 % per unit).
pub const PRESENT_LOAD: u8 = 40;
/// Present voltage (0.1 V).
pub const PRESENT_VOLTAGE: u8 = 42;
/// Present temperature (deg C).
pub const PRESENT_TEMPERATURE: u8 = 43;
/// Registered (a REG_WRITE waits).
pub const REGISTERED: u8 = 44;
/// Moving.
pub const MOVING: u8 = 46;
/// Lock.
pub const LOCK: u8 = 47;
/// Punch (2 bytes).
pub const PUNCH: u8 = 48;
/// Size of the control table.
pub const TABLE_SIZE: usize = 50;
/// The AX-12A's model number.
pub const AX12A_MODEL: u16 = 12;

/// Full travel: 0..1023 over 300 deg.
pub const DEG_PER_UNIT: f64 = 300.0 / 1023.0;
/// Centre position (150 deg).
pub const CENTER: f64 = 511.5;
/// Speed unit: 0.111 rpm.
pub const RPM_PER_SPEED_UNIT: f64 = 0.111;
/// No-load speed at 12 V (rpm).
pub const NO_LOAD_RPM: f64 = 59.0;

/// Position units to degrees from the centre.
pub fn units_to_deg(u: f64) -> f64 {
    (u - CENTER) * DEG_PER_UNIT
}

/// Degrees from the centre to the nearest position unit, clamped to 0..=1023.
pub fn deg_to_units(d: f64) -> u16 {
    (d / DEG_PER_UNIT + CENTER).round().clamp(0.0, 1023.0) as u16
}

/// Decodes a speed or load word: bit 10 is the direction (1 = CW, negative here).
pub fn signed_10bit(v: u16) -> i32 {
    let mag = (v & 0x3FF) as i32;
    if v & 0x400 != 0 {
        -mag
    } else {
        mag
    }
}

/// Encodes a signed magnitude with bit 10 as the CW (negative) direction.
pub fn encode_signed_10bit(v: i32) -> u16 {
    let mag = v.unsigned_abs().min(1023) as u16;
    if v < 0 {
        mag | 0x400
    } else {
        mag
    }
}

/// Servo health read-out.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Health {
    /// Present speed (rpm, negative = CW).
    pub speed_rpm: f64,
    /// Present load (%, negative = CW).
    pub load_percent: f64,
    /// Supply voltage (V).
    pub voltage: f64,
    /// Temperature (deg C).
    pub temperature: f64,
}

/// High-level AX-12A operations on a bus.
pub struct Ax12;

impl Ax12 {
    /// Checks that servo `id` answers and is an AX-12A.
    pub fn check<P: Port>(bus: &mut Bus<P>, id: u8) -> Result<(), DxlError> {
        bus.ping(id)?;
        let model = bus.read_u16(id, MODEL_NUMBER)?;
        if model != AX12A_MODEL {
            return Err(DxlError::BadReply(format!(
                "servo {id} is model {model}, not an AX-12A ({AX12A_MODEL})"
            )));
        }
        Ok(())
    }

    /// Sets the angle limits (units), so the servo refuses goals outside them.
    pub fn set_angle_limits<P: Port>(
        bus: &mut Bus<P>,
        id: u8,
        cw: u16,
        ccw: u16,
    ) -> Result<(), DxlError> {
        bus.write(
            id,
            CW_ANGLE_LIMIT,
            &[
                cw.to_le_bytes()[0],
                cw.to_le_bytes()[1],
                ccw.to_le_bytes()[0],
                ccw.to_le_bytes()[1],
            ],
        )
    }

    /// Torque on or off.
    pub fn torque<P: Port>(bus: &mut Bus<P>, id: u8, on: bool) -> Result<(), DxlError> {
        bus.write(id, TORQUE_ENABLE, &[on as u8])
    }

    /// Moving speed (0.111 rpm per unit; 0 = maximum).
    pub fn set_speed<P: Port>(bus: &mut Bus<P>, id: u8, units: u16) -> Result<(), DxlError> {
        bus.write_u16(id, MOVING_SPEED, units.min(1023))
    }

    /// Goal positions of several servos in one SYNC WRITE.
    pub fn sync_goals<P: Port>(bus: &mut Bus<P>, goals: &[(u8, u16)]) -> Result<(), DxlError> {
        let data: Vec<(u8, [u8; 2])> = goals
            .iter()
            .map(|(id, g)| (*id, g.min(&1023).to_le_bytes()))
            .collect();
        let entries: Vec<(u8, &[u8])> = data.iter().map(|(id, b)| (*id, &b[..])).collect();
        bus.sync_write(GOAL_POSITION, 2, &entries)
    }

    /// Present position (units).
    pub fn present_position<P: Port>(bus: &mut Bus<P>, id: u8) -> Result<u16, DxlError> {
        bus.read_u16(id, PRESENT_POSITION)
    }

    /// Speed, load, voltage and temperature in one READ of 6 bytes.
    pub fn health<P: Port>(bus: &mut Bus<P>, id: u8) -> Result<Health, DxlError> {
        let b = bus.read(id, PRESENT_SPEED, 6)?;
        Ok(Health {
            speed_rpm: signed_10bit(u16::from_le_bytes([b[0], b[1]])) as f64 * RPM_PER_SPEED_UNIT,
            load_percent: signed_10bit(u16::from_le_bytes([b[2], b[3]])) as f64 * 0.1,
            voltage: b[4] as f64 * 0.1,
            temperature: b[5] as f64,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_conversions() {
        assert_eq!(deg_to_units(0.0), 512);
        assert_eq!(deg_to_units(-150.0), 0);
        assert_eq!(deg_to_units(150.0), 1023);
        assert!((units_to_deg(deg_to_units(20.0) as f64) - 20.0).abs() < DEG_PER_UNIT / 2.0);
        // +/-20 deg is about +/-68 units around 512 (hardware.md): 580 and 443
        assert_eq!(deg_to_units(20.0), 580);
        assert_eq!(deg_to_units(-20.0), 443);
        assert_eq!(signed_10bit(0x400 | 100), -100);
        assert_eq!(encode_signed_10bit(-100), 0x400 | 100);
    }
}
