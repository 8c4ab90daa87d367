/*
 * Image files for the C API, without OpenImageIO (isf_renderer_write_image): PNG (8 bits a channel,
 * zlib "stored" blocks: no compression, so no zlib either), PFM (floats) and binary PPM/PGM.  Each is
 * written to a temporary file in the target's directory and renamed over it, so that a failure never
 * leaves a half-written file.  And the scaling of the buffers to displayable values, shared with isfc.
 */
#define _POSIX_C_SOURCE 200809L
#include "isf_api_internal.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

void isf_buffer_display(int buffer, size_t n, const float *src, const float *coverage, float *out, int *channels) {
    if (buffer == ISF_BUFFER_SHADE || buffer == ISF_BUFFER_NORMAL) {
        *channels = 3;
        for (size_t p = 0; p < n; p++)
            for (int i = 0; i < 3; i++) {
                float v = src[3 * p + i];
                out[3 * p + i] = buffer == ISF_BUFFER_SHADE ? v : coverage[p] == 0 ? 0.0f : 0.5f + 0.5f * v;
            }
        return;
    }
    *channels = 1;
    if (buffer == ISF_BUFFER_COVERAGE) {
        for (size_t p = 0; p < n; p++) out[p] = src[p];
        return;
    }
    /* depth: near bright (1), far 0.1, background 0; variance: divided by its largest finite value */
    float lo = INFINITY, hi = -INFINITY;
    for (size_t p = 0; p < n; p++)
        if (isfinite(src[p]) && coverage[p] != 0) {
            if (src[p] < lo) lo = src[p];
            if (src[p] > hi) hi = src[p];
        }
    for (size_t p = 0; p < n; p++) {
        out[p] = 0.0f;
        if (!(isfinite(src[p]) && coverage[p] != 0)) continue;
        if (buffer == ISF_BUFFER_DEPTH) out[p] = hi > lo ? 1.0f - 0.9f * (src[p] - lo) / (hi - lo) : 1.0f;
        else out[p] = hi > 0 ? src[p] / hi : 0.0f;
    }
}

static unsigned char to8(float v) {
    if (!(v > 0)) return 0;
    if (v >= 1) return 255;
    return (unsigned char)lroundf(255 * v);
}

static uint32_t crc_table[256];
static void crc_init(void) {
    for (uint32_t n = 0; n < 256; n++) {
        uint32_t c = n;
        for (int k = 0; k < 8; k++) c = c & 1 ? 0xedb88320u ^ (c >> 1) : c >> 1;
        crc_table[n] = c;
    }
}
static uint32_t crc(uint32_t c, const unsigned char *b, size_t n) {
    c ^= 0xffffffffu;
    for (size_t i = 0; i < n; i++) c = crc_table[(c ^ b[i]) & 0xff] ^ (c >> 8);
    return c ^ 0xffffffffu;
}

typedef struct {
    FILE *f;
    int ok;
} out_t;
static void put(out_t *o, const void *b, size_t n) {
    if (o->ok && n && fwrite(b, 1, n, o->f) != n) o->ok = 0;
}
static void be32(unsigned char *p, uint32_t v) {
    p[0] = (unsigned char)(v >> 24), p[1] = (unsigned char)(v >> 16), p[2] = (unsigned char)(v >> 8), p[3] = (unsigned char)v;
}
static void chunk(out_t *o, const char *type, const unsigned char *data, size_t n) {
    unsigned char h[8];
    be32(h, (uint32_t)n);
    memcpy(h + 4, type, 4);
    put(o, h, 8);
    put(o, data, n);
    uint32_t c = crc(crc(0, (const unsigned char *)type, 4), data, n);
    unsigned char t[4];
    be32(t, c);
    put(o, t, 4);
}

/* A PNG of 8-bit gray (channels 1) or RGB (3): the scanlines (filter 0) in zlib stored blocks. */
static int write_png(out_t *o, int w, int h, int channels, const float *data) {
    static int inited = 0;
    if (!inited) crc_init(), inited = 1; /* (idempotent: a race writes the same table) */
    static const unsigned char sig[8] = {137, 80, 78, 71, 13, 10, 26, 10};
    put(o, sig, 8);
    unsigned char ihdr[13];
    be32(ihdr, (uint32_t)w);
    be32(ihdr + 4, (uint32_t)h);
    ihdr[8] = 8, ihdr[9] = channels == 3 ? 2 : 0, ihdr[10] = 0, ihdr[11] = 0, ihdr[12] = 0;
    chunk(o, "IHDR", ihdr, 13);
    size_t row = 1 + (size_t)w * channels, raw = row * (size_t)h;
    size_t blocks = raw / 65535 + 1;
    size_t zlen = 2 + raw + 5 * blocks + 4;
    unsigned char *z = malloc(zlen);
    if (!z) return -1;
    size_t at = 0;
    z[at++] = 0x78, z[at++] = 0x01;
    uint32_t a = 1, b = 0; /* adler32 */
    size_t left = raw, y = 0, x = 0; /* x: the byte within the current row */
    for (size_t k = 0; k < blocks; k++) {
        size_t len = left < 65535 ? left : 65535;
        z[at++] = k + 1 == blocks ? 1 : 0;
        z[at++] = (unsigned char)len, z[at++] = (unsigned char)(len >> 8);
        z[at++] = (unsigned char)~len, z[at++] = (unsigned char)(~len >> 8);
        for (size_t i = 0; i < len; i++) {
            unsigned char byte = x == 0 ? 0 : to8(data[(y * (size_t)w) * channels + (x - 1)]);
            z[at++] = byte;
            a = (a + byte) % 65521, b = (b + a) % 65521;
            if (++x == row) x = 0, y++;
        }
        left -= len;
    }
    be32(z + at, (b << 16) | a);
    at += 4;
    chunk(o, "IDAT", z, at);
    free(z);
    chunk(o, "IEND", NULL, 0);
    return 0;
}

static int write_pfm(out_t *o, int w, int h, int channels, const float *data) {
    char head[64];
    int n = snprintf(head, sizeof head, "%s\n%d %d\n-1.0\n", channels == 3 ? "PF" : "Pf", w, h);
    put(o, head, (size_t)n);
    for (int y = h - 1; y >= 0; y--) put(o, data + (size_t)y * w * channels, sizeof(float) * (size_t)w * channels); /* bottom row first */
    return 0;
}

static int write_pnm(out_t *o, int w, int h, int channels, const float *data, int want_channels) {
    char head[64];
    int n = snprintf(head, sizeof head, "%s\n%d %d\n255\n", want_channels == 3 ? "P6" : "P5", w, h);
    put(o, head, (size_t)n);
    unsigned char *line = malloc((size_t)w * 3);
    if (!line) return -1;
    for (int y = 0; y < h; y++) {
        for (int x = 0; x < w; x++)
            for (int c = 0; c < want_channels; c++) {
                size_t p = (size_t)y * w + x;
                /* gray from RGB: the mean; RGB from gray: repeated */
                float v = channels == want_channels ? data[p * channels + c]
                          : channels == 3 ? (data[3 * p] + data[3 * p + 1] + data[3 * p + 2]) / 3 : data[p];
                line[(size_t)x * want_channels + c] = to8(v);
            }
        put(o, line, (size_t)w * want_channels);
    }
    free(line);
    return 0;
}

static const char *ext_of(const char *path) {
    const char *slash = strrchr(path, '/'), *dot = strrchr(path, '.');
    return dot && (!slash || dot > slash) ? dot + 1 : "";
}

int isf_write_image_file(const char *path, int width, int height, int channels, const float *data, char *err, size_t errlen) {
    const char *ext = ext_of(path);
    int kind = !strcasecmp(ext, "png") ? 1 : !strcasecmp(ext, "pfm") ? 2 : !strcasecmp(ext, "ppm") ? 3 : !strcasecmp(ext, "pgm") ? 4 : 0;
    if (!kind) {
        snprintf(err, errlen, "cannot write '%s': the runtime writes .png, .pfm, .ppm and .pgm images (isfc writes the others)", path);
        return -2;
    }
    size_t plen = strlen(path);
    char *tmp = malloc(plen + 32);
    if (!tmp) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    /* the temporary file beside the target: the same file system, so the rename is atomic */
    snprintf(tmp, plen + 32, "%s.tmp-XXXXXX", path);
    int fd = mkstemp(tmp);
    if (fd < 0) {
        snprintf(err, errlen, "cannot write '%s': %s", path, strerror(errno));
        free(tmp);
        return -1;
    }
    out_t o = {fdopen(fd, "wb"), 1};
    if (!o.f) {
        snprintf(err, errlen, "cannot write '%s': %s", path, strerror(errno));
        close(fd);
        unlink(tmp);
        free(tmp);
        return -1;
    }
    int rc = kind == 1 ? write_png(&o, width, height, channels, data)
             : kind == 2 ? write_pfm(&o, width, height, channels, data)
                         : write_pnm(&o, width, height, channels, data, kind == 3 ? 3 : 1);
    int saved = errno;
    if (fclose(o.f) != 0 && o.ok) o.ok = 0, saved = errno;
    if (rc != 0 || !o.ok) {
        snprintf(err, errlen, "cannot write '%s': %s", path, rc != 0 ? "out of memory" : strerror(saved));
        unlink(tmp);
        free(tmp);
        return -1;
    }
    /* mkstemp makes the file 0600: give it the mode a new file gets */
    mode_t mask = umask(0);
    umask(mask);
    chmod(tmp, 0666 & ~mask);
    if (rename(tmp, path) != 0) {
        snprintf(err, errlen, "cannot write '%s': %s", path, strerror(errno));
        unlink(tmp);
        free(tmp);
        return -1;
    }
    free(tmp);
    return 0;
}
