/*
 * glbench: the built-in planes and tunnel of docs/design.md through OpenGL, headless, timed
 * per frame.
 *
 * EGL's surfaceless platform (EGL_MESA_platform_surfaceless) gives a context with no X
 * server and no window; the render target is a framebuffer object (RGBA8 colour + 24-bit
 * depth). Everything texfilter does once before timing happens here once too: the 512x512
 * checker upload, glGenerateMipmap, shader compilation; then `warmup` untimed frames (more
 * until `warmup_ms` have passed, default 0: texfilter bench's rule, whose default is 200;
 * compare.py passes one value to both, so both warm alike) and `frames`
 * timed frames of clear + draw + glFinish. Prints one JSON object on stdout; with --out,
 * saves the last frame as PNG (rows flipped: GL's row 0 is the bottom, an image's the top).
 *
 * The scenes, exactly as docs/design.md (and crates/texfilter/src/scene/builtin.rs) define them:
 *   grazing-plane: plane y = 0, x, z in [-50, 50], two triangles, uv = (x/2, z/2), GL_REPEAT;
 *     gluLookAt eye (0,1,0) target (0,0.5,-10) up (0,1,0); gluPerspective 60 deg, w/h, 0.1, 1000;
 *   rotated-plane: the same with the camera rolled 45 degrees (up turned by -45 degrees about
 *     the view direction);
 *   tunnel: the inside of a cylinder of radius 1 along -z from z = 0 to -100, 64 facets,
 *     u = 4 turns round, v = -z / (2 pi / 4); eye (0,0,0) target (0,0,-10), same projection;
 *   tessellated-plane[:N]: the grazing plane cut into N x N quads (default N = 1000: 2 million
 *     triangles), vertex (i, j) at x, z = -50 + 100 i/N, -50 + 100 j/N (exactly 50 at i, j = N),
 *     quad (i, j) as the triangles (a, b, c), (a, c, d) of its corners (x0,z0), (x1,z0), (x1,z1),
 *     (x0,z1), as texfilter's `tessellated-plane:N`; same camera as grazing-plane;
 *   clear colour (64,128,192,255); default texture the 512x512 checker, texel (x,y) white when
 *   ((x>>3)+(y>>3)) even; --texture FILE.png uploads a PNG instead (any PNG colour type,
 *   expanded to RGBA8; its numbers are used as they are, as texfilter's --color linear does).
 * --srgb: texture and render target are GL_SRGB8_ALPHA8 with GL_FRAMEBUFFER_SRGB, so filtering
 *   happens in linear light as in texfilter's default --color srgb (the clear colour is
 *   given decoded, so that the stored sky is the same (64,128,192)).
 * --draw DIR: instead of a built-in scene, the draw that `texfilter export --out DIR` wrote
 *   (docs/export.md; read by drawfile.c): its triangles (glDrawArrays, three vertices each),
 *   its clip-from-world matrix, DIR/texture.png, its address modes and clear colour; the size
 *   is draw.json's (--size must equal it), and --srgb must be given exactly when its
 *   color_space is srgb, so that GL draws the picture texfilter draws.
 * Texture rows are uploaded first row first, so t = v with v down, as texfilter's glTF
 * convention (docs/design.md: "Same as OpenGL when the image's first row is uploaded first").
 *
 * Build: cc -O2 -o glbench glbench.c drawfile.c -lEGL -lOpenGL -lpng -lm
 * Usage: glbench --mode MODE [--scene NAME | --draw DIR] [--texture FILE.png] [--srgb]
 *                [--size WxH] [--frames N] [--warmup N] [--warmup-ms N] [--out FILE.png]
 *   MODE: nearest | linear | linear_mipmap_nearest | linear_mipmap_linear | anisoN (N = 2..16)
 * The driver is Mesa's choice: set GALLIUM_DRIVER=llvmpipe or softpipe; the JSON says which
 * renderer GL reports, so a wrong driver cannot go unnoticed.
 */
#define GL_GLEXT_PROTOTYPES 1
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/gl.h>
#include <GL/glext.h>
#include <math.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "drawfile.h"

#ifndef EGL_PLATFORM_SURFACELESS_MESA
#define EGL_PLATFORM_SURFACELESS_MESA 0x31DD
#endif
#ifndef GL_TEXTURE_MAX_ANISOTROPY
#define GL_TEXTURE_MAX_ANISOTROPY 0x84FE
#endif

#ifndef GL_MAX_TEXTURE_MAX_ANISOTROPY
#define GL_MAX_TEXTURE_MAX_ANISOTROPY 0x84FF
#endif

#define TEX_SIDE 512
#define MAX_FRAMES 100000

static void die(const char *what) {
    fprintf(stderr, "glbench: %s\n", what);
    exit(2);
}

struct options {
    const char *mode, *scene, *texture, *draw;
    int width, height, frames, warmup, warmup_ms;
    const char *out;
    int srgb, size_given, scene_given;
};

/* Parses "WxH" into *w, *h; returns 0 on success. */
static int parse_size(const char *s, int *w, int *h) {
    char tail;
    if (sscanf(s, "%dx%d%c", w, h, &tail) != 2) return -1;
    return (*w >= 1 && *h >= 1 && *w <= 16384 && *h <= 16384) ? 0 : -1;
}

static int parse_count(const char *s, int lo, int *out) {
    char *end;
    long v = strtol(s, &end, 10);
    if (*s == '\0' || *end != '\0' || v < lo || v > MAX_FRAMES) return -1;
    *out = (int)v;
    return 0;
}

#define DEFAULT_TESSELLATION 1000
#define MAX_TESSELLATION 2000

/* N of "tessellated-plane[:N]" (texfilter's limits), or -1 for any other name. */
static int tessellation(const char *scene) {
    const char *name = "tessellated-plane";
    size_t len = strlen(name);
    if (strncmp(scene, name, len)) return -1;
    if (scene[len] == '\0') return DEFAULT_TESSELLATION;
    if (scene[len] != ':') return -1;
    char *end;
    long n = strtol(scene + len + 1, &end, 10);
    if (scene[len + 1] == '\0' || *end != '\0' || n < 1 || n > MAX_TESSELLATION) return -1;
    return (int)n;
}

static struct options parse_args(int argc, char **argv) {
    struct options o = {NULL, "grazing-plane", NULL, NULL, 1024, 1024, 10, 2, 0, NULL, 0, 0, 0};
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--srgb")) { o.srgb = 1; continue; }
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!v) die("every option takes a value (see the header of glbench.c)");
        if (!strcmp(a, "--mode")) o.mode = v;
        else if (!strcmp(a, "--scene")) { o.scene = v; o.scene_given = 1; }
        else if (!strcmp(a, "--draw")) o.draw = v;
        else if (!strcmp(a, "--texture")) o.texture = v;
        else if (!strcmp(a, "--size")) { if (parse_size(v, &o.width, &o.height)) die("--size must be WxH"); o.size_given = 1; }
        else if (!strcmp(a, "--frames")) { if (parse_count(v, 1, &o.frames)) die("--frames must be >= 1"); }
        else if (!strcmp(a, "--warmup")) { if (parse_count(v, 0, &o.warmup)) die("--warmup must be >= 0"); }
        else if (!strcmp(a, "--warmup-ms")) { if (parse_count(v, 0, &o.warmup_ms)) die("--warmup-ms must be 0 to 100000"); }
        else if (!strcmp(a, "--out")) o.out = v;
        else die("unknown option (expected --mode, --scene, --draw, --texture, --srgb, --size, --frames, --warmup, --warmup-ms, --out)");
        i++;
    }
    if (!o.mode) die("--mode is required");
    if (o.draw && (o.scene_given || o.texture)) die("--draw brings its own triangles and texture: no --scene or --texture");
    if (o.draw) return o;
    if (strcmp(o.scene, "grazing-plane") && strcmp(o.scene, "rotated-plane") && strcmp(o.scene, "tunnel")
        && tessellation(o.scene) < 0)
        die("unknown --scene (grazing-plane, rotated-plane, tunnel, tessellated-plane[:N], N = 1..2000)");
    return o;
}

/* Min/mag filter and anisotropy of a mode name; returns 0 on success. */
static int mode_filters(const char *mode, GLint *min, GLint *mag, float *aniso) {
    *aniso = 1.0f;
    *mag = GL_LINEAR;
    if (!strcmp(mode, "nearest")) { *min = GL_NEAREST; *mag = GL_NEAREST; }
    else if (!strcmp(mode, "linear")) *min = GL_LINEAR;
    else if (!strcmp(mode, "linear_mipmap_nearest")) *min = GL_LINEAR_MIPMAP_NEAREST;
    else if (!strcmp(mode, "linear_mipmap_linear")) *min = GL_LINEAR_MIPMAP_LINEAR;
    else if (!strncmp(mode, "aniso", 5)) {
        int n;
        if (parse_count(mode + 5, 2, &n) || n > 16) return -1;
        *min = GL_LINEAR_MIPMAP_LINEAR;
        *aniso = (float)n;
    } else return -1;
    return 0;
}

/* A current GL context on the surfaceless platform: 3.3 core. */
static void make_context(void) {
    PFNEGLGETPLATFORMDISPLAYEXTPROC get_display =
        (PFNEGLGETPLATFORMDISPLAYEXTPROC)eglGetProcAddress("eglGetPlatformDisplayEXT");
    if (!get_display) die("eglGetPlatformDisplayEXT missing (install libegl-mesa0)");
    EGLDisplay dpy = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, NULL);
    EGLint major, minor;
    if (dpy == EGL_NO_DISPLAY || !eglInitialize(dpy, &major, &minor))
        die("no EGL surfaceless display (is Mesa's EGL installed?)");
    if (!eglBindAPI(EGL_OPENGL_API)) die("eglBindAPI(EGL_OPENGL_API) failed");
    const EGLint config_attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE,
                                     EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig config;
    EGLint n = 0;
    if (!eglChooseConfig(dpy, config_attribs, &config, 1, &n) || n < 1) die("no EGL config for desktop GL");
    const EGLint ctx_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                                  EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                  EGL_NONE};
    EGLContext ctx = eglCreateContext(dpy, config, EGL_NO_CONTEXT, ctx_attribs);
    if (ctx == EGL_NO_CONTEXT) die("cannot create a GL 3.3 core context");
    if (!eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) die("eglMakeCurrent (surfaceless) failed");
}

/* Column-major 4x4 matrices, as GL and glam store them. */
typedef struct { float m[16]; } mat4;

static mat4 mat_mul(mat4 a, mat4 b) {
    mat4 r;
    for (int c = 0; c < 4; c++)
        for (int row = 0; row < 4; row++) {
            float s = 0;
            for (int k = 0; k < 4; k++) s += a.m[k * 4 + row] * b.m[c * 4 + k];
            r.m[c * 4 + row] = s;
        }
    return r;
}

/* gluPerspective. */
static mat4 perspective(float fovy_deg, float aspect, float near, float far) {
    float f = 1.0f / tanf(fovy_deg * (float)M_PI / 360.0f);
    mat4 p = {{0}};
    p.m[0] = f / aspect;
    p.m[5] = f;
    p.m[10] = (far + near) / (near - far);
    p.m[11] = -1.0f;
    p.m[14] = 2.0f * far * near / (near - far);
    return p;
}

static void normalize3(float v[3]) {
    float l = sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int i = 0; i < 3; i++) v[i] /= l;
}

static void cross3(const float a[3], const float b[3], float r[3]) {
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
}

/* gluLookAt. */
static mat4 look_at(const float eye[3], const float target[3], const float up[3]) {
    float f[3] = {target[0] - eye[0], target[1] - eye[1], target[2] - eye[2]}, s[3], u[3];
    normalize3(f);
    cross3(f, up, s);
    normalize3(s);
    cross3(s, f, u);
    mat4 v = {{s[0], u[0], -f[0], 0, s[1], u[1], -f[1], 0, s[2], u[2], -f[2], 0, 0, 0, 0, 1}};
    v.m[12] = -(s[0] * eye[0] + s[1] * eye[1] + s[2] * eye[2]);
    v.m[13] = -(u[0] * eye[0] + u[1] * eye[1] + u[2] * eye[2]);
    v.m[14] = f[0] * eye[0] + f[1] * eye[1] + f[2] * eye[2];
    return v;
}

static GLuint compile(GLenum type, const char *src) {
    GLuint s = glCreateShader(type);
    glShaderSource(s, 1, &src, NULL);
    glCompileShader(s);
    GLint ok;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[2048];
        glGetShaderInfoLog(s, sizeof log, NULL, log);
        fprintf(stderr, "glbench: shader: %s\n", log);
        exit(1);
    }
    return s;
}

static const char *VS =
    "#version 330 core\n"
    "layout(location = 0) in vec3 position;\n"
    "layout(location = 1) in vec2 uv;\n"
    "uniform mat4 transform;\n"
    "out vec2 v_uv;\n"
    "void main() { v_uv = uv; gl_Position = transform * vec4(position, 1.0); }\n";
static const char *FS =
    "#version 330 core\n"
    "in vec2 v_uv;\n"
    "uniform sampler2D tex;\n"
    "out vec4 color;\n"
    "void main() { color = texture(tex, v_uv); }\n";

/* v turned by `degrees` about the unit axis a (Rodrigues' formula). */
static void rotate3(float v[3], const float a[3], float degrees) {
    float t = degrees * (float)M_PI / 180.0f, c = cosf(t), s = sinf(t);
    float axv[3], d = a[0] * v[0] + a[1] * v[1] + a[2] * v[2], r[3];
    cross3(a, v, axv);
    for (int i = 0; i < 3; i++) r[i] = v[i] * c + axv[i] * s + a[i] * d * (1.0f - c);
    memcpy(v, r, sizeof r);
}

/* The scene's camera: eye, target and up. */
static void scene_camera(const char *scene, float eye[3], float target[3], float up[3]) {
    const float grazing_eye[3] = {0, 1, 0}, grazing_target[3] = {0, 0.5f, -10};
    const float tunnel_eye[3] = {0, 0, 0}, tunnel_target[3] = {0, 0, -10};
    int tunnel = !strcmp(scene, "tunnel");
    memcpy(eye, tunnel ? tunnel_eye : grazing_eye, 3 * sizeof(float));
    memcpy(target, tunnel ? tunnel_target : grazing_target, 3 * sizeof(float));
    up[0] = 0, up[1] = 1, up[2] = 0;
    if (!strcmp(scene, "rotated-plane")) {
        float axis[3] = {target[0] - eye[0], target[1] - eye[1], target[2] - eye[2]};
        normalize3(axis);
        rotate3(up, axis, -45.0f);
    }
}

/* The built-in scene's clip-from-world matrix for a w x h image. */
static mat4 scene_matrix(const char *scene, int w, int h) {
    float eye[3], target[3], up[3];
    scene_camera(scene, eye, target, up);
    return mat_mul(perspective(60.0f, (float)w / (float)h, 0.1f, 1000.0f), look_at(eye, target, up));
}

/* The program with its transform (column-major) set. */
static void setup_program(const float transform[16]) {
    GLuint prog = glCreateProgram();
    glAttachShader(prog, compile(GL_VERTEX_SHADER, VS));
    glAttachShader(prog, compile(GL_FRAGMENT_SHADER, FS));
    glLinkProgram(prog);
    GLint ok;
    glGetProgramiv(prog, GL_LINK_STATUS, &ok);
    if (!ok) die("program does not link");
    glUseProgram(prog);
    glUniformMatrix4fv(glGetUniformLocation(prog, "transform"), 1, GL_FALSE, transform);
    glUniform1i(glGetUniformLocation(prog, "tex"), 0);
}

#define TUNNEL_SIDES 64
#define MAX_VERTICES (2 * (TUNNEL_SIDES + 1))
#define MAX_INDICES (6 * TUNNEL_SIDES)

/* The grazing plane as n x n quads into vertices (x y z u v) and indices; returns the index count. */
static int tessellated_plane(int n, float *vertices, GLuint *indices) {
    int side = n + 1, ni = 0;
    for (int j = 0; j < side; j++)
        for (int i = 0; i < side; i++) {
            float x = i == n ? 50.0f : -50.0f + 100.0f * ((float)i / (float)n);
            float z = j == n ? 50.0f : -50.0f + 100.0f * ((float)j / (float)n);
            float v[5] = {x, 0.0f, z, x / 2.0f, z / 2.0f};
            memcpy(&vertices[(j * side + i) * 5], v, sizeof v);
        }
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) {
            GLuint a = (GLuint)(j * side + i), b = a + 1, c = a + (GLuint)side + 1, d = a + (GLuint)side;
            GLuint tri[6] = {a, b, c, a, c, d};
            memcpy(&indices[ni], tri, sizeof tri);
            ni += 6;
        }
    return ni;
}

/* n vertices of x y z u v into a new VAO (left bound): attributes 0 (position) and 1 (uv). */
static void upload_vertices(const float *vertices, size_t n) {
    GLuint vao, vbo;
    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    glGenBuffers(1, &vbo);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(n * 5 * sizeof(float)), vertices, GL_STATIC_DRAW);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 5 * sizeof(float), (void *)0);
    glVertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, 5 * sizeof(float), (void *)(3 * sizeof(float)));
    glEnableVertexAttribArray(0);
    glEnableVertexAttribArray(1);
}

/* The scene's triangles in a VAO (x y z u v per vertex); returns the index count. */
static int setup_geometry(const char *scene) {
    int n = tessellation(scene);
    size_t max_vertices = n > 0 ? (size_t)(n + 1) * (size_t)(n + 1) : MAX_VERTICES;
    size_t max_indices = n > 0 ? 6 * (size_t)n * (size_t)n : MAX_INDICES;
    float *vertices = malloc(max_vertices * 5 * sizeof(float));
    GLuint *indices = malloc(max_indices * sizeof(GLuint));
    if (!vertices || !indices) die("out of memory for the scene's triangles");
    int nv = 0, ni = 0;
    if (n > 0) {
        nv = (int)max_vertices;
        ni = tessellated_plane(n, vertices, indices);
    } else if (!strcmp(scene, "tunnel")) {
        const float length = 100.0f, repeats = 4.0f, period = 2.0f * (float)M_PI / repeats;
        for (int i = 0; i <= TUNNEL_SIDES; i++) {
            float t = (float)i / TUNNEL_SIDES, s = sinf(t * 2.0f * (float)M_PI), c = cosf(t * 2.0f * (float)M_PI);
            for (int k = 0; k < 2; k++) {
                float z = k ? -length : 0.0f;
                float v[5] = {c, s, z, t * repeats, -z / period};
                memcpy(&vertices[nv++ * 5], v, sizeof v);
            }
        }
        for (int i = 0; i < TUNNEL_SIDES; i++) {
            GLuint a = 2 * i, b = 2 * i + 2;
            GLuint tri[6] = {a, a + 1, b + 1, a, b + 1, b};
            memcpy(&indices[ni], tri, sizeof tri);
            ni += 6;
        }
    } else {
        const float corners[4][2] = {{-50, -50}, {50, -50}, {50, 50}, {-50, 50}};
        for (int i = 0; i < 4; i++) {
            float x = corners[i][0], z = corners[i][1];
            float v[5] = {x, 0.0f, z, x / 2.0f, z / 2.0f};
            memcpy(&vertices[nv++ * 5], v, sizeof v);
        }
        const GLuint quad[6] = {0, 1, 2, 0, 2, 3};
        memcpy(indices, quad, sizeof quad);
        ni = 6;
    }
    upload_vertices(vertices, nv);
    GLuint ibo;
    glGenBuffers(1, &ibo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)ni * sizeof(GLuint), indices, GL_STATIC_DRAW);
    free(vertices);
    free(indices);
    return ni;
}

/* A PNG file as RGBA8, first row first; exits with a message naming the file on failure. */
static unsigned char *read_png(const char *path, int *w, int *h) {
    FILE *f = fopen(path, "rb");
    if (!f) { fprintf(stderr, "glbench: %s: cannot open\n", path); exit(2); }
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    png_infop info = png ? png_create_info_struct(png) : NULL;
    if (!info || setjmp(png_jmpbuf(png))) { fprintf(stderr, "glbench: %s: not a readable PNG\n", path); exit(2); }
    png_init_io(png, f);
    png_read_info(png, info);
    png_set_expand(png);
    png_set_strip_16(png);
    png_set_gray_to_rgb(png);
    png_set_filler(png, 0xff, PNG_FILLER_AFTER);
    png_read_update_info(png, info);
    *w = (int)png_get_image_width(png, info);
    *h = (int)png_get_image_height(png, info);
    if (*w > 16384 || *h > 16384 || png_get_rowbytes(png, info) != (size_t)*w * 4) {
        fprintf(stderr, "glbench: %s: unsupported PNG size or layout\n", path);
        exit(2);
    }
    unsigned char *px = malloc((size_t)*w * *h * 4);
    png_bytep *rows = malloc(sizeof(png_bytep) * *h);
    if (!px || !rows) die("out of memory");
    for (int y = 0; y < *h; y++) rows[y] = px + (size_t)y * *w * 4;
    png_read_image(png, rows);
    png_destroy_read_struct(&png, &info, NULL);
    free(rows);
    fclose(f);
    return px;
}

/* The checker or the --texture file, uploaded first row first, mipmapped by GL; filters
 * per the mode. */
static void setup_texture(const char *file, int srgb, GLint min, GLint mag, float aniso, GLint wrap_s,
                          GLint wrap_t) {
    static unsigned char checker[TEX_SIDE * TEX_SIDE * 4];
    unsigned char *texels = checker;
    int tw = TEX_SIDE, th = TEX_SIDE;
    for (int y = 0; y < TEX_SIDE; y++)
        for (int x = 0; x < TEX_SIDE; x++) {
            unsigned char c = (((x >> 3) + (y >> 3)) % 2 == 0) ? 255 : 0;
            unsigned char *p = &checker[(y * TEX_SIDE + x) * 4];
            p[0] = p[1] = p[2] = c;
            p[3] = 255;
        }
    if (file) texels = read_png(file, &tw, &th);
    GLuint tex;
    glGenTextures(1, &tex);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, tex);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, srgb ? GL_SRGB8_ALPHA8 : GL_RGBA8, tw, th, 0, GL_RGBA, GL_UNSIGNED_BYTE,
                 texels);
    if (texels != checker) free(texels);
    glGenerateMipmap(GL_TEXTURE_2D);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, wrap_s);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, wrap_t);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, min);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, mag);
    if (aniso > 1.0f) glTexParameterf(GL_TEXTURE_2D, GL_TEXTURE_MAX_ANISOTROPY, aniso);
}

/* An sRGB-encoded 8-bit value decoded to linear light. */
static float srgb_decode(int v) {
    float c = v / 255.0f;
    return c <= 0.04045f ? c / 12.92f : powf((c + 0.055f) / 1.055f, 2.4f);
}

/* An RGBA8 + depth FBO of the image size, bound for drawing and reading, cleared to `clear`
 * (8-bit RGBA in the render target's colour space, alpha linear). */
static void setup_framebuffer(int w, int h, int srgb, const int clear[4]) {
    GLuint fbo, rb[2];
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glGenRenderbuffers(2, rb);
    glBindRenderbuffer(GL_RENDERBUFFER, rb[0]);
    glRenderbufferStorage(GL_RENDERBUFFER, srgb ? GL_SRGB8_ALPHA8 : GL_RGBA8, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb[0]);
    glBindRenderbuffer(GL_RENDERBUFFER, rb[1]);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb[1]);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) die("framebuffer incomplete");
    glViewport(0, 0, w, h);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    if (srgb) {
        glEnable(GL_FRAMEBUFFER_SRGB);
        glClearColor(srgb_decode(clear[0]), srgb_decode(clear[1]), srgb_decode(clear[2]), clear[3] / 255.0f);
    } else {
        glClearColor(clear[0] / 255.0f, clear[1] / 255.0f, clear[2] / 255.0f, clear[3] / 255.0f);
    }
}

/* indexed: glDrawElements of `count` indices; otherwise glDrawArrays of `count` vertices. */
static void draw_frame(int count, int indexed) {
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    if (indexed) glDrawElements(GL_TRIANGLES, count, GL_UNSIGNED_INT, (void *)0);
    else glDrawArrays(GL_TRIANGLES, 0, count);
    glFinish();
}

static double now_ms(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec * 1e3 + t.tv_nsec / 1e6;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Median of n > 0 values (sorts them). */
static double median(double *v, int n) {
    qsort(v, n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* Reads the framebuffer back and writes it as an RGBA PNG, top row first. Returns 0 on success. */
static int save_png(const char *path, int w, int h) {
    unsigned char *px = malloc((size_t)w * h * 4);
    if (!px) return -1;
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, px);
    /* Write beside the target, then rename: no half-written image on failure. */
    size_t len = strlen(path) + 8;
    char *tmp = malloc(len);
    snprintf(tmp, len, "%s.tmp", path);
    FILE *f = fopen(tmp, "wb");
    png_structp png = f ? png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL) : NULL;
    png_infop info = png ? png_create_info_struct(png) : NULL;
    int rc = -1;
    if (info && !setjmp(png_jmpbuf(png))) {
        png_init_io(png, f);
        png_set_IHDR(png, info, w, h, 8, PNG_COLOR_TYPE_RGBA, PNG_INTERLACE_NONE,
                     PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
        png_write_info(png, info);
        for (int y = h - 1; y >= 0; y--) png_write_row(png, px + (size_t)y * w * 4);
        png_write_end(png, NULL);
        rc = 0;
    }
    if (png) png_destroy_write_struct(&png, info ? &info : NULL);
    if (f && fclose(f) != 0) rc = -1;
    if (rc == 0 && rename(tmp, path) != 0) rc = -1;
    if (rc != 0) remove(tmp);
    free(tmp);
    free(px);
    return rc;
}

int main(int argc, char **argv) {
    struct options o = parse_args(argc, argv);
    GLint min, mag;
    float aniso;
    if (mode_filters(o.mode, &min, &mag, &aniso))
        die("unknown --mode (nearest, linear, linear_mipmap_nearest, linear_mipmap_linear, aniso2..16)");
    struct draw d;
    if (o.draw) {
        read_draw(o.draw, &d);
        check_draw(&d, o.size_given, o.width, o.height, o.srgb);
        o.width = d.width, o.height = d.height;
    }
    make_context();
    const int sky[4] = {64, 128, 192, 255};
    setup_framebuffer(o.width, o.height, o.srgb, o.draw ? d.clear : sky);
    int count, indexed = !o.draw;
    if (o.draw) {
        setup_program(d.matrix);
        upload_vertices(d.vertices, (size_t)d.triangles * 3);
        free(d.vertices);
        count = (int)(d.triangles * 3);
        setup_texture(d.texture, o.srgb, min, mag, aniso, d.wrap_s, d.wrap_t);
    } else {
        mat4 t = scene_matrix(o.scene, o.width, o.height);
        setup_program(t.m);
        count = setup_geometry(o.scene);
        setup_texture(o.texture, o.srgb, min, mag, aniso, GL_REPEAT, GL_REPEAT);
    }
    if (glGetError() != GL_NO_ERROR) die("GL error during setup");

    int warmup_frames = 0;
    for (double t0 = now_ms(); warmup_frames < o.warmup || now_ms() - t0 < o.warmup_ms; warmup_frames++)
        draw_frame(count, indexed);
    double *times = malloc(sizeof(double) * o.frames);
    if (!times) die("out of memory");
    for (int i = 0; i < o.frames; i++) {
        double t0 = now_ms();
        draw_frame(count, indexed);
        times[i] = now_ms() - t0;
    }
    double min_ms = times[0];
    for (int i = 1; i < o.frames; i++) min_ms = times[i] < min_ms ? times[i] : min_ms;
    double med = median(times, o.frames);
    free(times);
    if (o.out && save_png(o.out, o.width, o.height)) {
        fprintf(stderr, "glbench: %s: cannot write PNG\n", o.out);
        return 1;
    }
    GLfloat max_aniso = 0;
    glGetFloatv(GL_MAX_TEXTURE_MAX_ANISOTROPY, &max_aniso);
    if (glGetError() != GL_NO_ERROR) max_aniso = 0; /* not supported: report 0 */
    printf("{\"mode\": \"%s\", \"scene\": \"%s\", \"draw\": %s, \"triangles\": %d, \"renderer\": \"%s\", "
           "\"version\": \"%s\", \"width\": %d, \"height\": %d, \"frames\": %d, \"warmup\": %d, "
           "\"warmup_ms\": %d, \"warmup_frames\": %d, \"median_ms\": %.4f, \"min_ms\": %.4f, \"max_anisotropy\": %.0f}\n",
           o.mode, o.draw ? d.scene : o.scene, o.draw ? "true" : "false", count / 3, (const char *)glGetString(GL_RENDERER),
           (const char *)glGetString(GL_VERSION), o.width, o.height, o.frames, o.warmup, o.warmup_ms, warmup_frames, med, min_ms,
           max_aniso);
    return 0;
}
