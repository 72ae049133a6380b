/* FDCAN bit timing and filter encoding of the STM32G4 port. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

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
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
