/* drive.h -- the plates' motion (drive.c): state kept in the world. */
#ifndef VL_DRIVE_H
#define VL_DRIVE_H

#include <stdint.h>

/* A change of Gamma or nu is spread over this many periods of the new
 * frequency (the blend of drive.c). */
#define VL_DRIVE_BLEND_PERIODS 1.0

/* The bottom plate at step n, k = n - step0 (signed: the step before step0
 * too), s = k dt:
 *   z(n) = A sin(2 pi turns(n)) + d(s),  vz(n) = A omega cos(2 pi turns(n)) + d'(s)
 *   turns(n) = turns0 + k nu dt, reduced exactly (vl_math_turns)
 *   d(s) = (a + c s)(1 - s/T)^2 for s < T = blend_steps dt, else 0.
 * A change at step m restarts turns from the phase at m (continuous), sets A
 * and omega to the new values, and a, c so that z and vz at m are those of
 * the motion before the change (d(m) = a, d'(m) = c - 2 a / T); d and d'
 * vanish at s = T. */
typedef struct vl_drive {
    double per_step_hi;   /* [turns] nu dt = per_step_hi + per_step_lo exactly */
    double per_step_lo;   /* [turns] */
    double omega;         /* [rad/s] 2 pi nu */
    double amplitude;     /* [m] A = Gamma g / omega^2 */
    double turns0;        /* [turns] phase at step0, in [-1/2, 1/2] */
    uint64_t step0;       /* step of the last change (0 from init) */
    double blend_a_m;     /* a [m] */
    double blend_c_m_s;   /* c [m/s] */
    double blend_T_s;     /* T [s] */
    uint64_t blend_steps; /* T / dt; 0: no blend */
} vl_drive;

#endif
