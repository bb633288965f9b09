/* drive.c -- the plates: their position and speed at a step, and the drive
 * (amplitude, frequency and phase) they follow. */
#include "internal.h"

#include <math.h>

void vl__plate(const vl_world *w, uint64_t step, double *z, double *vz)
{
    double phase = w->phase0 + w->omega * ((double)(step - w->phase_step0) * w->dt);
    *z = w->amplitude * sin(phase);
    *vz = w->amplitude * w->omega * cos(phase);
}

void vl__drive_set(vl_world *w, double gamma, double freq)
{
    /* keep the plate's phase continuous across a frequency change */
    double phase = w->phase0 + w->omega * ((double)(w->step - w->phase_step0) * w->dt);
    w->param[VL_PARAM_GAMMA] = gamma;
    w->param[VL_PARAM_FREQUENCY] = freq;
    w->omega = 2.0 * M_PI * freq;
    w->amplitude = w->omega > 0.0 ? gamma * w->gravity / (w->omega * w->omega) : 0.0;
    w->phase0 = fmod(phase, 2.0 * M_PI);
    w->phase_step0 = w->step;
}
