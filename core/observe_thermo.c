/* observe_thermo.c -- the plain averages' getters: granular temperatures,
 * velocity distributions with their kurtosis, and the virial pressure (the
 * sampling itself is in observe.c's vl__obs_sample). */
#include "observe.h"

#include <math.h>

vl_code vl_obs_get_temperature(const vl_world *w, int k, vl_obs_temperature *out)
{
    obs_layout L;
    if (!layout_of(w, &L) || L.q_T < 0 || k < 0 || k >= L.ns) return VL_ERR_INPUT;
    const int floor_level = vl__obs_floor(w, &L);
    out->T_J = vl__obs_blocked_floor(w, &L, L.q_T + 2 * k, floor_level);
    out->Tz_J = vl__obs_blocked_floor(w, &L, L.q_T + 2 * k + 1, floor_level);
    return VL_OK;
}

vl_code vl_obs_get_vdist(const vl_world *w, int k, double *c, double *P, double *P_err, double *gauss,
                     size_t n, vl_obs_vdist_info *info)
{
    obs_layout L;
    if (!layout_of(w, &L) || !L.vbins || k < 0 || k >= L.ns) return VL_ERR_INPUT;
    if ((c || P || P_err || gauss) && n < L.vbins) return VL_ERR_INPUT;
    const obs_head *H = head(w);
    const double range = w->scene.measure.vdist_range, width = 2.0 * range / (double)L.vbins;
    const double *hist = PTR(w, L.o_vhist, double) + (size_t)k * L.vbins;
    const double total = H->vdist_total[k];
    for (size_t b = 0; b < L.vbins; b++) {
        double cb = -range + width * ((double)b + 0.5);
        double norm = total > 0.0 ? 1.0 / (total * width) : NAN;
        if (c) c[b] = cb;
        if (P) P[b] = hist[b] * norm;
        if (P_err) P_err[b] = sqrt(hist[b]) * norm;
        if (gauss) gauss[b] = exp(-0.5 * cb * cb) / sqrt(2.0 * M_PI);
    }
    if (info) {
        info->bins = L.vbins;
        info->kurtosis = vl__obs_blocked(w, &L, L.q_kurt + 2 * k);
        info->outside = total > 0.0 ? H->vdist_out[k] / total : NAN;
        info->v0_m_s = sqrt(vl__obs_blocked(w, &L, L.q_kurt + 2 * k + 1).mean);
    }
    return VL_OK;
}

vl_code vl_obs_get_pressure(const vl_world *w, vl_obs_pressure *out)
{
    obs_layout L;
    if (!layout_of(w, &L) || L.q_P < 0) return VL_ERR_INPUT;
    const int floor_level = vl__obs_floor(w, &L);
    out->P_Pa = vl__obs_blocked_floor(w, &L, L.q_P, floor_level);
    out->P_small_Pa = vl__obs_blocked_floor(w, &L, L.q_P + 1, floor_level);
    if (L.ns < 2) {
        const vl_obs_value nan = { NAN, NAN, NAN, NAN, 1 };
        out->P_small_Pa = nan;
    }
    return VL_OK;
}
