/* The classic CAN frame as the node core, the HAL and the message table see it. */
#ifndef PROTO_FRAME_H
#define PROTO_FRAME_H

#include <stdint.h>

#define PROTO_FRAME_MAX_LEN 8u /* classic CAN; the protocol never needs CAN FD */

/* proto_frame_t.flags */
#define PROTO_FRAME_EXT 0x01u /* 29-bit identifier (never sent by the node; counted as foreign) */
#define PROTO_FRAME_RTR 0x02u /* remote request (never used by the protocol) */
#define PROTO_FRAME_ERR 0x04u /* error frame reported by a controller (id holds the class) */

typedef struct proto_frame {
    uint32_t id;                       /* 11-bit id, or 29-bit with PROTO_FRAME_EXT */
    uint8_t len;                       /* 0..8 data bytes */
    uint8_t flags;                     /* PROTO_FRAME_* */
    uint8_t data[PROTO_FRAME_MAX_LEN]; /* bytes past len are zero */
} proto_frame_t;

#endif
