/* obs.c -- the one place that reads the core's observables for the panels.
 * The core accumulates and fits; this file only copies the numbers out
 * (into buffers the front owns) once per frame. */
#include "tui.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* G(r) bins, owned by the front; grown when a scene has more bins. */
static double *g_r, *g_g;
static size_t g_cap;

void tui_obs_pull(const tui_app *a, tui_obs *o)
{
    memset(o, 0, sizeof *o);
    const vl_world *w = a->w;
    o->samples = vl_obs_samples(w);

    size_t nb = vl_obs_gr_bins(w);
    if (nb > g_cap) {
        free(g_r);
        free(g_g);
        g_r = malloc(nb * sizeof *g_r);
        g_g = malloc(nb * sizeof *g_g);
        g_cap = g_r && g_g ? nb : 0;
    }
    if (nb && nb <= g_cap && o->samples > 0 &&
        vl_obs_get_gr(w, 0, 0, g_r, g_g, NULL, nb) == VL_OK) {
        o->have_gr = 1;
        o->gr_n = nb;
        o->gr_r = g_r;
        o->gr_g = g_g;
    }

    vl_obs_temperature tl, ts;
    if (vl_obs_get_temperature(w, 0, &tl) == VL_OK &&
        (vl_world_scene(w)->n_species < 2 || vl_obs_get_temperature(w, 1, &ts) == VL_OK) &&
        o->samples > 0) {
        o->have_T = 1;
        o->T_L = tl.T_J.mean;
        o->T_L_err = tl.T_J.err;
        o->lb_T_L = tl.T_J.lower_bound;
        if (vl_world_scene(w)->n_species > 1) {
            o->T_s = ts.T_J.mean;
            o->T_s_err = ts.T_J.err;
            o->lb_T_s = ts.T_J.lower_bound;
        } else {
            o->T_s = o->T_s_err = NAN;
        }
    }

    vl_obs_pressure p;
    if (o->samples > 0 && vl_obs_get_pressure(w, &p) == VL_OK) {
        o->have_P = 1;
        o->P = p.P_Pa.mean;
        o->P_err = p.P_Pa.err;
        o->lb_P = p.P_Pa.lower_bound;
        o->P_small = p.P_small_Pa.mean;
        o->P_small_err = p.P_small_Pa.err;
        o->lb_P_small = p.P_small_Pa.lower_bound;
    }

    vl_obs_fit f;
    if (o->samples > 0 && vl_obs_get_depletion(w, &f) == VL_OK && f.points > 0 &&
        isfinite(f.P_over_T_m3)) {
        o->have_fit = 1;
        o->p_over_t = f.P_over_T_m3;
        o->p_over_t_err = f.P_over_T_err_m3;
        o->lb_p_over_t = f.P_over_T_lower_bound;
        o->fit_points = f.points;
        o->fit_chi2_dof = f.chi2_dof;
        if (isfinite(f.T_dep_J.mean)) {
            o->have_Tdep = 1;
            o->T_dep = f.T_dep_J.mean;
            o->T_dep_err = f.T_dep_J.err;
            o->lb_T_dep = f.T_dep_J.lower_bound;
        }
    }

    vl_obs_segregation s;
    if (o->samples > 0 && vl_obs_get_segregation(w, &s) == VL_OK) {
        o->have_seg = 1;
        o->seg = s.fraction;
        o->seg_neighbours = s.neighbours;
    }
}

/* The segregation trace is the core's time series, copied into the app. */
void tui_obs_trace(tui_app *a)
{
    size_t n = vl_obs_series_len(a->w);
    if (n > TUI_TRACE_CAP) n = TUI_TRACE_CAP;
    size_t nt = vl_obs_get_series(a->w, VL_COL_TIME, a->trace_t, n);
    size_t nv = vl_obs_get_series(a->w, VL_COL_SEG_FRACTION, a->trace_v, n);
    a->trace_n = (int)(nt < nv ? nt : nv);
}

void tui_obs_reset(tui_app *a)
{
    vl_obs_reset(a->w);
    a->trace_n = 0;
}
