/*
 * flight_board.h: the flight board's firmware core (the Rust crate flight-board) as a C
 * library, libflight_board_c.a. The board side of the Raspberry Pi link of
 * docs/board-protocol.md: it decodes the Pi's frames, stops the ESCs 100 ms after the last
 * valid actuator command (latched until a disarmed command), clamps pulses and servo goals,
 * honours the pilot's RC arm switch, and writes the 50 Hz reports and the AX-12A SYNC WRITE.
 *
 * Use: fb_limits_default, adjust, fb_init once; then in the main loop fb_receive with each
 * chunk of UART bytes and fb_tick with a monotonic microsecond clock (at least once per
 * millisecond or so). After each fb_tick: output esc_us on the two PWM channels, write
 * servo_packet[0..servo_len) to the servo bus and report[0..report_len) to the Pi, and feed
 * the watchdog only if feed_watchdog is 1 and the PWM outputs were set.
 *
 * No heap; all storage is the caller's. Not reentrant: one caller per fb_board at a time
 * (call fb_receive and fb_tick from the same context, or guard them). Every function returns
 * FB_OK or a negative FB_ERR_*.
 */
#ifndef FLIGHT_BOARD_H
#define FLIGHT_BOARD_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define FB_OK 0
#define FB_ERR_NULL (-1)           /* a pointer argument is NULL */
#define FB_ERR_NOT_INIT (-2)       /* the fb_board was not initialised by fb_init */
#define FB_ERR_PANIC (-3)          /* hosted builds only: an internal error was caught */
#define FB_ERR_ESC_LIMITS (-10)    /* esc_stop_us / esc_max_us outside [500, 2500], or max <= stop */
#define FB_ERR_SERVO_LIMITS (-11)  /* a servo's min > max, or max > 1023 */
#define FB_ERR_SERVO_IDS (-12)     /* servo IDs equal, or one above 253 */
#define FB_ERR_TIMEOUT (-13)       /* timeout_us outside [20000, 1000000] or <= 2 report periods */
#define FB_ERR_REPORT_PERIOD (-14) /* report_period_us outside [5000, 100000] */

/* fb_outputs.motors */
#define FB_MOTORS_DISARMED 0  /* no command yet, or the last one disarmed: stop pulses */
#define FB_MOTORS_RUNNING 1   /* armed: the commanded pulses, clamped */
#define FB_MOTORS_TIMED_OUT 2 /* no valid command for timeout_us: stop pulses, latched */
#define FB_MOTORS_KILLED 3    /* armed by the Pi, the pilot's switch off: stop pulses */

#define FB_BOARD_WORDS 128
#define FB_REPORT_MAX 210 /* three frames of at most 70 bytes */
#define FB_SERVO_BUF 16

/* Storage for one board: static or on a stack that outlives its use; initialise with fb_init. */
typedef struct fb_board {
    uint64_t opaque[FB_BOARD_WORDS];
} fb_board;

typedef struct fb_limits {
    uint32_t timeout_us;       /* no valid command for this long stops the motors (100000) */
    uint32_t report_period_us; /* reports to the Pi (20000, 50 Hz) */
    uint16_t esc_stop_us;      /* the pulse that stops the motors (1000) */
    uint16_t esc_max_us;       /* the highest pulse ever output (1900) */
    uint16_t servo_min[2];     /* servo goal limits, AX-12A units: left, right (0) */
    uint16_t servo_max[2];     /* (1023) */
    uint8_t servo_ids[2];      /* Dynamixel IDs: left, right (1, 2) */
    uint8_t arm_switch;        /* 1: an RC arm switch is wired; motors run only while it is on */
} fb_limits;

typedef struct fb_inputs {
    uint16_t battery_mv;   /* battery voltage (mV) */
    uint16_t servo_pos[2]; /* the servos' present positions (units), as last read */
    uint8_t servo_err[2];  /* their Dynamixel error bytes */
    uint8_t arm_switch;    /* 1: the RC arm switch is on */
} fb_inputs;

typedef struct fb_outputs {
    uint16_t esc_us[2];      /* ESC pulses to output (us): left, right */
    uint8_t motors;          /* FB_MOTORS_* */
    uint8_t feed_watchdog;   /* 1: the loop is healthy (the clock ran forward) */
    uint8_t prearm;          /* the Pi's pre-arm state (0x04): 0 ready, 1 calibrating, else the refusal (an LED) */
    uint8_t _reserved;
    uint16_t servo_len;      /* bytes of servo_packet to write to the servo bus (0 or 14) */
    uint16_t report_len;     /* bytes of report to write to the Pi (0: none due) */
    uint8_t servo_packet[FB_SERVO_BUF];
    uint8_t report[FB_REPORT_MAX];
} fb_outputs;

/* The paper's vehicle's limits (the defaults in the comments above). */
int32_t fb_limits_default(fb_limits *out);
/* Checks the limits together and starts a board with the motors stopped. */
int32_t fb_init(fb_board *board, const fb_limits *limits);
/* Bytes from the Pi's UART, received at now_us (any split of the stream; len may be 0). */
int32_t fb_receive(fb_board *board, uint64_t now_us, const uint8_t *bytes, size_t len);
/* The board at now_us: fills out. */
int32_t fb_tick(fb_board *board, uint64_t now_us, const fb_inputs *inputs, fb_outputs *out);
/* The bytes a board needs (at most sizeof(fb_board)). */
size_t fb_board_size(void);

#ifdef __cplusplus
}
#endif

#endif /* FLIGHT_BOARD_H */
