/*
 * imgdiff: how far two PNG images of the same size are apart, in 8-bit values.
 *
 * Prints one JSON object: the largest and the mean absolute difference over the R, G and B
 * channels of every pixel (alpha is 255 in both renders and is left out), and the fraction
 * of pixels whose largest channel difference exceeds 1 (rounding) and 8 (a visible step).
 * Both images are read as 8-bit RGBA with libpng's simplified API, whatever their format.
 *
 * Build: cc -O2 -o imgdiff imgdiff.c -lpng
 * Usage: imgdiff A.png B.png     (exit 2 on unreadable input or different sizes)
 */
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Reads `path` as RGBA8 into a new buffer; exits 2 with a message naming the file. */
static unsigned char *read_rgba(const char *path, png_uint_32 *w, png_uint_32 *h) {
    png_image img;
    memset(&img, 0, sizeof img);
    img.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&img, path)) {
        fprintf(stderr, "imgdiff: %s: %s\n", path, img.message);
        exit(2);
    }
    img.format = PNG_FORMAT_RGBA;
    unsigned char *px = malloc(PNG_IMAGE_SIZE(img));
    if (!px || !png_image_finish_read(&img, NULL, px, 0, NULL)) {
        fprintf(stderr, "imgdiff: %s: %s\n", path, px ? img.message : "out of memory");
        exit(2);
    }
    *w = img.width;
    *h = img.height;
    return px;
}

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: imgdiff A.png B.png\n");
        return 2;
    }
    png_uint_32 wa, ha, wb, hb;
    unsigned char *a = read_rgba(argv[1], &wa, &ha);
    unsigned char *b = read_rgba(argv[2], &wb, &hb);
    if (wa != wb || ha != hb) {
        fprintf(stderr, "imgdiff: %s is %ux%u but %s is %ux%u\n", argv[1], wa, ha, argv[2], wb, hb);
        return 2;
    }
    size_t n = (size_t)wa * ha, over1 = 0, over8 = 0;
    unsigned long long sum = 0;
    int max = 0;
    for (size_t i = 0; i < n; i++) {
        int pixel_max = 0;
        for (int c = 0; c < 3; c++) {
            int d = abs((int)a[i * 4 + c] - (int)b[i * 4 + c]);
            sum += d;
            pixel_max = d > pixel_max ? d : pixel_max;
        }
        max = pixel_max > max ? pixel_max : max;
        over1 += pixel_max > 1;
        over8 += pixel_max > 8;
    }
    printf("{\"width\": %u, \"height\": %u, \"max_abs\": %d, \"mean_abs\": %.4f, "
           "\"frac_over_1\": %.6f, \"frac_over_8\": %.6f}\n",
           wa, ha, max, (double)sum / (3.0 * n), (double)over1 / n, (double)over8 / n);
    free(a);
    free(b);
    return 0;
}
