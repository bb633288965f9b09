/* drive.c -- the plates' motion: z_bottom = A sin(omega t), the top plate a
 * gap above, with t = n dt from the step count and the phase reduced
 * exactly in turns (vl_math_turns): k nu dt as a double-double, whose whole
 * turns go without rounding, so the phase is right to a few 2^-53 turns at
 * any step, with our own sin and cos (elementary.c) on |x| <= pi. (The
 * integer step modulo steps per period would be exact too, but only when
 * the period is a whole number of steps: the default dt = t_c/50 gives
 * 33,333.3 steps per period at 30 Hz.)
 *
 * A change of Gamma or nu (vl_world_set_param, live from the TUI or a
 * recording) keeps the plates' position and velocity continuous: the
 * phase runs on from where it was, the amplitude and frequency take their
 * new values at once, and the difference of position and velocity between
 * the motion before and the new sinusoid at that step is carried by a
 * blend d(s) = (a + c s)(1 - s/T)^2 that starts with those differences and
 * vanishes, with its slope, after T = one period of the new frequency
 * (drive.h). Physically: a shaker whose amplitude control settles over one
 * cycle instead of jumping; the plates' extra acceleration during the blend
 * is of the order of the change times g (|d''| <= 6|a|/T^2 + 4|c|/T), there
 * is no impulse, and no drift of the mean position remains after T. (A
 * jump of Gamma by 0.1 at 30 Hz moved the plates by up to 28 um at once
 * before: an impulsive overlap of 2 % of r_s.) */
#include "internal.h"
#include "elementary.h"

#define TWO_PI 0x1.921fb54442d18p+2 /* 2 pi rounded [rad per turn] */

/* The sinusoid of the current amplitude and frequency at step n. */
static void sinusoid(const vl_world *w, int64_t k, double *z, double *vz)
{
    const vl_drive *d = &w->drive;
    const double theta = TWO_PI * vl_math_turns(d->turns0, d->per_step_hi, d->per_step_lo, k);
    *z = d->amplitude * vl_math_sin(theta);
    *vz = d->amplitude * d->omega * vl_math_cos(theta);
}

void vl__plate(const vl_world *w, uint64_t step, double *z, double *vz)
{
    const vl_drive *d = &w->drive;
    /* signed: the edge correction asks for the step before the last change
       (and before step 0) */
    const int64_t k = (int64_t)(step - d->step0);
    sinusoid(w, k, z, vz);
    if (d->blend_steps > 0 && k < (int64_t)d->blend_steps) {
        const double s = (double)k * w->dt, T = d->blend_T_s;
        const double u = 1.0 - s / T, p = d->blend_a_m + d->blend_c_m_s * s;
        *z += p * u * u;
        *vz += d->blend_c_m_s * u * u - 2.0 * p * u / T;
    }
}

/* Amplitude, frequency and the steps per turn of (gamma, freq), phase
 * turns0 from step w->step; no blend. */
static void set_motion(vl_world *w, double gamma, double freq, double turns0)
{
    vl_drive *d = &w->drive;
    w->param[VL_PARAM_GAMMA] = gamma;
    w->param[VL_PARAM_FREQUENCY] = freq;
    d->omega = TWO_PI * freq;
    d->amplitude = d->omega > 0.0 ? gamma * w->gravity / (d->omega * d->omega) : 0.0;
    vl_math_two_prod(freq, w->dt, &d->per_step_hi, &d->per_step_lo);
    d->turns0 = turns0;
    d->step0 = w->step;
    d->blend_a_m = d->blend_c_m_s = d->blend_T_s = 0.0;
    d->blend_steps = 0;
}

void vl__drive_init(vl_world *w, double gamma, double freq) { set_motion(w, gamma, freq, 0.0); }

void vl__drive_set(vl_world *w, double gamma, double freq)
{
    vl_drive *d = &w->drive;
    double z0, v0; /* the motion before the change, at this step */
    vl__plate(w, w->step, &z0, &v0);
    const double turns = vl_math_turns(d->turns0, d->per_step_hi, d->per_step_lo,
                                       (int64_t)(w->step - d->step0));
    set_motion(w, gamma, freq, turns);
    double z1, v1; /* the new sinusoid there */
    sinusoid(w, 0, &z1, &v1);
    const double a = z0 - z1, dv = v0 - v1;
    if (a == 0.0 && dv == 0.0) return;
    /* one period of the new frequency, a whole number of steps (at least 1) */
    const double steps = freq > 0.0 ? vl_math_rint(VL_DRIVE_BLEND_PERIODS / (freq * w->dt)) : 1.0;
    d->blend_steps = steps >= 1.0 ? (uint64_t)steps : 1;
    d->blend_T_s = (double)d->blend_steps * w->dt;
    d->blend_a_m = a;
    d->blend_c_m_s = dv + 2.0 * a / d->blend_T_s;
}
