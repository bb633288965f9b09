/* rng.c -- xoshiro256** (Blackman & Vigna), seeded through splitmix64.
 * Own code rather than GSL's so that the state is four words the world
 * hash and snapshot cover directly. */
#include "internal.h"
#include "elementary.h"

#include <math.h>

static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

void vl__rng_seed(uint64_t s[4], uint64_t seed)
{
    uint64_t x = seed;
    for (int i = 0; i < 4; i++) s[i] = splitmix64(&x);
}

static inline uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

uint64_t vl__rng_next(uint64_t s[4])
{
    uint64_t result = rotl(s[1] * 5, 7) * 9;
    uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
}

double vl__rng_uniform(uint64_t s[4])
{
    return (double)(vl__rng_next(s) >> 11) * 0x1.0p-53;
}

/* Box-Muller without caching the second value, so the state stays 4 words. */
double vl__rng_normal(uint64_t s[4])
{
    double u1 = 1.0 - vl__rng_uniform(s); /* (0, 1] */
    double u2 = vl__rng_uniform(s);
    return sqrt(-2.0 * vl_math_log(u1)) * vl_math_cos(2.0 * M_PI * u2); /* our own: replay anywhere */
}
