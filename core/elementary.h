/* elementary.h -- the core's own sin, cos and log (elementary.c), for every
 * value that enters the state, so that a run gives the same bits with any
 * compiler, libm and CPU. Internal: tests may include it. */
#ifndef VL_ELEMENTARY_H
#define VL_ELEMENTARY_H

#include <stdint.h>

/* The largest |x| [rad] whose reduction modulo pi/2 is exact here
 * (2^20 pi/2); vl_math_sin and vl_math_cos return NaN beyond it. */
#define VL_MATH_TRIG_MAX 0x1.921fb54442d18p+20

/* Within 1 ulp of the true value (measured against glibc: docs/replay.md). */
double vl_math_sin(double x);  /* |x| <= VL_MATH_TRIG_MAX [rad] */
double vl_math_cos(double x);  /* |x| <= VL_MATH_TRIG_MAX [rad] */
double vl_math_log(double x);  /* natural log; x > 0 (0: -inf, < 0 or NaN: NaN) */

/* Nearest integer to x (ties to even), exact, for |x| < 2^51. */
double vl_math_rint(double x);

/* a * b = *hi + *lo exactly (Dekker's product, no fused multiply-add), for
 * |a|, |b| well inside the double range. */
void vl_math_two_prod(double a, double b, double *hi, double *lo);

/* The phase in turns of a drive of *hi + lo turns per step, k steps after
 * a step whose phase was turns0 [turns], reduced to [-1/2, 1/2]: the whole
 * turns go exactly, the error is a few 2^-53 turns for any |k| < 2^53. */
double vl_math_turns(double turns0, double per_step_hi, double per_step_lo, int64_t k);

#endif
