/* scene.c -- scene defaults, validation (the ranges of the key table in
 * keys.c, then the rules between fields) and the contact laws derived from it. */
#include "keys.h"
#include "elementary.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

/* The paper's common parameters (Fig. 2 caption). */
#define PAPER_RADIUS_LARGE_M 4.0e-3
#define PAPER_SIZE_RATIO 3.33
#define PAPER_GAP_OVER_RL 2.3
#define STEEL_DENSITY_KG_M3 7800.0
#define PAPER_FREQUENCY_HZ 30.0
#define PAPER_GAMMA 3.5
#define STANDARD_GRAVITY_M_S2 9.81
#define PAPER_RESTITUTION 0.9
#define DEFAULT_CONTACT_TIME_S 5.0e-5
#define DEFAULT_STEPS_PER_CONTACT 50.0
#define DEFAULT_FRICTION 0.2
#define DEFAULT_BOX_M 0.080
#define VL_MAX_SKIN_OVER_RMAX 4.0 /* a larger skin only lists pairs that never touch */

vl_scene vl_scene_default(void)
{
    vl_scene s;
    memset(&s, 0, sizeof s);
    s.lx_m = DEFAULT_BOX_M;
    s.ly_m = DEFAULT_BOX_M;
    s.gap_m = PAPER_GAP_OVER_RL * PAPER_RADIUS_LARGE_M;
    s.frequency_Hz = PAPER_FREQUENCY_HZ;
    s.gamma = PAPER_GAMMA;
    s.gravity_m_s2 = STANDARD_GRAVITY_M_S2;
    s.n_species = 2;
    s.species[0] = (vl_species){ PAPER_RADIUS_LARGE_M, STEEL_DENSITY_KG_M3, -1, 0.132 };
    s.species[1] = (vl_species){ PAPER_RADIUS_LARGE_M / PAPER_SIZE_RATIO, STEEL_DENSITY_KG_M3,
                                 -1, 0.080 };
    s.restitution = PAPER_RESTITUTION;
    s.restitution_wall = PAPER_RESTITUTION;
    s.contact_time_s = DEFAULT_CONTACT_TIME_S;
    s.stiffness_N_m = 0.0;
    s.friction = DEFAULT_FRICTION;
    s.friction_wall = DEFAULT_FRICTION;
    s.tangential = VL_TANGENTIAL_COULOMB;
    s.tangential_stiffness = 2.0 / 7.0; /* the ratio that makes normal and
                                            tangential periods match */
    s.tangential_damping = 0.5;
    s.seed = 1;
    s.dt_s = 0.0;
    s.steps_per_contact = DEFAULT_STEPS_PER_CONTACT;
    s.duration_s = 0.0;
    s.cycles = 100.0;
    s.warmup_s = 0.0;
    /* smallest worst-phase restitution and contact-time errors of the four (docs/accuracy.md) */
    s.integrator = VL_INTEGRATOR_VERLET_PREDICT_EDGE;
    s.initial_speed_m_s = 0.0;
    s.skin_m = 0.0;
    s.max_overlap_fraction = 0.10;
    s.threads = 1;
    s.measure.gr = VL_GR_NONE;
    s.measure.gr_bin_m = 0.1e-3;
    s.measure.gr_rmax_m = 20e-3;
    s.measure.vdist_bins = 61;
    s.measure.vdist_range = 5.0;
    s.measure.msd_points = 1000;
    s.measure.series_points = 2000;
    s.measure.fit_after_s = 0.0;
    s.measure.sample_every = 100;
    return s;
}

const char *vl_code_name(vl_code code)
{
    switch (code) {
    case VL_OK: return "ok";
    case VL_ERR_INPUT: return "bad input";
    case VL_ERR_PLACEMENT: return "placement failed";
    case VL_ERR_MEMORY: return "memory block too small";
    case VL_ERR_NUMERIC: return "numerical failure";
    case VL_ERR_ESCAPE: return "particle escaped";
    case VL_ERR_OVERFLOW: return "table overflow";
    case VL_ERR_SNAPSHOT: return "snapshot mismatch";
    }
    return "unknown";
}

void vl__set_msg(char *msg, size_t len, const char *fmt, ...)
{
    if (!msg || !len) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, len, fmt, ap);
    va_end(ap);
}

/* A scene check's failure: the message, and VL_ERR_INPUT. */
#define fail(msg, len, ...) (vl__set_msg((msg), (len), __VA_ARGS__), VL_ERR_INPUT)

double vl_sphere_volume(double r) { return 4.0 / 3.0 * M_PI * r * r * r; }

int64_t vl_scene_count(const vl_scene *s, int k)
{
    const vl_species *sp = &s->species[k];
    if (sp->count >= 0) return sp->count;
    double v = s->lx_m * s->ly_m * s->gap_m;
    return (int64_t)llround(sp->volume_fraction * v / vl_sphere_volume(sp->radius_m));
}

double vl_scene_dt(const vl_scene *s)
{
    if (s->dt_s > 0.0) return s->dt_s;
    double tc = s->contact_time_s;
    if (s->stiffness_N_m > 0.0) { /* the shortest contact sets dt */
        tc = INFINITY;
        for (int a = 0; a < s->n_species; a++)
            for (int b = -1; b < s->n_species; b++) {
                vl_contact_law law = vl_scene_contact_law(s, a, b);
                if (law.t_c_s < tc) tc = law.t_c_s;
            }
    }
    return tc / s->steps_per_contact;
}

vl_contact_law vl_scene_contact_law(const vl_scene *s, int a, int b)
{
    vl_contact_law law;
    double ma = s->species[a].density_kg_m3 * vl_sphere_volume(s->species[a].radius_m);
    double e = b < 0 ? s->restitution_wall : s->restitution;
    if (b < 0) {
        law.m_eff_kg = ma;
    } else {
        double mb = s->species[b].density_kg_m3 * vl_sphere_volume(s->species[b].radius_m);
        law.m_eff_kg = ma * mb / (ma + mb);
    }
    double ln_e = vl_math_log(e); /* our own: the same constants with any libm */
    if (s->stiffness_N_m > 0.0) {
        /* one k_n; damping from e: beta = c w0 / sqrt(1 + c^2), c = -ln e / pi */
        double c = -ln_e / M_PI;
        double w0 = sqrt(s->stiffness_N_m / law.m_eff_kg);
        double beta = c * w0 / sqrt(1.0 + c * c);
        law.k_n_N_m = s->stiffness_N_m;
        law.gamma_n_kg_s = 2.0 * law.m_eff_kg * beta;
        law.t_c_s = M_PI / sqrt(w0 * w0 - beta * beta);
    } else {
        double tc = s->contact_time_s;
        law.k_n_N_m = law.m_eff_kg * (M_PI * M_PI + ln_e * ln_e) / (tc * tc);
        law.gamma_n_kg_s = -2.0 * law.m_eff_kg * ln_e / tc;
        law.t_c_s = tc;
    }
    law.e = e;
    law.k_t_N_m = s->tangential_stiffness * law.k_n_N_m;
    law.gamma_t_kg_s = s->tangential_damping * law.gamma_n_kg_s;
    law.mu = b < 0 ? s->friction_wall : s->friction;
    return law;
}

double vl_scene_skin(const vl_scene *s)
{
    if (s->skin_m > 0.0) return s->skin_m;
    double rmin = INFINITY;
    for (int k = 0; k < s->n_species; k++)
        if (s->species[k].radius_m < rmin) rmin = s->species[k].radius_m;
    return VL_AUTO_SKIN_OVER_RMIN * rmin;
}

/* Every key of the table (keys.c) in use must be in its range; the species
 * keys for every species of the scene, species 2 and 3 (C scenes only)
 * through the [large] rows. */
static vl_code check_table(const vl_scene *s, char *msg, size_t len)
{
    static const char *extra[VL_MAX_SPECIES] = { "large", "small", "species2", "species3" };
    for (size_t i = 0; i < VL_KEY_COUNT; i++) {
        const key_def *k = &vl__keys[i];
        const int sp = vl__key_species(k);
        if (sp >= s->n_species) continue;
        /* the [large] rows also stand for species 2 and 3 */
        const int last = sp == 0 ? s->n_species - 1 : 0;
        for (int shift = 0; shift <= last; shift++) {
            if (sp == 0 && shift == 1) continue; /* species 1 has rows of its own */
            if (!vl__key_active(s, k, shift)) continue;
            const double v = vl__key_get(s, k, shift);
            if (vl__key_in_range(k, v)) continue;
            char field[48], range[160];
            snprintf(field, sizeof field, "%s.%s", sp >= 0 ? extra[sp + shift] : k->section,
                     k->name);
            vl__key_describe(k, range, sizeof range);
            const char *unit = vl__key_unit(k);
            if (k->kind == KK_REAL)
                return fail(msg, len, "%s = %g%s%s is out of range: %s", field, v, *unit ? " " : "",
                            unit, range);
            return fail(msg, len, "%s = %.15g is out of range: %s", field, v, range);
        }
    }
    return VL_OK;
}

/* The table's ranges, then the rules between fields. */
vl_code vl_scene_check(const vl_scene *s, char *msg, size_t len)
{
    if (msg && len) msg[0] = '\0';
    if (s->n_species < 1 || s->n_species > VL_MAX_SPECIES)
        return fail(msg, len, "n_species = %d is out of range: allowed [1, %d]", s->n_species,
                    VL_MAX_SPECIES);
    if (check_table(s, msg, len) != VL_OK) return VL_ERR_INPUT;
    if (s->gamma > 0.0 && s->frequency_Hz <= 0.0)
        return fail(msg, len, "drive.frequency = %g Hz must be > 0 when drive.gamma = %g > 0",
                    s->frequency_Hz, s->gamma);
    static const char *names[VL_MAX_SPECIES] = { "large", "small", "species2", "species3" };
    double rmax = 0.0;
    int64_t ntot = 0;
    for (int k = 0; k < s->n_species; k++) {
        const vl_species *sp = &s->species[k];
        if (2.0 * sp->radius_m >= s->gap_m)
            return fail(msg, len,
                        "box.gap = %g m is smaller than a %s diameter (%g m): allowed gap > %g m",
                        s->gap_m, names[k], 2.0 * sp->radius_m, 2.0 * sp->radius_m);
        if (sp->radius_m > rmax) rmax = sp->radius_m;
        int64_t n = vl_scene_count(s, k);
        if (n > VL_MAX_PARTICLES)
            return fail(msg, len, "%s: %lld spheres is too many: allowed at most %lld", names[k],
                        (long long)n, (long long)VL_MAX_PARTICLES);
        ntot += n;
    }
    if (ntot < 1) return fail(msg, len, "the scene has no spheres: give a count or volume_fraction");
    if (ntot > VL_MAX_PARTICLES)
        return fail(msg, len, "%lld spheres in all is too many: allowed at most %lld",
                    (long long)ntot, (long long)VL_MAX_PARTICLES);
    if (s->skin_m > VL_MAX_SKIN_OVER_RMAX * rmax)
        return fail(msg, len, "numerics.skin = %g m is out of range: allowed [0, %g] m (%g times "
                    "the largest radius)", s->skin_m, VL_MAX_SKIN_OVER_RMAX * rmax,
                    VL_MAX_SKIN_OVER_RMAX);
    /* the 3x3 cell stencil must not see a neighbour twice through the periodic box */
    double cell = 2.0 * rmax + vl_scene_skin(s);
    double need = VL_MIN_CELLS * cell;
    if (s->lx_m < need)
        return fail(msg, len, "box.lx = %g m is too small for spheres of radius %g m: allowed >= %g m",
                    s->lx_m, rmax, need);
    if (s->ly_m < need)
        return fail(msg, len, "box.ly = %g m is too small for spheres of radius %g m: allowed >= %g m",
                    s->ly_m, rmax, need);
    const vl_measure *m = &s->measure;
    const double half_box = 0.5 * fmin(s->lx_m, s->ly_m);
    /* only G(r) reads the range: a small box without it needs no gr_rmax */
    if (m->gr != VL_GR_NONE && (m->gr_rmax_m < m->gr_bin_m || m->gr_rmax_m > half_box))
        return fail(msg, len, "measure.gr_rmax = %g m is out of range: allowed [%g, %g] m "
                    "(measure.gr_bin to half the box)", m->gr_rmax_m, m->gr_bin_m, half_box);
    if (m->gr != VL_GR_NONE && m->gr_rmax_m / m->gr_bin_m > VL_MAX_GR_BINS)
        return fail(msg, len, "measure.gr_rmax / measure.gr_bin = %g bins: allowed at most %d",
                    m->gr_rmax_m / m->gr_bin_m, VL_MAX_GR_BINS);
    if (m->depletion_fit && s->n_species >= 2 &&
        2.0 * s->species[1].radius_m / m->gr_bin_m > VL_OBS_FIT_MAX_POINTS)
        return fail(msg, len, "measure.gr_bin = %g m gives more than %d bins in the depletion-fit "
                    "window 2 r_s: allowed gr_bin >= %g m", m->gr_bin_m, VL_OBS_FIT_MAX_POINTS,
                    2.0 * s->species[1].radius_m / VL_OBS_FIT_MAX_POINTS);
    if (m->drag_count > vl_scene_count(s, 0))
        return fail(msg, len, "measure.drag_count = %lld is out of range: allowed [0, %lld] (large spheres)",
                    (long long)m->drag_count, (long long)vl_scene_count(s, 0));
    if (m->depletion_fit && (m->gr == VL_GR_NONE || !m->pressure))
        return fail(msg, len, "measure.depletion_fit = yes needs measure.gr and measure.pressure");
    if (s->n_species < 2 && (m->depletion_fit || m->gr > VL_GR_LL))
        return fail(msg, len, "measure: the depletion fit and L-s G(r) need two species");
    return VL_OK;
}

/* FNV-1a over the scene's physics fields (never over padding). */
uint64_t vl_hash_bytes(uint64_t h, const void *p, size_t n)
{
    const unsigned char *c = p;
    for (size_t i = 0; i < n; i++) {
        h ^= c[i];
        h *= 0x100000001b3ull;
    }
    return h;
}
#define HF(h, field) h = vl_hash_bytes(h, &(field), sizeof(field))

uint64_t vl_scene_hash(const vl_scene *s)
{
    uint64_t h = VL_HASH_SEED;
    HF(h, s->lx_m); HF(h, s->ly_m); HF(h, s->gap_m);
    HF(h, s->frequency_Hz); HF(h, s->gamma); HF(h, s->gravity_m_s2);
    HF(h, s->n_species);
    for (int k = 0; k < s->n_species; k++) {
        int64_t n = vl_scene_count(s, k);
        HF(h, s->species[k].radius_m); HF(h, s->species[k].density_kg_m3); HF(h, n);
    }
    HF(h, s->restitution); HF(h, s->restitution_wall); HF(h, s->contact_time_s);
    HF(h, s->stiffness_N_m); HF(h, s->friction); HF(h, s->friction_wall);
    int t = (int)s->tangential;
    HF(h, t);
    HF(h, s->tangential_stiffness); HF(h, s->tangential_damping);
    HF(h, s->seed);
    double dt = vl_scene_dt(s);
    HF(h, dt);
    HF(h, s->warmup_s);
    int integ = (int)s->integrator;
    HF(h, integ);
    HF(h, s->initial_speed_m_s);
    double skin = vl_scene_skin(s);
    HF(h, skin);
    HF(h, s->max_overlap_fraction);
    HF(h, s->pair_capacity);
    const vl_measure *m = &s->measure;
    int gr = (int)m->gr;
    HF(h, gr); HF(h, m->gr_bin_m); HF(h, m->gr_rmax_m); HF(h, m->temperatures);
    HF(h, m->vdist); HF(h, m->vdist_bins); HF(h, m->vdist_range); HF(h, m->pressure);
    HF(h, m->depletion_fit); HF(h, m->msd); HF(h, m->msd_points); HF(h, m->segregation);
    HF(h, m->energy); HF(h, m->sample_every); HF(h, m->drag_force_N); HF(h, m->drag_count);
    HF(h, m->series_points); HF(h, m->fit_after_s);
    return h;
}
