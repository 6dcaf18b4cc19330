/* The receding-floor benchmark of issue 3 rendered by Mesa (OSMesa; llvmpipe when
 * GALLIUM_DRIVER=llvmpipe, threads from LP_NUM_THREADS), for frame-time ratios and for a
 * PSNR comparison of the pixels with textura's.
 *
 *   cc -O2 bench/osmesa_floor.c -o /tmp/osmesa_floor -lOSMesa -lGLU -lGL
 *   LP_NUM_THREADS=2 /tmp/osmesa_floor 1024 20 /tmp/mesa_floor.ppm
 *
 * Prints "<ms> ms/frame" (median of the frames after one warm-up frame) on its last line. */
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glu.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + t.tv_nsec * 1e-9;
}

static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv) {
    int size = argc > 1 ? atoi(argv[1]) : 1024;
    int frames = argc > 2 ? atoi(argv[2]) : 20;
    const char *out = argc > 3 ? argv[3] : NULL;
    OSMesaContext ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, NULL);
    unsigned char *buf = malloc((size_t)size * size * 4);
    if (!ctx || !buf || !OSMesaMakeCurrent(ctx, buf, GL_UNSIGNED_BYTE, size, size)) {
        fprintf(stderr, "cannot create an OSMesa context\n");
        return 1;
    }
    fprintf(stderr, "GL_RENDERER: %s\n", glGetString(GL_RENDERER));
    /* 256x256 checker, 8x8 checks, white at texel (0,0). */
    static unsigned char tex[256 * 256 * 4];
    for (int j = 0; j < 256; j++)
        for (int i = 0; i < 256; i++) {
            unsigned char v = ((i * 8 / 256 + j * 8 / 256) % 2 == 0) ? 255 : 0;
            unsigned char *p = tex + 4 * (j * 256 + i);
            p[0] = p[1] = p[2] = v;
            p[3] = 255;
        }
    GLuint t;
    glGenTextures(1, &t);
    glBindTexture(GL_TEXTURE_2D, t);
    gluBuild2DMipmaps(GL_TEXTURE_2D, GL_RGBA8, 256, 256, GL_RGBA, GL_UNSIGNED_BYTE, tex);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_REPLACE);
    glEnable(GL_TEXTURE_2D);
    glEnable(GL_DEPTH_TEST);
    glViewport(0, 0, size, size);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    gluPerspective(60.0, 1.0, 0.1, 200.0);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    gluLookAt(0, 1, 0, 0, 0.6, -10, 0, 1, 0);
    double *times = malloc(sizeof(double) * (frames + 1));
    for (int f = 0; f <= frames; f++) {
        double t0 = now();
        glClearColor(0, 0, 0, 0);
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        glBegin(GL_QUADS);
        glTexCoord2f(0, 0);   glVertex3f(-50, 0, -50);
        glTexCoord2f(0, 50);  glVertex3f(-50, 0, 50);
        glTexCoord2f(50, 50); glVertex3f(50, 0, 50);
        glTexCoord2f(50, 0);  glVertex3f(50, 0, -50);
        glEnd();
        glFinish();
        times[f] = now() - t0;
    }
    qsort(times + 1, frames, sizeof(double), cmp);
    if (out) {
        FILE *fp = fopen(out, "wb");
        fprintf(fp, "P6\n%d %d\n255\n", size, size);
        for (int y = size - 1; y >= 0; y--)
            for (int x = 0; x < size; x++) fwrite(buf + 4 * ((size_t)y * size + x), 1, 3, fp);
        fclose(fp);
    }
    printf("%.3f ms/frame\n", times[1 + frames / 2] * 1e3);
    return 0;
}
