/* The Embree side of `cargo bench --bench rays`: traces the ray sets that the bench wrote
 * (the same rays our passes trace) through Embree 3 and prints its rays per second.
 * Built by the bench only where Embree is installed (Debian's libembree-dev):
 *   cc -O3 -march=native -fopenmp rays.c -lembree3 -o embree_rays
 * Input (little-endian): u32 triangles, quads, spheres; then 9, 12 and 4 floats each
 * (vertices; parallelogram corners p, p+u, p+u+v, p+v; centre and radius); then u32 sets,
 * and per set u32 kind (0 closest hit, 1 any hit), u32 n and n rays of 8 floats
 * (origin, tnear, direction, tfar). Output, one line per set and API:
 *   set K api single|packet8 rays N hits H median_ms T min_ms T
 * Threads: OpenMP, as many as the machine has (OMP_NUM_THREADS to change). */
#include <embree3/rtcore.h>
#include <math.h>
#include <omp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static FILE *in;
static void read_or_die(void *p, size_t n) {
    if (fread(p, 1, n, in) != n) {
        fprintf(stderr, "embree_rays: truncated input\n");
        exit(2);
    }
}
static uint32_t u32(void) {
    uint32_t v;
    read_or_die(&v, 4);
    return v;
}
static float *floats(size_t n) {
    float *p = malloc(n * sizeof(float) + 16);
    read_or_die(p, n * sizeof(float));
    return p;
}
static double now_ms(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}
static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* One geometry of `count` primitives of `per` vertices (3: triangles, 4: quads) from a
 * flat array of `per` * 3 floats each. */
static void mesh(RTCDevice dev, RTCScene scene, enum RTCGeometryType type, int per, const float *v,
                 uint32_t count) {
    if (count == 0) return;
    RTCGeometry g = rtcNewGeometry(dev, type);
    float *vb = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                        3 * sizeof(float), (size_t)count * per);
    memcpy(vb, v, (size_t)count * per * 3 * sizeof(float));
    unsigned *ib = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0,
                                           per == 3 ? RTC_FORMAT_UINT3 : RTC_FORMAT_UINT4,
                                           per * sizeof(unsigned), count);
    for (size_t i = 0; i < (size_t)count * per; i++) ib[i] = (unsigned)i;
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
}

/* Traces set `r` (n rays) once; returns the hits. */
static long trace(RTCScene scene, int kind, int packet, const float *r, uint32_t n) {
    long hits = 0;
    if (!packet) {
#pragma omp parallel for schedule(dynamic, 1024) reduction(+ : hits)
        for (long i = 0; i < (long)n; i++) {
            const float *q = r + 8 * i;
            struct RTCIntersectContext ctx;
            rtcInitIntersectContext(&ctx);
            struct RTCRayHit rh;
            rh.ray.org_x = q[0], rh.ray.org_y = q[1], rh.ray.org_z = q[2], rh.ray.tnear = q[3];
            rh.ray.dir_x = q[4], rh.ray.dir_y = q[5], rh.ray.dir_z = q[6], rh.ray.tfar = q[7];
            rh.ray.time = 0, rh.ray.mask = 0xffffffff, rh.ray.id = 0, rh.ray.flags = 0;
            if (kind == 0) {
                rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
                rtcIntersect1(scene, &ctx, &rh);
                hits += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
            } else {
                rtcOccluded1(scene, &ctx, &rh.ray);
                hits += rh.ray.tfar < 0.0f;
            }
        }
        return hits;
    }
#pragma omp parallel for schedule(dynamic, 128) reduction(+ : hits)
    for (long b = 0; b < ((long)n + 7) / 8; b++) {
        struct RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
        struct RTCRayHit8 rh;
        int valid[8] __attribute__((aligned(32)));
        for (int k = 0; k < 8; k++) {
            long i = b * 8 + k;
            valid[k] = i < (long)n ? -1 : 0;
            const float *q = r + 8 * (i < (long)n ? i : 0);
            rh.ray.org_x[k] = q[0], rh.ray.org_y[k] = q[1], rh.ray.org_z[k] = q[2];
            rh.ray.tnear[k] = q[3], rh.ray.dir_x[k] = q[4], rh.ray.dir_y[k] = q[5];
            rh.ray.dir_z[k] = q[6], rh.ray.tfar[k] = q[7], rh.ray.time[k] = 0;
            rh.ray.mask[k] = 0xffffffff, rh.ray.id[k] = 0, rh.ray.flags[k] = 0;
            rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        }
        if (kind == 0) {
            rtcIntersect8(valid, scene, &ctx, &rh);
            for (int k = 0; k < 8; k++) hits += valid[k] && rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
        } else {
            rtcOccluded8(valid, scene, &ctx, &rh.ray);
            for (int k = 0; k < 8; k++) hits += valid[k] && rh.ray.tfar[k] < 0.0f;
        }
    }
    return hits;
}

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: embree_rays INPUT REPEATS\n");
        return 2;
    }
    in = fopen(argv[1], "rb");
    if (!in) {
        perror(argv[1]);
        return 2;
    }
    int repeats = atoi(argv[2]);
    uint32_t nt = u32(), nq = u32(), ns = u32();
    float *tri = floats((size_t)nt * 9), *quad = floats((size_t)nq * 12), *sph = floats((size_t)ns * 4);
    RTCDevice dev = rtcNewDevice(NULL);
    if (!dev) {
        fprintf(stderr, "embree_rays: no Embree device (error %d)\n", rtcGetDeviceError(NULL));
        return 2;
    }
    double t0 = now_ms();
    RTCScene scene = rtcNewScene(dev);
    mesh(dev, scene, RTC_GEOMETRY_TYPE_TRIANGLE, 3, tri, nt);
    mesh(dev, scene, RTC_GEOMETRY_TYPE_QUAD, 4, quad, nq);
    if (ns > 0) {
        RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_SPHERE_POINT);
        float *vb = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4,
                                            4 * sizeof(float), ns);
        memcpy(vb, sph, (size_t)ns * 4 * sizeof(float));
        rtcCommitGeometry(g);
        rtcAttachGeometry(scene, g);
        rtcReleaseGeometry(g);
    }
    rtcCommitScene(scene);
    printf("build_ms %.3f threads %d\n", now_ms() - t0, omp_get_max_threads());
    uint32_t sets = u32();
    for (uint32_t s = 0; s < sets; s++) {
        uint32_t kind = u32(), n = u32();
        float *r = floats((size_t)n * 8);
        for (int packet = 0; packet < 2; packet++) {
            double *ms = malloc(sizeof(double) * (repeats + 1));
            long hits = trace(scene, kind, packet, r, n); /* warm-up */
            for (int k = 0; k < repeats; k++) {
                double a = now_ms();
                trace(scene, kind, packet, r, n);
                ms[k] = now_ms() - a;
            }
            qsort(ms, repeats, sizeof(double), cmp);
            printf("set %u api %s rays %u hits %ld median_ms %.3f min_ms %.3f\n", s,
                   packet ? "packet8" : "single", n, hits, ms[repeats / 2], ms[0]);
            free(ms);
        }
        free(r);
    }
    rtcReleaseScene(scene);
    rtcReleaseDevice(dev);
    return 0;
}
