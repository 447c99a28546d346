//! The checksums of the links, each with its catalogue check value in the tests.

const CRC8_DVB_S2_TABLE: [u8; 256] = {
    let mut t = [0u8; 256];
    let mut i = 0;
    while i < 256 {
        let mut c = i as u8;
        let mut k = 0;
        while k < 8 {
            c = if c & 0x80 != 0 {
                (c << 1) ^ 0xD5
            } else {
                c << 1
            };
            k += 1;
        }
        t[i] = c;
        i += 1;
    }
    t
};

/// One step of CRC-8/DVB-S2 (poly 0xD5, init 0, no reflection, no final XOR), bit by bit as
/// INAV's `crc8_dvb_s2` (`common/crc.c`).
pub fn crc8_dvb_s2(crc: u8, byte: u8) -> u8 {
    let mut c = crc ^ byte;
    for _ in 0..8 {
        c = if c & 0x80 != 0 {
            (c << 1) ^ 0xD5
        } else {
            c << 1
        };
    }
    c
}

/// CRC-8/DVB-S2 of a slice from 0 (table driven; equal to folding [`crc8_dvb_s2`]): MSP v2.
pub fn crc8_dvb_s2_slice(data: &[u8]) -> u8 {
    data.iter()
        .fold(0u8, |c, &b| CRC8_DVB_S2_TABLE[(c ^ b) as usize])
}

/// CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no final XOR): the flight
/// board's frames.
pub fn crc16_ccitt_false(data: &[u8]) -> u16 {
    let mut crc: u16 = 0xFFFF;
    for &b in data {
        crc ^= (b as u16) << 8;
        for _ in 0..8 {
            crc = if crc & 0x8000 != 0 {
                (crc << 1) ^ 0x1021
            } else {
                crc << 1
            };
        }
    }
    crc
}

/// One byte into CRC-16/MCRF4XX, MAVLink's "X.25" (`crc_accumulate` of the MAVLink C
/// library: poly 0x1021 reflected, init 0xFFFF, no final XOR).
pub fn x25_accumulate(crc: u16, byte: u8) -> u16 {
    let mut tmp = byte ^ (crc as u8);
    tmp ^= tmp << 4;
    let tmp = tmp as u16;
    (crc >> 8) ^ (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4)
}

/// CRC-16/MCRF4XX of a slice from 0xFFFF.
pub fn x25(data: &[u8]) -> u16 {
    data.iter().fold(0xFFFF, |c, &b| x25_accumulate(c, b))
}

/// The Dynamixel Protocol 1.0 checksum: `!(sum of bytes)` over ID .. last parameter.
pub fn dynamixel_checksum(body: &[u8]) -> u8 {
    !body.iter().fold(0u8, |a, b| a.wrapping_add(*b))
}

/// The TFmini-S checksum: the low byte of the sum of bytes 0-7.
pub fn byte_sum(data: &[u8]) -> u8 {
    data.iter().fold(0u8, |a, x| a.wrapping_add(*x))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn catalogue_check_values() {
        // reveng CRC catalogue: check = CRC of "123456789"
        assert_eq!(crc8_dvb_s2_slice(b"123456789"), 0xBC);
        assert_eq!(b"123456789".iter().fold(0, |c, &b| crc8_dvb_s2(c, b)), 0xBC);
        assert_eq!(crc16_ccitt_false(b"123456789"), 0x29B1);
        assert_eq!(x25(b"123456789"), 0x6F91);
    }

    #[test]
    fn crc8_by_hand_from_the_polynomial() {
        // 0x01 shifts left 8 times; the top bit is set after 7 shifts (0x80), so the 8th
        // step gives (0x80 << 1) ^ 0xD5 = 0xD5.
        assert_eq!(crc8_dvb_s2(0, 0x01), 0xD5);
        assert_eq!(crc8_dvb_s2(0, 0x00), 0x00);
        // 0x80: (0x80 << 1) ^ 0xD5 = 0xD5, then 0x7F, 0xFE, 0x29, 0x52, 0xA4, 0x9D, 0xEF.
        assert_eq!(crc8_dvb_s2(0, 0x80), 0xEF);
    }

    #[test]
    fn table_and_bitwise_crc8_agree_on_every_byte() {
        for c in 0..=255u8 {
            for b in [0u8, 1, 0x5A, 0xD5, 0xFF] {
                assert_eq!(crc8_dvb_s2(c, b), CRC8_DVB_S2_TABLE[(c ^ b) as usize]);
            }
        }
    }

    #[test]
    fn dynamixel_manual_checksum() {
        // eManual 1.0 PING example: FF FF 01 02 01 FB
        assert_eq!(dynamixel_checksum(&[0x01, 0x02, 0x01]), 0xFB);
    }
}
