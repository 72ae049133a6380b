/* Bit timing search and filter encoding for the STM32G4 FDCAN (RM0440 section 44). */
#include "fdcan_config.h"

#include <stdbool.h>
#include <string.h>

/* Hardware ranges of FDCAN_NBTP (RM0440 44.4.6) and this port's design rules: at least 8 tq
 * per bit and a phase segment 2 of at least 2 tq (ISO 11898-1 information processing time). */
#define TQ_MIN        8u
#define TQ_MAX        (1u + 256u + 128u)
#define TSEG1_MIN     2u
#define TSEG1_MAX     256u
#define TSEG2_MIN     2u
#define TSEG2_MAX     128u
#define SJW_MAX       128u
#define PRESCALER_MAX 512u
#define SP_TOLERANCE  30u /* permille */

fdcan_timing_status_t fdcan_timing_compute(uint32_t clock_hz, uint32_t bitrate,
                                           uint16_t sample_permille, fdcan_timing_t *out)
{
    if (out == NULL || clock_hz == 0u || bitrate < 10000u || bitrate > 1000000u ||
        sample_permille < 500u || sample_permille > 950u) {
        return FDCAN_TIMING_BAD_ARGUMENT;
    }
    bool found = false;
    fdcan_timing_t best = {0};
    uint32_t best_err = 0; /* |sample tq * 1000 - target * q|, compared across q by scaling */
    uint32_t best_q = 1;
    for (uint32_t brp = 1; brp <= PRESCALER_MAX; brp++) {
        uint64_t per_bit = (uint64_t)bitrate * brp;
        if (clock_hz % per_bit != 0u) {
            continue;
        }
        uint32_t q = (uint32_t)(clock_hz / per_bit);
        if (q < TQ_MIN) {
            break; /* q only falls as the prescaler grows */
        }
        if (q > TQ_MAX) {
            continue;
        }
        /* Quanta up to and including the sample point (sync + tseg1), rounded to nearest. */
        uint32_t sp_tq = (q * sample_permille + 500u) / 1000u;
        uint32_t tseg2 = q - sp_tq;
        if (tseg2 < TSEG2_MIN) {
            tseg2 = TSEG2_MIN;
        }
        if (tseg2 > TSEG2_MAX) {
            tseg2 = TSEG2_MAX;
        }
        uint32_t tseg1 = q - 1u - tseg2;
        if (tseg1 > TSEG1_MAX) {
            tseg1 = TSEG1_MAX;
            tseg2 = q - 1u - tseg1;
            if (tseg2 > TSEG2_MAX) {
                continue;
            }
        }
        if (tseg1 < TSEG1_MIN) {
            continue;
        }
        uint32_t num = (1u + tseg1) * 1000u;
        uint32_t want = (uint32_t)sample_permille * q;
        uint32_t err = num > want ? num - want : want - num;
        /* err / q is the error in permille; compare err/q < best_err/best_q exactly. */
        if (!found || (uint64_t)err * best_q < (uint64_t)best_err * q) {
            found = true;
            best_err = err;
            best_q = q;
            best.prescaler = (uint16_t)brp;
            best.tseg1 = (uint16_t)tseg1;
            best.tseg2 = (uint16_t)tseg2;
            best.sjw = (uint16_t)(tseg2 < SJW_MAX ? tseg2 : SJW_MAX);
            best.quanta = (uint16_t)q;
            best.sample_permille = (uint16_t)((num + q / 2u) / q);
        }
    }
    if (!found) {
        return FDCAN_TIMING_NO_EXACT_RATE;
    }
    if (best_err > SP_TOLERANCE * best_q) {
        return FDCAN_TIMING_SAMPLE_POINT_FAR;
    }
    *out = best;
    return FDCAN_TIMING_OK;
}

uint32_t fdcan_timing_nbtp(const fdcan_timing_t *t)
{
    return ((uint32_t)(t->sjw - 1u) << 25) | ((uint32_t)(t->prescaler - 1u) << 16) |
           ((uint32_t)(t->tseg1 - 1u) << 8) | (uint32_t)(t->tseg2 - 1u);
}

/* Element fields (RM0440 44.3.3, tables "Standard message ID filter element" and "Extended
 * message ID filter element"): classic filter (id + mask), store matches in RX FIFO 0. */
#define SFT_CLASSIC (2u << 30)
#define SFEC_FIFO0  (1u << 27)
#define EFEC_FIFO0  (1u << 29)
#define EFT_CLASSIC (2u << 30)
/* FDCAN_RXGFC fields (RM0440 44.4.25). */
#define RXGFC_LSE_SHIFT 24u
#define RXGFC_LSS_SHIFT 16u
#define RXGFC_ANFS_REJ  (2u << 4)
#define RXGFC_ANFE_REJ  (2u << 2)
#define RXGFC_RRFS      (1u << 1)
#define RXGFC_RRFE      (1u << 0)

int fdcan_filters_build(const hal_can_filter_t *filters, size_t n, fdcan_filter_image_t *img)
{
    if (img == NULL || (filters == NULL && n > 0u)) {
        return HAL_EINVAL;
    }
    if (n > FDCAN_STD_FILTERS + FDCAN_EXT_FILTERS) {
        return HAL_ENOSPC;
    }
    fdcan_filter_image_t tmp;
    memset(&tmp, 0, sizeof tmp);
    for (size_t i = 0; i < n; i++) {
        const hal_can_filter_t *f = &filters[i];
        if (f->ext) {
            if (f->id > 0x1FFFFFFFu || f->mask > 0x1FFFFFFFu) {
                return HAL_EINVAL;
            }
            if (tmp.n_ext >= FDCAN_EXT_FILTERS) {
                return HAL_ENOSPC;
            }
            tmp.ext[tmp.n_ext][0] = EFEC_FIFO0 | f->id;
            tmp.ext[tmp.n_ext][1] = EFT_CLASSIC | f->mask;
            tmp.n_ext++;
        } else {
            if (f->id > 0x7FFu || f->mask > 0x7FFu) {
                return HAL_EINVAL;
            }
            if (tmp.n_std >= FDCAN_STD_FILTERS) {
                return HAL_ENOSPC;
            }
            tmp.std[tmp.n_std] = SFT_CLASSIC | SFEC_FIFO0 | (f->id << 16) | f->mask;
            tmp.n_std++;
        }
    }
    /* Remote frames are never part of the protocol: always rejected. With no filter at all,
     * non-matching frames of both kinds are accepted into FIFO 0 (ANFS = ANFE = 0). */
    tmp.rxgfc = RXGFC_RRFS | RXGFC_RRFE | ((uint32_t)tmp.n_ext << RXGFC_LSE_SHIFT) |
                ((uint32_t)tmp.n_std << RXGFC_LSS_SHIFT);
    if (n > 0u) {
        tmp.rxgfc |= RXGFC_ANFS_REJ | RXGFC_ANFE_REJ;
    }
    *img = tmp;
    return HAL_OK;
}

uint32_t fdcan_backoff_ms(uint32_t bus_offs_in_a_row)
{
    if (bus_offs_in_a_row == 0u) {
        return 0u;
    }
    uint32_t ms = 10u;
    for (uint32_t i = 1u; i < bus_offs_in_a_row && ms < 1000u; i++) {
        ms *= 2u;
    }
    return ms < 1000u ? ms : 1000u;
}

/* Element header fields (RM0440 44.3.3). */
#define E0_XTD       (1u << 30)
#define E0_RTR       (1u << 29)
#define E0_STD_SHIFT 18u
#define E1_DLC_SHIFT 16u

int fdcan_tx_element(const proto_frame_t *frame, uint32_t words[FDCAN_ELEMENT_WORDS])
{
    bool ext = (frame->flags & PROTO_FRAME_EXT) != 0u;
    if (frame->len > PROTO_FRAME_MAX_LEN || (!ext && frame->id > 0x7FFu) ||
        frame->id > 0x1FFFFFFFu || (frame->flags & PROTO_FRAME_ERR) != 0u) {
        return HAL_EINVAL;
    }
    uint32_t w0 = ext ? (E0_XTD | frame->id) : (frame->id << E0_STD_SHIFT);
    if ((frame->flags & PROTO_FRAME_RTR) != 0u) {
        w0 |= E0_RTR;
    }
    uint32_t d[2] = {0u, 0u};
    for (uint32_t i = 0; i < frame->len; i++) {
        d[i / 4u] |= (uint32_t)frame->data[i] << (8u * (i % 4u)); /* byte 0 in bits 7:0 */
    }
    words[0] = w0;
    words[1] = (uint32_t)frame->len << E1_DLC_SHIFT;
    words[2] = d[0];
    words[3] = d[1];
    return HAL_OK;
}

void fdcan_rx_element(const uint32_t words[FDCAN_ELEMENT_WORDS], proto_frame_t *frame)
{
    memset(frame, 0, sizeof *frame);
    uint32_t w0 = words[0];
    if ((w0 & E0_XTD) != 0u) {
        frame->id = w0 & 0x1FFFFFFFu;
        frame->flags |= PROTO_FRAME_EXT;
    } else {
        frame->id = (w0 >> E0_STD_SHIFT) & 0x7FFu;
    }
    uint32_t dlc = (words[1] >> E1_DLC_SHIFT) & 0xFu;
    frame->len = (uint8_t)(dlc > 8u ? 8u : dlc);
    if ((w0 & E0_RTR) != 0u) {
        frame->flags |= PROTO_FRAME_RTR;
        return;
    }
    for (uint32_t i = 0; i < frame->len; i++) {
        frame->data[i] = (uint8_t)(words[2u + i / 4u] >> (8u * (i % 4u)));
    }
}

uint64_t fdcan_rx_time_us(uint64_t now_us, uint16_t tscv, uint16_t rx_ts, uint32_t bitrate,
                          const proto_frame_t *frame)
{
    if (bitrate == 0u) {
        return now_us;
    }
    uint32_t since_sof = (uint16_t)(tscv - rx_ts); /* bit times, modulo the counter */
    /* SOF to the end of EOF without stuffing: 44 bits + data (11-bit id), 64 + data (29-bit). */
    uint32_t len = frame->len > 8u ? 8u : frame->len;
    uint32_t frame_bits = ((frame->flags & PROTO_FRAME_EXT) != 0u ? 64u : 44u) +
                          ((frame->flags & PROTO_FRAME_RTR) != 0u ? 0u : 8u * len);
    if (frame_bits >= since_sof) {
        return now_us;
    }
    uint64_t ago_us = ((uint64_t)(since_sof - frame_bits) * 1000000u) / bitrate;
    return ago_us < now_us ? now_us - ago_us : 0u;
}
