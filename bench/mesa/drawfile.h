/*
 * drawfile: reads a directory written by `texfilter export` (docs/export.md): draw.json,
 * triangles.bin and the name of the texture PNG, for glbench's --draw DIR.
 */
#ifndef DRAWFILE_H
#define DRAWFILE_H

#include <GL/gl.h>

struct draw {
    char scene[256];            /* draw.json "scene", JSON escapes kept (glbench prints it) */
    int width, height;          /* the size the matrix was made for */
    int srgb;                   /* color_space "srgb" (1) or "linear" (0) */
    int clear[4];               /* clear colour, 8-bit RGBA in that colour space */
    GLint wrap_s, wrap_t;       /* the address modes (u, v) as GL's wrap modes */
    float matrix[16];           /* clip from world, column-major */
    long triangles;
    float *vertices;            /* x y z u v, three vertices per triangle */
    char *texture;              /* path of the texture PNG */
};

/* Reads DIR/draw.json and DIR/triangles.bin; exits with status 2 and a message naming the
 * file on anything malformed. */
void read_draw(const char *dir, struct draw *d);

/* Exits with status 2 unless glbench's options draw the same picture: --size (when given)
 * equal to the draw's, --srgb given exactly when its colour space is srgb. */
void check_draw(const struct draw *d, int size_given, int width, int height, int srgb);

#endif
