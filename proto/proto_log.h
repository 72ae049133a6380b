/* candump log lines (the format of `candump -l` / `candump -L`, read by canplayer and log2asc):
 *
 *   (<sec>.<usec or nsec>) <iface> <id>#<data> [R|T]
 *
 * <id> is 3 hex digits (11-bit) or 8 hex digits (29-bit; with CAN_ERR_FLAG 0x20000000 set it
 * is an error frame whose low bits are the error class). <data> is one of
 *   {hex bytes}           classic, 0..8 bytes, optional '_' + hex digit 9..F (len8_dlc)
 *   R{len}                remote request, length 0..8 optional, optional '_' + 9..F
 *   #<flags>{hex bytes}   CAN FD: one hex flags nibble (BRS 1, ESI 2, FDF 4), 0..64 bytes
 *                         (lengths 0..8, 12, 16, 20, 24, 32, 48, 64)
 * Hex bytes may be separated by '.'. The optional trailing " R" / " T" marks a received or
 * transmitted frame. Blank lines and DROPCOUNT lines ("... DROPCOUNT: ...") carry no frame.
 *
 * Freestanding: parsing and formatting work on caller buffers; no heap, no stdio. */
#ifndef PROTO_LOG_H
#define PROTO_LOG_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "proto_frame.h"

#define PROTO_LOG_MAX_DATA 64u  /* CAN FD */
#define PROTO_LOG_IFNAME   16u  /* IFNAMSIZ, terminating NUL included */
#define PROTO_LOG_LINE_MAX 512u /* longest valid line is about 330 characters */

/* proto_log_frame_t.flags */
#define PROTO_LOG_EXT 0x01u /* 29-bit id (8 digits) */
#define PROTO_LOG_RTR 0x02u /* remote request */
#define PROTO_LOG_ERR 0x04u /* error frame: id = error class (CAN_ERR_FLAG removed) */
#define PROTO_LOG_FD  0x08u /* CAN FD frame ("##") */

#define PROTO_LOG_CAN_ERR_FLAG 0x20000000u
#define PROTO_LOG_CAN_EFF_MASK 0x1FFFFFFFu

/* CAN FD flags nibble (linux/can.h) */
#define PROTO_LOG_FD_BRS 0x1u
#define PROTO_LOG_FD_ESI 0x2u
#define PROTO_LOG_FD_FDF 0x4u

typedef struct proto_log_frame {
    uint64_t ts_sec;                  /* seconds */
    uint32_t ts_nsec;                 /* nanoseconds, < 1e9 */
    uint8_t ts_digits;                /* 6 or 9 decimals as written (the writer keeps it) */
    char iface[PROTO_LOG_IFNAME];     /* NUL terminated, 1..15 characters */
    uint32_t id;                      /* without flag bits */
    uint8_t flags;                    /* PROTO_LOG_* */
    uint8_t fd_flags;                 /* FD only: the flags nibble */
    uint8_t len;                      /* data bytes; for RTR the requested length */
    uint8_t len8_dlc;                 /* classic frames of 8 bytes: DLC 9..15, else 0 */
    char dir;                         /* 'R', 'T' or 0 when the line has no direction */
    uint8_t data[PROTO_LOG_MAX_DATA]; /* bytes past len are zero */
} proto_log_frame_t;

typedef enum proto_log_status {
    PROTO_LOG_OK = 0,
    PROTO_LOG_SKIP,        /* blank or DROPCOUNT line: no frame, not an error */
    PROTO_LOG_E_TOO_LONG,  /* the line exceeds PROTO_LOG_LINE_MAX */
    PROTO_LOG_E_CHAR,      /* a NUL or control character in the line */
    PROTO_LOG_E_TS_OPEN,   /* missing '(' */
    PROTO_LOG_E_TS_SEC,    /* seconds missing or not decimal */
    PROTO_LOG_E_TS_RANGE,  /* seconds overflow */
    PROTO_LOG_E_TS_DOT,    /* missing '.' in the timestamp */
    PROTO_LOG_E_TS_FRAC,   /* not 6 or 9 decimals */
    PROTO_LOG_E_TS_CLOSE,  /* missing ')' */
    PROTO_LOG_E_SPACE,     /* missing single space between fields */
    PROTO_LOG_E_IFACE,     /* interface name empty, too long or with a bad character */
    PROTO_LOG_E_ID_HEX,    /* a non-hex character in the id */
    PROTO_LOG_E_ID_DIGITS, /* id not 3 or 8 hex digits */
    PROTO_LOG_E_ID_RANGE,  /* 11-bit id above 0x7FF, or 8-digit id with flag bits 0xC0000000 */
    PROTO_LOG_E_HASH,      /* missing '#' after the id */
    PROTO_LOG_E_DATA_HEX,  /* a non-hex character in the data */
    PROTO_LOG_E_ODD,       /* half a byte (odd number of hex digits) */
    PROTO_LOG_E_DOT,       /* misplaced '.' separator */
    PROTO_LOG_E_TOO_MANY,  /* more than 8 (classic) or 64 (FD) bytes */
    PROTO_LOG_E_FD_LEN,    /* FD length not one of 0..8, 12, 16, 20, 24, 32, 48, 64 */
    PROTO_LOG_E_FD_FLAGS,  /* FD flags nibble missing or not hex */
    PROTO_LOG_E_FD_ERR,    /* an error frame written as FD */
    PROTO_LOG_E_RTR_LEN,   /* RTR length not 0..8 */
    PROTO_LOG_E_DLC,       /* '_' dlc not 9..F, or not after exactly 8 bytes */
    PROTO_LOG_E_TRAILING,  /* junk after the frame (only " R" or " T" may follow) */
    PROTO_LOG_E_NO_NEWLINE /* reader: the last line has no newline (a cut-off log) */
} proto_log_status_t;

/* A sentence naming what is wrong ("odd number of hex digits in the data"); never NULL. */
const char *proto_log_status_text(proto_log_status_t st);

/* Parses one line (without its newline; one trailing '\r' of a CRLF line end is dropped, a
 * '\r' anywhere else is refused as a control character).
 * OK: *out holds the frame. SKIP: blank or DROPCOUNT. Otherwise an error, *col the 1-based
 * column of the offending character, and *out untouched. len may exceed PROTO_LOG_LINE_MAX:
 * the line is then refused with E_TOO_LONG (column PROTO_LOG_LINE_MAX + 1) without reading it. */
proto_log_status_t proto_log_parse(const char *line, size_t len, proto_log_frame_t *out,
                                   size_t *col);

/* The streaming reader's fast path: parses the line that starts at buf (avail bytes readable,
 * the line ends with '\n'). true: *out holds its frame, *line_len its length without '\n'.
 * false for anything else (no newline within reach, a bad, blank or DROPCOUNT line, or a form
 * it leaves to the exact parser): *out is then scratch, and the caller finds the line's end and
 * calls proto_log_parse for the exact answer. A true answer is always proto_log_parse's frame,
 * bit for bit. Parsing in place, without a copy, is the point of it. */
bool proto_log_parse_fast(const char *buf, size_t avail, proto_log_frame_t *out, size_t *line_len);

/* The bytes from a line's start proto_log_parse_fast wants readable to take its wide path;
 * with fewer it runs the exact parser in place (same answers, slower). */
#define PROTO_LOG_FAST_WINDOW 256u

/* Formats f as one line with '\n' into buf (NUL terminated). Returns the length without the
 * NUL, or 0 when buf is too small or f is invalid (length, id range, FD flags, iface). */
size_t proto_log_format(const proto_log_frame_t *f, char *buf, size_t size);

/* Classic frame <-> log frame. to_log: timestamp, iface and direction from the arguments.
 * from_log: false for FD frames (they do not fit a classic frame); len8_dlc is dropped. */
void proto_log_from_frame(const proto_frame_t *f, uint64_t ts_sec, uint32_t ts_nsec,
                          const char *iface, proto_log_frame_t *out);
bool proto_log_to_frame(const proto_log_frame_t *l, proto_frame_t *out);

#endif
