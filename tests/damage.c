/*
 * damage.c - write randomly damaged copies of a file (tests/damage_test.sh).
 *
 *   damage IN OUTDIR SEED COUNT [SPAN]
 *
 * Writes OUTDIR/d<i>.h5, i = 0..COUNT-1: copies of IN in which 1 to 8
 * bytes at random offsets within the first SPAN bytes (default 122880 =
 * 120 KB, or the whole file if shorter) are overwritten with random
 * values.  Deterministic: the same SEED gives the same files on every
 * machine (xorshift64*, not the C library's rand).  Prints one line per
 * file: "d<i>.h5 offset:value ...".
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static uint64_t rng_state;

static uint64_t next(void)
{
    uint64_t x = rng_state;
    x ^= x >> 12;
    x ^= x << 25;
    x ^= x >> 27;
    rng_state = x;
    return x * 0x2545F4914F6CDD1DULL;
}

int main(int argc, char **argv)
{
    if (argc < 5) {
        fputs("usage: damage IN OUTDIR SEED COUNT [SPAN]\n", stderr);
        return 64;
    }
    FILE *f = fopen(argv[1], "rb");
    if (!f) {
        perror(argv[1]);
        return 66;
    }
    fseek(f, 0, SEEK_END);
    long size = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *buf = malloc(size > 0 ? (size_t)size : 1);
    if (!buf || fread(buf, 1, (size_t)size, f) != (size_t)size) {
        fprintf(stderr, "%s: cannot read\n", argv[1]);
        return 74;
    }
    fclose(f);
    rng_state = strtoull(argv[3], NULL, 10) * 0x9E3779B97F4A7C15ULL + 1;
    long count = atol(argv[4]);
    long span = argc > 5 ? atol(argv[5]) : 122880;
    if (span > size)
        span = size;
    if (span < 1)
        return 65;
    unsigned char *copy = malloc((size_t)size);
    for (long i = 0; i < count; i++) {
        char path[4096];
        memcpy(copy, buf, (size_t)size);
        snprintf(path, sizeof path, "%s/d%ld.h5", argv[2], i);
        printf("d%ld.h5", i);
        int nb = 1 + (int)(next() % 8);
        for (int k = 0; k < nb; k++) {
            long off = (long)(next() % (uint64_t)span);
            unsigned char v = (unsigned char)next();
            if (v == copy[off])
                v ^= 0xff; /* always a change */
            copy[off] = v;
            printf(" %ld:%u", off, v);
        }
        putchar('\n');
        FILE *o = fopen(path, "wb");
        if (!o || fwrite(copy, 1, (size_t)size, o) != (size_t)size ||
            fclose(o) != 0) {
            perror(path);
            return 73;
        }
    }
    free(copy);
    free(buf);
    return 0;
}
