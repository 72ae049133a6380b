/* The candump reader's fast path, internal to legproto: proto_log.c offers it as
 * proto_log_parse_fast, and the streaming reader (proto_log_io.c) inlines it into its loop,
 * which saves a call per line. Not a public interface. */
#ifndef PROTO_LOG_FAST_H
#define PROTO_LOG_FAST_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "proto_log.h"

/* A bit test rather than a chain of compares: the fast path decides it without a branch. */
static inline bool fd_len_ok(size_t n)
{
    const uint64_t below_64 = 0x1FFu | 1ull << 12 | 1ull << 16 | 1ull << 20 | 1ull << 24 |
                              1ull << 32 | 1ull << 48; /* 0..8, 12, 16, 20, 24, 32, 48 */
    return ((n < 64u) & (unsigned)((below_64 >> (n & 63u)) & 1u)) | (n == 64u);
}

/* Eight bytes as a little-endian word: the first character is the lowest byte. */
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
#define LOG_SWAR 1
static inline uint64_t load8(const char *p)
{
    uint64_t w;
    memcpy(&w, p, sizeof w);
    return w;
}

/* The value of eight digits: pairs, then quads, then the whole (no lane ever carries). */
static inline uint32_t value8(uint64_t w)
{
    w -= 0x3030303030303030u;
    w = (w * 10u + (w >> 8)) & 0x00FF00FF00FF00FFu;   /* 2-digit lanes in bytes 0, 2, 4, 6 */
    w = (w * 100u + (w >> 16)) & 0x0000FFFF0000FFFFu; /* 4-digit lanes in bits 0 and 32 */
    return (uint32_t)((w & 0xFFFFu) * 10000u + (w >> 32));
}
#else
#define LOG_SWAR 0
#endif

#if LOG_SWAR && defined(__SSE2__) && defined(__x86_64__)
#include <emmintrin.h>
#define LOG_FAST_SSE2 1

/* The value of one hex digit, or 0xFF. */
static inline unsigned hex_value(char c)
{
    unsigned digit = (unsigned)(unsigned char)c - '0';
    unsigned alpha = ((unsigned)(unsigned char)c | 0x20u) - 'a';
    return digit <= 9u ? digit : alpha <= 5u ? alpha + 10u : 0xFFu;
}

/* The fast path reads whole 16-byte blocks past the bytes it decides on; every read stays
 * below PROTO_LOG_FAST_WINDOW bytes from the line start (the longest line it accepts is 191
 * characters, the last block it reads starts at 176). */

static inline __m128i load16(const char *s)
{
    return _mm_loadu_si128((const __m128i *)(const void *)s);
}

/* A bit per byte of the 64 in b that equals c or d (bit k for byte k). */
static inline uint64_t eq_mask64(const __m128i b[4], char c, char d)
{
    __m128i vc = _mm_set1_epi8(c);
    __m128i vd = _mm_set1_epi8(d);
    uint64_t m = 0;
    for (unsigned k = 0; k < 4u; k++) {
        __m128i eq = _mm_or_si128(_mm_cmpeq_epi8(b[k], vc), _mm_cmpeq_epi8(b[k], vd));
        m |= (uint64_t)(unsigned)_mm_movemask_epi8(eq) << (16u * k);
    }
    return m;
}

/* 0xFF in the first n (0..16) of 16 lanes, 0 in the others: one load rather than a broadcast
 * and a compare. */
static const uint8_t log_first_lanes[32] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF,
                                            0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
static inline __m128i first_lanes(size_t n)
{
    return _mm_loadu_si128((const __m128i *)(const void *)(log_first_lanes + 16u - n));
}

/* A bit per byte of x that is in lo..lo+span, as unsigned bytes: x - lo, wrapping, is at most
 * span exactly then, which an unsigned minimum tells (SSE2 has no unsigned compare). *off is
 * x - lo. */
static inline __m128i in_range(__m128i x, char lo, char span, __m128i *off)
{
    *off = _mm_sub_epi8(x, _mm_set1_epi8(lo));
    return _mm_cmpeq_epi8(_mm_min_epu8(*off, _mm_set1_epi8(span)), *off);
}

/* A bit per hex digit among the sixteen characters at s, and in *nib their nibble values
 * (meaningless where the character is not hex). A digit's value is c - '0' and a letter's
 * (c | 0x20) - 'a' + 10; the other one wraps far above 15, so their minimum is the value. */
static inline unsigned hex16(const char *s, __m128i *nib)
{
    __m128i x = load16(s);
    __m128i d, a;
    __m128i digit = in_range(x, '0', 9, &d);
    __m128i alpha = in_range(_mm_or_si128(x, _mm_set1_epi8(0x20)), 'a', 5, &a);
    *nib = _mm_min_epu8(d, _mm_add_epi8(a, _mm_set1_epi8(10)));
    return (unsigned)_mm_movemask_epi8(_mm_or_si128(digit, alpha));
}

/* The hex digits at the start of a hex16 mask: 0..16. */
static inline size_t hex_prefix(unsigned mask)
{
    return (size_t)__builtin_ctz(~mask | 0x10000u);
}

/* The first `digits` (0..16, even) hex digits at s as bytes into data[0..7]; the bytes past
 * them are written as zeros. false when one of them is not a hex digit. */
static inline bool hex_bytes16(const char *s, uint8_t *data, size_t digits)
{
    __m128i nib;
    if (hex_prefix(hex16(s, &nib)) < digits) {
        return false;
    }
    nib = _mm_and_si128(nib, first_lanes(digits));
    /* (first << 4) | second in each 16-bit lane, then the lanes narrowed to bytes */
    __m128i pairs = _mm_or_si128(_mm_slli_epi16(_mm_and_si128(nib, _mm_set1_epi16(0xFF)), 4),
                                 _mm_srli_epi16(nib, 8));
    _mm_storel_epi64((__m128i *)(void *)data, _mm_packus_epi16(pairs, pairs));
    return true;
}

/* Eight nibbles (the first in byte 0) to the four bytes they spell, the first in bits 0..7. */
static inline uint32_t nibbles_to_bytes(uint64_t v)
{
    v = ((v << 4) | (v >> 8)) & 0x00FF00FF00FF00FFu;
    v = (v | (v >> 8)) & 0x0000FFFF0000FFFFu;
    return (uint32_t)(v | (v >> 16));
}

/* The value of n (8..16) decimal digits at s, known to be digits: eight at once, then the
 * rest one by one (a log's seconds keep their length, so the loop is well predicted). */
static inline uint64_t decimal_8_16(const char *s, size_t n)
{
    uint64_t v = value8(load8(s));
    for (size_t k = 8u; k < n; k++) {
        v = v * 10u + (uint64_t)(s[k] - '0');
    }
    return v;
}

/* The fast path on the line at s, with PROTO_LOG_FAST_WINDOW bytes readable from s: true and
 * *f, *line_len as proto_log_parse_fast gives them, or false (*f scratch). The field boundaries
 * (the two spaces, the '#', the newline) come from masks over the line's first 64 bytes, so
 * each field is parsed from the line start rather than after the one before it, and the next
 * line's start is known early. The common forms are accepted; anything else (a '.' or '_' in
 * the data, seconds outside 8..16 digits, a bad line) is left to the exact path. */
static inline bool log_fast_window(const char *s, proto_log_frame_t *f, size_t *line_len)
{
    /* zeroed with seven stores of a zero register: gcc makes a memset (or a loop of stores)
     * of this size a call */
    _Static_assert(sizeof *f == 112u, "the frame is seven 16-byte blocks");
    __m128i zero = _mm_setzero_si128();
    char *fb = (char *)f;
    _mm_storeu_si128((__m128i *)(void *)fb, zero);
    _mm_storeu_si128((__m128i *)(void *)(fb + 16), zero);
    _mm_storeu_si128((__m128i *)(void *)(fb + 32), zero);
    _mm_storeu_si128((__m128i *)(void *)(fb + 48), zero);
    _mm_storeu_si128((__m128i *)(void *)(fb + 64), zero);
    _mm_storeu_si128((__m128i *)(void *)(fb + 80), zero);
    _mm_storeu_si128((__m128i *)(void *)(fb + 96), zero);
    __m128i b[4] = {load16(s), load16(s + 16), load16(s + 32), load16(s + 48)};
    /* the spaces and '#'s in one mask: the first two must be the spaces, the third the '#'
     * (an interface name with a '#' in it goes to the exact path) */
    uint64_t marks = eq_mask64(b, ' ', '#');
    uint64_t newlines = eq_mask64(b, '\n', '\n');
    size_t end;
    if (newlines != 0u) {
        end = (size_t)__builtin_ctzll(newlines);
    } else {
        /* a long FD line: its end in the next two blocks of 64 */
        __m128i c[4] = {load16(s + 64), load16(s + 80), load16(s + 96), load16(s + 112)};
        __m128i d[4] = {load16(s + 128), load16(s + 144), load16(s + 160), load16(s + 176)};
        uint64_t nl1 = eq_mask64(c, '\n', '\n');
        uint64_t nl2 = eq_mask64(d, '\n', '\n');
        if (nl1 != 0u) {
            end = 64u + (size_t)__builtin_ctzll(nl1);
        } else if (nl2 != 0u) {
            end = 128u + (size_t)__builtin_ctzll(nl2);
        } else {
            return false;
        }
    }
    size_t sp1 = (size_t)__builtin_ctzll(marks | 0x8000000000000000u);
    marks &= marks - 1u;
    size_t sp2 = (size_t)__builtin_ctzll(marks | 0x8000000000000000u);
    marks &= marks - 1u;
    size_t hash = (size_t)__builtin_ctzll(marks | 0x8000000000000000u);
    if ((s[0] != '(') | (s[sp1] != ' ') | (s[sp2] != ' ') | (s[hash] != '#') | (sp2 >= 48u) |
        (hash >= end)) {
        return false;
    }

    /* (seconds.fraction): 8..16 digits of seconds, 6 or 9 decimals */
    if (sp1 == 19u && s[11] == '.' && s[18] == ')') {
        /* candump's own form, 10 digits and 6 decimals: the sixteen digits side by side in one
         * vector, in pairs, then in fours (S1-4, S5-8, S9 S10 F1 F2, F3-6) */
        __m128i sec_part = first_lanes(10);
        __m128i d;
        __m128i is_digit16 = in_range(_mm_or_si128(_mm_and_si128(sec_part, load16(s + 1)),
                                                   _mm_andnot_si128(sec_part, load16(s + 2))),
                                      '0', 9, &d);
        if (_mm_movemask_epi8(is_digit16) != 0xFFFF) {
            return false;
        }
        __m128i pairs = _mm_add_epi16(
            _mm_mullo_epi16(_mm_and_si128(d, _mm_set1_epi16(0xFF)), _mm_set1_epi16(10)),
            _mm_srli_epi16(d, 8));
        __m128i fours = _mm_madd_epi16(pairs, _mm_setr_epi16(100, 1, 100, 1, 100, 1, 100, 1));
        /* and in eights (each four fits 16 bits): S1-8 and S9 S10 F1-6, both below 10^8 */
        __m128i eights = _mm_madd_epi16(_mm_packs_epi32(fours, fours),
                                        _mm_setr_epi16(10000, 1, 10000, 1, 10000, 1, 10000, 1));
        uint64_t both = (uint64_t)_mm_cvtsi128_si64(eights);
        uint32_t high = (uint32_t)both, low = (uint32_t)(both >> 32);
        uint32_t low_sec = low / 1000000u;
        f->ts_sec = (uint64_t)high * 100u + low_sec;
        f->ts_nsec = (low - low_sec * 1000000u) * 1000u;
        f->ts_digits = 6;
    } else {
        __m128i unused;
        uint32_t digits = (uint32_t)_mm_movemask_epi8(in_range(b[0], '0', 9, &unused)) |
                          (uint32_t)_mm_movemask_epi8(in_range(b[1], '0', 9, &unused)) << 16;
        size_t sec_digits = (size_t)__builtin_ctz(~(digits >> 1));
        size_t dot = 1u + sec_digits;
        size_t frac_digits = sp1 - 2u - dot; /* wraps to a huge value when sp1 is too early */
        if (sec_digits < 8u || sec_digits > 16u || s[dot] != '.' || s[sp1 - 1u] != ')' ||
            (frac_digits != 6u && frac_digits != 9u)) {
            return false;
        }
        uint32_t frac_mask = (1u << frac_digits) - 1u;
        if (((digits >> (dot + 1u)) & frac_mask) != frac_mask) {
            return false;
        }
        f->ts_sec = decimal_8_16(s + 1, sec_digits);
        if (frac_digits == 6u) {
            f->ts_nsec = value8((load8(s + dot + 1u) << 16) | 0x3030u) * 1000u;
        } else {
            f->ts_nsec = value8(load8(s + dot + 1u)) * 10u + (uint32_t)(s[dot + 9u] - '0');
        }
        f->ts_digits = (uint8_t)frac_digits;
    }

    /* interface: 1..15 printable characters between the spaces */
    size_t name_len = sp2 - sp1 - 1u;
    if (name_len == 0u || name_len >= PROTO_LOG_IFNAME) {
        return false;
    }
    __m128i name = load16(s + sp1 + 1u);
    __m128i in_name = first_lanes(name_len);
    __m128i unused;
    __m128i printable = in_range(name, ' ', 0x7E - ' ', &unused);
    if (_mm_movemask_epi8(_mm_andnot_si128(printable, in_name)) != 0) {
        return false;
    }
    _mm_storeu_si128((__m128i *)(void *)f->iface, _mm_and_si128(name, in_name));

    /* id: 3 or 8 hex digits up to the '#' */
    size_t id_start = sp2 + 1u;
    size_t id_digits = hash - id_start;
    __m128i nib;
    size_t id_hex = hex_prefix(hex16(s + id_start, &nib));
    /* (nibbles past the id are masked to 0..15: nibbles_to_bytes wants nibbles) */
    nib = _mm_and_si128(nib, _mm_set1_epi8(0x0F));
    uint32_t id = __builtin_bswap32(nibbles_to_bytes((uint64_t)_mm_cvtsi128_si64(nib)));
    size_t id_shift = 4u * (8u - (id_digits < 8u ? id_digits : 8u)); /* 32 for no digits */
    id = (uint32_t)((uint64_t)id >> id_shift);
    /* From here on the forms are told apart with flags rather than branches: a mixed log's
     * lines alternate between them at random, which branches would mispredict. */
    bool ext = id_digits == 8u;
    bool ok = id_hex == id_digits;
    ok &= ((id_digits == 3u) & (id <= 0x7FFu)) | (ext & ((id & 0xC0000000u) == 0u));
    uint32_t err = (uint32_t)ext & (id >> 29);         /* CAN_ERR_FLAG: an error frame */
    f->flags = (uint8_t)((uint32_t)ext << (2u * err)); /* PROTO_LOG_EXT or PROTO_LOG_ERR */
    f->id = id & ~(err << 29);

    /* the line end: "\n" or "\r\n", after an optional " R" / " T" */
    size_t stop = end - (s[end - 1u] == '\r');
    char dir = s[stop - 1u];
    bool has_dir = (s[stop - 2u] == ' ') & ((dir == 'R') | (dir == 'T'));
    f->dir = (char)(dir & -(int)has_dir);
    stop -= (size_t)has_dir * 2u;

    if (!ok) {
        return false;
    }

    /* payload after the '#', up to stop */
    size_t p = hash + 1u;
    size_t n = stop - p; /* wraps to a huge value when stop is short: refused below */
    char c = s[p];
    if (c == '#') {
        unsigned fl = hex_value(s[p + 1u]);
        n -= 2u;
        p += 2u;
        if (err != 0u || stop < p || fl > 0xFu || (n & 1u) != 0u || !fd_len_ok(n / 2u)) {
            return false;
        }
        f->flags |= PROTO_LOG_FD;
        f->fd_flags = (uint8_t)fl;
        for (size_t k = 0; k < n; k += 16u) {
            if (!hex_bytes16(s + p + k, f->data + k / 2u, n - k < 16u ? n - k : 16u)) {
                return false;
            }
        }
        f->len = (uint8_t)(n / 2u);
    } else if ((c | 0x20) == 'r') {
        f->flags |= PROTO_LOG_RTR;
        unsigned rtr_len = (unsigned)(unsigned char)(s[p + 1u] - '0');
        if (n == 2u && rtr_len <= 8u) {
            f->len = (uint8_t)rtr_len;
        } else if (n != 1u) {
            return false;
        }
    } else {
        if (n > 16u || (n & 1u) != 0u || !hex_bytes16(s + p, f->data, n)) {
            return false;
        }
        f->len = (uint8_t)(n / 2u);
    }
    *line_len = end;
    return true;
}
#else
#define LOG_FAST_SSE2 0
#endif

#endif
