/* FDCAN1 driver of the STM32G4 port: classic CAN, RX FIFO 0 by interrupt into the node's
 * ring, TX FIFO with a queue-full status, bus-off detection and recovery with backoff
 * (RM0440 section 44, FDCAN). */
#include <string.h>

#include "g4.h"
#include "stm32g4_regs.h"

void FDCAN1_IT0_IRQHandler(void);
void FDCAN1_IT1_IRQHandler(void);

static struct {
    g4_can_rx_sink_t sink;
    void *sink_user;
    hal_can_state_cb_t state_cb;
    void *state_user;
    volatile hal_can_state_t state;
    volatile bool recover_armed;
    volatile uint32_t bus_offs_in_a_row;
    uint64_t bus_off_at_us;
    uint64_t recovered_at_us;
    g4_can_stats_t stats;
    fdcan_filter_image_t filters;
    uint32_t bitrate;
} can;

/* Error state from the protocol status register; PSR is read once (reading clears LEC). */
static hal_can_state_t state_from_psr(uint32_t psr)
{
    if ((psr & FDCAN_PSR_BO) != 0u) {
        return HAL_CAN_BUS_OFF;
    }
    if ((psr & FDCAN_PSR_EP) != 0u) {
        return HAL_CAN_ERROR_PASSIVE;
    }
    if ((psr & FDCAN_PSR_EW) != 0u) {
        return HAL_CAN_ERROR_WARNING;
    }
    return HAL_CAN_ERROR_ACTIVE;
}

static hal_can_counters_t counters(void)
{
    uint32_t ecr = FDCAN_ECR;
    hal_can_counters_t c = {(uint8_t)FDCAN_ECR_TEC(ecr), (uint8_t)FDCAN_ECR_REC(ecr)};
    return c;
}

static void report_state(hal_can_state_t st)
{
    if (st == can.state) {
        return;
    }
    can.state = st;
    if (can.state_cb != NULL) {
        can.state_cb(can.state_user, st, counters());
    }
}

/* Enters configuration mode (INIT, then CCE): bounded, the controller answers in a few
 * kernel clocks once it is clocked. */
static bool enter_config(void)
{
    FDCAN_CCCR |= FDCAN_CCCR_INIT;
    for (uint32_t i = 0; i < 100000u; i++) {
        if ((FDCAN_CCCR & FDCAN_CCCR_INIT) != 0u) {
            FDCAN_CCCR |= FDCAN_CCCR_CCE;
            return true;
        }
    }
    return false;
}

/* Leaves INIT: the controller joins the bus after 11 recessive bits (or, after bus-off,
 * after 129 x 11 recessive bits, ISO 11898-1 fault confinement). */
static void leave_config(void)
{
    FDCAN_CCCR &= ~(FDCAN_CCCR_INIT | FDCAN_CCCR_CCE);
}

/* Writes the filter image into the message RAM lists and RXGFC (configuration mode). */
static void load_filters(const fdcan_filter_image_t *img)
{
    for (uint32_t i = 0; i < FDCAN_STD_FILTERS; i++) {
        FDCAN_SRAM_WORD(FDCAN_SRAM_FLS + 4u * i) = i < img->n_std ? img->std[i] : 0u;
    }
    for (uint32_t i = 0; i < FDCAN_EXT_FILTERS; i++) {
        FDCAN_SRAM_WORD(FDCAN_SRAM_FLE + 8u * i) = i < img->n_ext ? img->ext[i][0] : 0u;
        FDCAN_SRAM_WORD(FDCAN_SRAM_FLE + 8u * i + 4u) = i < img->n_ext ? img->ext[i][1] : 0u;
    }
    FDCAN_RXGFC = img->rxgfc;
}

int g4_can_init(uint32_t bitrate, uint16_t sample_permille, fdcan_timing_status_t *why)
{
    memset(&can, 0, sizeof can);
    can.state = HAL_CAN_STOPPED;
    fdcan_timing_t t;
    fdcan_timing_status_t ts = fdcan_timing_compute(G4_SYSCLK_HZ, bitrate, sample_permille, &t);
    if (why != NULL) {
        *why = ts;
    }
    if (ts != FDCAN_TIMING_OK) {
        return HAL_EINVAL;
    }
    /* Kernel clock = PCLK1 (170 MHz); PA11 = FDCAN1_RX, PA12 = FDCAN1_TX, alternate
     * function 9 (STM32G431/G474 datasheets, alternate function table). */
    RCC_CCIPR = (RCC_CCIPR & ~RCC_CCIPR_FDCANSEL_MASK) | RCC_CCIPR_FDCANSEL_PCLK;
    RCC_APB1ENR1 |= RCC_APB1ENR1_FDCANEN;
    RCC_AHB2ENR |= RCC_AHB2ENR_GPIOAEN;
    (void)RCC_AHB2ENR;
    GPIO_AFRH(GPIOA_BASE_ADDR) =
        (GPIO_AFRH(GPIOA_BASE_ADDR) & ~((0xFu << 12) | (0xFu << 16))) | (9u << 12) | (9u << 16);
    GPIO_OSPEEDR(GPIOA_BASE_ADDR) |= (0x3u << 22) | (0x3u << 24);
    GPIO_MODER(GPIOA_BASE_ADDR) = (GPIO_MODER(GPIOA_BASE_ADDR) & ~((0x3u << 22) | (0x3u << 24))) |
                                  (GPIO_MODE_AF << 22) | (GPIO_MODE_AF << 24);

    if (!enter_config()) {
        return HAL_EIO;
    }
    FDCAN_CKDIV = 0u; /* kernel clock undivided */
    FDCAN_CCCR &= ~(FDCAN_CCCR_FDOE | FDCAN_CCCR_BRSE | FDCAN_CCCR_DAR); /* classic, retries */
    FDCAN_NBTP = fdcan_timing_nbtp(&t);
    FDCAN_TSCC = FDCAN_TSCC_TSS_INTERNAL; /* RX elements carry their start-of-frame time */
    can.bitrate = bitrate;
    for (uint32_t w = 0; w < FDCAN_SRAM_WORDS; w++) {
        FDCAN_SRAM_WORD(4u * w) = 0u;
    }
    (void)fdcan_filters_build(NULL, 0u, &can.filters);
    load_filters(&can.filters);
    FDCAN_TXBC &= ~FDCAN_TXBC_TFQM; /* FIFO: frames leave in the order the node queued them */
    /* RX FIFO 0 new/lost on line 0; error warning/passive/bus-off on line 1. */
    FDCAN_IR = 0xFFFFFFFFu;
    FDCAN_IE = FDCAN_IR_RF0N | FDCAN_IR_RF0L | FDCAN_IR_EW | FDCAN_IR_EP | FDCAN_IR_BO;
    FDCAN_ILS = FDCAN_ILS_BERR | FDCAN_ILS_PERR;
    FDCAN_ILE = FDCAN_ILE_EINT0 | FDCAN_ILE_EINT1;
    /* Priority 4 of 16 (upper nibble) for IRQ 21 and 22: bytes 1 and 2 of IPR5. */
    NVIC_IPR(G4_IRQ_FDCAN1_IT0 / 4u) =
        (NVIC_IPR(G4_IRQ_FDCAN1_IT0 / 4u) & ~0x00FFFF00u) | 0x00404000u;
    NVIC_ISER(0) = (1u << G4_IRQ_FDCAN1_IT0) | (1u << G4_IRQ_FDCAN1_IT1);
    leave_config();
    can.state = HAL_CAN_ERROR_ACTIVE;
    return HAL_OK;
}

void g4_can_set_rx_sink(g4_can_rx_sink_t sink, void *user)
{
    NVIC_ICER(0) = 1u << G4_IRQ_FDCAN1_IT0;
    can.sink = sink;
    can.sink_user = user;
    NVIC_ISER(0) = 1u << G4_IRQ_FDCAN1_IT0;
}

int g4_can_send(const proto_frame_t *frame)
{
    uint32_t w[FDCAN_ELEMENT_WORDS];
    if (frame == NULL || fdcan_tx_element(frame, w) != HAL_OK) {
        return HAL_EINVAL;
    }
    if (can.state == HAL_CAN_BUS_OFF || can.state == HAL_CAN_STOPPED) {
        return HAL_ENETDOWN;
    }
    uint32_t fqs = FDCAN_TXFQS;
    if ((fqs & FDCAN_TXFQS_QF) != 0u) {
        can.stats.tx_full++;
        return HAL_EAGAIN;
    }
    uint32_t pi = FDCAN_TXFQS_PI(fqs);
    uint32_t base = FDCAN_SRAM_TXB + pi * FDCAN_SRAM_ELEM;
    for (uint32_t i = 0; i < FDCAN_ELEMENT_WORDS; i++) {
        FDCAN_SRAM_WORD(base + 4u * i) = w[i];
    }
    FDCAN_TXBAR = 1u << pi;
    can.stats.tx_frames++;
    return HAL_OK;
}

int g4_can_set_filters(const hal_can_filter_t *filters, size_t n)
{
    fdcan_filter_image_t img;
    int rc = fdcan_filters_build(filters, n, &img);
    if (rc != HAL_OK) {
        return rc;
    }
    bool running = (FDCAN_CCCR & FDCAN_CCCR_INIT) == 0u;
    if (!enter_config()) {
        return HAL_EIO;
    }
    can.filters = img;
    load_filters(&can.filters);
    if (running) {
        leave_config();
    }
    return HAL_OK;
}

hal_can_state_t g4_can_state(hal_can_counters_t *cnt)
{
    if (cnt != NULL) {
        *cnt = counters();
    }
    return can.state;
}

void g4_can_set_state_callback(hal_can_state_cb_t cb, void *user)
{
    NVIC_ICER(0) = 1u << G4_IRQ_FDCAN1_IT1;
    can.state_cb = cb;
    can.state_user = user;
    NVIC_ISER(0) = 1u << G4_IRQ_FDCAN1_IT1;
}

int g4_can_recover(void)
{
    if (can.state != HAL_CAN_BUS_OFF) {
        return can.state == HAL_CAN_STOPPED ? HAL_EIO : HAL_OK;
    }
    can.recover_armed = true;
    return HAL_OK;
}

void g4_can_poll(uint64_t now_us)
{
    if (can.state == HAL_CAN_BUS_OFF && can.recover_armed) {
        uint64_t wait_us = (uint64_t)fdcan_backoff_ms(can.bus_offs_in_a_row) * 1000u;
        /* The error interrupt writes bus_off_at_us: read the 64-bit value with it masked. */
        uint32_t primask;
        G4_IRQ_SAVE(primask);
        uint64_t since = can.bus_off_at_us;
        G4_IRQ_RESTORE(primask);
        if (now_us - since >= wait_us) {
            can.recover_armed = false;
            can.recovered_at_us = now_us;
            can.stats.recoveries++;
            /* Hardware set INIT on bus-off; clearing it starts the recovery sequence. */
            FDCAN_CCCR &= ~FDCAN_CCCR_INIT;
        }
    }
}

void g4_can_get_stats(g4_can_stats_t *out)
{
    *out = can.stats;
}

/* Line 0: RX FIFO 0. Drains every element into the sink, oldest first. */
void FDCAN1_IT0_IRQHandler(void)
{
    uint32_t ir = FDCAN_IR & (FDCAN_IR_RF0N | FDCAN_IR_RF0L);
    FDCAN_IR = ir;
    if ((ir & FDCAN_IR_RF0L) != 0u) {
        can.stats.rx_lost++;
    }
    uint64_t now = g4_time_us();
    uint16_t tscv = (uint16_t)FDCAN_TSCV; /* the controller's bit-time counter, now */
    for (uint32_t n = 0; n < 3u; n++) {   /* FIFO 0 holds 3 elements */
        uint32_t s = FDCAN_RXF0S;
        if (FDCAN_RXF0S_FL(s) == 0u) {
            break;
        }
        uint32_t gi = FDCAN_RXF0S_GI(s);
        uint32_t base = FDCAN_SRAM_RF0 + gi * FDCAN_SRAM_ELEM;
        uint32_t w[FDCAN_ELEMENT_WORDS];
        for (uint32_t i = 0; i < FDCAN_ELEMENT_WORDS; i++) {
            w[i] = FDCAN_SRAM_WORD(base + 4u * i);
        }
        FDCAN_RXF0A = gi;
        proto_frame_t f;
        fdcan_rx_element(w, &f);
        can.stats.rx_frames++;
        uint64_t t = fdcan_rx_time_us(now, tscv, (uint16_t)w[1], can.bitrate, &f);
        if (can.sink == NULL || !can.sink(can.sink_user, &f, t)) {
            can.stats.rx_dropped++;
        }
    }
}

/* Line 1: error warning / passive / bus-off changes. */
void FDCAN1_IT1_IRQHandler(void)
{
    uint32_t ir = FDCAN_IR & (FDCAN_IR_EW | FDCAN_IR_EP | FDCAN_IR_BO);
    FDCAN_IR = ir;
    hal_can_state_t st = state_from_psr(FDCAN_PSR);
    if (st == HAL_CAN_BUS_OFF && can.state != HAL_CAN_BUS_OFF) {
        uint64_t now = g4_time_us();
        can.stats.bus_offs++;
        /* Two seconds on the bus since the last recovery: this one starts from 10 ms again. */
        if (can.stats.recoveries > 0u && now - can.recovered_at_us > 2000000u) {
            can.bus_offs_in_a_row = 0u;
        }
        if (can.bus_offs_in_a_row < 0xFFFFu) {
            can.bus_offs_in_a_row = can.bus_offs_in_a_row + 1u;
        }
        can.bus_off_at_us = now;
    }
    report_state(st);
}
