/* Pure computations for the STM32G4 FDCAN set-up, kept free of registers so the host tests
 * them: nominal bit timing from the kernel clock, and the message-RAM filter elements for the
 * HAL's id/mask filters (RM0440 section 44, FDCAN). */
#ifndef FDCAN_CONFIG_H
#define FDCAN_CONFIG_H

#include <stddef.h>
#include <stdint.h>

#include "hal.h"

/* Why a bit timing could not be computed. */
typedef enum fdcan_timing_status {
    FDCAN_TIMING_OK = 0,
    FDCAN_TIMING_BAD_ARGUMENT = 1,    /* clock or rate 0, rate above 1 Mbit/s or below 10 kbit/s,
                                         sample point outside 50.0 .. 95.0 % */
    FDCAN_TIMING_NO_EXACT_RATE = 2,   /* no prescaler gives a whole number of 8..385 quanta */
    FDCAN_TIMING_SAMPLE_POINT_FAR = 3 /* best split misses the sample point by > 3.0 % */
} fdcan_timing_status_t;

/* Nominal bit timing in time quanta (tq); the register fields are these minus one. */
typedef struct fdcan_timing {
    uint16_t prescaler;       /* kernel clock periods per tq, 1..512 */
    uint16_t tseg1;           /* propagation + phase segment 1, 2..256 tq */
    uint16_t tseg2;           /* phase segment 2, 2..128 tq */
    uint16_t sjw;             /* resynchronisation jump width, 1..128 tq (= tseg2) */
    uint16_t quanta;          /* tq per bit: 1 (sync) + tseg1 + tseg2 */
    uint16_t sample_permille; /* achieved sample point, rounded */
} fdcan_timing_t;

/* Nominal bit timing for `bitrate` bit/s from a `clock_hz` kernel clock, with the sample point
 * nearest to `sample_permille` (875 = 87.5 %, CiA 301's recommendation). Prefers the smallest
 * prescaler among equally close sample points. The rate must be met exactly. On failure *out
 * is left unchanged and the status says why. */
fdcan_timing_status_t fdcan_timing_compute(uint32_t clock_hz, uint32_t bitrate,
                                           uint16_t sample_permille, fdcan_timing_t *out);

/* The FDCAN_NBTP register value for a computed timing (RM0440 44.4.6). */
uint32_t fdcan_timing_nbtp(const fdcan_timing_t *t);

/* Filter slots of the G4 message RAM (fixed layout, RM0440 44.3.3). */
#define FDCAN_STD_FILTERS 28u
#define FDCAN_EXT_FILTERS 8u

/* What goes into the message RAM's filter lists and the RXGFC register. */
typedef struct fdcan_filter_image {
    uint32_t std[FDCAN_STD_FILTERS];    /* 11-bit filter elements (one word each) */
    uint32_t ext[FDCAN_EXT_FILTERS][2]; /* 29-bit filter elements (two words each) */
    uint8_t n_std;
    uint8_t n_ext;
    uint32_t rxgfc; /* FDCAN_RXGFC: list sizes, non-matching frames, remote frames */
} fdcan_filter_image_t;

/* Builds the filter image for the HAL's id/mask filters: every matching frame goes to RX
 * FIFO 0, everything else and every remote frame is rejected; n = 0 accepts every data frame.
 * HAL_EINVAL when an id or mask exceeds its width (11 or 29 bits) or filters is NULL with
 * n > 0, HAL_ENOSPC when more filters of one kind than slots; *img is then unchanged. */
int fdcan_filters_build(const hal_can_filter_t *filters, size_t n, fdcan_filter_image_t *img);

/* Words of a classic frame in a message-RAM element: header T0/R0, T1/R1, 8 data bytes. */
#define FDCAN_ELEMENT_WORDS 4u

/* Encodes frame as a TX buffer element (RM0440 44.3.3, "Tx buffer element"): classic CAN, no
 * bit-rate switch, no TX event. HAL_EINVAL (words unchanged) for len > 8, an 11-bit id above
 * 0x7FF, a 29-bit id above 0x1FFFFFFF or an error frame (which cannot be sent). */
int fdcan_tx_element(const proto_frame_t *frame, uint32_t words[FDCAN_ELEMENT_WORDS]);

/* Decodes an RX FIFO element (RM0440 44.3.3, "Rx FIFO element") into *frame: id, EXT, RTR,
 * length (a DLC of 9..15 in classic CAN still means 8 bytes), data (none for a remote
 * frame; bytes past len zero). Never fails. */
void fdcan_rx_element(const uint32_t words[FDCAN_ELEMENT_WORDS], proto_frame_t *frame);

/* Reception time of a frame, close to its end as the node's clock tracker wants it: the
 * controller stamps the start of frame with its 16-bit bit-time counter (rx_ts); tscv is that
 * counter read at now_us. The frame's nominal length (without stuff bits) is added to reach
 * its end. The counter wraps after 65,536 bit times (65 ms at 1 Mbit/s), far longer than a
 * frame waits in the FIFO. Never later than now_us; bitrate 0 gives now_us. */
uint64_t fdcan_rx_time_us(uint64_t now_us, uint16_t tscv, uint16_t rx_ts, uint32_t bitrate,
                          const proto_frame_t *frame);

/* Bus-off recovery backoff: how long to wait before rejoining the bus after the n-th bus-off
 * in a row (n >= 1): 10 ms doubled each time, capped at 1 s, so a node with a broken
 * transceiver cannot keep disturbing the bus. n = 0 gives 0. */
uint32_t fdcan_backoff_ms(uint32_t bus_offs_in_a_row);

#endif
