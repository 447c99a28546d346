//! The driver against the register-level simulated device.

use imu::sim::SimLsm9ds1;
use imu::{
    AxisMap, Config, Error, I2c, Lsm9ds1, AG_ADDR, CTRL_REG1_G, CTRL_REG2_M, CTRL_REG3_M,
    CTRL_REG6_XL, CTRL_REG8, M_ADDR,
};

const ACC: [f64; 3] = [0.5, -1.25, 9.7];
const GYRO: [f64; 3] = [0.2, -0.7, 1.5];
const MAG: [f64; 3] = [0.31, -0.05, -0.22];

fn device() -> SimLsm9ds1 {
    SimLsm9ds1::new(Box::new(|| (ACC, GYRO, MAG)))
}

#[test]
fn configures_the_control_registers_as_the_datasheet_says() {
    let imu = Lsm9ds1::new(device(), Config::default()).unwrap();
    let dev = imu.release();
    // 238 Hz (ODR 4) and +/-500 dps (FS_G 01): 100 01 0 00
    assert_eq!(dev.ag_register(CTRL_REG1_G), (0b100 << 5) | (0b01 << 3));
    // 238 Hz and +/-4 g (FS_XL 10)
    assert_eq!(dev.ag_register(CTRL_REG6_XL), (0b100 << 5) | (0b10 << 3));
    assert_eq!(dev.ag_register(CTRL_REG8), 0x44); // BDU + IF_ADD_INC
    assert_eq!(dev.m_register(CTRL_REG2_M), 0x00); // 4 gauss
    assert_eq!(dev.m_register(CTRL_REG3_M), 0x00); // continuous
}

#[test]
fn reads_back_what_the_part_senses_within_one_lsb() {
    let mut imu = Lsm9ds1::new(device(), Config::default()).unwrap();
    let r = imu.read().unwrap();
    let (a_lsb, g_lsb, m_lsb) = imu::sensitivities(imu.config()).unwrap();
    for i in 0..3 {
        assert!(
            (r.acc[i] - ACC[i]).abs() <= 0.5 / a_lsb + 1e-12,
            "acc {i}: {}",
            r.acc[i]
        );
        assert!(
            (r.gyro[i] - GYRO[i]).abs() <= 0.5 / g_lsb + 1e-12,
            "gyro {i}"
        );
        assert!(
            (r.mag[i] - MAG[i]).abs() <= 0.5 / m_lsb + 1e-12,
            "mag {i}: {}",
            r.mag[i]
        );
    }
}

#[test]
fn full_scale_choice_changes_the_quantisation_and_saturates() {
    let mut cfg = Config {
        accel_fs_g: 2,
        ..Config::default()
    };
    let big = SimLsm9ds1::new(Box::new(|| ([30.0, 0.0, 9.8], GYRO, MAG)));
    let mut imu = Lsm9ds1::new(big, cfg).unwrap();
    let r = imu.read().unwrap();
    // saturates at i16::MAX counts of 0.061 mg = 1.9988 g
    assert!(
        (r.acc[0] - 32767.0 * 0.061e-3 * imu::G0).abs() < 1e-9,
        "{}",
        r.acc[0]
    );
    cfg.accel_fs_g = 16;
    let mut imu = Lsm9ds1::new(
        SimLsm9ds1::new(Box::new(|| ([30.0, 0.0, 9.8], GYRO, MAG))),
        cfg,
    )
    .unwrap();
    assert!((imu.read().unwrap().acc[0] - 30.0).abs() < 0.01);
    assert!(matches!(
        Lsm9ds1::new(
            device(),
            Config {
                gyro_fs_dps: 1000,
                ..Config::default()
            }
        ),
        Err(Error::Config(_))
    ));
}

#[test]
fn magnetometer_axis_map_must_match_the_part() {
    // The part's magnetometer x is opposite to its accelerometer x (the default). A driver
    // configured with the identity reads the field with x flipped.
    let mut wrong = Lsm9ds1::new(
        device(),
        Config {
            mag_axes: AxisMap::IDENTITY,
            ..Config::default()
        },
    )
    .unwrap();
    let r = wrong.read().unwrap();
    assert!((r.mag[0] + MAG[0]).abs() < 1e-3 && (r.mag[1] - MAG[1]).abs() < 1e-3);
    let m = AxisMap::parse("-y,-x,z").unwrap();
    assert_eq!(m.apply([1.0, 2.0, 3.0]), [-2.0, -1.0, 3.0]);
    assert_eq!(m.inverse().apply(m.apply([1.0, 2.0, 3.0])), [1.0, 2.0, 3.0]);
    assert_eq!(m.to_string(), "-y,-x,z");
    assert!(
        AxisMap::parse("x,x,z").is_err()
            && AxisMap::parse("x,y").is_err()
            && AxisMap::parse("x,q,z").is_err()
    );
}

#[test]
fn body_mounting_map_applies_to_all_three_sensors() {
    let cfg = Config {
        body_axes: AxisMap::parse("y,-x,z").unwrap(),
        ..Config::default()
    };
    let mut imu = Lsm9ds1::new(device(), cfg).unwrap();
    let r = imu.read().unwrap();
    assert!((r.acc[0] - ACC[1]).abs() < 0.01 && (r.acc[1] + ACC[0]).abs() < 0.01);
    assert!((r.gyro[0] - GYRO[1]).abs() < 0.01 && (r.mag[1] + MAG[0]).abs() < 0.01);
}

#[test]
fn wrong_device_and_unplugged_bus_are_named_errors() {
    // an MPU-9250 at the address answers 0x71
    use embedded_hal_mock::eh1::i2c::{Mock, Transaction};
    let other = Mock::new(&[Transaction::write_read(AG_ADDR, vec![0x0F], vec![0x71])]);
    let mut done = other.clone();
    let e = Lsm9ds1::new(other, Config::default())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("WHO_AM_I = 0x71") && e.contains("0x6B"), "{e}");
    done.done();
    let mut dev = device();
    dev.fail_after = Some(12);
    let mut imu = Lsm9ds1::new(dev, Config::default()).unwrap();
    assert!(imu.read().is_ok());
    let e = imu.read().unwrap_err().to_string();
    assert!(e.contains("unplugged"), "{e}");
    let mut sim = device();
    assert!(sim.write_read(0x55, &[0x0F], &mut [0u8]).is_err());
    let _ = (AG_ADDR, M_ADDR);
}

#[test]
fn linux_bus_reports_a_missing_device_file() {
    let e = imu::linux::open("/dev/i2c-does-not-exist")
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("/dev/i2c-does-not-exist"), "{e}");
}
