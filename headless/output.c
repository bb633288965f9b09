/* output.c -- manifest.json, tables and final.xyz of a headless run.
 * Every file goes through a temporary name and a rename (headless.h). */
#define _GNU_SOURCE
#include "output.h"
#include "headless.h"

#include <inttypes.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

/* ----------------------------------------------------------------- text */

void hl_text_add(hl_text *t, const char *s, size_t n)
{
    if (t->len + n + 1 > t->cap) {
        size_t cap = t->cap ? t->cap : 4096;
        while (cap < t->len + n + 1) cap *= 2;
        char *nb = realloc(t->buf, cap);
        if (!nb) {
            fputs("vlayer-headless: out of memory\n", stderr);
            exit(HL_EXIT_INPUT);
        }
        t->buf = nb;
        t->cap = cap;
    }
    memcpy(t->buf + t->len, s, n);
    t->len += n;
    t->buf[t->len] = '\0';
}

void hl_text_printf(hl_text *t, const char *fmt, ...)
{
    char small[1024];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(small, sizeof small, fmt, ap);
    va_end(ap);
    if (n < 0) return;
    if ((size_t)n < sizeof small) {
        hl_text_add(t, small, (size_t)n);
        return;
    }
    char *big = malloc((size_t)n + 1);
    if (!big) return;
    va_start(ap, fmt);
    vsnprintf(big, (size_t)n + 1, fmt, ap);
    va_end(ap);
    hl_text_add(t, big, (size_t)n);
    free(big);
}

void hl_text_free(hl_text *t)
{
    free(t->buf);
    memset(t, 0, sizeof *t);
}

const char *hl_build_info(void)
{
#if defined(__clang__)
#define HL_CC "clang " __clang_version__
#elif defined(__GNUC__)
#define HL_CC "gcc " __VERSION__
#else
#define HL_CC "unknown compiler"
#endif
#if defined(__OPTIMIZE__)
#define HL_OPT "optimised"
#else
#define HL_OPT "-O0"
#endif
#if defined(__FAST_MATH__)
#define HL_FM ", fast-math (not deterministic!)"
#else
#define HL_FM ""
#endif
    return HL_CC ", " HL_OPT ", -ffp-contract=off" HL_FM;
}

/* --------------------------------------------------------------- thermo */

const char *hl_thermo_columns(void)
{
    return "Step Time_s Cycles KE_J PE_J T_L_J T_s_J Tz_L_J Tz_s_J MaxOverlap Contacts\n";
}

/* Instantaneous per-species temperatures of the state (not averages: those
 * are the observables in manifest.json). */
void hl_thermo_row(hl_text *t, const vl_world *w)
{
    vl_particles p = vl_world_particles(w);
    double th[VL_MAX_SPECIES] = { 0 }, tz[VL_MAX_SPECIES] = { 0 };
    size_t cnt[VL_MAX_SPECIES] = { 0 };
    for (size_t i = 0; i < p.n; i++) {
        int k = p.species[i];
        th[k] += 0.5 * p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]);
        tz[k] += p.mass[i] * p.vz[i] * p.vz[i];
        cnt[k]++;
    }
    for (int k = 0; k < VL_MAX_SPECIES; k++)
        if (cnt[k]) {
            th[k] /= (double)cnt[k];
            tz[k] /= (double)cnt[k];
        } else {
            th[k] = tz[k] = NAN;
        }
    double ke, pe;
    vl_world_energy(w, &ke, &pe);
    vl_counters c = vl_world_counters(w);
    const vl_scene *s = vl_world_scene(w);
    double time = vl_world_time(w);
    hl_text_printf(t, "%" PRIu64 " %.10g %.6f %.10g %.10g %.10g %.10g %.10g %.10g %.6g %" PRIu64 "\n",
                   vl_world_steps(w), time, time * s->frequency_Hz, ke, pe, th[0], th[1], tz[0],
                   tz[1], c.max_overlap_ratio, c.contacts);
}

/* ---------------------------------------------------------------- files */

static const char *const output_names[] = { "manifest.json", "thermo.tsv", "series.tsv", "gr.tsv",
                                            "vdist.tsv", "msd.tsv", "drag.tsv", "final.xyz",
                                            "checkpoint.bin", "record.txt", NULL };

const char *hl_outputs_existing(const char *dir, const char *allowed)
{
    char real_allowed[PATH_MAX] = "";
    if (allowed && !realpath(allowed, real_allowed)) real_allowed[0] = '\0';
    for (int i = 0; output_names[i]; i++) {
        char path[4200], real[PATH_MAX];
        snprintf(path, sizeof path, "%s/%s", dir, output_names[i]);
        if (!realpath(path, real)) continue; /* does not exist */
        if (real_allowed[0] && !strcmp(real, real_allowed)) continue;
        return output_names[i];
    }
    return NULL;
}

/* Numbers in JSON: non-finite is null. */
static void json_num(FILE *f, const char *key, double v, int comma)
{
    if (isfinite(v)) fprintf(f, "  \"%s\": %.17g%s\n", key, v, comma ? "," : "");
    else fprintf(f, "  \"%s\": null%s\n", key, comma ? "," : "");
}

static void json_str(FILE *f, const char *s)
{
    fputc('"', f);
    for (const unsigned char *c = (const unsigned char *)s; *c; c++) {
        if (*c == '"' || *c == '\\') fprintf(f, "\\%c", *c);
        else if (*c == '\n') fputs("\\n", f);
        else if (*c < 0x20) fprintf(f, "\\u%04x", *c);
        else fputc(*c, f);
    }
    fputc('"', f);
}

/* The scene's INI text as a JSON object of sections. */
static void json_scene(FILE *f, const char *text)
{
    fputs("  \"scene\": {", f);
    int in_section = 0, first_key = 1;
    const char *p = text;
    while (*p) {
        const char *e = strchr(p, '\n');
        size_t n = e ? (size_t)(e - p) : strlen(p);
        char line[512];
        snprintf(line, sizeof line, "%.*s", (int)(n < sizeof line ? n : sizeof line - 1), p);
        p += n + (e != NULL);
        if (line[0] == '[') {
            char *close = strchr(line, ']');
            if (close) *close = '\0';
            fprintf(f, "%s\n    \"%s\": {", in_section ? "}," : "", line + 1);
            in_section = 1;
            first_key = 1;
            continue;
        }
        char *eq = strstr(line, " = ");
        if (!eq) continue;
        *eq = '\0';
        const char *v = eq + 3;
        char *end;
        double x = strtod(v, &end);
        fprintf(f, "%s\"%s\": ", first_key ? "" : ", ", line);
        if (end != v && !*end && isfinite(x)) fputs(v, f);
        else json_str(f, v);
        first_key = 0;
    }
    fprintf(f, "%s\n  },\n", in_section ? "}" : "");
}

/* The scalars of the manifest: each a time average with its error,
 * correlation time and lower-bound flag (NaN / null when not measured). */
typedef struct measured {
    vl_obs_value T_s, T_L, Tz_s, Tz_L, P, P_small, P_over_T, T_dep, T_dep_total;
    vl_obs_value D_L, v_term, k_drag, T_FD, seg_avg, kurt_s, kurt_L, G_LL_contact, n_LL;
    double G_LL_contact_r, chi2, P_over_T_fit_err, fit_points;
    double seg, seg_neighbours;
    double residual, dissipated, work_plates;
} measured;

static void measure(const vl_world *w, measured *m)
{
    const double nan = NAN;
    const vl_obs_value none = { NAN, NAN, NAN, NAN, 0 };
    const vl_scene *s = vl_world_scene(w);
    m->T_s = m->T_L = m->Tz_s = m->Tz_L = m->P = m->P_small = m->P_over_T = none;
    m->T_dep = m->T_dep_total = m->D_L = m->v_term = m->k_drag = m->T_FD = none;
    m->seg_avg = m->kurt_s = m->kurt_L = m->G_LL_contact = m->n_LL = none;
    m->G_LL_contact_r = m->chi2 = m->P_over_T_fit_err = m->fit_points = nan;
    m->seg = m->seg_neighbours = nan;
    m->residual = m->dissipated = m->work_plates = nan;
    vl_obs_temperature t;
    if (vl_obs_get_temperature(w, 0, &t) == VL_OK) { m->T_L = t.T_J; m->Tz_L = t.Tz_J; }
    if (s->n_species > 1 && vl_obs_get_temperature(w, 1, &t) == VL_OK) {
        m->T_s = t.T_J; m->Tz_s = t.Tz_J;
    }
    vl_obs_vdist_info vi;
    if (vl_obs_get_vdist(w, 0, NULL, NULL, NULL, NULL, 0, &vi) == VL_OK) m->kurt_L = vi.kurtosis;
    if (s->n_species > 1 && vl_obs_get_vdist(w, 1, NULL, NULL, NULL, NULL, 0, &vi) == VL_OK)
        m->kurt_s = vi.kurtosis;
    vl_obs_pressure p;
    if (vl_obs_get_pressure(w, &p) == VL_OK) { m->P = p.P_Pa; m->P_small = p.P_small_Pa; }
    /* G_LL at contact: the first bin whose centre is beyond 2 r_L */
    size_t nb = vl_obs_gr_bins(w);
    if (nb > 0) {
        const double bin = s->measure.gr_bin_m, contact = 2.0 * s->species[0].radius_m;
        size_t k = (size_t)floor(contact / bin);
        if (bin * ((double)k + 0.5) <= contact) k++;
        if (k < nb && vl_obs_get_gr_bin(w, 0, 0, k, &m->G_LL_contact) == VL_OK)
            m->G_LL_contact_r = bin * ((double)k + 0.5);
    }
    vl_obs_fit fit;
    if (vl_obs_get_depletion(w, &fit) == VL_OK) {
        const vl_obs_value pt = { fit.P_over_T_m3, fit.P_over_T_err_m3, fit.P_over_T_tau_s, NAN,
                                  fit.P_over_T_lower_bound };
        m->P_over_T = pt;
        m->P_over_T_fit_err = fit.P_over_T_fit_err_m3;
        m->chi2 = fit.chi2_dof;
        m->T_dep = fit.T_dep_J;
        m->T_dep_total = fit.T_dep_total_J;
        m->fit_points = fit.points;
    }
    vl_obs_diffusion d;
    if (vl_obs_get_diffusion(w, &d) == VL_OK) {
        m->D_L = d.D_m2_s; m->v_term = d.v_term_m_s; m->k_drag = d.k_drag_kg_s; m->T_FD = d.T_FD_J;
    }
    vl_obs_segregation sg;
    if (vl_obs_get_segregation(w, &sg) == VL_OK) {
        m->seg = sg.fraction; m->seg_avg = sg.fraction_avg; m->seg_neighbours = sg.neighbours;
    }
    vl_obs_get_configuration(w, &m->n_LL); /* stays none without two large spheres */
    vl_obs_energy en;
    if (vl_obs_get_energy(w, &en) == VL_OK) {
        m->residual = en.residual_J; m->dissipated = en.dissipated_J; m->work_plates = en.work_plates_J;
    }
}

/* "X", "X_err", "X_tau_s", "X_err_lower_bound" (docs/errors.md). */
static void json_value(FILE *f, const char *key, vl_obs_value v)
{
    char k[64];
    json_num(f, key, v.mean, 1);
    snprintf(k, sizeof k, "%s_err", key);
    json_num(f, k, v.err, 1);
    snprintf(k, sizeof k, "%s_tau_s", key);
    json_num(f, k, v.tau_s, 1);
    if (isfinite(v.mean)) fprintf(f, "  \"%s_err_lower_bound\": %s,\n", key, v.lower_bound ? "true" : "false");
    else fprintf(f, "  \"%s_err_lower_bound\": null,\n", key);
}

static int write_manifest(FILE *f, const vl_world *w, const hl_result *r, const char **files,
                          int n_files)
{
    const vl_scene *s = vl_world_scene(w);
    measured m;
    measure(w, &m);
    vl_counters c = vl_world_counters(w);
    fprintf(f, "{\n  \"format\": \"vlayer-manifest 1\",\n  \"version\": \"%s\",\n", vl_version());
    fprintf(f, "  \"layout\": %u,\n  \"compiler\": ", VL_LAYOUT_VERSION);
    json_str(f, hl_build_info());
    fputs(",\n  \"flags\": ", f);
    json_str(f, vl_build_flags());
    fputs(",\n  \"preset\": ", f);
    json_str(f, r->preset_path);
    fputs(",\n  \"overrides\": [", f);
    for (int i = 0; i < r->n_sets; i++) {
        fputs(i ? ", " : "", f);
        json_str(f, r->sets[i]);
    }
    fputs("],\n  \"status\": ", f);
    json_str(f, r->status->code == VL_OK ? "ok" : vl_code_name(r->status->code));
    fputs(",\n  \"status_message\": ", f);
    json_str(f, r->status->message);
    fputs(",\n  \"resumed_from\": ", f);
    if (r->resumed_from) json_str(f, r->resumed_from);
    else fputs("null", f);
    fprintf(f, ",\n  \"seed\": %" PRIu64 ",\n  \"steps\": %" PRIu64 ",\n", s->seed, vl_world_steps(w));
    json_num(f, "dt", vl_world_dt(w), 1);
    json_num(f, "time", vl_world_time(w), 1);
    fprintf(f, "  \"n_large\": %" PRId64 ",\n  \"n_small\": %" PRId64 ",\n", vl_scene_count(s, 0),
            s->n_species > 1 ? vl_scene_count(s, 1) : 0);
    fprintf(f, "  \"final_hash\": \"%016" PRIx64 "\",\n", vl_world_hash(w));
    fprintf(f, "  \"scene_hash\": \"%016" PRIx64 "\",\n", vl_scene_hash(s));
    json_num(f, "wall_s", r->wall_s, 1);
    json_num(f, "loop_s", r->loop_s, 1);
    fprintf(f, "  \"steps_this_process\": %" PRIu64 ",\n", r->steps_done);
    fprintf(f, "  \"rebuilds_this_process\": %" PRIu64 ",\n", r->rebuilds);
    json_num(f, "particle_steps_per_s", r->rate, 1);
    fprintf(f, "  \"threads\": %d,\n", s->threads);
    fprintf(f, "  \"samples\": %" PRIu64 ",\n", vl_obs_samples(w));
    json_value(f, "T_s", m.T_s);
    json_value(f, "T_L", m.T_L);
    json_value(f, "Tz_s", m.Tz_s);
    json_value(f, "Tz_L", m.Tz_L);
    json_value(f, "kurtosis_s", m.kurt_s);
    json_value(f, "kurtosis_L", m.kurt_L);
    json_value(f, "P", m.P);
    json_value(f, "P_small", m.P_small);
    json_num(f, "G_LL_contact_r", m.G_LL_contact_r, 1);
    json_value(f, "G_LL_contact", m.G_LL_contact);
    json_value(f, "P_over_T", m.P_over_T);
    json_num(f, "P_over_T_fit_err", m.P_over_T_fit_err, 1);
    json_num(f, "fit_chi2_dof", m.chi2, 1); json_num(f, "fit_points", m.fit_points, 1);
    json_value(f, "T_dep", m.T_dep);
    json_value(f, "T_dep_total", m.T_dep_total);
    json_value(f, "D_L", m.D_L);
    json_value(f, "v_term", m.v_term);
    json_value(f, "k_drag", m.k_drag);
    json_value(f, "T_FD", m.T_FD);
    json_num(f, "segregation", m.seg, 1);
    json_value(f, "segregation_avg", m.seg_avg);
    json_num(f, "segregation_neighbours", m.seg_neighbours, 1);
    json_value(f, "configuration_n_LL", m.n_LL);
    json_num(f, "energy_residual", m.residual, 1);
    json_num(f, "energy_dissipated", m.dissipated, 1);
    json_num(f, "work_plates", m.work_plates, 1);
    json_num(f, "max_overlap", c.max_overlap_ratio, 1);
    fputs("  \"units\": {\"dt\": \"s\", \"time\": \"s\", \"wall_s\": \"s\", \"T\": \"J (k_B = 1)\", "
          "\"P\": \"Pa\", \"P_over_T\": \"1/m^3\", \"D_L\": \"m^2/s\", \"v_term\": \"m/s\", "
          "\"k_drag\": \"kg/s\", \"energy\": \"J\", \"segregation\": \"largest-cluster fraction\", "
          "\"configuration_n_LL\": \"large neighbours per large sphere, the slow variable no "
          "error's plateau lies below\", "
          "\"max_overlap\": \"largest overlap / smaller radius\", \"frame\": \"lab\", "
          "\"_err\": \"standard error of the mean, blocking at the plateau (docs/errors.md)\", "
          "\"_tau_s\": \"s, integrated autocorrelation time\", "
          "\"_err_lower_bound\": \"true: run too short for a plateau, _err and _tau_s are lower bounds\"},\n", f);
    fputs("  \"files\": [", f);
    for (int i = 0; i < n_files; i++) fprintf(f, "%s\"%s\"", i ? ", " : "", files[i]);
    fputs("],\n", f);
    json_scene(f, r->scene_text);
    fputs("  \"scene_ini\": ", f);
    json_str(f, r->scene_text);
    fputs("\n}\n", f);
    return 0;
}

static const int gr_pairs[3][2] = { { 0, 0 }, { 0, 1 }, { 1, 1 } };
static const char *species_tag[2] = { "LL", "Ls" };

static int write_gr(FILE *f, const vl_world *w)
{
    const vl_scene *s = vl_world_scene(w);
    size_t n = vl_obs_gr_bins(w);
    int npairs = s->measure.gr == VL_GR_LL ? 1 : s->measure.gr == VL_GR_LL_LS ? 2 : 3;
    if (s->n_species < 2) npairs = 1;
    double *r = calloc(n, sizeof *r), *g = calloc(3 * n, sizeof *g), *ge = calloc(3 * n, sizeof *ge);
    if (!r || !g || !ge) { free(r); free(g); free(ge); return -1; }
    for (int k = 0; k < npairs; k++)
        vl_obs_get_gr(w, gr_pairs[k][0], gr_pairs[k][1], r, g + k * n, ge + k * n, n);
    vl_obs_fit fit;
    int have_fit = vl_obs_get_depletion(w, &fit) == VL_OK;
    double rl = s->species[0].radius_m, rs = s->n_species > 1 ? s->species[1].radius_m : 0.0;
    fprintf(f, "# vlayer G(r): pair correlation of the projected (x, y) centres, 2-D ring normalisation\n");
    fprintf(f, "# samples %" PRIu64 ", bin %.17g m, r_L %.17g m, r_s %.17g m\n", vl_obs_samples(w),
            s->measure.gr_bin_m, rl, rs);
    fprintf(f, "# contact 2r_L = %.17g m, depletion window ends at 2r_L + 2r_s = %.17g m\n", 2 * rl,
            2 * rl + 2 * rs);
    fprintf(f, "# G_err: standard error of each bin's time average, blocking at the plateau "
               "(docs/errors.md); bins whose error is a lower bound (run too short):");
    for (int k = 0; k < npairs; k++) {
        size_t lb = 0;
        double tau = 0.0; /* the longest correlation time of the pair's bins [s] */
        for (size_t b = 0; b < n; b++) {
            vl_obs_value v;
            if (vl_obs_get_gr_bin(w, gr_pairs[k][0], gr_pairs[k][1], b, &v) != VL_OK) continue;
            lb += v.lower_bound != 0;
            if (v.tau_s > tau) tau = v.tau_s;
        }
        fprintf(f, " %s %zu of %zu (longest tau %.3g s)%s", k == 0 ? "LL" : k == 1 ? "Ls" : "ss", lb,
                n, tau, k + 1 < npairs ? "," : "");
    }
    fputc('\n', f);
    if (have_fit)
        fprintf(f, "# depletion fit: P_over_T %.17g +- %s%.6g 1/m^3 (tau %.6g s), chi2/dof %.6g, "
                   "%d points\n",
                fit.P_over_T_m3, fit.P_over_T_lower_bound ? ">=" : "", fit.P_over_T_err_m3,
                fit.P_over_T_tau_s, fit.chi2_dof, fit.points);
    fprintf(f, "# r_m");
    for (int k = 0; k < npairs; k++) {
        const char *tag = k == 0 ? "LL" : k == 1 ? "Ls" : "ss";
        fprintf(f, " G_%s G_%s_err", tag, tag);
    }
    fprintf(f, "%s\n", have_fit ? " G_LL_fit" : "");
    (void)species_tag;
    for (size_t i = 0; i < n; i++) {
        fprintf(f, "%.10g", r[i]);
        for (int k = 0; k < npairs; k++) fprintf(f, " %.10g %.10g", g[k * n + i], ge[k * n + i]);
        if (have_fit) {
            /* the fitted curve over the window, nan elsewhere (gnuplot leaves a gap) */
            double v = NAN;
            if (r[i] > 2 * rl && r[i] < 2 * rl + 2 * rs)
                v = exp(fit.P_over_T_m3 * vl_obs_overlap_volume(r[i], rl, rs));
            fprintf(f, " %.10g", v);
        }
        fputc('\n', f);
    }
    free(r); free(g); free(ge);
    return 0;
}

static int write_vdist(FILE *f, const vl_world *w)
{
    const vl_scene *s = vl_world_scene(w);
    size_t n = (size_t)s->measure.vdist_bins;
    int ns = s->n_species < 2 ? 1 : 2;
    double *c = calloc(n, sizeof *c), *P = calloc(2 * n, sizeof *P), *Pe = calloc(2 * n, sizeof *Pe),
           *ga = calloc(n, sizeof *ga);
    if (!c || !P || !Pe || !ga) { free(c); free(P); free(Pe); free(ga); return -1; }
    vl_obs_vdist_info info[2];
    memset(info, 0, sizeof info);
    for (int k = 0; k < ns; k++)
        vl_obs_get_vdist(w, k, c, P + k * n, Pe + k * n, ga, n, &info[k]);
    fprintf(f, "# vlayer horizontal velocity distributions: c = v / v0, v0 = sqrt(<v_x^2>)\n");
    for (int k = 0; k < ns; k++)
        fprintf(f, "# %s: v0 %.10g m/s, kurtosis %.6g +- %s%.3g (Gaussian 3), outside %.3g\n",
                k ? "small" : "large", info[k].v0_m_s, info[k].kurtosis.mean,
                info[k].kurtosis.lower_bound ? ">=" : "", info[k].kurtosis.err, info[k].outside);
    fprintf(f, "# c P_L P_L_err%s gauss\n", ns > 1 ? " P_s P_s_err" : "");
    for (size_t i = 0; i < n; i++) {
        fprintf(f, "%.10g", c[i]);
        for (int k = 0; k < ns; k++) fprintf(f, " %.10g %.10g", P[k * n + i], Pe[k * n + i]);
        fprintf(f, " %.10g\n", ga[i]);
    }
    free(c); free(P); free(Pe); free(ga);
    return 0;
}

static int write_msd(FILE *f, const vl_world *w, int drag)
{
    size_t n = vl_obs_msd_len(w);
    double *tau = calloc(n + 1, sizeof *tau), *msd = calloc(n + 1, sizeof *msd),
           *drift = calloc(n + 1, sizeof *drift);
    if (!tau || !msd || !drift) { free(tau); free(msd); free(drift); return -1; }
    vl_obs_get_msd(w, tau, msd, drift, n);
    vl_obs_diffusion d;
    int fit = vl_obs_get_diffusion(w, &d) == VL_OK;
    if (drag) {
        fprintf(f, "# vlayer drag: mean x displacement of the tagged large spheres, F = %.10g N\n",
                vl_world_scene(w)->measure.drag_force_N);
        if (fit)
            fprintf(f, "# v_term (mean drift velocity) %.10g +- %s%.3g m/s (tau %.3g s), k_drag %.10g "
                       "kg/s, T_FD %.10g J (D fitted over %.6g..%.6g s)\n",
                    d.v_term_m_s.mean, d.v_term_m_s.lower_bound ? ">=" : "", d.v_term_m_s.err,
                    d.v_term_m_s.tau_s, d.k_drag_kg_s.mean, d.T_FD_J.mean, d.fit_from_s, d.fit_to_s);
        fprintf(f, "# tau_s drift_m\n");
        for (size_t i = 0; i < n; i++) fprintf(f, "%.10g %.10g\n", tau[i], drift[i]);
    } else {
        fprintf(f, "# vlayer MSD of the large spheres, per component: ((dx^2) + (dy^2)) / 2\n");
        if (fit)
            fprintf(f, "# fit over %.6g..%.6g s: D %.10g +- >=%.3g m^2/s (the fit's error: a lower "
                       "bound)\n",
                    d.fit_from_s, d.fit_to_s, d.D_m2_s.mean, d.D_m2_s.err);
        fprintf(f, "# tau_s msd_m2 drift_m\n");
        for (size_t i = 0; i < n; i++) fprintf(f, "%.10g %.10g %.10g\n", tau[i], msd[i], drift[i]);
    }
    free(tau); free(msd); free(drift);
    return 0;
}

static int write_series(FILE *f, const vl_world *w)
{
    size_t n = vl_obs_series_len(w);
    double *col = calloc((n + 1) * VL_COL_COUNT, sizeof *col);
    if (!col) return -1;
    for (int k = 0; k < VL_COL_COUNT; k++) vl_obs_get_series(w, (vl_obs_col)k, col + (size_t)k * n, n);
    fprintf(f, "# vlayer sampled observables (instantaneous values of each kept sample; nan: not measured)\n#");
    for (int k = 0; k < VL_COL_COUNT; k++) fprintf(f, " %s", vl_obs_col_name((vl_obs_col)k));
    fputc('\n', f);
    for (size_t i = 0; i < n; i++) {
        for (int k = 0; k < VL_COL_COUNT; k++) fprintf(f, "%s%.10g", k ? " " : "", col[(size_t)k * n + i]);
        fputc('\n', f);
    }
    free(col);
    return 0;
}

static int write_thermo(FILE *f, const vl_world *w, const hl_text *thermo)
{
    fprintf(f, "# vlayer thermo: instantaneous state, lab frame; T = per-species mean of m(v_x^2+v_y^2)/2,\n"
            "# Tz = m v_z^2; MaxOverlap = largest overlap / smaller radius so far; dt %.17g s\n",
            vl_world_dt(w));
    fprintf(f, "# %s", hl_thermo_columns());
    if (thermo->len) fwrite(thermo->buf, 1, thermo->len, f);
    return 0;
}

typedef enum { F_MANIFEST, F_THERMO, F_SERIES, F_GR, F_VDIST, F_MSD, F_DRAG, F_XYZ, F_RECORD } file_id;

int hl_write_outputs(const vl_world *w, const hl_result *res, const hl_text *thermo,
                     const hl_text *record, char *msg, size_t msg_len)
{
    const vl_scene *s = vl_world_scene(w);
    const vl_measure *m = &s->measure;
    int want[9] = { 1, 1, vl_obs_series_len(w) > 0, m->gr != VL_GR_NONE, m->vdist,
                    vl_obs_msd_len(w) > 0 && m->msd, vl_obs_msd_len(w) > 0 && m->drag_count > 0, 1,
                    record != NULL };
    const char *names[9] = { "manifest.json", "thermo.tsv", "series.tsv", "gr.tsv", "vdist.tsv",
                             "msd.tsv", "drag.tsv", "final.xyz", "record.txt" };
    const char *files[11];
    int n_files = 0;
    for (int i = 0; i < 9; i++)
        if (want[i]) files[n_files++] = names[i];
    files[n_files++] = "checkpoint.bin";
    if (res->trajectory) files[n_files++] = res->trajectory;
    /* the manifest last: it is the mark of a complete set */
    static const int order[9] = { F_THERMO, F_SERIES, F_GR, F_VDIST, F_MSD, F_DRAG, F_XYZ, F_RECORD, F_MANIFEST };
    for (int k = 0; k < 9; k++) {
        int i = order[k];
        if (!want[i]) continue;
        char path[4200];
        snprintf(path, sizeof path, "%s/%s", res->out_dir, names[i]);
        hl_atomic a;
        if (hl_atomic_open(&a, path, msg, msg_len)) return -1;
        int bad = 0;
        switch ((file_id)i) {
        case F_MANIFEST: bad = write_manifest(a.f, w, res, files, n_files); break;
        case F_THERMO: bad = write_thermo(a.f, w, thermo); break;
        case F_SERIES: bad = write_series(a.f, w); break;
        case F_GR: bad = write_gr(a.f, w); break;
        case F_VDIST: bad = write_vdist(a.f, w); break;
        case F_MSD: bad = write_msd(a.f, w, 0); break;
        case F_DRAG: bad = write_msd(a.f, w, 1); break;
        case F_XYZ: bad = vl_front_xyz_frame(a.f, w); break;
        case F_RECORD: fwrite(record->buf, 1, record->len, a.f); break;
        }
        if (hl_atomic_close(&a, bad, msg, msg_len)) return -1;
    }
    return 0;
}
