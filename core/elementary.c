/* elementary.c -- sin, cos and log of our own, for everything that enters
 * the state: the plates' position and velocity (sin, cos), the contact
 * constants (log of the restitution) and the normal deviates of the initial
 * velocities (log, cos). libm's differ between libms, versions and CPU
 * features (glibc picks FMA variants at run time; musl's are others), so a
 * recording made on one machine would not replay on another.
 *
 * Only IEEE-exact operations: +, -, *, / (each correctly rounded by every
 * IEEE 754 machine in round-to-nearest) and exact operations on the bits of
 * a double (its exponent), evaluated in double (FLT_EVAL_METHOD 0: SSE2 on
 * x86-64, aarch64; checked below) and never contracted into fused
 * multiply-adds (the Makefile's -ffp-contract=off: an FMA rounds once where
 * the text rounds twice, which changes bits). The algorithms and
 * coefficients are fdlibm's (Sun Microsystems, 1993: "Permission to use,
 * copy, modify, and distribute this software is freely granted, provided
 * that this notice is preserved"), in the form FreeBSD's msun and musl
 * use: minimax polynomials on [-pi/4, pi/4] and, for log, on
 * [sqrt(2)/2, sqrt(2)], each documented there to err by less than 1 ulp.
 *
 * Accuracy, measured by tests/test_elementary.c against glibc (which rounds
 * these nearly always correctly) over the ranges used, densely at random and
 * at the edges: at most 1 ulp apart (docs/replay.md gives the numbers).
 *
 * Argument reduction: x - n pi/2 in three stages of 33-bit pieces of pi/2
 * (Cody and Waite), each product n * piece exact for |n| <= 2^20, so the
 * reduced argument is right to about 2^-118 relative to x, which covers
 * every double up to 2^20 pi/2 (VL_MATH_TRIG_MAX); beyond it NaN. The drive
 * passes |x| <= pi (its phase is reduced exactly in turns, vl_math_turns),
 * the normal deviates 0 <= x < 2 pi. */
#include "elementary.h"

#include <float.h>
#include <math.h> /* NAN, INFINITY: constants only, no libm call */
#include <string.h>

#if !defined(FLT_EVAL_METHOD) || FLT_EVAL_METHOD != 0
#error "elementary.c needs double expressions evaluated in double (FLT_EVAL_METHOD 0)"
#endif

static uint64_t bits_of(double x)
{
    uint64_t u;
    memcpy(&u, &x, sizeof u);
    return u;
}

static double double_of(uint64_t u)
{
    double x;
    memcpy(&x, &u, sizeof x);
    return x;
}

/* 2^52: adding and subtracting it rounds a smaller |x| to an integer */
#define ROUND_SHIFT 0x1p52

double vl_math_rint(double x)
{
    const double a = x < 0.0 ? -x : x;
    if (!(a < ROUND_SHIFT)) return x; /* an integer already, or Inf or NaN */
    const double r = (a + ROUND_SHIFT) - ROUND_SHIFT;
    return x < 0.0 ? -r : r;
}

/* Veltkamp's split: a = hi + lo, each with at most 26 significant bits. */
#define SPLIT_FACTOR 134217729.0 /* 2^27 + 1 */

static void split(double a, double *hi, double *lo)
{
    const double c = SPLIT_FACTOR * a;
    const double h = c - (c - a);
    *hi = h;
    *lo = a - h;
}

void vl_math_two_prod(double a, double b, double *hi, double *lo)
{
    double ah, al, bh, bl;
    const double p = a * b;
    split(a, &ah, &al);
    split(b, &bh, &bl);
    *hi = p;
    *lo = ((ah * bh - p) + ah * bl + al * bh) + al * bl;
}

double vl_math_turns(double turns0, double per_step_hi, double per_step_lo, int64_t k)
{
    const double kd = (double)k; /* exact for |k| < 2^53 */
    double p, pe;
    vl_math_two_prod(kd, per_step_hi, &p, &pe); /* k * hi = p + pe exactly */
    /* p's fractional part is a double: the whole turns go without rounding */
    const double f = p - vl_math_rint(p);
    const double t = (f + (pe + kd * per_step_lo)) + turns0;
    return t - vl_math_rint(t);
}

/* ----------------------------------------------------------- sin and cos */

/* sin x ~ x + S1 x^3 + ... + S6 x^13 and cos x ~ 1 - x^2/2 + C1 x^4 + ... +
 * C6 x^14 on [-pi/4, pi/4] (fdlibm's __kernel_sin, __kernel_cos) */
static const double S1 = -0x1.5555555555549p-3, S2 = 0x1.111111110f8a6p-7,
                    S3 = -0x1.a01a019c161d5p-13, S4 = 0x1.71de357b1fe7dp-19,
                    S5 = -0x1.ae5e68a2b9cebp-26, S6 = 0x1.5d93a5acfd57cp-33;
static const double C1 = 0x1.555555555554cp-5, C2 = -0x1.6c16c16c15177p-10,
                    C3 = 0x1.a01a019cb159p-16, C4 = -0x1.27e4f809c52adp-22,
                    C5 = 0x1.1ee9ebdb4b1c4p-29, C6 = -0x1.8fae9be8838d4p-37;

/* 2/pi, and pi/2 as PIO2_1 + PIO2_2 + PIO2_3 + PIO2_3T: the first three with
 * 33 significant bits (so n * piece is exact for |n| <= 2^20), each T the
 * rest of pi/2 after the pieces before it */
static const double INV_PIO2 = 0x1.45f306dc9c883p-1;
static const double PIO2_1 = 0x1.921fb544p+0, PIO2_1T = 0x1.0b4611a626331p-34;
static const double PIO2_2 = 0x1.0b4611a6p-34, PIO2_2T = 0x1.3198a2e037073p-69;
static const double PIO2_3 = 0x1.3198a2ep-69, PIO2_3T = 0x1.b839a252049c1p-104;
static const double PIO4 = 0x1.921fb54442d18p-1;

/* Bits lost to cancellation after which the next stage of pi/2 is taken. */
#define REDUCE_STAGE2_BITS 16
#define REDUCE_STAGE3_BITS 49

/* sin(x + y), |x + y| <= ~pi/4, y a tail below half an ulp of x (tail:
 * whether there is one; without, the shorter form fdlibm uses) */
static double kernel_sin(double x, double y, int tail)
{
    const double z = x * x, w = z * z;
    const double r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    const double v = z * x;
    if (!tail) return x + v * (S1 + z * r);
    return x - ((z * (0.5 * y - v * r) - y) - v * S1);
}

/* cos(x + y), as kernel_sin */
static double kernel_cos(double x, double y)
{
    const double z = x * x, w = z * z;
    const double r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    const double hz = 0.5 * z, u = 1.0 - hz;
    return u + (((1.0 - u) - hz) + (z * r - x * y));
}

static int exponent_of(double x) { return (int)((bits_of(x) >> 52) & 0x7ff); }

/* x = n pi/2 + (*y0 + *y1), |*y0 + *y1| <= ~pi/4, for |x| <= VL_MATH_TRIG_MAX
 * (fdlibm's __rem_pio2, medium case). */
static int reduce_pio2(double x, double *y0, double *y1)
{
    const double fn = vl_math_rint(x * INV_PIO2);
    const int n = (int)fn;
    double r = x - fn * PIO2_1; /* exact: fn * PIO2_1 is, and x is within a factor 2 of it */
    double w = fn * PIO2_1T;
    double y = r - w;
    const int ex = exponent_of(x);
    if (ex - exponent_of(y) > REDUCE_STAGE2_BITS) { /* cancellation: the next 33 bits */
        double t = r;
        w = fn * PIO2_2;
        r = t - w;
        w = fn * PIO2_2T - ((t - r) - w);
        y = r - w;
        if (ex - exponent_of(y) > REDUCE_STAGE3_BITS) {
            t = r;
            w = fn * PIO2_3;
            r = t - w;
            w = fn * PIO2_3T - ((t - r) - w);
            y = r - w;
        }
    }
    *y0 = y;
    *y1 = (r - y) - w;
    return n;
}

double vl_math_sin(double x)
{
    const double a = x < 0.0 ? -x : x;
    if (a <= PIO4) return kernel_sin(x, 0.0, 0);
    if (!(a <= VL_MATH_TRIG_MAX)) return NAN; /* outside the exact reduction, Inf, NaN */
    double y0, y1;
    switch (reduce_pio2(x, &y0, &y1) & 3) {
    case 0: return kernel_sin(y0, y1, 1);
    case 1: return kernel_cos(y0, y1);
    case 2: return -kernel_sin(y0, y1, 1);
    default: return -kernel_cos(y0, y1);
    }
}

double vl_math_cos(double x)
{
    const double a = x < 0.0 ? -x : x;
    if (a <= PIO4) return kernel_cos(x, 0.0);
    if (!(a <= VL_MATH_TRIG_MAX)) return NAN;
    double y0, y1;
    switch (reduce_pio2(x, &y0, &y1) & 3) {
    case 0: return kernel_cos(y0, y1);
    case 1: return -kernel_sin(y0, y1, 1);
    case 2: return -kernel_cos(y0, y1);
    default: return kernel_sin(y0, y1, 1);
    }
}

/* ------------------------------------------------------------------- log */

/* log x = k ln 2 + log(1 + f), 1 + f in [sqrt(2)/2, sqrt(2)]; log(1 + f) =
 * f - f^2/2 + s (f^2/2 + R(s^2)), s = f / (2 + f) (fdlibm's __ieee754_log).
 * ln 2 = LN2_HI + LN2_LO, LN2_HI with trailing zeros so k LN2_HI is exact. */
static const double LN2_HI = 0x1.62e42feep-1, LN2_LO = 0x1.a39ef35793c76p-33;
static const double LG1 = 0x1.5555555555593p-1, LG2 = 0x1.999999997fa04p-2,
                    LG3 = 0x1.2492494229359p-2, LG4 = 0x1.c71c51d8e78afp-3,
                    LG5 = 0x1.7466496cb03dep-3, LG6 = 0x1.39a09d078c69fp-3,
                    LG7 = 0x1.2f112df3e5244p-3;

/* High words: the smallest normal, +Inf, 1.0, and that of sqrt(2)/2, where
 * the reduction moves the exponent on by one. */
#define HI_MIN_NORMAL 0x00100000u
#define HI_INF 0x7ff00000u
#define HI_ONE 0x3ff00000u
#define HI_SQRT1_2 0x3fe6a09eu
#define SUBNORMAL_SCALE 0x1p54 /* brings a subnormal into the normal range */
#define SUBNORMAL_SCALE_LOG2 54

double vl_math_log(double x)
{
    uint64_t u = bits_of(x);
    uint32_t hx = (uint32_t)(u >> 32);
    int k = 0;
    if (hx < HI_MIN_NORMAL || (hx >> 31)) {
        if ((u << 1) == 0) return -INFINITY; /* +-0 */
        if (hx >> 31) return NAN;            /* x < 0 */
        k -= SUBNORMAL_SCALE_LOG2;           /* subnormal */
        x *= SUBNORMAL_SCALE;
        u = bits_of(x);
        hx = (uint32_t)(u >> 32);
    } else if (hx >= HI_INF) {
        return x; /* +Inf or NaN */
    } else if (hx == HI_ONE && (u << 32) == 0) {
        return 0.0;
    }
    /* x = 2^k (1 + f), 1 + f in [sqrt(2)/2, sqrt(2)) */
    hx += HI_ONE - HI_SQRT1_2;
    k += (int)(hx >> 20) - 0x3ff;
    hx = (hx & 0x000fffffu) + HI_SQRT1_2;
    x = double_of((uint64_t)hx << 32 | (u & 0xffffffffu));
    const double f = x - 1.0, hfsq = 0.5 * f * f;
    const double s = f / (2.0 + f), z = s * s, w = z * z;
    const double t1 = w * (LG2 + w * (LG4 + w * LG6));
    const double t2 = z * (LG1 + w * (LG3 + w * (LG5 + w * LG7)));
    const double R = t2 + t1, dk = (double)k;
    return s * (hfsq + R) + dk * LN2_LO - hfsq + f + dk * LN2_HI;
}
