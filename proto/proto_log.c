/* candump log line parser and formatter. Freestanding: buffers in, buffers out. One pass over
 * the line, no backtracking; every refusal names the column it stopped at. */
#include <string.h>

#include "proto_log.h"
#include "proto_log_fast.h"

const char *proto_log_status_text(proto_log_status_t st)
{
    switch (st) {
    case PROTO_LOG_OK:
        return "ok";
    case PROTO_LOG_SKIP:
        return "no frame on this line";
    case PROTO_LOG_E_TOO_LONG:
        return "line too long";
    case PROTO_LOG_E_CHAR:
        return "control or non-ASCII character";
    case PROTO_LOG_E_TS_OPEN:
        return "expected '(' opening the timestamp";
    case PROTO_LOG_E_TS_SEC:
        return "expected decimal seconds in the timestamp";
    case PROTO_LOG_E_TS_RANGE:
        return "timestamp seconds overflow";
    case PROTO_LOG_E_TS_DOT:
        return "expected '.' in the timestamp";
    case PROTO_LOG_E_TS_FRAC:
        return "timestamp needs 6 or 9 decimals";
    case PROTO_LOG_E_TS_CLOSE:
        return "expected ')' closing the timestamp";
    case PROTO_LOG_E_SPACE:
        return "expected one space";
    case PROTO_LOG_E_IFACE:
        return "bad interface name (1 to 15 printable characters)";
    case PROTO_LOG_E_ID_HEX:
        return "non-hex character in the CAN id";
    case PROTO_LOG_E_ID_DIGITS:
        return "CAN id needs 3 or 8 hex digits";
    case PROTO_LOG_E_ID_RANGE:
        return "CAN id out of range";
    case PROTO_LOG_E_HASH:
        return "expected '#' after the CAN id";
    case PROTO_LOG_E_DATA_HEX:
        return "non-hex character in the data";
    case PROTO_LOG_E_ODD:
        return "odd number of hex digits in the data";
    case PROTO_LOG_E_DOT:
        return "'.' only between two data bytes";
    case PROTO_LOG_E_TOO_MANY:
        return "too many data bytes";
    case PROTO_LOG_E_FD_LEN:
        return "CAN FD data length not 0-8, 12, 16, 20, 24, 32, 48 or 64";
    case PROTO_LOG_E_FD_FLAGS:
        return "expected a hex flags nibble after '##'";
    case PROTO_LOG_E_FD_ERR:
        return "error frame written as CAN FD";
    case PROTO_LOG_E_RTR_LEN:
        return "remote frame length not 0-8";
    case PROTO_LOG_E_DLC:
        return "'_' DLC must be 9-F after exactly 8 data bytes";
    case PROTO_LOG_E_TRAILING:
        return "unexpected text after the frame (only \" R\" or \" T\")";
    case PROTO_LOG_E_NO_NEWLINE:
        return "last line has no newline (log cut off)";
    }
    return "unknown error";
}

/* hex digit value + 1, 0 for anything else: one load per character on the hot path */
static const uint8_t hex_plus1[256] = {
    ['0'] = 1,  ['1'] = 2,  ['2'] = 3,  ['3'] = 4,  ['4'] = 5,  ['5'] = 6,  ['6'] = 7,  ['7'] = 8,
    ['8'] = 9,  ['9'] = 10, ['A'] = 11, ['B'] = 12, ['C'] = 13, ['D'] = 14, ['E'] = 15, ['F'] = 16,
    ['a'] = 11, ['b'] = 12, ['c'] = 13, ['d'] = 14, ['e'] = 15, ['f'] = 16,
};

/* hex digit value, or 0xFF */
static uint8_t hexval(char c)
{
    return (uint8_t)(hex_plus1[(unsigned char)c] - 1u);
}

static bool is_ctrl(char c)
{
    unsigned char u = (unsigned char)c;
    return u < 0x20u || u >= 0x7Fu;
}

/* Eight ASCII digits at once (SWAR, load8 and value8 in proto_log_fast.h), for the timestamps
 * every line starts with. */
#if LOG_SWAR
/* true when all eight bytes are '0'..'9': high nibble 3, and low nibble + 6 stays below 16 */
static bool all_digits8(uint64_t w)
{
    const uint64_t hi = 0xF0F0F0F0F0F0F0F0u;
    const uint64_t three = 0x3030303030303030u;
    return (w & hi) == three && ((w + 0x0606060606060606u) & hi) == three;
}

/* One flag bit (0x80) per byte of w that is zero. Exact for the lowest such byte; above it
 * a borrow may flag more, which only the first one matters for. */
static uint64_t zero_bytes(uint64_t w)
{
    return (w - 0x0101010101010101u) & ~w & 0x8080808080808080u;
}

/* Length of an interface name that ends within these eight bytes (1..7 printable characters
 * before a space), or 0 when that is not the case and the byte loop must decide. */
static size_t name_len8(uint64_t w)
{
    uint64_t sp = zero_bytes(w ^ 0x2020202020202020u);
    if (sp == 0u) {
        return 0;
    }
    size_t len = (size_t)__builtin_ctzll(sp) / 8u;
    if (len == 0u) {
        return 0;
    }
    uint64_t keep = ~(uint64_t)0 >> (64u - 8u * len);
    /* below 0x21, 0x7F, or 0x80 and above: not a name character */
    uint64_t low = (w - 0x2121212121212121u) & ~w & 0x8080808080808080u;
    uint64_t del = zero_bytes(w ^ 0x7F7F7F7F7F7F7F7Fu);
    uint64_t high = w & 0x8080808080808080u;
    return ((low | del | high) & keep) == 0u ? len : 0u;
}
#endif

static bool is_digit(char c)
{
    return (unsigned char)(c - '0') <= 9u;
}

/* Parses hex bytes with optional '.' separators from s[*i] up to end or a space / '_'. */
static proto_log_status_t parse_data(const char *s, size_t n, size_t *i, uint8_t *data, size_t max,
                                     size_t *count)
{
    size_t k = 0;
    size_t p = *i;
    /* fast path: plain hex pairs */
    while (p + 1u < n && k < max) {
        uint8_t hi = hexval(s[p]);
        uint8_t lo = hexval(s[p + 1u]);
        if ((hi | lo) > 0xFu) {
            break;
        }
        data[k++] = (uint8_t)((hi << 4) | lo);
        p += 2u;
    }
    while (p < n && s[p] != ' ' && s[p] != '_' && s[p] != '\n') {
        if (s[p] == '.') {
            /* a separator must sit between two bytes */
            if (k == 0u || p + 1u >= n || hexval(s[p + 1u]) == 0xFFu) {
                *i = p;
                return PROTO_LOG_E_DOT;
            }
            p++;
        }
        uint8_t hi = hexval(s[p]);
        if (hi == 0xFFu) {
            *i = p;
            return PROTO_LOG_E_DATA_HEX;
        }
        if (p + 1u >= n || s[p + 1u] == ' ' || s[p + 1u] == '.' || s[p + 1u] == '_' ||
            s[p + 1u] == '\n') {
            *i = p + 1u;
            return PROTO_LOG_E_ODD;
        }
        uint8_t lo = hexval(s[p + 1u]);
        if (lo == 0xFFu) {
            *i = p + 1u;
            return PROTO_LOG_E_DATA_HEX;
        }
        if (k >= max) {
            *i = p;
            return PROTO_LOG_E_TOO_MANY;
        }
        data[k++] = (uint8_t)((hi << 4) | lo);
        p += 2u;
    }
    *i = p;
    *count = k;
    return PROTO_LOG_OK;
}

static bool starts_with(const char *s, size_t n, const char *word)
{
    size_t w = strlen(word);
    return n >= w && memcmp(s, word, w) == 0;
}

/* Parses after the id's '#' (at s[i]) into f; *i is left at the failing column on error. */
static proto_log_status_t parse_payload(const char *s, size_t n, size_t *i, proto_log_frame_t *f)
{
    size_t p = *i;
    proto_log_status_t st;
    size_t count = 0;
    if (p < n && s[p] == '#') {
        p++;
        if ((f->flags & PROTO_LOG_ERR) != 0u) {
            *i = p - 2u;
            return PROTO_LOG_E_FD_ERR;
        }
        uint8_t fl = p < n ? hexval(s[p]) : 0xFFu;
        if (fl == 0xFFu) {
            *i = p;
            return PROTO_LOG_E_FD_FLAGS;
        }
        f->flags |= PROTO_LOG_FD;
        f->fd_flags = fl;
        p++;
        size_t start = p;
        st = parse_data(s, n, &p, f->data, PROTO_LOG_MAX_DATA, &count);
        if (st == PROTO_LOG_OK && p < n && s[p] == '_') {
            st = PROTO_LOG_E_DLC;
        }
        if (st == PROTO_LOG_OK && !fd_len_ok(count)) {
            p = start;
            st = PROTO_LOG_E_FD_LEN;
        }
        f->len = (uint8_t)count;
    } else if (p < n && (s[p] == 'R' || s[p] == 'r')) {
        p++;
        f->flags |= PROTO_LOG_RTR;
        f->len = 0;
        st = PROTO_LOG_OK;
        if (p < n && s[p] != ' ' && s[p] != '_' && s[p] != '\n') {
            if (s[p] < '0' || s[p] > '8') {
                *i = p;
                return PROTO_LOG_E_RTR_LEN;
            }
            f->len = (uint8_t)(s[p] - '0');
            p++;
        }
    } else {
        st = parse_data(s, n, &p, f->data, 8u, &count);
        f->len = (uint8_t)count;
    }
    if (st != PROTO_LOG_OK) {
        *i = p;
        return st;
    }
    if (p < n && s[p] == '_') {
        uint8_t d = p + 1u < n ? hexval(s[p + 1u]) : 0xFFu;
        if ((f->flags & PROTO_LOG_FD) != 0u || f->len != 8u || d < 9u || d > 15u) {
            *i = p;
            return PROTO_LOG_E_DLC;
        }
        f->len8_dlc = d;
        p += 2u;
    }
    *i = p;
    return PROTO_LOG_OK;
}

/* The grammar proper, on a line that is neither blank nor a DROPCOUNT line. The line ends at
 * n or at a '\n', whichever comes first; *end is where it ended. */
static proto_log_status_t parse_line(const char *s, size_t n, proto_log_frame_t *out, size_t *col,
                                     size_t *end)
{
    proto_log_frame_t *fp = out; /* scratch: the callers decide what a failure leaves */
    memset(fp, 0, sizeof *fp);   /* padding too: frames compare with memcmp */
    size_t i = 0;
    proto_log_status_t st = PROTO_LOG_OK;

    /* (seconds.fraction) */
    if (s[i] != '(') {
        *col = i + 1u;
        return PROTO_LOG_E_TS_OPEN;
    }
    i++;
    size_t start = i;
    uint64_t sec = 0;
#if LOG_SWAR
    if (i + 8u <= n && all_digits8(load8(s + i))) {
        sec = value8(load8(s + i));
        i += 8u;
    }
#endif
    while (i < n && is_digit(s[i])) {
        uint64_t d = (uint64_t)(s[i] - '0');
        /* 19 digits always fit in 64 bits; only a 20th can overflow */
        if (i - start >= 19u && sec > (UINT64_MAX - d) / 10u) {
            *col = i + 1u;
            return PROTO_LOG_E_TS_RANGE;
        }
        sec = sec * 10u + d;
        i++;
    }
    if (i == start) {
        *col = i + 1u;
        return PROTO_LOG_E_TS_SEC;
    }
    if (i >= n || s[i] != '.') {
        *col = i + 1u;
        return PROTO_LOG_E_TS_DOT;
    }
    i++;
    start = i;
    uint32_t frac = 0;
#if LOG_SWAR
    /* the usual 6 decimals: shifted up two bytes under two '0's they read as 8 digits */
    if (i + 8u <= n && s[i + 6u] == ')') {
        uint64_t w = (load8(s + i) << 16) | 0x3030u;
        if (all_digits8(w)) {
            frac = value8(w);
            i += 6u;
        }
    }
#endif
    while (i < n && is_digit(s[i]) && i - start < 9u) {
        frac = frac * 10u + (uint32_t)(s[i] - '0');
        i++;
    }
    size_t digits = i - start;
    if ((digits != 6u && digits != 9u) || (i < n && is_digit(s[i]))) {
        *col = (i < n && is_digit(s[i])) ? i + 1u : start + 1u;
        return PROTO_LOG_E_TS_FRAC;
    }
    if (i >= n || s[i] != ')') {
        *col = i + 1u;
        return PROTO_LOG_E_TS_CLOSE;
    }
    i++;
    fp->ts_sec = sec;
    fp->ts_digits = (uint8_t)digits;
    fp->ts_nsec = digits == 6u ? frac * 1000u : frac;

    /* interface */
    if (i >= n || s[i] != ' ') {
        *col = i + 1u;
        return PROTO_LOG_E_SPACE;
    }
    i++;
    start = i;
#if LOG_SWAR
    if (i + 8u <= n) {
        size_t len = name_len8(load8(s + i));
        i += len; /* a short printable name and its space found at once, or 0: the loop */
    }
#endif
    while (i < n && s[i] != ' ') {
        if (i - start >= PROTO_LOG_IFNAME - 1u || is_ctrl(s[i])) {
            *col = i + 1u;
            return PROTO_LOG_E_IFACE;
        }
        i++;
    }
    if (i == start) {
        *col = i + 1u;
        return PROTO_LOG_E_IFACE;
    }
    memcpy(fp->iface, s + start, i - start);
    if (i >= n) {
        *col = i + 1u;
        return PROTO_LOG_E_SPACE;
    }
    i++;

    /* id */
    start = i;
    uint32_t id = 0;
    while (i < n && s[i] != '#') {
        uint8_t h = hexval(s[i]);
        if (h == 0xFFu) {
            *col = i + 1u;
            return i - start >= 1u && s[i] == ' ' ? PROTO_LOG_E_HASH : PROTO_LOG_E_ID_HEX;
        }
        if (i - start >= 8u) {
            *col = i + 1u;
            return PROTO_LOG_E_ID_DIGITS;
        }
        id = (id << 4) | h;
        i++;
    }
    size_t id_digits = i - start;
    if (i >= n) {
        *col = i + 1u;
        return id_digits == 0u ? PROTO_LOG_E_ID_DIGITS : PROTO_LOG_E_HASH;
    }
    if (id_digits == 3u) {
        if (id > 0x7FFu) {
            *col = start + 1u;
            return PROTO_LOG_E_ID_RANGE;
        }
    } else if (id_digits == 8u) {
        if ((id & 0xC0000000u) != 0u) {
            *col = start + 1u;
            return PROTO_LOG_E_ID_RANGE;
        }
        if ((id & PROTO_LOG_CAN_ERR_FLAG) != 0u) {
            fp->flags |= PROTO_LOG_ERR;
            id &= PROTO_LOG_CAN_EFF_MASK;
        } else {
            fp->flags |= PROTO_LOG_EXT;
        }
    } else {
        *col = start + 1u;
        return PROTO_LOG_E_ID_DIGITS;
    }
    fp->id = id;
    i++; /* '#' */

    st = parse_payload(s, n, &i, fp);
    if (st != PROTO_LOG_OK) {
        *col = i + 1u;
        return st;
    }

    /* optional direction */
    if (i < n && s[i] != '\n') {
        if (i + 2u <= n && s[i] == ' ' && (s[i + 1u] == 'R' || s[i + 1u] == 'T') &&
            (i + 2u == n || s[i + 2u] == '\n')) {
            fp->dir = s[i + 1u];
            i += 2u;
        } else {
            /* " R" or " T" followed by a control byte (a stray '\r'): point at that byte */
            bool dir_then_ctrl = i + 2u < n && s[i] == ' ' &&
                                 (s[i + 1u] == 'R' || s[i + 1u] == 'T') && is_ctrl(s[i + 2u]);
            *col = (dir_then_ctrl ? i + 2u : i) + 1u;
            return PROTO_LOG_E_TRAILING;
        }
    }
    *end = i;
    return PROTO_LOG_OK;
}

proto_log_status_t proto_log_parse(const char *line, size_t len, proto_log_frame_t *out,
                                   size_t *col)
{
    size_t dummy = 0;
    if (col == NULL) {
        col = &dummy;
    }
    *col = 0;
    if (line == NULL || out == NULL) {
        *col = 1;
        return PROTO_LOG_E_CHAR;
    }
    if (len > PROTO_LOG_LINE_MAX) {
        *col = PROTO_LOG_LINE_MAX + 1u;
        return PROTO_LOG_E_TOO_LONG;
    }
    /* A DOS line end (CRLF, as a log saved on Windows has): the '\r' belongs to the line end,
     * as python-can and log2asc read it. A '\r' anywhere else is still a control character. */
    if (len > 0u && line[len - 1u] == '\r') {
        len--;
    }
    if (len == 0u || line[0] == ' ' || line[0] == '\t') {
        size_t k = 0;
        while (k < len && (line[k] == ' ' || line[k] == '\t')) {
            k++;
        }
        if (k == len) {
            return PROTO_LOG_SKIP; /* blank: spaces and tabs only */
        }
    }
    if (line[0] == 'D' && starts_with(line, len, "DROPCOUNT")) {
        return PROTO_LOG_SKIP;
    }
    size_t end = 0;
    proto_log_frame_t f;
    proto_log_status_t st = parse_line(line, len, &f, col, &end);
    if (st == PROTO_LOG_OK && end != len) {
        *col = end + 1u; /* a '\n' inside the line */
        return PROTO_LOG_E_CHAR;
    }
    if (st == PROTO_LOG_OK) {
        *out = f;
    }
    /* where the grammar stopped at a control or non-ASCII byte, say that rather than what
     * the grammar expected there (binary junk, a stray '\r', a tab) */
    if (st != PROTO_LOG_OK && *col >= 1u && *col <= len && is_ctrl(line[*col - 1u])) {
        st = PROTO_LOG_E_CHAR;
    }
    return st;
}

/* The exact path, for a line that may end anywhere within avail bytes. */
static bool parse_fast_exact(const char *buf, size_t avail, proto_log_frame_t *out,
                             size_t *line_len)
{
    size_t n = avail < PROTO_LOG_LINE_MAX + 1u ? avail : PROTO_LOG_LINE_MAX + 1u;
    size_t col = 0;
    size_t end = 0;
    if (parse_line(buf, n, out, &col, &end) != PROTO_LOG_OK || end == n || buf[end] != '\n') {
        return false;
    }
    *line_len = end;
    return true;
}

bool proto_log_parse_fast(const char *buf, size_t avail, proto_log_frame_t *out, size_t *line_len)
{
    if (buf == NULL || out == NULL || line_len == NULL || avail == 0u || buf[0] != '(') {
        return false;
    }
#if LOG_FAST_SSE2
    if (avail >= PROTO_LOG_FAST_WINDOW) {
        return log_fast_window(buf, out, line_len);
    }
#endif
    return parse_fast_exact(buf, avail, out, line_len);
}

/* ---- formatting ---- */

static const char hex_upper[] = "0123456789ABCDEF";

static bool iface_ok(const char *name)
{
    size_t k = 0;
    for (; k < PROTO_LOG_IFNAME && name[k] != '\0'; k++) {
        unsigned char c = (unsigned char)name[k];
        if (c <= 0x20u || c >= 0x7Fu) {
            return false;
        }
    }
    return k >= 1u && k < PROTO_LOG_IFNAME;
}

static bool frame_ok(const proto_log_frame_t *f)
{
    if (f->ts_nsec >= 1000000000u || (f->ts_digits != 6u && f->ts_digits != 9u) ||
        (f->ts_digits == 6u && f->ts_nsec % 1000u != 0u) || !iface_ok(f->iface)) {
        return false;
    }
    if (f->dir != 0 && f->dir != 'R' && f->dir != 'T') {
        return false;
    }
    if ((f->flags & ~(PROTO_LOG_EXT | PROTO_LOG_RTR | PROTO_LOG_ERR | PROTO_LOG_FD)) != 0u) {
        return false;
    }
    bool ext = (f->flags & PROTO_LOG_EXT) != 0u;
    bool err = (f->flags & PROTO_LOG_ERR) != 0u;
    bool fd = (f->flags & PROTO_LOG_FD) != 0u;
    bool rtr = (f->flags & PROTO_LOG_RTR) != 0u;
    if ((ext && err) || (fd && (err || rtr))) {
        return false;
    }
    if (f->id > ((ext || err) ? PROTO_LOG_CAN_EFF_MASK : 0x7FFu)) {
        return false;
    }
    if (fd ? (!fd_len_ok(f->len) || f->fd_flags > 0xFu) : (f->len > 8u || f->fd_flags != 0u)) {
        return false;
    }
    if (f->len8_dlc != 0u && (fd || f->len != 8u || f->len8_dlc < 9u || f->len8_dlc > 15u)) {
        return false;
    }
    return true;
}

/* Writes the decimal digits of v at p; returns the count. */
static size_t put_u64(char *p, uint64_t v)
{
    char tmp[20];
    size_t k = 0;
    do {
        tmp[k++] = (char)('0' + (int)(v % 10u));
        v /= 10u;
    } while (v != 0u && k < sizeof tmp);
    for (size_t j = 0; j < k; j++) {
        p[j] = tmp[k - 1u - j];
    }
    return k;
}

size_t proto_log_format(const proto_log_frame_t *f, char *buf, size_t size)
{
    /* the longest line: 20 + 1 + 9 + 4 + 15 + 1 + 8 + 3 + 128 + 2 + 2 + NUL < 200 */
    char line[256];
    if (f == NULL || buf == NULL || !frame_ok(f)) {
        return 0;
    }
    size_t n = 0;
    line[n++] = '(';
    n += put_u64(line + n, f->ts_sec);
    line[n++] = '.';
    uint32_t frac = f->ts_digits == 6u ? f->ts_nsec / 1000u : f->ts_nsec;
    for (size_t k = f->ts_digits; k > 0u; k--) {
        line[n + k - 1u] = (char)('0' + (int)(frac % 10u));
        frac /= 10u;
    }
    n += f->ts_digits;
    line[n++] = ')';
    line[n++] = ' ';
    size_t il = strlen(f->iface);
    memcpy(line + n, f->iface, il);
    n += il;
    line[n++] = ' ';
    uint32_t id = f->id;
    unsigned digits = 3u;
    if ((f->flags & PROTO_LOG_ERR) != 0u) {
        id |= PROTO_LOG_CAN_ERR_FLAG;
        digits = 8u;
    } else if ((f->flags & PROTO_LOG_EXT) != 0u) {
        digits = 8u;
    }
    for (unsigned k = digits; k > 0u; k--) {
        line[n + k - 1u] = hex_upper[id & 0xFu];
        id >>= 4;
    }
    n += digits;
    line[n++] = '#';
    if ((f->flags & PROTO_LOG_RTR) != 0u) {
        line[n++] = 'R';
        if (f->len != 0u) {
            line[n++] = (char)('0' + f->len);
        }
    } else {
        if ((f->flags & PROTO_LOG_FD) != 0u) {
            line[n++] = '#';
            line[n++] = hex_upper[f->fd_flags & 0xFu];
        }
        for (uint8_t k = 0; k < f->len; k++) {
            line[n++] = hex_upper[f->data[k] >> 4];
            line[n++] = hex_upper[f->data[k] & 0xFu];
        }
    }
    if (f->len8_dlc != 0u) {
        line[n++] = '_';
        line[n++] = hex_upper[f->len8_dlc & 0xFu];
    }
    if (f->dir != 0) {
        line[n++] = ' ';
        line[n++] = f->dir;
    }
    line[n++] = '\n';
    if (n + 1u > size) {
        return 0;
    }
    memcpy(buf, line, n);
    buf[n] = '\0';
    return n;
}

void proto_log_from_frame(const proto_frame_t *f, uint64_t ts_sec, uint32_t ts_nsec,
                          const char *iface, proto_log_frame_t *out)
{
    if (f == NULL || out == NULL) {
        return;
    }
    proto_log_frame_t l;
    memset(&l, 0, sizeof l);
    l.ts_sec = ts_sec;
    l.ts_nsec = ts_nsec;
    l.ts_digits = ts_nsec % 1000u == 0u ? 6u : 9u;
    if (iface != NULL) {
        size_t k = 0;
        while (k < PROTO_LOG_IFNAME - 1u && iface[k] != '\0') {
            l.iface[k] = iface[k];
            k++;
        }
    }
    l.id = f->id;
    if ((f->flags & PROTO_FRAME_EXT) != 0u) {
        l.flags |= PROTO_LOG_EXT;
    }
    if ((f->flags & PROTO_FRAME_RTR) != 0u) {
        l.flags |= PROTO_LOG_RTR;
    }
    if ((f->flags & PROTO_FRAME_ERR) != 0u) {
        l.flags = (uint8_t)((l.flags & ~PROTO_LOG_EXT) | PROTO_LOG_ERR);
    }
    l.len = f->len > 8u ? 8u : f->len;
    if ((l.flags & PROTO_LOG_RTR) == 0u) {
        memcpy(l.data, f->data, l.len);
    }
    *out = l;
}

bool proto_log_to_frame(const proto_log_frame_t *l, proto_frame_t *out)
{
    if (l == NULL || out == NULL || (l->flags & PROTO_LOG_FD) != 0u || l->len > 8u) {
        return false;
    }
    proto_frame_t f;
    memset(&f, 0, sizeof f);
    f.id = l->id;
    f.len = l->len;
    if ((l->flags & PROTO_LOG_EXT) != 0u) {
        f.flags |= PROTO_FRAME_EXT;
    }
    if ((l->flags & PROTO_LOG_RTR) != 0u) {
        f.flags |= PROTO_FRAME_RTR;
    }
    if ((l->flags & PROTO_LOG_ERR) != 0u) {
        f.flags |= PROTO_FRAME_ERR;
    }
    if ((l->flags & PROTO_LOG_RTR) == 0u) {
        memcpy(f.data, l->data, l->len);
    }
    *out = f;
    return true;
}
