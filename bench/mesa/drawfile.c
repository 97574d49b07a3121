/*
 * drawfile: reads what `texfilter export --out DIR` writes (docs/export.md).
 *
 * draw.json is texfilter's own output (serde_json, every key read here at the top level and
 * unique), so a small scanner finds each key by name; triangles.bin is checked whole:
 * magic, version, floats per vertex, and a size that is exactly the header plus its
 * triangle count, which must also be draw.json's.
 */
#define GL_GLEXT_PROTOTYPES 1
#include "drawfile.h"

#include <GL/glext.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void bad(const char *path, const char *what) {
    fprintf(stderr, "glbench: %s: %s\n", path, what);
    exit(2);
}

/* The whole file, NUL-terminated; *len its size. */
static char *slurp(const char *path, long *len) {
    FILE *f = fopen(path, "rb");
    if (!f) bad(path, "cannot open");
    if (fseek(f, 0, SEEK_END) || (*len = ftell(f)) < 0 || fseek(f, 0, SEEK_SET)) bad(path, "cannot read");
    char *buf = malloc((size_t)*len + 1);
    if (!buf) bad(path, "out of memory");
    if (fread(buf, 1, (size_t)*len, f) != (size_t)*len) bad(path, "cannot read");
    buf[*len] = '\0';
    fclose(f);
    return buf;
}

/* Just past `"key":` (and any whitespace) in `json`, or exits naming the key. */
static const char *value_of(const char *json, const char *key, const char *path) {
    char quoted[64];
    snprintf(quoted, sizeof quoted, "\"%s\"", key);
    const char *p = strstr(json, quoted);
    if (!p) {
        char msg[96];
        snprintf(msg, sizeof msg, "no \"%s\" (not written by texfilter export?)", key);
        bad(path, msg);
    }
    p += strlen(quoted);
    while (*p == ' ' || *p == '\n' || *p == '\r' || *p == '\t') p++;
    if (*p++ != ':') bad(path, "malformed JSON");
    while (*p == ' ' || *p == '\n' || *p == '\r' || *p == '\t') p++;
    return p;
}

/* A string value as written, escapes included (so that it prints into JSON as it is). */
static void json_string(const char *json, const char *key, const char *path, char *out, size_t size) {
    const char *p = value_of(json, key, path);
    if (*p++ != '"') bad(path, "expected a string value");
    const char *start = p;
    for (; *p && *p != '"'; p++)
        if (*p == '\\' && p[1]) p++;
    if (*p != '"') bad(path, "unterminated string");
    if ((size_t)(p - start) >= size) bad(path, "string value too long");
    memcpy(out, start, (size_t)(p - start));
    out[p - start] = '\0';
}

static long json_long(const char *json, const char *key, const char *path) {
    char *end;
    long v = strtol(value_of(json, key, path), &end, 10);
    if (*end != ',' && *end != '\n' && *end != ' ' && *end != '}' && *end != '\r') bad(path, "expected an integer");
    return v;
}

/* An array of exactly n integers. */
static void json_ints(const char *json, const char *key, const char *path, int *out, int n) {
    const char *p = value_of(json, key, path);
    if (*p++ != '[') bad(path, "expected an array");
    for (int i = 0; i < n; i++) {
        char *end;
        out[i] = (int)strtol(p, &end, 10);
        if (end == p) bad(path, "expected an integer in an array");
        p = end;
        while (*p == ' ' || *p == '\n' || *p == '\r' || *p == '\t') p++;
        if (*p++ != (i + 1 < n ? ',' : ']')) bad(path, "array of the wrong length");
    }
}

/* texfilter's address mode `name` as GL's wrap mode (GL's default border colour is
 * transparent black, as texfilter's clamp-to-border). */
static GLint wrap_mode(const char *name, const char *path) {
    if (!strcmp(name, "repeat")) return GL_REPEAT;
    if (!strcmp(name, "mirror-repeat")) return GL_MIRRORED_REPEAT;
    if (!strcmp(name, "clamp-to-edge")) return GL_CLAMP_TO_EDGE;
    if (!strcmp(name, "clamp-to-border")) return GL_CLAMP_TO_BORDER;
    bad(path, "unknown address mode");
    return 0;
}

static uint32_t le32(const unsigned char *b) {
    return (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24;
}

static float lef32(const unsigned char *b) {
    uint32_t u = le32(b);
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

static char *join(const char *dir, const char *name) {
    size_t len = strlen(dir) + strlen(name) + 2;
    char *p = malloc(len);
    if (!p) bad(dir, "out of memory");
    snprintf(p, len, "%s/%s", dir, name);
    return p;
}

#define HEADER_BYTES 84
#define TRIANGLE_BYTES (3 * 5 * 4)

void read_draw(const char *dir, struct draw *d) {
    char *json_path = join(dir, "draw.json");
    long len;
    char *json = slurp(json_path, &len);
    char format[64], space[16], file[256], mode[32];
    json_string(json, "format", json_path, format, sizeof format);
    if (strcmp(format, "texfilter-draw") || json_long(json, "version", json_path) != 1)
        bad(json_path, "not a version 1 texfilter-draw file");
    json_string(json, "scene", json_path, d->scene, sizeof d->scene);
    d->width = (int)json_long(json, "width", json_path);
    d->height = (int)json_long(json, "height", json_path);
    if (d->width < 1 || d->height < 1 || d->width > 16384 || d->height > 16384) bad(json_path, "size out of range");
    json_string(json, "color_space", json_path, space, sizeof space);
    if (strcmp(space, "srgb") && strcmp(space, "linear")) bad(json_path, "color_space is neither srgb nor linear");
    d->srgb = !strcmp(space, "srgb");
    json_ints(json, "clear_color", json_path, d->clear, 4);
    json_string(json, "address_mode_u", json_path, mode, sizeof mode);
    d->wrap_s = wrap_mode(mode, json_path);
    json_string(json, "address_mode_v", json_path, mode, sizeof mode);
    d->wrap_t = wrap_mode(mode, json_path);
    long triangles = json_long(json, "triangles", json_path);
    json_string(json, "texture_file", json_path, file, sizeof file);
    d->texture = join(dir, file);
    json_string(json, "triangles_file", json_path, file, sizeof file);
    free(json);

    char *bin_path = join(dir, file);
    unsigned char *b = (unsigned char *)slurp(bin_path, &len);
    if (len < HEADER_BYTES || memcmp(b, "TEXFTRI\0", 8)) bad(bin_path, "not a triangles.bin (magic)");
    if (le32(b + 8) != 1 || le32(b + 12) != 5) bad(bin_path, "not version 1 with 5 floats per vertex");
    for (int i = 0; i < 16; i++) d->matrix[i] = lef32(b + 16 + 4 * i);
    d->triangles = (long)le32(b + 80);
    if (d->triangles > 0x7fffffffL / 3) bad(bin_path, "too many triangles for one GL draw");
    if (len != HEADER_BYTES + d->triangles * TRIANGLE_BYTES) bad(bin_path, "size does not match its triangle count");
    if (d->triangles != triangles) bad(bin_path, "triangle count differs from draw.json's");
    d->vertices = malloc((size_t)d->triangles * 15 * sizeof(float) + 1);
    if (!d->vertices) bad(bin_path, "out of memory");
    for (long i = 0; i < d->triangles * 15; i++) d->vertices[i] = lef32(b + HEADER_BYTES + 4 * i);
    free(b);
    free(bin_path);
    free(json_path);
}

void check_draw(const struct draw *d, int size_given, int width, int height, int srgb) {
    if (size_given && (width != d->width || height != d->height))
        bad("--size", "differs from the draw's size in draw.json (export at the size wanted)");
    if (srgb != d->srgb) bad("--srgb", d->srgb ? "needed: the draw's color_space is srgb" : "given, but the draw's color_space is linear");
}
