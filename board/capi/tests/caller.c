/*
 * A C caller of libflight_board_c.a through flight_board.h, as a vendor main loop would
 * use it: the header compiles under -std=c99 -Wall -Wextra -Werror, the layout of its structs
 * is the library's, and the board behaves as docs/board-protocol.md says. The actuator
 * frames are built here with this file's own CRC-16/CCITT-FALSE, an independent check of the
 * frame format. Exit 0 when every check holds; each failure is printed.
 */
#include "flight_board.h"

#include <stdio.h>
#include <string.h>

static int failures = 0;
static int checks = 0;

#define CHECK(cond)                                                        \
    do {                                                                   \
        checks++;                                                          \
        if (!(cond)) {                                                     \
            failures++;                                                    \
            fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
        }                                                                  \
    } while (0)

static uint16_t crc16_ccitt_false(const uint8_t *p, size_t n) {
    uint16_t crc = 0xFFFF;
    for (size_t i = 0; i < n; i++) {
        crc ^= (uint16_t)(p[i] << 8);
        for (int b = 0; b < 8; b++)
            crc = (crc & 0x8000) ? (uint16_t)((crc << 1) ^ 0x1021) : (uint16_t)(crc << 1);
    }
    return crc;
}

/* AA 55 LEN TYPE payload CRC_L CRC_H: the 0x01 actuator command. Returns its length. */
static size_t actuators(uint8_t *f, uint16_t esc_l, uint16_t esc_r, uint16_t s_l, uint16_t s_r, uint8_t armed) {
    uint8_t p[9] = {(uint8_t)esc_l, (uint8_t)(esc_l >> 8), (uint8_t)esc_r, (uint8_t)(esc_r >> 8),
                    (uint8_t)s_l,   (uint8_t)(s_l >> 8),   (uint8_t)s_r,   (uint8_t)(s_r >> 8), armed};
    f[0] = 0xAA;
    f[1] = 0x55;
    f[2] = 9;
    f[3] = 0x01;
    memcpy(f + 4, p, 9);
    uint16_t crc = crc16_ccitt_false(f + 2, 11);
    f[13] = (uint8_t)crc;
    f[14] = (uint8_t)(crc >> 8);
    return 15;
}

static fb_board board; /* static storage: zeroed, refused until fb_init */

int main(void) {
    fb_limits lim;
    fb_inputs in;
    fb_outputs out;
    uint8_t frame[16];

    CHECK(fb_board_size() <= sizeof(fb_board));
    /* the library's struct sizes (asserted on the Rust side too) */
    CHECK(sizeof(fb_limits) == 24 && sizeof(fb_inputs) == 10 && sizeof(fb_outputs) == 238);
    CHECK(offsetof(fb_outputs, report) == 28 && offsetof(fb_outputs, servo_packet) == 12);
    memset(&in, 0, sizeof in);
    CHECK(fb_tick(&board, 0, &in, &out) == FB_ERR_NOT_INIT);
    CHECK(fb_limits_default(&lim) == FB_OK);
    CHECK(lim.timeout_us == 100000 && lim.esc_stop_us == 1000 && lim.esc_max_us == 1900);
    CHECK(lim.servo_ids[0] == 1 && lim.servo_ids[1] == 2 && lim.arm_switch == 1);

    /* bad limits are refused by name */
    fb_limits bad = lim;
    bad.esc_max_us = 900;
    CHECK(fb_init(&board, &bad) == FB_ERR_ESC_LIMITS);
    bad = lim;
    bad.timeout_us = 30000;
    CHECK(fb_init(&board, &bad) == FB_ERR_TIMEOUT);
    CHECK(fb_init(NULL, &lim) == FB_ERR_NULL);
    CHECK(fb_init(&board, &lim) == FB_OK);
    CHECK(fb_receive(&board, 0, NULL, 4) == FB_ERR_NULL);

    /* an armed command with the switch on: the pulses run, clamped to 1900 */
    in.arm_switch = 1;
    in.battery_mv = 22200;
    size_t n = actuators(frame, 1500, 2300, 600, 424, 1);
    CHECK(fb_receive(&board, 0, frame, n) == FB_OK);
    CHECK(fb_tick(&board, 0, &in, &out) == FB_OK);
    CHECK(out.motors == FB_MOTORS_RUNNING);
    CHECK(out.esc_us[0] == 1500 && out.esc_us[1] == 1900);
    CHECK(out.feed_watchdog == 1);
    CHECK(out.prearm == 1); /* calibrating until the Pi says otherwise */
    /* the SYNC WRITE: FF FF FE 0A 83 1E 02, ID 1 goal 600, ID 2 goal 424, checksum */
    CHECK(out.servo_len == 14);
    CHECK(out.servo_packet[0] == 0xFF && out.servo_packet[2] == 0xFE && out.servo_packet[4] == 0x83);
    CHECK(out.servo_packet[7] == 1 && out.servo_packet[8] == (600 & 0xFF) && out.servo_packet[9] == (600 >> 8));
    /* the first report: heartbeat 0x02, then the status 0x81 with the pulses being output */
    CHECK(out.report_len > 0);
    CHECK(out.report[0] == 0xAA && out.report[1] == 0x55 && out.report[3] == 0x02);
    size_t hb = 4 + out.report[2] + 2;
    CHECK(out.report[hb + 3] == 0x81 && out.report[hb + 2] == 12);
    CHECK(out.report[hb + 4] == (22200 & 0xFF) && out.report[hb + 5] == (22200 >> 8));
    CHECK(out.report[hb + 12] == (1500 & 0xFF) && out.report[hb + 13] == (1500 >> 8));
    CHECK(crc16_ccitt_false(out.report + hb + 2, 14) ==
          (uint16_t)(out.report[hb + 16] | (out.report[hb + 17] << 8)));

    /* the pilot's switch off kills the motors */
    in.arm_switch = 0;
    CHECK(fb_tick(&board, 1000, &in, &out) == FB_OK);
    CHECK(out.motors == FB_MOTORS_KILLED && out.esc_us[0] == 1000 && out.esc_us[1] == 1000);
    in.arm_switch = 1;

    /* commands every 20 ms up to 60 ms, then none: running to 155 ms, stopped from 160 ms */
    for (uint64_t t = 5000; t <= 200000; t += 5000) {
        if (t <= 60000 && t % 20000 == 0) {
            n = actuators(frame, 1400, 1400, 512, 512, 1);
            CHECK(fb_receive(&board, t, frame, n) == FB_OK);
        }
        CHECK(fb_tick(&board, t, &in, &out) == FB_OK);
        if (t < 160000)
            CHECK(out.motors == FB_MOTORS_RUNNING && out.esc_us[0] == (t < 20000 ? 1500 : 1400));
        else
            CHECK(out.motors == FB_MOTORS_TIMED_OUT && out.esc_us[0] == 1000 && out.esc_us[1] == 1000);
    }
    /* a frame with a bad CRC changes nothing; the stop stays latched */
    n = actuators(frame, 1400, 1400, 512, 512, 1);
    frame[13] ^= 0xFF;
    CHECK(fb_receive(&board, 205000, frame, n) == FB_OK);
    CHECK(fb_tick(&board, 205000, &in, &out) == FB_OK && out.motors == FB_MOTORS_TIMED_OUT);

    if (failures) {
        fprintf(stderr, "flight_board C caller: %d of %d checks failed\n", failures, checks);
        return 1;
    }
    printf("flight_board C caller: all %d checks hold\n", checks);
    return 0;
}
