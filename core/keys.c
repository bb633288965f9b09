/* keys.c -- the table of scene keys: each field of vl_scene a preset may
 * set, with its section and name, kind (which also gives the field's C
 * type), unit, allowed range and either/or pair. The preset reader and
 * writer (preset.c) and the scene check (scene.c) both read it, so a range
 * is written once. */
#include "keys.h"

#include <assert.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

static const char *const tangential_names[] = { "coulomb", "history", NULL };
static const char *const integrator_names[] = { "verlet", "verlet-predict", "verlet-edge",
                                                 "verlet-predict-edge", NULL };
static const char *const gr_names[] = { "none", "LL", "LL+Ls", "all", NULL };

#define OFF(field) offsetof(vl_scene, field)
#define BIG_M 1e3                       /* no lab scene is a kilometre wide [m] */
#define MAXP ((double)VL_MAX_PARTICLES) /* most spheres a scene may hold */

const key_def vl__keys[] = {
    { "box", "lx", KK_REAL, KU_LENGTH, 0, BIG_M, 1, OFF(lx_m), KP_NONE, 0, NULL, "box side along x (periodic)" },
    { "box", "ly", KK_REAL, KU_LENGTH, 0, BIG_M, 1, OFF(ly_m), KP_NONE, 0, NULL, "box side along y (periodic)" },
    { "box", "gap", KK_REAL, KU_LENGTH, 0, BIG_M, 1, OFF(gap_m), KP_NONE, 0, NULL, "plate separation h" },
    { "drive", "frequency", KK_REAL, KU_FREQ, 0, 1e6, 0, OFF(frequency_Hz), KP_NONE, 0, NULL, "drive frequency nu" },
    { "drive", "gamma", KK_REAL, KU_NONE, 0, 1e3, 0, OFF(gamma), KP_NONE, 0, NULL, "peak plate acceleration / g" },
    { "drive", "gravity", KK_REAL, KU_ACCEL, 0, 1e4, 0, OFF(gravity_m_s2), KP_NONE, 0, NULL, "g, along -z" },
    { "large", "radius", KK_REAL, KU_LENGTH, 0, BIG_M, 1, OFF(species[0].radius_m), KP_NONE, 0, NULL, "large sphere radius r_L" },
    { "large", "density", KK_REAL, KU_DENSITY, 0, 1e6, 1, OFF(species[0].density_kg_m3), KP_NONE, 0, NULL, "material density" },
    { "large", "volume_fraction", KK_REAL, KU_NONE, 0, 0.74, 0, OFF(species[0].volume_fraction), KP_COUNT_L, 0, NULL, "rho_L = N V / (lx ly gap) (or count)" },
    { "large", "count", KK_I64, KU_NONE, 0, MAXP, 0, OFF(species[0].count), KP_COUNT_L, 1, NULL, "number of large spheres (or volume_fraction)" },
    { "small", "radius", KK_REAL, KU_LENGTH, 0, BIG_M, 1, OFF(species[1].radius_m), KP_NONE, 0, NULL, "small sphere radius r_s" },
    { "small", "density", KK_REAL, KU_DENSITY, 0, 1e6, 1, OFF(species[1].density_kg_m3), KP_NONE, 0, NULL, "material density" },
    { "small", "volume_fraction", KK_REAL, KU_NONE, 0, 0.74, 0, OFF(species[1].volume_fraction), KP_COUNT_S, 0, NULL, "rho_s (or count)" },
    { "small", "count", KK_I64, KU_NONE, 0, MAXP, 0, OFF(species[1].count), KP_COUNT_S, 1, NULL, "number of small spheres (or volume_fraction)" },
    { "contact", "restitution", KK_REAL, KU_NONE, 0, 1, 1, OFF(restitution), KP_NONE, 0, NULL, "e, sphere-sphere" },
    { "contact", "restitution_wall", KK_REAL, KU_NONE, 0, 1, 1, OFF(restitution_wall), KP_NONE, 0, NULL, "e, sphere-plate" },
    { "contact", "contact_time", KK_REAL, KU_TIME, 0, 1, 1, OFF(contact_time_s), KP_STIFFNESS, 0, NULL, "t_c of every pair type (or stiffness)" },
    { "contact", "stiffness", KK_REAL, KU_STIFF, 0, 1e15, 1, OFF(stiffness_N_m), KP_STIFFNESS, 1, NULL, "one k_n for every pair type (or contact_time)" },
    { "contact", "friction", KK_REAL, KU_NONE, 0, 10, 0, OFF(friction), KP_NONE, 0, NULL, "Coulomb mu, sphere-sphere" },
    { "contact", "friction_wall", KK_REAL, KU_NONE, 0, 10, 0, OFF(friction_wall), KP_NONE, 0, NULL, "Coulomb mu, sphere-plate" },
    { "contact", "tangential", KK_ENUM, KU_NONE, 0, 0, 0, OFF(tangential), KP_NONE, 0, tangential_names, "coulomb | history" },
    { "contact", "tangential_stiffness", KK_REAL, KU_NONE, 0, 10, 0, OFF(tangential_stiffness), KP_NONE, 0, NULL, "k_t / k_n (history only)" },
    { "contact", "tangential_damping", KK_REAL, KU_NONE, 0, 100, 0, OFF(tangential_damping), KP_NONE, 0, NULL, "gamma_t / gamma_n" },
    { "run", "seed", KK_U64, KU_NONE, 0, 0, 0, OFF(seed), KP_NONE, 0, NULL, "placement seed (same seed, same bits)" },
    { "run", "steps_per_contact", KK_REAL, KU_NONE, 1, 1e6, 0, OFF(steps_per_contact), KP_DT, 0, NULL, "dt = t_c / this (or dt)" },
    { "run", "dt", KK_REAL, KU_TIME, 0, 1, 1, OFF(dt_s), KP_DT, 1, NULL, "time step (or steps_per_contact)" },
    { "run", "duration", KK_REAL, KU_TIME, 0, 1e9, 1, OFF(duration_s), KP_LENGTH, 1, NULL, "run length (or cycles)" },
    { "run", "cycles", KK_REAL, KU_NONE, 0, 1e12, 1, OFF(cycles), KP_LENGTH, 0, NULL, "run length in drive periods (or duration)" },
    { "run", "warmup", KK_REAL, KU_TIME, 0, 1e9, 0, OFF(warmup_s), KP_NONE, 0, NULL, "observables start after this" },
    { "run", "integrator", KK_ENUM, KU_NONE, 0, 0, 0, OFF(integrator), KP_NONE, 0, integrator_names, "verlet | verlet-predict | verlet-edge | verlet-predict-edge" },
    { "run", "initial_speed", KK_REAL, KU_SPEED, 0, 1e3, 0, OFF(initial_speed_m_s), KP_NONE, 0, NULL, "rms of random initial velocities" },
    { "run", "threads", KK_INT, KU_NONE, 1, VL_MAX_THREADS, 0, OFF(threads), KP_NONE, 0, NULL, "worker threads (same bits at any count)" },
    { "numerics", "skin", KK_REAL, KU_LENGTH, 0, BIG_M, 0, OFF(skin_m), KP_NONE, 0, NULL, "neighbour-list skin; 0: automatic" },
    { "numerics", "max_overlap_fraction", KK_REAL, KU_NONE, 0, 1, 1, OFF(max_overlap_fraction), KP_NONE, 0, NULL, "health: overlap / smaller radius limit" },
    { "numerics", "pair_capacity", KK_I64, KU_NONE, 0, 2147483647.0, 0, OFF(pair_capacity), KP_NONE, 0, NULL, "neighbour-pair table size; 0: automatic" },
    { "measure", "gr", KK_ENUM, KU_NONE, 0, 0, 0, OFF(measure.gr), KP_NONE, 0, gr_names, "none | LL | LL+Ls | all" },
    { "measure", "gr_bin", KK_REAL, KU_LENGTH, 0, BIG_M, 1, OFF(measure.gr_bin_m), KP_NONE, 0, NULL, "G(r) bin width" },
    { "measure", "gr_rmax", KK_REAL, KU_LENGTH, 0, BIG_M, 1, OFF(measure.gr_rmax_m), KP_NONE, 0, NULL, "G(r) range" },
    { "measure", "temperatures", KK_BOOL, KU_NONE, 0, 0, 0, OFF(measure.temperatures), KP_NONE, 0, NULL, "granular temperatures (yes/no)" },
    { "measure", "vdist", KK_BOOL, KU_NONE, 0, 0, 0, OFF(measure.vdist), KP_NONE, 0, NULL, "velocity distributions (yes/no)" },
    { "measure", "vdist_bins", KK_INT, KU_NONE, 2, VL_MAX_GR_BINS, 0, OFF(measure.vdist_bins), KP_NONE, 0, NULL, "velocity histogram bins" },
    { "measure", "vdist_range", KK_REAL, KU_NONE, 0, 100, 1, OFF(measure.vdist_range), KP_NONE, 0, NULL, "histogram half-width in units of v0" },
    { "measure", "pressure", KK_BOOL, KU_NONE, 0, 0, 0, OFF(measure.pressure), KP_NONE, 0, NULL, "virial pressure (yes/no)" },
    { "measure", "depletion_fit", KK_BOOL, KU_NONE, 0, 0, 0, OFF(measure.depletion_fit), KP_NONE, 0, NULL, "fit ln G_LL = (P/T) V_ov (yes/no)" },
    { "measure", "msd", KK_BOOL, KU_NONE, 0, 0, 0, OFF(measure.msd), KP_NONE, 0, NULL, "mean-squared displacement (yes/no)" },
    { "measure", "msd_points", KK_INT, KU_NONE, 2, 1e7, 0, OFF(measure.msd_points), KP_NONE, 0, NULL, "longest MSD / drag lag, in samples (lags log-spaced)" },
    { "measure", "segregation", KK_BOOL, KU_NONE, 0, 0, 0, OFF(measure.segregation), KP_NONE, 0, NULL, "cluster order parameter (yes/no)" },
    { "measure", "energy", KK_BOOL, KU_NONE, 0, 0, 0, OFF(measure.energy), KP_NONE, 0, NULL, "energy balance (yes/no)" },
    { "measure", "sample_every", KK_I64, KU_NONE, 1, 1e15, 0, OFF(measure.sample_every), KP_NONE, 0, NULL, "steps between samples" },
    { "measure", "drag_force", KK_REAL, KU_FORCE, -1e6, 1e6, 0, OFF(measure.drag_force_N), KP_NONE, 0, NULL, "force along +x on tagged large spheres" },
    { "measure", "series_points", KK_INT, KU_NONE, 2, 1e7, 0, OFF(measure.series_points), KP_NONE, 0, NULL, "capacity of the time series" },
    { "measure", "fit_after", KK_REAL, KU_TIME, 0, 1e9, 0, OFF(measure.fit_after_s), KP_NONE, 0, NULL, "D and v_term fitted over lags >= this; 0: later half" },
    { "measure", "drag_count", KK_I64, KU_NONE, 0, MAXP, 0, OFF(measure.drag_count), KP_NONE, 0, NULL, "number of tagged large spheres" },
};

_Static_assert(sizeof vl__keys / sizeof vl__keys[0] == VL_KEY_COUNT, "VL_KEY_COUNT is the table's length");

static const char *const unit_names[] = { "", "m", "s", "Hz", "kg/m^3", "N/m", "N", "m/s^2", "m/s" };

const char *vl__key_unit(const key_def *k) { return unit_names[k->unit]; }

/* The field of k in s, `shift` entries of s->species on from the one the
 * table names (0 for a key outside [large] and [small]). */
static unsigned char *field_of(const vl_scene *s, const key_def *k, int shift)
{
    return (unsigned char *)s + k->offset + (size_t)shift * sizeof(vl_species);
}

int vl__key_species(const key_def *k)
{
    const size_t first = offsetof(vl_scene, species), all = sizeof(((vl_scene *)0)->species);
    if (k->offset < first || k->offset >= first + all) return -1;
    return (int)((k->offset - first) / sizeof(vl_species));
}

double vl__key_get(const vl_scene *s, const key_def *k, int shift)
{
    const unsigned char *f = field_of(s, k, shift);
    switch (k->kind) {
    case KK_REAL: { double x; memcpy(&x, f, sizeof x); return x; }
    case KK_I64: { int64_t x; memcpy(&x, f, sizeof x); return (double)x; }
    case KK_U64: { uint64_t x; memcpy(&x, f, sizeof x); return (double)x; }
    case KK_INT:
    case KK_BOOL:
    case KK_ENUM: { int x; memcpy(&x, f, sizeof x); return x; }
    }
    return 0.0;
}

void vl__key_put(vl_scene *s, const key_def *k, int shift, double v)
{
    unsigned char *f = field_of(s, k, shift);
    switch (k->kind) {
    case KK_REAL: memcpy(f, &v, sizeof v); return;
    case KK_I64: { int64_t x = (int64_t)v; memcpy(f, &x, sizeof x); return; }
    case KK_U64: { uint64_t x = (uint64_t)v; memcpy(f, &x, sizeof x); return; }
    case KK_INT:
    case KK_BOOL:
    case KK_ENUM: { int x = (int)v; memcpy(f, &x, sizeof x); return; }
    }
}

/* The switch member of k's pair. */
static const key_def *switch_of(const key_def *k)
{
    for (size_t i = 0; i < VL_KEY_COUNT; i++)
        if (vl__keys[i].pair == k->pair && vl__keys[i].is_switch) return &vl__keys[i];
    return NULL;
}

/* A switch is given when its field is not its pair's "not given" value:
 * an integer (a count) when >= 0, a real when nonzero (a negative one is
 * given, and out of its range). */
static int switch_given(const vl_scene *s, const key_def *sw, int shift)
{
    const double v = vl__key_get(s, sw, shift);
    return sw->kind == KK_REAL ? v != 0.0 : v >= 0.0;
}

int vl__key_active(const vl_scene *s, const key_def *k, int shift)
{
    if (k->pair == KP_NONE) return 1;
    const key_def *sw = switch_of(k);
    assert(sw); /* every pair has a switch member */
    const int given = switch_given(s, sw, shift);
    return k->is_switch ? given : !given;
}

void vl__key_select(vl_scene *s, const key_def *k)
{
    if (k->pair == KP_NONE || k->is_switch) return;
    const key_def *sw = switch_of(k);
    assert(sw);
    vl__key_put(s, sw, 0, sw->kind == KK_REAL ? 0.0 : -1.0);
}

int vl__key_partner(const key_def *k)
{
    if (k->pair == KP_NONE) return -1;
    for (size_t i = 0; i < VL_KEY_COUNT; i++)
        if (vl__keys[i].pair == k->pair && &vl__keys[i] != k) return (int)i;
    return -1;
}

int vl__key_in_range(const key_def *k, double v)
{
    switch (k->kind) {
    case KK_U64: return 1;
    case KK_BOOL: return v == 0.0 || v == 1.0;
    case KK_ENUM: {
        int n = 0;
        while (k->enums[n]) n++;
        return v >= 0.0 && v < n;
    }
    case KK_REAL:
    case KK_INT:
    case KK_I64: break;
    }
    if (v != v) return 0; /* NaN */
    return (k->lo_open ? v > k->lo : v >= k->lo) && v <= k->hi;
}

void vl__key_describe(const key_def *k, char *buf, size_t len)
{
    switch (k->kind) {
    case KK_BOOL: snprintf(buf, len, "allowed yes or no"); return;
    case KK_U64: snprintf(buf, len, "allowed an integer in [0, 18446744073709551615]"); return;
    case KK_ENUM: {
        size_t off = (size_t)snprintf(buf, len, "allowed");
        for (int i = 0; k->enums[i] && off < len; i++)
            off += (size_t)snprintf(buf + off, len - off, "%s %s", i ? " |" : "", k->enums[i]);
        return;
    }
    case KK_INT:
    case KK_I64:
        snprintf(buf, len, "allowed an integer in [%.15g, %.15g]", k->lo, k->hi);
        return;
    case KK_REAL:
        snprintf(buf, len, "allowed %s%.15g, %.15g]%s%s", k->lo_open ? "(" : "[", k->lo, k->hi,
                 k->unit != KU_NONE ? " " : "", unit_names[k->unit]);
        return;
    }
}
