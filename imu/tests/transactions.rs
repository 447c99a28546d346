//! The driver's I2C transactions, byte for byte, against embedded-hal-mock: the datasheet's
//! start-up sequence (DocID025715: WHO_AM_I 0x68 / 0x3D, CTRL_REG8 BDU + IF_ADD_INC, the
//! ODR and full-scale fields), the three burst reads, the conversion by the datasheet's
//! sensitivities (table 3), and the bus's errors passed through with their kind.

// the binary literals are grouped by the registers' fields (ODR, FS, ...)
#![allow(clippy::unusual_byte_groupings)]

use embedded_hal::i2c::{ErrorKind, NoAcknowledgeSource};
use embedded_hal_mock::eh1::i2c::{Mock, Transaction};
use imu::{Config, DynI2c, Error, Lsm9ds1, AG_ADDR, G0, M_ADDR};

/// WHO_AM_I of both parts, then the seven configuration writes of `Config::default()`:
/// 238 Hz (ODR 100), +/-500 dps (FS_G 01), +/-4 g (FS_XL 10), 80 Hz magnetometer (DO 111)
/// in ultra-high performance with temperature compensation, 4 gauss, continuous, z UHP.
fn start_up() -> Vec<Transaction> {
    vec![
        Transaction::write_read(AG_ADDR, vec![0x0F], vec![0x68]),
        Transaction::write_read(M_ADDR, vec![0x0F], vec![0x3D]),
        Transaction::write(AG_ADDR, vec![0x22, 0x44]),
        Transaction::write(AG_ADDR, vec![0x10, 0b100_01_000]),
        Transaction::write(AG_ADDR, vec![0x20, 0b100_10_000]),
        Transaction::write(M_ADDR, vec![0x20, 0b1_11_111_00]),
        Transaction::write(M_ADDR, vec![0x21, 0x00]),
        Transaction::write(M_ADDR, vec![0x22, 0x00]),
        Transaction::write(M_ADDR, vec![0x23, 0b11 << 2]),
    ]
}

fn le(v: [i16; 3]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

#[test]
fn start_up_and_one_reading_are_the_datasheets_transactions() {
    let mut t = start_up();
    t.extend([
        // gyro from OUT_X_L_G, accelerometer from OUT_X_L_XL (auto-increment by IF_ADD_INC),
        // magnetometer from OUT_X_L_M with bit 7 set (its auto-increment)
        Transaction::write_read(AG_ADDR, vec![0x18], le([1000, -2000, 0])),
        Transaction::write_read(AG_ADDR, vec![0x28], le([16384, 0, -8192])),
        Transaction::write_read(M_ADDR, vec![0xA8], le([1000, -500, 2000])),
    ]);
    let bus = Mock::new(&t);
    let mut check = bus.clone();
    let mut imu = Lsm9ds1::new(bus, Config::default()).unwrap();
    let r = imu.read().unwrap();
    // 0.122 mg/LSB at +/-4 g; 17.5 mdps/LSB at 500 dps; 0.14 mgauss/LSB at 4 gauss
    let acc = 0.122e-3 * G0;
    assert!((r.acc[0] - 16384.0 * acc).abs() < 1e-12 && r.acc[1] == 0.0);
    assert!((r.acc[2] + 8192.0 * acc).abs() < 1e-12);
    let dps = 17.5e-3_f64.to_radians();
    assert!((r.gyro[0] - 1000.0 * dps).abs() < 1e-12 && (r.gyro[1] + 2000.0 * dps).abs() < 1e-12);
    // the magnetometer's x is opposite the accelerometer's (the default axis map)
    assert!((r.mag[0] + 0.14).abs() < 1e-12 && (r.mag[1] + 0.07).abs() < 1e-12);
    assert!((r.mag[2] - 0.28).abs() < 1e-12);
    check.done();
}

#[test]
fn another_full_scale_writes_its_own_codes() {
    let cfg = Config {
        accel_fs_g: 16,
        gyro_fs_dps: 2000,
        mag_fs_gauss: 12,
        ag_odr: 6,
        mag_odr: 0,
        ..Config::default()
    };
    let bus = Mock::new(&[
        Transaction::write_read(AG_ADDR, vec![0x0F], vec![0x68]),
        Transaction::write_read(M_ADDR, vec![0x0F], vec![0x3D]),
        Transaction::write(AG_ADDR, vec![0x22, 0x44]),
        Transaction::write(AG_ADDR, vec![0x10, 0b110_11_000]),
        Transaction::write(AG_ADDR, vec![0x20, 0b110_01_000]),
        Transaction::write(M_ADDR, vec![0x20, 0b1_11_000_00]),
        Transaction::write(M_ADDR, vec![0x21, 0b10 << 5]),
        Transaction::write(M_ADDR, vec![0x22, 0x00]),
        Transaction::write(M_ADDR, vec![0x23, 0b11 << 2]),
    ]);
    let mut check = bus.clone();
    Lsm9ds1::new(bus, cfg).unwrap();
    check.done();
}

#[test]
fn a_wrong_magnetometer_stops_the_start_up_before_any_write() {
    let bus = Mock::new(&[
        Transaction::write_read(AG_ADDR, vec![0x0F], vec![0x68]),
        Transaction::write_read(M_ADDR, vec![0x0F], vec![0x00]),
    ]);
    let mut check = bus.clone();
    match Lsm9ds1::new(bus, Config::default()) {
        Err(Error::WrongDevice {
            part: "magnetometer",
            addr: M_ADDR,
            expected: 0x3D,
            found: 0x00,
        }) => {}
        Err(e) => panic!("{e}"),
        Ok(_) => panic!("accepted a wrong device"),
    }
    check.done();
}

#[test]
fn bus_errors_keep_their_kind_also_behind_the_dynamic_bus() {
    let nack = ErrorKind::NoAcknowledge(NoAcknowledgeSource::Address);
    let mut t = start_up();
    t.push(Transaction::write_read(AG_ADDR, vec![0x18], vec![0; 6]).with_error(nack));
    let bus = Mock::new(&t);
    let mut check = bus.clone();
    let mut imu = Lsm9ds1::new(DynI2c::new(bus), Config::default()).unwrap();
    match imu.read() {
        Err(Error::Bus(e)) => {
            assert_eq!(e.kind, nack);
            assert!(!e.to_string().is_empty());
        }
        other => panic!("{:?}", other.map(|_| ())),
    }
    check.done();
}
