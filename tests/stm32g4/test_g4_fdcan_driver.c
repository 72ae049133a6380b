/* The FDCAN1 driver of the STM32G4 port (hal/stm32g4/fdcan.c) against a register model: the
 * driver is compiled with G4_FAKE_REGS, so every register and message-RAM access lands here.
 * The model stores what is written and plays the controller's part where the driver waits
 * for it: RX FIFO 0 fill level and get index, acknowledgement, TX FIFO status, protocol
 * status. What is checked is what the driver writes and how it reacts, in particular the
 * queue-full status, the RX interrupt feeding the sink, and bus-off recovery with backoff. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <string.h>

#include "g4.h"
#include "stm32g4_regs.h"

void FDCAN1_IT0_IRQHandler(void);
void FDCAN1_IT1_IRQHandler(void);

/* ---- the register model ---- */

#define MODEL_REGS 64u
#define RXQ_MAX    8u
#define ACK_NONE   0xFFFFFFFFu

static struct {
    uint32_t addr[MODEL_REGS];
    uint32_t val[MODEL_REGS];
    unsigned n;
    uint32_t sram[FDCAN_SRAM_WORDS];
    uint32_t rxq[RXQ_MAX][FDCAN_ELEMENT_WORDS]; /* frames waiting in RX FIFO 0 */
    unsigned rxq_n;
    uint32_t acks;
    uint64_t now_us;
} m;

static volatile uint32_t *cell(uint32_t addr)
{
    for (unsigned i = 0; i < m.n; i++) {
        if (m.addr[i] == addr) {
            return &m.val[i];
        }
    }
    assert_true(m.n < MODEL_REGS);
    m.addr[m.n] = addr;
    m.val[m.n] = 0u;
    return &m.val[m.n++];
}

/* The FIFO as the controller shows it: the oldest frame at get index 0, removed once the
 * driver has written its index to RXF0A (seen at the next status read). */
static void rx_fifo_update(void)
{
    volatile uint32_t *ack = cell(0x40006494u);
    if (*ack != ACK_NONE) {
        assert_int_equal(*ack, 0u); /* the driver acknowledges the index it was given */
        *ack = ACK_NONE;
        m.acks++;
        if (m.rxq_n > 0u) {
            memmove(m.rxq[0], m.rxq[1], sizeof m.rxq[0] * (m.rxq_n - 1u));
            m.rxq_n--;
        }
    }
    if (m.rxq_n > 0u) {
        memcpy(&m.sram[FDCAN_SRAM_RF0 / 4u], m.rxq[0], sizeof m.rxq[0]);
    }
    *cell(0x40006490u) = m.rxq_n > 3u ? 3u : m.rxq_n; /* fill level, get index 0 */
}

volatile uint32_t *g4_fake_reg(uint32_t addr)
{
    if (addr >= FDCAN1_SRAM_ADDR && addr < FDCAN1_SRAM_ADDR + 4u * FDCAN_SRAM_WORDS) {
        return &m.sram[(addr - FDCAN1_SRAM_ADDR) / 4u];
    }
    if (addr == 0x40006490u) {
        rx_fifo_update();
    }
    return cell(addr);
}

uint64_t g4_time_us(void)
{
    return m.now_us;
}

/* Frames compare field by field (the struct has padding). */
static void frame_equal(const proto_frame_t *a, const proto_frame_t *b)
{
    assert_int_equal(a->id, b->id);
    assert_int_equal(a->len, b->len);
    assert_int_equal(a->flags, b->flags);
    assert_memory_equal(a->data, b->data, PROTO_FRAME_MAX_LEN);
}

static void rx_push(const proto_frame_t *f)
{
    assert_true(m.rxq_n < RXQ_MAX);
    assert_int_equal(fdcan_tx_element(f, m.rxq[m.rxq_n]), HAL_OK); /* same layout as RX */
    m.rxq[m.rxq_n][1] |= 0x1000u + 200u * m.rxq_n; /* start-of-frame stamps 200 bits apart */
    m.rxq_n++;
}

/* ---- what the driver reports ---- */

static proto_frame_t got[8];
static uint64_t got_t[8];
static unsigned got_n;
static bool sink_full;

static bool sink(void *user, const proto_frame_t *f, uint64_t t_us)
{
    assert_true(user == &got_n);
    if (sink_full || got_n >= 8u) {
        return false;
    }
    got[got_n] = *f;
    got_t[got_n] = t_us;
    got_n++;
    return true;
}

static hal_can_state_t seen_state[8];
static unsigned seen_n;

static void state_cb(void *user, hal_can_state_t st, hal_can_counters_t cnt)
{
    (void)user;
    (void)cnt;
    if (seen_n < 8u) {
        seen_state[seen_n++] = st;
    }
}

static int setup(void **state)
{
    (void)state;
    memset(&m, 0, sizeof m);
    *cell(0x40006494u) = ACK_NONE;
    got_n = 0;
    seen_n = 0;
    sink_full = false;
    return 0;
}

static int start(void **state)
{
    setup(state);
    fdcan_timing_status_t why = FDCAN_TIMING_BAD_ARGUMENT;
    assert_int_equal(g4_can_init(1000000u, 875u, &why), HAL_OK);
    assert_int_equal(why, FDCAN_TIMING_OK);
    g4_can_set_rx_sink(sink, &got_n);
    g4_can_set_state_callback(state_cb, NULL);
    return 0;
}

static void init_programs_classic_1_mbit(void **state)
{
    setup(state);
    assert_int_equal(g4_can_init(1000000u, 875u, NULL), HAL_OK);
    /* (ISER is write-one-to-set; the model keeps the last write: check it before others.) */
    assert_int_equal(NVIC_ISER(0) & (3u << 21), 3u << 21);
    fdcan_timing_t t;
    assert_int_equal(fdcan_timing_compute(170000000u, 1000000u, 875u, &t), FDCAN_TIMING_OK);
    assert_int_equal(FDCAN_NBTP, fdcan_timing_nbtp(&t));
    assert_int_equal(FDCAN_CCCR & (FDCAN_CCCR_INIT | FDCAN_CCCR_CCE | FDCAN_CCCR_FDOE |
                                   FDCAN_CCCR_BRSE | FDCAN_CCCR_DAR),
                     0u);              /* running, classic, automatic retransmission */
    assert_int_equal(FDCAN_RXGFC, 3u); /* no filter yet: data frames in, remote frames out */
    assert_int_equal(FDCAN_ILE, 3u);
    assert_int_equal(FDCAN_IE & (FDCAN_IR_RF0N | FDCAN_IR_BO | FDCAN_IR_EP | FDCAN_IR_EW),
                     FDCAN_IR_RF0N | FDCAN_IR_BO | FDCAN_IR_EP | FDCAN_IR_EW);
    assert_int_equal(FDCAN_ILS & FDCAN_ILS_RXFIFO0, 0u); /* RX on line 0, errors on line 1 */
    assert_int_equal(RCC_CCIPR & RCC_CCIPR_FDCANSEL_MASK, RCC_CCIPR_FDCANSEL_PCLK);
    assert_int_equal(NVIC_IPR(5) & 0x00FFFF00u, 0x00404000u); /* IRQ 21, 22 at priority 4 */
    assert_int_equal(g4_can_state(NULL), HAL_CAN_ERROR_ACTIVE);
}

static void bad_bit_rate_leaves_the_controller_stopped(void **state)
{
    setup(state);
    fdcan_timing_status_t why = FDCAN_TIMING_OK;
    assert_int_equal(g4_can_init(800000u, 875u, &why), HAL_EINVAL);
    assert_int_equal(why, FDCAN_TIMING_NO_EXACT_RATE);
    assert_int_equal(g4_can_state(NULL), HAL_CAN_STOPPED);
    proto_frame_t f = {0x123u, 0, 0, {0}};
    assert_int_equal(g4_can_send(&f), HAL_ENETDOWN);
}

static void send_fills_the_put_slot_and_requests_it(void **state)
{
    (void)state;
    FDCAN_TXFQS = 2u << 16; /* put index 2, not full */
    proto_frame_t f = {0x2A5u, 3, 0, {9, 8, 7, 0, 0, 0, 0, 0}};
    assert_int_equal(g4_can_send(&f), HAL_OK);
    uint32_t want[FDCAN_ELEMENT_WORDS];
    assert_int_equal(fdcan_tx_element(&f, want), HAL_OK);
    assert_memory_equal(&m.sram[(FDCAN_SRAM_TXB + 2u * FDCAN_SRAM_ELEM) / 4u], want, sizeof want);
    assert_int_equal(FDCAN_TXBAR, 1u << 2);
    g4_can_stats_t s;
    g4_can_get_stats(&s);
    assert_int_equal(s.tx_frames, 1);
}

static void full_tx_fifo_is_reported_not_overwritten(void **state)
{
    (void)state;
    FDCAN_TXFQS = FDCAN_TXFQS_QF | (1u << 16);
    FDCAN_TXBAR = 0u;
    proto_frame_t f = {0x100u, 0, 0, {0}};
    assert_int_equal(g4_can_send(&f), HAL_EAGAIN);
    assert_int_equal(FDCAN_TXBAR, 0u);
    f.len = 9;
    FDCAN_TXFQS = 0u;
    assert_int_equal(g4_can_send(&f), HAL_EINVAL);
    g4_can_stats_t s;
    g4_can_get_stats(&s);
    assert_int_equal(s.tx_full, 1);
    assert_int_equal(s.tx_frames, 0);
}

static void filters_reach_the_message_ram(void **state)
{
    (void)state;
    const hal_can_filter_t f[2] = {{0x080u, 0x7FFu, false}, {0x105u, 0x7FFu, false}};
    assert_int_equal(g4_can_set_filters(f, 2), HAL_OK);
    fdcan_filter_image_t img;
    assert_int_equal(fdcan_filters_build(f, 2, &img), HAL_OK);
    assert_int_equal(m.sram[FDCAN_SRAM_FLS / 4u], img.std[0]);
    assert_int_equal(m.sram[FDCAN_SRAM_FLS / 4u + 1u], img.std[1]);
    assert_int_equal(m.sram[FDCAN_SRAM_FLS / 4u + 2u], 0u);
    assert_int_equal(FDCAN_RXGFC, img.rxgfc);
    assert_int_equal(FDCAN_CCCR & FDCAN_CCCR_INIT, 0u); /* back on the bus */
    const hal_can_filter_t bad = {0x800u, 0x7FFu, false};
    assert_int_equal(g4_can_set_filters(&bad, 1), HAL_EINVAL);
    assert_int_equal(FDCAN_RXGFC, img.rxgfc); /* unchanged */
}

static void rx_interrupt_drains_fifo_into_the_sink(void **state)
{
    (void)state;
    proto_frame_t a = {0x081u, 8, 0, {1, 2, 3, 4, 5, 6, 7, 8}};
    proto_frame_t b = {0x12345u, 2, PROTO_FRAME_EXT, {0xAA, 0xBB, 0, 0, 0, 0, 0, 0}};
    rx_push(&a);
    rx_push(&b);
    m.now_us = 7777u;
    FDCAN_TSCV = 0x1000u + 1000u; /* the first frame started 1000 bit times ago */
    FDCAN1_IT0_IRQHandler();
    assert_int_equal(got_n, 2);
    frame_equal(&got[0], &a);
    frame_equal(&got[1], &b);
    /* End of frame: 1000 - (44 + 64) bits ago for the first, 800 - (64 + 16) for the second. */
    assert_int_equal(got_t[0], 7777u - 892u);
    assert_int_equal(got_t[1], 7777u - 720u);
    assert_int_equal(FDCAN_TSCC, FDCAN_TSCC_TSS_INTERNAL);
    (void)FDCAN_RXF0S; /* let the model see the last acknowledgement */
    assert_int_equal(m.acks, 2);
    assert_int_equal(m.rxq_n, 0);
}

static void refused_and_lost_frames_are_counted(void **state)
{
    (void)state;
    proto_frame_t a = {0x081u, 0, 0, {0}};
    rx_push(&a);
    sink_full = true;
    FDCAN_IR = FDCAN_IR_RF0N | FDCAN_IR_RF0L;
    FDCAN1_IT0_IRQHandler();
    g4_can_stats_t s;
    g4_can_get_stats(&s);
    assert_int_equal(s.rx_frames, 1);
    assert_int_equal(s.rx_dropped, 1);
    assert_int_equal(s.rx_lost, 1);
}

/* Bus-off at t_us: the controller sets INIT and reports BO. */
static void bus_off_at(uint64_t t_us)
{
    m.now_us = t_us;
    FDCAN_CCCR |= FDCAN_CCCR_INIT;
    FDCAN_PSR = FDCAN_PSR_BO | FDCAN_PSR_EP | FDCAN_PSR_EW;
    FDCAN_IR = FDCAN_IR_BO;
    FDCAN1_IT1_IRQHandler();
}

/* The controller back on the bus after the 129 x 11 recessive bits. */
static void bus_back(void)
{
    FDCAN_PSR = 0u;
    FDCAN_IR = FDCAN_IR_BO;
    FDCAN1_IT1_IRQHandler();
}

/* Time from the bus-off to the cleared INIT, polling every millisecond up to 2 s. */
static uint64_t recovery_delay(uint64_t t_off)
{
    assert_int_equal(g4_can_recover(), HAL_OK);
    for (uint64_t t = t_off; t < t_off + 2000000u; t += 1000u) {
        g4_can_poll(t);
        if ((FDCAN_CCCR & FDCAN_CCCR_INIT) == 0u) {
            return t - t_off;
        }
    }
    return UINT64_MAX;
}

static void bus_off_recovers_with_backoff(void **state)
{
    (void)state;
    bus_off_at(1000000u);
    assert_int_equal(g4_can_state(NULL), HAL_CAN_BUS_OFF);
    assert_int_equal(seen_n, 1);
    assert_int_equal(seen_state[0], HAL_CAN_BUS_OFF);
    proto_frame_t f = {0x100u, 0, 0, {0}};
    assert_int_equal(g4_can_send(&f), HAL_ENETDOWN);
    /* Nothing happens without the node's request. */
    g4_can_poll(1050000u);
    assert_int_equal(FDCAN_CCCR & FDCAN_CCCR_INIT, FDCAN_CCCR_INIT);
    /* Requested late: the backoff has already passed, so it starts at once. */
    assert_int_equal(recovery_delay(1050000u), 0u);
    bus_back();
    assert_int_equal(seen_state[seen_n - 1u], HAL_CAN_ERROR_ACTIVE);
    /* Bus-offs in a row: 20 ms, then 40 ms after the event. */
    bus_off_at(1100000u);
    assert_int_equal(recovery_delay(1100000u), 20000u);
    bus_back();
    bus_off_at(1200000u);
    assert_int_equal(recovery_delay(1200000u), 40000u);
    bus_back();
    /* More than two seconds on the bus forgive the past: back to 10 ms. */
    bus_off_at(3400000u);
    assert_int_equal(recovery_delay(3400000u), 10000u);
    g4_can_stats_t s;
    g4_can_get_stats(&s);
    assert_int_equal(s.bus_offs, 4);
    assert_int_equal(s.recoveries, 4);
}

static void error_states_are_reported(void **state)
{
    (void)state;
    FDCAN_PSR = FDCAN_PSR_EW;
    FDCAN_ECR = 100u | (5u << 8);
    FDCAN_IR = FDCAN_IR_EW;
    FDCAN1_IT1_IRQHandler();
    hal_can_counters_t c;
    assert_int_equal(g4_can_state(&c), HAL_CAN_ERROR_WARNING);
    assert_int_equal(c.tec, 100);
    assert_int_equal(c.rec, 5);
    FDCAN_PSR = FDCAN_PSR_EW | FDCAN_PSR_EP;
    FDCAN1_IT1_IRQHandler();
    assert_int_equal(g4_can_state(NULL), HAL_CAN_ERROR_PASSIVE);
    assert_int_equal(seen_n, 2);
    assert_int_equal(g4_can_recover(), HAL_OK); /* not bus-off: nothing to do */
}

#define T(f) cmocka_unit_test_setup_teardown(f, start, NULL)

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(init_programs_classic_1_mbit),
        cmocka_unit_test(bad_bit_rate_leaves_the_controller_stopped),
        T(send_fills_the_put_slot_and_requests_it),
        T(full_tx_fifo_is_reported_not_overwritten),
        T(filters_reach_the_message_ram),
        T(rx_interrupt_drains_fifo_into_the_sink),
        T(refused_and_lost_frames_are_counted),
        T(bus_off_recovers_with_backoff),
        T(error_states_are_reported),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
