/* FDCAN bit timing and filter encoding of the STM32G4 port. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <string.h>

#include "fdcan_config.h"

/* Every computed timing must describe exactly the requested rate within the NBTP ranges. */
static void check_consistent(const fdcan_timing_t *t, uint32_t clock_hz, uint32_t bitrate)
{
    assert_int_equal(t->quanta, 1u + t->tseg1 + t->tseg2);
    assert_int_equal((uint64_t)t->prescaler * t->quanta * bitrate, clock_hz);
    assert_true(t->prescaler >= 1u && t->prescaler <= 512u);
    assert_true(t->tseg1 >= 2u && t->tseg1 <= 256u);
    assert_true(t->tseg2 >= 2u && t->tseg2 <= 128u);
    assert_true(t->sjw >= 1u && t->sjw <= t->tseg2);
}

static void one_mbit_from_170_mhz(void **state)
{
    (void)state;
    fdcan_timing_t t;
    assert_int_equal(fdcan_timing_compute(170000000u, 1000000u, 875u, &t), FDCAN_TIMING_OK);
    check_consistent(&t, 170000000u, 1000000u);
    /* Prescaler 1, 170 tq: sample after 149 tq = 87.6 %, the closest any split gets. */
    assert_int_equal(t.prescaler, 1);
    assert_int_equal(t.quanta, 170);
    assert_int_equal(t.tseg1, 148);
    assert_int_equal(t.tseg2, 21);
    assert_int_equal(t.sjw, 21);
    assert_int_equal(t.sample_permille, 876);
    assert_int_equal(fdcan_timing_nbtp(&t), (20u << 25) | (0u << 16) | (147u << 8) | 20u);
}

static void half_mbit_from_170_mhz(void **state)
{
    (void)state;
    fdcan_timing_t t;
    assert_int_equal(fdcan_timing_compute(170000000u, 500000u, 875u, &t), FDCAN_TIMING_OK);
    check_consistent(&t, 170000000u, 500000u);
    /* 340 tq would need tseg1 = 297 > 256; prescaler 2 gives the same 87.6 %. */
    assert_int_equal(t.prescaler, 2);
    assert_int_equal(t.quanta, 170);
    assert_int_equal(t.sample_permille, 876);
}

static void other_sample_points(void **state)
{
    (void)state;
    fdcan_timing_t t;
    assert_int_equal(fdcan_timing_compute(170000000u, 1000000u, 750u, &t), FDCAN_TIMING_OK);
    check_consistent(&t, 170000000u, 1000000u);
    /* No divisor of 170 is a multiple of 4: 128/170 = 75.3 % is the closest. */
    assert_int_equal(t.sample_permille, 753);
    assert_int_equal(fdcan_timing_compute(170000000u, 250000u, 800u, &t), FDCAN_TIMING_OK);
    check_consistent(&t, 170000000u, 250000u);
    assert_int_equal(t.sample_permille, 800);
    /* 8 MHz (HSE as kernel clock), 500 kbit/s: 16 tq, 14/16 = 87.5 % exactly. */
    assert_int_equal(fdcan_timing_compute(8000000u, 500000u, 875u, &t), FDCAN_TIMING_OK);
    check_consistent(&t, 8000000u, 500000u);
    assert_int_equal(t.quanta, 16);
    assert_int_equal(t.sample_permille, 875);
}

static void impossible_combinations_are_refused(void **state)
{
    (void)state;
    fdcan_timing_t t = {7, 7, 7, 7, 7, 7};
    const fdcan_timing_t before = t;
    /* 170 MHz / 800 kbit/s = 212.5: no prescaler gives whole quanta. */
    assert_int_equal(fdcan_timing_compute(170000000u, 800000u, 875u, &t),
                     FDCAN_TIMING_NO_EXACT_RATE);
    /* 4 MHz at 1 Mbit/s leaves 4 tq per bit, fewer than 8. */
    assert_int_equal(fdcan_timing_compute(4000000u, 1000000u, 875u, &t),
                     FDCAN_TIMING_NO_EXACT_RATE);
    /* 8 MHz at 1 Mbit/s: 8 tq, and tseg2 >= 2 caps the sample point at 75 %. */
    assert_int_equal(fdcan_timing_compute(8000000u, 1000000u, 900u, &t),
                     FDCAN_TIMING_SAMPLE_POINT_FAR);
    assert_int_equal(fdcan_timing_compute(0u, 1000000u, 875u, &t), FDCAN_TIMING_BAD_ARGUMENT);
    assert_int_equal(fdcan_timing_compute(170000000u, 0u, 875u, &t), FDCAN_TIMING_BAD_ARGUMENT);
    assert_int_equal(fdcan_timing_compute(170000000u, 2000000u, 875u, &t),
                     FDCAN_TIMING_BAD_ARGUMENT);
    assert_int_equal(fdcan_timing_compute(170000000u, 1000000u, 400u, &t),
                     FDCAN_TIMING_BAD_ARGUMENT);
    assert_int_equal(fdcan_timing_compute(170000000u, 1000000u, 990u, &t),
                     FDCAN_TIMING_BAD_ARGUMENT);
    assert_int_equal(fdcan_timing_compute(170000000u, 1000000u, 875u, NULL),
                     FDCAN_TIMING_BAD_ARGUMENT);
    assert_memory_equal(&t, &before, sizeof t);
}

static void filters_encode_id_and_mask(void **state)
{
    (void)state;
    const hal_can_filter_t f[3] = {
        {0x105u, 0x7FFu, false}, /* one id of this node */
        {0x000u, 0x00Fu, false}, /* broadcasts: node bits 0 */
        {0x1ABCDEFu, 0x1FFFFFFFu, true},
    };
    fdcan_filter_image_t img;
    assert_int_equal(fdcan_filters_build(f, 3, &img), HAL_OK);
    assert_int_equal(img.n_std, 2);
    assert_int_equal(img.n_ext, 1);
    /* SFT = 2 (classic), SFEC = 1 (FIFO 0), SFID1 = id, SFID2 = mask. */
    assert_int_equal(img.std[0], 0x88000000u | (0x105u << 16) | 0x7FFu);
    assert_int_equal(img.std[1], 0x88000000u | 0x00Fu);
    assert_int_equal(img.ext[0][0], 0x20000000u | 0x1ABCDEFu);
    assert_int_equal(img.ext[0][1], 0x80000000u | 0x1FFFFFFFu);
    /* LSE 1, LSS 2, reject non-matching (ANFS = ANFE = 2), reject remote frames. */
    assert_int_equal(img.rxgfc, (1u << 24) | (2u << 16) | (2u << 4) | (2u << 2) | 3u);
}

static void no_filter_accepts_all_data_frames(void **state)
{
    (void)state;
    fdcan_filter_image_t img;
    assert_int_equal(fdcan_filters_build(NULL, 0, &img), HAL_OK);
    assert_int_equal(img.n_std, 0);
    assert_int_equal(img.rxgfc, 3u);
}

static void bad_filters_are_refused(void **state)
{
    (void)state;
    fdcan_filter_image_t img;
    img.n_std = 9;
    const hal_can_filter_t wide = {0x800u, 0x7FFu, false};
    assert_int_equal(fdcan_filters_build(&wide, 1, &img), HAL_EINVAL);
    const hal_can_filter_t wide_mask = {0x1u, 0xFFFu, false};
    assert_int_equal(fdcan_filters_build(&wide_mask, 1, &img), HAL_EINVAL);
    const hal_can_filter_t wide_ext = {0x20000000u, 0u, true};
    assert_int_equal(fdcan_filters_build(&wide_ext, 1, &img), HAL_EINVAL);
    assert_int_equal(fdcan_filters_build(NULL, 2, &img), HAL_EINVAL);
    hal_can_filter_t many[FDCAN_EXT_FILTERS + 1];
    for (size_t i = 0; i < FDCAN_EXT_FILTERS + 1; i++) {
        many[i].id = (uint32_t)i;
        many[i].mask = 0x1FFFFFFFu;
        many[i].ext = true;
    }
    assert_int_equal(fdcan_filters_build(many, FDCAN_EXT_FILTERS + 1, &img), HAL_ENOSPC);
    assert_int_equal(img.n_std, 9); /* unchanged */
}

static void backoff_doubles_up_to_one_second(void **state)
{
    (void)state;
    assert_int_equal(fdcan_backoff_ms(0), 0);
    assert_int_equal(fdcan_backoff_ms(1), 10);
    assert_int_equal(fdcan_backoff_ms(2), 20);
    assert_int_equal(fdcan_backoff_ms(5), 160);
    assert_int_equal(fdcan_backoff_ms(7), 640);
    assert_int_equal(fdcan_backoff_ms(8), 1000);
    assert_int_equal(fdcan_backoff_ms(0xFFFFFFFFu), 1000);
}

static void tx_elements_encode_classic_frames(void **state)
{
    (void)state;
    uint32_t w[FDCAN_ELEMENT_WORDS] = {0};
    proto_frame_t f = {0x105u, 5, 0, {0x11, 0x22, 0x33, 0x44, 0x55, 0, 0, 0}};
    assert_int_equal(fdcan_tx_element(&f, w), HAL_OK);
    assert_int_equal(w[0], 0x105u << 18); /* 11-bit id in ID[28:18] */
    assert_int_equal(w[1], 5u << 16);     /* DLC 5, classic, no bit-rate switch, no event */
    assert_int_equal(w[2], 0x44332211u);  /* little-endian bytes */
    assert_int_equal(w[3], 0x00000055u);
    proto_frame_t x = {0x1ABCDEFu, 0, PROTO_FRAME_EXT | PROTO_FRAME_RTR, {0}};
    assert_int_equal(fdcan_tx_element(&x, w), HAL_OK);
    assert_int_equal(w[0], (1u << 30) | (1u << 29) | 0x1ABCDEFu);
    assert_int_equal(w[1], 0u);
}

static void tx_elements_refuse_what_cannot_be_sent(void **state)
{
    (void)state;
    uint32_t w[FDCAN_ELEMENT_WORDS] = {1, 2, 3, 4};
    const uint32_t before[FDCAN_ELEMENT_WORDS] = {1, 2, 3, 4};
    proto_frame_t f = {0x800u, 0, 0, {0}};
    assert_int_equal(fdcan_tx_element(&f, w), HAL_EINVAL);
    f.id = 0x20000000u;
    f.flags = PROTO_FRAME_EXT;
    assert_int_equal(fdcan_tx_element(&f, w), HAL_EINVAL);
    f.id = 1;
    f.len = 9;
    assert_int_equal(fdcan_tx_element(&f, w), HAL_EINVAL);
    f.len = 0;
    f.flags = PROTO_FRAME_ERR;
    assert_int_equal(fdcan_tx_element(&f, w), HAL_EINVAL);
    assert_memory_equal(w, before, sizeof w);
}

static void rx_elements_decode_round_trip(void **state)
{
    (void)state;
    for (uint32_t len = 0; len <= 8u; len++) {
        proto_frame_t f;
        memset(&f, 0, sizeof f); /* padding too: the whole struct is compared below */
        f.id = 0x7FFu - len;
        f.len = (uint8_t)len;
        for (uint32_t i = 0; i < PROTO_FRAME_MAX_LEN; i++) {
            f.data[i] = i < len ? (uint8_t)(0xA0u + i) : 0u; /* bytes past len are zero */
        }
        uint32_t w[FDCAN_ELEMENT_WORDS];
        assert_int_equal(fdcan_tx_element(&f, w), HAL_OK);
        w[1] |= 0x7Fu << 24; /* RX elements carry a filter index and time stamp there */
        w[1] |= 0xBEEFu;
        if (len < 8u) {
            w[3] |= 0xFF000000u; /* stale bytes past the length must not leak out */
        }
        proto_frame_t g;
        fdcan_rx_element(w, &g);
        assert_memory_equal(&g, &f, sizeof f);
    }
}

static void rx_elements_decode_flags_and_long_dlc(void **state)
{
    (void)state;
    const uint32_t ext[FDCAN_ELEMENT_WORDS] = {(1u << 30) | 0x1234567u, 12u << 16, 0x04030201u,
                                               0x08070605u};
    proto_frame_t g;
    fdcan_rx_element(ext, &g);
    assert_int_equal(g.id, 0x1234567u);
    assert_int_equal(g.flags, PROTO_FRAME_EXT);
    assert_int_equal(g.len, 8); /* DLC 12 in classic CAN: 8 bytes */
    assert_int_equal(g.data[7], 8);
    const uint32_t rtr[FDCAN_ELEMENT_WORDS] = {(1u << 29) | (0x123u << 18), 4u << 16, 0xFFFFFFFFu,
                                               0xFFFFFFFFu};
    fdcan_rx_element(rtr, &g);
    assert_int_equal(g.id, 0x123u);
    assert_int_equal(g.flags, PROTO_FRAME_RTR);
    assert_int_equal(g.len, 4);
    assert_int_equal(g.data[0], 0); /* a remote frame carries no data */
}

static void rx_time_is_the_end_of_the_frame(void **state)
{
    (void)state;
    proto_frame_t f = {0x081u, 8, 0, {0}};
    /* Start of frame 500 bit times ago at 1 Mbit/s; the frame is 44 + 64 = 108 bits long. */
    assert_int_equal(fdcan_rx_time_us(10000u, 1500u, 1000u, 1000000u, &f), 10000u - 392u);
    /* Across the counter's wrap. */
    assert_int_equal(fdcan_rx_time_us(10000u, 100u, 65136u, 1000000u, &f), 10000u - 392u);
    /* 500 kbit/s: two microseconds per bit. */
    assert_int_equal(fdcan_rx_time_us(10000u, 1500u, 1000u, 500000u, &f), 10000u - 784u);
    /* Extended id, no data: 64 bits. */
    proto_frame_t x = {0x1234567u, 0, PROTO_FRAME_EXT, {0}};
    assert_int_equal(fdcan_rx_time_us(10000u, 164u, 0u, 1000000u, &x), 10000u - 100u);
    /* Still on the wire by the counter (stamp older than it can be): never in the future. */
    assert_int_equal(fdcan_rx_time_us(10000u, 50u, 0u, 1000000u, &f), 10000u);
    assert_int_equal(fdcan_rx_time_us(10000u, 1500u, 1000u, 0u, &f), 10000u);
    assert_int_equal(fdcan_rx_time_us(100u, 60000u, 0u, 1000000u, &f), 0u);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(one_mbit_from_170_mhz),
        cmocka_unit_test(half_mbit_from_170_mhz),
        cmocka_unit_test(other_sample_points),
        cmocka_unit_test(impossible_combinations_are_refused),
        cmocka_unit_test(filters_encode_id_and_mask),
        cmocka_unit_test(no_filter_accepts_all_data_frames),
        cmocka_unit_test(bad_filters_are_refused),
        cmocka_unit_test(backoff_doubles_up_to_one_second),
        cmocka_unit_test(tx_elements_encode_classic_frames),
        cmocka_unit_test(tx_elements_refuse_what_cannot_be_sent),
        cmocka_unit_test(rx_elements_decode_round_trip),
        cmocka_unit_test(rx_elements_decode_flags_and_long_dlc),
        cmocka_unit_test(rx_time_is_the_end_of_the_frame),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
