/* draw.c -- the view: reads the model and the pulled observables, draws
 * every panel. Nothing here changes the simulation.
 *
 * Sub-cell resolution: a braille character holds 2 x 4 dots; with the usual
 * terminal cell of width:height = 1:2 a dot is square, so one scale [dots/m]
 * for both axes keeps a sphere round. Without a UTF-8 locale one character
 * per cell is used instead. */
#include "tui.h"

#include <curses.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#define CELL_DOTS_X 2             /* braille dots per cell, horizontally */
#define CELL_DOTS_Y 4             /* and vertically */
#define BRAILLE_BASE 0x2800       /* U+2800, the empty braille pattern */
#define RIGHT_MIN_COLS 36         /* narrowest right-hand column of panels [columns] */
#define TEMPS_ROWS 8              /* temperatures panel incl. border [rows] */
#define SEG_MIN_ROWS 6            /* smallest segregation panel [rows] */
#define SIDE_MAX_BODY_FRACTION 0.5 /* the side view takes at most this much of the body */
#define GR_YMIN_TOP 2.0           /* G(r) axis reaches at least this [1] */
#define GR_HEADROOM 1.1           /* G(r) axis top over the largest value [1] */
#define STANDARD_LABEL_COLS 6     /* width of the G(r) y labels [columns] */
#define SIDE_SLAB_OVER_RL 1.0     /* side view: spheres with |y - ly/2| below this many r_L */
#define HELP_COLS 78              /* help box width [columns] */

/* ------------------------------------------------------------ colour roles */

enum role {
    R_NONE = 0, R_AXIS, R_MARK, R_SMALL, R_GR, R_LARGE, R_FIT, R_PLATE, /* canvas, by priority */
    R_TITLE, R_LABEL, R_WARN, R_KEY, R_STATUS, R_COUNT
};

typedef struct scheme {
    short fg;      /* colour on the terminal's own background */
    attr_t color_attr;
    attr_t mono_attr; /* NO_COLOR / --no-color / no colour terminal */
} scheme;

static const scheme schemes[R_COUNT] = {
    [R_NONE] = { -1, A_NORMAL, A_NORMAL },
    [R_AXIS] = { -1, A_DIM, A_DIM },
    [R_MARK] = { COLOR_RED, A_NORMAL, A_DIM },
    [R_SMALL] = { COLOR_CYAN, A_NORMAL, A_NORMAL },
    [R_GR] = { COLOR_GREEN, A_BOLD, A_NORMAL },
    [R_LARGE] = { COLOR_YELLOW, A_BOLD, A_BOLD },
    [R_FIT] = { COLOR_MAGENTA, A_BOLD, A_BOLD },
    [R_PLATE] = { COLOR_WHITE, A_BOLD, A_BOLD },
    [R_TITLE] = { COLOR_BLUE, A_BOLD, A_BOLD },
    [R_LABEL] = { -1, A_NORMAL, A_NORMAL },
    [R_WARN] = { COLOR_RED, A_BOLD, A_BOLD | A_REVERSE },
    [R_KEY] = { -1, A_REVERSE, A_REVERSE },
    [R_STATUS] = { -1, A_REVERSE, A_REVERSE },
};

static bool g_color;
static bool g_utf8;

static attr_t role_attr(int r)
{
    if (!g_color) return schemes[r].mono_attr;
    return schemes[r].color_attr | (r ? COLOR_PAIR(r) : 0);
}

void tui_draw_init(tui_app *a)
{
    g_utf8 = a->utf8;
    g_color = a->color && has_colors();
    if (g_color) {
        start_color();
        use_default_colors();
        for (int r = 1; r < R_COUNT; r++) init_pair((short)r, schemes[r].fg, -1);
    }
    a->color = g_color;
}

/* ------------------------------------------------------------ text helpers */

/* Display columns of a UTF-8 string (every character we print is 1 wide). */
static int u8cols(const char *s)
{
    int n = 0;
    for (; *s; s++) n += ((unsigned char)*s & 0xC0) != 0x80;
    return n;
}

/* Prints at most `maxc` columns of s at (y, x) in role r; returns columns used. */
static int put(int y, int x, int maxc, int r, const char *s)
{
    if (maxc <= 0 || y < 0 || y >= LINES || x >= COLS) return 0;
    char buf[512];
    int cols = 0;
    size_t o = 0;
    for (const char *p = s; *p && o + 4 < sizeof buf;) {
        size_t len = 1;
        if (((unsigned char)*p & 0xE0) == 0xC0) len = 2;
        else if (((unsigned char)*p & 0xF0) == 0xE0) len = 3;
        else if (((unsigned char)*p & 0xF8) == 0xF0) len = 4;
        if (cols >= maxc || x + cols >= COLS) break;
        memcpy(buf + o, p, len);
        o += len;
        p += len;
        cols++;
    }
    buf[o] = 0;
    attrset(role_attr(r));
    mvaddstr(y, x, buf);
    attrset(A_NORMAL);
    return cols;
}

static int putf(int y, int x, int maxc, int r, const char *fmt, ...)
    __attribute__((format(printf, 5, 6)));
static int putf(int y, int x, int maxc, int r, const char *fmt, ...)
{
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    return put(y, x, maxc, r, buf);
}

/* Greek letters where the terminal can show them. */
static const char *GAMMA(void) { return g_utf8 ? "Γ" : "Gamma"; }
static const char *NU(void) { return g_utf8 ? "ν" : "nu"; }
static const char *PM(void) { return g_utf8 ? "±" : "+-"; }
static const char *GE(void) { return g_utf8 ? "≥" : ">="; }

/* A panel frame with a title on the top border. */
static void frame(int y, int x, int h, int w, const char *title)
{
    if (h < 2 || w < 2) return;
    attrset(role_attr(R_AXIS));
    mvhline(y, x + 1, ACS_HLINE, w - 2);
    mvhline(y + h - 1, x + 1, ACS_HLINE, w - 2);
    mvvline(y + 1, x, ACS_VLINE, h - 2);
    mvvline(y + 1, x + w - 1, ACS_VLINE, h - 2);
    mvaddch(y, x, ACS_ULCORNER);
    mvaddch(y, x + w - 1, ACS_URCORNER);
    mvaddch(y + h - 1, x, ACS_LLCORNER);
    mvaddch(y + h - 1, x + w - 1, ACS_LRCORNER);
    attrset(A_NORMAL);
    if (title) {
        int c = put(y, x + 2, w - 4, R_TITLE, " ");
        c += put(y, x + 2 + c, w - 4 - c, R_TITLE, title);
        put(y, x + 2 + c, w - 4 - c, R_TITLE, " ");
    }
}

/* "(1.234 ± 0.012)e-07" with a shared exponent; "1.234e-07" without error.
 * An error that is only a lower bound (the run is too short for its
 * plateau, docs/errors.md) reads "(1.234 ± ≥0.012)e-07". */
static void fmt_pm(char *buf, size_t len, double v, double err, int lower_bound)
{
    if (!isfinite(v)) {
        snprintf(buf, len, "n/a");
        return;
    }
    if (v == 0.0) {
        snprintf(buf, len, "0");
        return;
    }
    int e = (int)floor(log10(fabs(v)));
    double scale = pow(10.0, e);
    if (isfinite(err) && err > 0.0)
        snprintf(buf, len, "(%.3f %s %s%.3f)e%+03d", v / scale, PM(), lower_bound ? GE() : "",
                 err / scale, e);
    else
        snprintf(buf, len, "%.3fe%+03d", v / scale, e);
}

/* ------------------------------------------------------------------ canvas */

typedef struct canvas {
    int cw, ch;          /* cells */
    int dw, dh;          /* dots */
    unsigned char *bits; /* braille pattern per cell */
    unsigned char *role; /* colour role per cell (highest priority wins) */
} canvas;

static canvas *canvas_get(canvas *c, int cw, int ch)
{
    size_t need = (size_t)(cw > 0 ? cw : 0) * (size_t)(ch > 0 ? ch : 0);
    size_t have = (size_t)c->cw * (size_t)c->ch;
    if (need > have || !c->bits) {
        free(c->bits);
        free(c->role);
        c->bits = calloc(need ? need : 1, 1);
        c->role = calloc(need ? need : 1, 1);
        if (!c->bits || !c->role) return NULL;
    }
    c->cw = cw;
    c->ch = ch;
    c->dw = cw * CELL_DOTS_X;
    c->dh = ch * CELL_DOTS_Y;
    memset(c->bits, 0, need);
    memset(c->role, 0, need);
    return c;
}

/* Braille dot bit of dot (dx, dy) inside a cell (ISO/TR 11548-1 numbering). */
static unsigned char braille_bit(int dx, int dy)
{
    static const unsigned char bit[CELL_DOTS_Y][CELL_DOTS_X] = {
        { 0x01, 0x08 }, { 0x02, 0x10 }, { 0x04, 0x20 }, { 0x40, 0x80 }
    };
    return bit[dy][dx];
}

static void dot(canvas *c, int px, int py, int r)
{
    if (px < 0 || py < 0 || px >= c->dw || py >= c->dh) return;
    size_t k = (size_t)(py / CELL_DOTS_Y) * (size_t)c->cw + (size_t)(px / CELL_DOTS_X);
    c->bits[k] |= braille_bit(px % CELL_DOTS_X, py % CELL_DOTS_Y);
    if (r > c->role[k]) c->role[k] = (unsigned char)r;
}

/* A filled disc, centre (cx, cy) and radius rr in dots; `wrap` repeats it
 * periodically across the canvas edges. The centre dot is always set, so a
 * sphere smaller than a dot is still visible. */
static void disc(canvas *c, double cx, double cy, double rr, int r, bool wrap)
{
    int x0 = (int)floor(cx - rr), x1 = (int)ceil(cx + rr);
    int y0 = (int)floor(cy - rr), y1 = (int)ceil(cy + rr);
    for (int py = y0; py <= y1; py++)
        for (int px = x0; px <= x1; px++) {
            double ddx = px + 0.5 - cx, ddy = py + 0.5 - cy;
            if (ddx * ddx + ddy * ddy > rr * rr) continue;
            int qx = px, qy = py;
            if (wrap) {
                qx = ((qx % c->dw) + c->dw) % c->dw;
                qy = ((qy % c->dh) + c->dh) % c->dh;
            }
            dot(c, qx, qy, r);
        }
    int qx = (int)floor(cx), qy = (int)floor(cy);
    if (wrap) {
        qx = ((qx % c->dw) + c->dw) % c->dw;
        qy = ((qy % c->dh) + c->dh) % c->dh;
    }
    dot(c, qx, qy, r);
}

/* A straight line between two dots (Bresenham). */
static void line(canvas *c, int x0, int y0, int x1, int y1, int r)
{
    int dx = abs(x1 - x0), sx = x0 < x1 ? 1 : -1;
    int dy = -abs(y1 - y0), sy = y0 < y1 ? 1 : -1;
    int err = dx + dy;
    for (;;) {
        dot(c, x0, y0, r);
        if (x0 == x1 && y0 == y1) break;
        int e2 = 2 * err;
        if (e2 >= dy) { err += dy; x0 += sx; }
        if (e2 <= dx) { err += dx; y0 += sy; }
    }
}

static void canvas_blit(const canvas *c, int y, int x)
{
    for (int j = 0; j < c->ch; j++)
        for (int i = 0; i < c->cw; i++) {
            size_t k = (size_t)j * (size_t)c->cw + (size_t)i;
            unsigned b = c->bits[k];
            if (!b) continue;
            char s[5];
            if (g_utf8) {
                unsigned cp = BRAILLE_BASE + b;
                s[0] = (char)(0xE0 | (cp >> 12));
                s[1] = (char)(0x80 | ((cp >> 6) & 0x3F));
                s[2] = (char)(0x80 | (cp & 0x3F));
                s[3] = 0;
            } else {
                /* one character per cell: the densest role decides */
                int r = c->role[k];
                s[0] = r == R_LARGE ? 'O' : r == R_SMALL ? '.' : r == R_PLATE ? '=' : '*';
                s[1] = 0;
            }
            attrset(role_attr(c->role[k]));
            mvaddstr(y + j, x + i, s);
        }
    attrset(A_NORMAL);
}

static double wrap_into(double x, double l)
{
    double r = fmod(x, l);
    return r < 0.0 ? r + l : r;
}

/* ------------------------------------------------------------------ panels */

static canvas g_view, g_side, g_plot, g_trace;

/* Top view: x to the right, y up, scale [dots/m] equal on both axes. */
static void draw_top(const tui_app *a, int y, int x, int h, int w)
{
    const vl_scene *s = vl_world_scene(a->w);
    char title[128];
    snprintf(title, sizeof title, "top view %.0fx%.0f mm  seed %llu", s->lx_m * 1e3, s->ly_m * 1e3,
             (unsigned long long)s->seed);
    frame(y, x, h, w, title);
    canvas *c = canvas_get(&g_view, w - 2, h - 2);
    if (!c || c->cw < 1 || c->ch < 1) return;
    double scale = fmin(c->dw / s->lx_m, c->dh / s->ly_m); /* [dots/m] */
    vl_particles p = vl_world_particles(a->w);
    /* small first, then large on top */
    for (int pass = 0; pass < 2; pass++)
        for (size_t i = 0; i < p.n; i++) {
            bool large = p.species[i] == 0;
            if (large != (pass == 1)) continue;
            double px = wrap_into(p.x[i], s->lx_m) * scale;
            double py = (s->ly_m - wrap_into(p.y[i], s->ly_m)) * scale;
            disc(c, px, py, p.radius[i] * scale, large ? R_LARGE : R_SMALL, true);
        }
    canvas_blit(c, y + 1, x + 1);
}

/* Side view (x-z), lab frame: the plates at their current height. */
static void draw_side(const tui_app *a, int y, int x, int h, int w)
{
    const vl_scene *s = vl_world_scene(a->w);
    double zb, vzb;
    vl_world_plates(a->w, &zb, &vzb);
    double omega = 2.0 * M_PI * vl_world_param(a->w, VL_PARAM_FREQUENCY);      /* [rad/s] */
    double amp = vl_world_param(a->w, VL_PARAM_GAMMA) * s->gravity_m_s2 / (omega * omega); /* [m] */
    double zlo = -amp, zhi = s->gap_m + amp;                                     /* [m] */
    /* a slab through the middle of the box: the whole depth would hide every sphere */
    double half = SIDE_SLAB_OVER_RL * s->species[0].radius_m; /* [m] */
    double ymid = s->ly_m / 2.0;                              /* [m] */
    char title[128];
    snprintf(title, sizeof title,
             "side view x-z  plate z_b %+.2f mm  A %.2f mm  slab y %.0f-%.0f mm", zb * 1e3,
             amp * 1e3, (ymid - half) * 1e3, (ymid + half) * 1e3);
    frame(y, x, h, w, title);
    canvas *c = canvas_get(&g_side, w - 2, h - 2);
    if (!c || c->cw < 1 || c->ch < 1) return;
    double scale = fmin(c->dw / s->lx_m, c->dh / (zhi - zlo)); /* [dots/m] */
    double ztop_dots = (zhi - zlo) * scale;
    double yoff = (c->dh - ztop_dots) / 2.0; /* centre the band vertically [dots] */
#define ZROW(z) (yoff + (zhi - (z)) * scale)
    for (int px = 0; px < (int)(s->lx_m * scale); px++) {
        dot(c, px, (int)floor(ZROW(zb)), R_PLATE);
        dot(c, px, (int)floor(ZROW(zb + s->gap_m)), R_PLATE);
    }
    vl_particles p = vl_world_particles(a->w);
    for (int pass = 0; pass < 2; pass++)
        for (size_t i = 0; i < p.n; i++) {
            bool large = p.species[i] == 0;
            if (large != (pass == 1)) continue;
            if (fabs(wrap_into(p.y[i], s->ly_m) - ymid) > half) continue;
            disc(c, wrap_into(p.x[i], s->lx_m) * scale, ZROW(p.z[i]), p.radius[i] * scale,
                 large ? R_LARGE : R_SMALL, false);
        }
#undef ZROW
    canvas_blit(c, y + 1, x + 1);
}

static void draw_gr(const tui_app *a, const tui_obs *o, int y, int x, int h, int w)
{
    const vl_scene *s = vl_world_scene(a->w);
    double rl = s->species[0].radius_m, rs = s->n_species > 1 ? s->species[1].radius_m : 0.0;
    double rmark = 2.0 * rl + 2.0 * rs; /* end of the depletion range [m] */
    char title[96];
    if (o->have_fit)
        snprintf(title, sizeof title, "G_LL(r) and fit (%d bins, chi2/dof %.2g)", o->fit_points,
                 o->fit_chi2_dof);
    else
        snprintf(title, sizeof title, "G_LL(r)");
    frame(y, x, h, w, title);
    int iy = y + 1, ix = x + 1, ih = h - 2, iw = w - 2;
    if (ih < 3 || iw < STANDARD_LABEL_COLS + 4) return;
    if (!o->have_gr || o->gr_n < 2) {
        put(iy + ih / 2, ix + 1, iw - 2, R_LABEL,
            s->measure.gr == VL_GR_NONE ? "G(r) not measured ([measure] gr = none)"
                                        : "G(r): no samples yet");
        return;
    }
    double r0 = 2.0 * rl - rs;                 /* left edge of the axis [m] */
    double r1 = o->gr_r[o->gr_n - 1];          /* right edge [m] */
    if (r1 <= r0) r0 = o->gr_r[0];
    double gmax = GR_YMIN_TOP;
    for (size_t i = 0; i < o->gr_n; i++)
        if (o->gr_r[i] >= r0 && isfinite(o->gr_g[i])) gmax = fmax(gmax, o->gr_g[i] * GR_HEADROOM);
    if (o->have_fit) gmax = fmax(gmax, exp(o->p_over_t * vl_obs_overlap_volume(2.0 * rl, rl, rs)) * GR_HEADROOM);

    canvas *c = canvas_get(&g_plot, iw - STANDARD_LABEL_COLS, ih - 1);
    if (!c) return;
#define PX(r) ((int)floor(((r) - r0) / (r1 - r0) * (c->dw - 1)))
#define PY(g) ((int)floor((1.0 - (g) / gmax) * (c->dh - 1)))
    for (int py = 0; py < c->dh; py += 2) dot(c, PX(rmark), py, R_MARK);
    for (int px = 0; px < c->dw; px += 3) dot(c, px, PY(1.0), R_AXIS);
    int lx = -1, ly = -1;
    for (size_t i = 0; i < o->gr_n; i++) {
        if (o->gr_r[i] < r0 || !isfinite(o->gr_g[i])) continue;
        int px = PX(o->gr_r[i]), py = PY(fmin(o->gr_g[i], gmax));
        if (lx >= 0) line(c, lx, ly, px, py, R_GR);
        else dot(c, px, py, R_GR);
        lx = px;
        ly = py;
    }
    if (o->have_fit) {
        int fx = -1, fy = -1;
        for (int px = PX(2.0 * rl); px <= PX(rmark); px++) {
            double r = r0 + (double)px / (c->dw - 1) * (r1 - r0);
            double g = exp(o->p_over_t * vl_obs_overlap_volume(r, rl, rs));
            int py = PY(fmin(g, gmax));
            if (fx >= 0) line(c, fx, fy, px, py, R_FIT);
            fx = px;
            fy = py;
        }
    }
#undef PY
    canvas_blit(c, iy, ix + STANDARD_LABEL_COLS);
    putf(iy, ix, STANDARD_LABEL_COLS, R_LABEL, "%5.1f", gmax);
    putf(iy + (int)((1.0 - 1.0 / gmax) * (c->ch - 0.5)), ix, STANDARD_LABEL_COLS, R_LABEL, "%5.1f", 1.0);
    putf(iy + c->ch - 1, ix, STANDARD_LABEL_COLS, R_LABEL, "%5.1f", 0.0);
    putf(iy + ih - 1, ix + STANDARD_LABEL_COLS, 8, R_LABEL, "%.1f", r0 * 1e3);
    /* the marker's label: "2r_L+2r_s=10.4" where it fits before the right label */
    char rt[32], mk[48];
    int n = snprintf(rt, sizeof rt, "%.1f mm", r1 * 1e3);
    int mcol = ix + STANDARD_LABEL_COLS + PX(rmark) / CELL_DOTS_X;
    int m = snprintf(mk, sizeof mk, "2r_L+2r_s=%.1f", rmark * 1e3);
    if (mcol - 1 + m >= ix + iw - n) m = snprintf(mk, sizeof mk, "%.1f", rmark * 1e3);
    put(iy + ih - 1, mcol - 1, m, R_MARK, mk);
    put(iy + ih - 1, ix + iw - n, n, R_LABEL, rt);
#undef PX
}

static void draw_temps(const tui_app *a, const tui_obs *o, int y, int x, int h, int w)
{
    const vl_measure *m = &vl_world_scene(a->w)->measure;
    /* before the first sample (warmup) a measured quantity has no value yet */
    const char *t_none = m->temperatures ? "no samples yet" : "not measured";
    const char *p_none = m->pressure ? "no samples yet" : "not measured";
    char title[64];
    snprintf(title, sizeof title, "temperatures (k_B = 1)  %llu samples", (unsigned long long)o->samples);
    frame(y, x, h, w, title);
    char b[96];
    int r = y + 1, c = x + 2, cw = w - 4;
    if (o->have_T) {
        fmt_pm(b, sizeof b, o->T_s, o->T_s_err, o->lb_T_s);
        putf(r++, c, cw, R_LABEL, "T_s   %s J", b);
        fmt_pm(b, sizeof b, o->T_L, o->T_L_err, o->lb_T_L);
        putf(r++, c, cw, R_LABEL, "T_L   %s J", b);
    } else {
        putf(r++, c, cw, R_LABEL, "T_s   %s", t_none);
        putf(r++, c, cw, R_LABEL, "T_L   %s", t_none);
    }
    if (o->have_P) {
        fmt_pm(b, sizeof b, o->P, o->P_err, o->lb_P);
        putf(r++, c, cw, R_LABEL, "P     %s Pa", b);
        fmt_pm(b, sizeof b, o->P_small, o->P_small_err, o->lb_P_small);
        putf(r++, c, cw, R_LABEL, "P_s   %s Pa", b);
    } else {
        putf(r++, c, cw, R_LABEL, "P     %s", p_none);
        putf(r++, c, cw, R_LABEL, "P_s   %s", p_none);
    }
    if (o->have_fit) {
        fmt_pm(b, sizeof b, o->p_over_t, o->p_over_t_err, o->lb_p_over_t);
        putf(r++, c, cw, R_FIT, "P/T   %s m^-3", b);
    } else {
        put(r++, c, cw, R_LABEL, "P/T   no fit yet");
    }
    if (o->have_Tdep) {
        fmt_pm(b, sizeof b, o->T_dep, o->T_dep_err, o->lb_T_dep);
        putf(r++, c, cw, R_LABEL, "T_dep %s J", b);
    } else {
        put(r++, c, cw, R_LABEL, "T_dep no fit yet");
    }
    (void)r;
}

static void draw_trace(const tui_app *a, const tui_obs *o, int y, int x, int h, int w)
{
    char title[96];
    if (o->have_seg)
        snprintf(title, sizeof title, "segregation  largest cluster %.2f  <n_LL> %.2f", o->seg,
                 o->seg_neighbours);
    else
        snprintf(title, sizeof title, "segregation");
    frame(y, x, h, w, title);
    int iy = y + 1, ix = x + 1, ih = h - 2, iw = w - 2;
    if (ih < 1 || iw < 8) return;
    if (!o->have_seg || a->trace_n < 1) {
        put(iy + ih / 2, ix + 1, iw - 2, R_LABEL,
            vl_world_scene(a->w)->measure.segregation ? "no samples yet"
                                                      : "not measured ([measure] segregation = no)");
        return;
    }
    canvas *c = canvas_get(&g_trace, iw - 5, ih);
    if (!c) return;
    double t0 = a->trace_t[0], t1 = a->trace_t[a->trace_n - 1];
    if (t1 <= t0) t1 = t0 + 1.0;
    int lx = -1, ly = -1;
    for (int i = 0; i < a->trace_n; i++) {
        int px = (int)floor((a->trace_t[i] - t0) / (t1 - t0) * (c->dw - 1));
        int py = (int)floor((1.0 - fmin(fmax(a->trace_v[i], 0.0), 1.0)) * (c->dh - 1));
        if (lx >= 0) line(c, lx, ly, px, py, R_LARGE);
        else dot(c, px, py, R_LARGE);
        lx = px;
        ly = py;
    }
    canvas_blit(c, iy, ix + 5);
    put(iy, ix, 4, R_LABEL, "1.0");
    put(iy + ih - 1, ix, 4, R_LABEL, "0.0");
    (void)t1;
}

/* ----------------------------------------------------------- lines, boxes */

static void draw_status(const tui_app *a)
{
    const vl_scene *s = vl_world_scene(a->w);
    double t = vl_world_time(a->w);
    double nu = vl_world_param(a->w, VL_PARAM_FREQUENCY);
    char seg[12][64];
    int n = 0;
    if (a->failed) snprintf(seg[n++], 64, "FAILED");
    else if (a->paused) snprintf(seg[n++], 64, "[paused]");
    if (a->record) snprintf(seg[n++], 64, "[REC]");
    /* paused, to the microsecond: a single step's frame (".") can be less
       than a millisecond of simulated time */
    snprintf(seg[n++], 64, "t=%.*fs", a->paused ? 6 : 3, t);
    /* cycles: the drive phase over 2 pi is the true count after a change of nu;
     * t nu is shown, which equals it while nu has not changed */
    snprintf(seg[n++], 64, "cyc=%.1f", t * nu);
    snprintf(seg[n++], 64, "%.2g steps/s", a->steps_per_s);
    snprintf(seg[n++], 64, "RTF %.2g", a->real_time_factor);
    snprintf(seg[n++], 64, "%s %.2f", GAMMA(), vl_world_param(a->w, VL_PARAM_GAMMA));
    snprintf(seg[n++], 64, "%s %.1fHz", NU(), nu);
    snprintf(seg[n++], 64, "N_L %lld", (long long)vl_scene_count(s, 0));
    if (s->n_species > 1) snprintf(seg[n++], 64, "N_s %lld", (long long)vl_scene_count(s, 1));
    int total = 0;
    for (int i = 0; i < n; i++) total += u8cols(seg[i]) + 1;
    int sep = total + n <= COLS ? 2 : 1;
    attrset(role_attr(R_STATUS));
    mvhline(0, 0, ' ', COLS);
    int c = 0;
    for (int i = 0; i < n && c < COLS; i++) {
        c += put(0, c, COLS - c, a->failed && i == 0 ? R_WARN : R_STATUS, seg[i]);
        for (int k = 0; k < sep && c < COLS; k++) c += put(0, c, 1, R_STATUS, " ");
    }
}

/* The key bar: drawn from the key table; help and quit always fit. */
static void draw_keybar(const tui_app *a, int row)
{
    (void)a;
    char speed[32];
    uint64_t sp = tui_speeds[a->speed];
    if (sp == TUI_SPEED_MAX) snprintf(speed, sizeof speed, " max %.0f fps ", a->frames_per_s);
    else snprintf(speed, sizeof speed, " x%llu %.0f fps ", (unsigned long long)sp, a->frames_per_s);
    int reserve = u8cols(speed);
    for (int i = 0; i < tui_n_keys; i++)
        if (tui_keys[i].bar && (tui_keys[i].key == '?' || tui_keys[i].key == 'q'))
            reserve += u8cols(tui_keys[i].name) + u8cols(tui_keys[i].bar) + 1;
    move(row, 0);
    clrtoeol();
    int c = 0;
    for (int pass = 0; pass < 2; pass++)
        for (int i = 0; i < tui_n_keys; i++) {
            const tui_key *k = &tui_keys[i];
            if (!k->bar) continue;
            bool tail = k->key == '?' || k->key == 'q';
            if (tail != (pass == 1)) continue;
            char label[32];
            snprintf(label, sizeof label, "%s", k->bar);
            if (g_utf8) {
                if (!strncmp(label, "Gamma", 5)) snprintf(label, sizeof label, "Γ%s", k->bar + 5);
                else if (!strncmp(label, "nu", 2)) snprintf(label, sizeof label, "ν%s", k->bar + 2);
            }
            int need = u8cols(k->name) + u8cols(label) + 1;
            if (!tail && c + need + reserve > COLS) continue;
            c += put(row, c, COLS - c, R_KEY, k->name);
            c += put(row, c, COLS - c, R_LABEL, label);
            c += put(row, c, COLS - c, R_LABEL, " ");
        }
    put(row, COLS - u8cols(speed), u8cols(speed), R_TITLE, speed);
}

static void centre_box(int h, int w, int *y, int *x)
{
    if (w > COLS) w = COLS;
    if (h > LINES) h = LINES;
    *y = (LINES - h) / 2;
    *x = (COLS - w) / 2;
    attrset(A_NORMAL);
    for (int j = 0; j < h; j++) mvhline(*y + j, *x, ' ', w);
}

static void draw_help(void)
{
    int h = tui_n_keys + 5, w = HELP_COLS, y, x;
    centre_box(h, w, &y, &x);
    frame(y, x, h, w, "vlayer help: keys");
    for (int i = 0; i < tui_n_keys; i++) {
        const tui_key *k = &tui_keys[i];
        char names[16];
        if (k->alt == ' ') snprintf(names, sizeof names, "%s space", k->name);
        else if (k->alt && k->alt >= 32 && k->alt < 127) snprintf(names, sizeof names, "%s %c", k->name, k->alt);
        else snprintf(names, sizeof names, "%s", k->name);
        put(y + 2 + i, x + 2, 9, R_KEY, names);
        put(y + 2 + i, x + 12, w - 14, R_LABEL, k->help);
    }
    put(y + h - 2, x + 2, w - 4, R_AXIS, "any key closes this help");
}

static void draw_failure(const tui_app *a)
{
    int w = COLS - 4 < 76 ? COLS - 4 : 76, h = 7, y, x;
    centre_box(h, w, &y, &x);
    frame(y, x, h, w, "the run stopped");
    /* the message may be long: two lines */
    int cw = w - 4;
    int len = (int)strlen(a->fail_msg);
    put(y + 2, x + 2, cw, R_WARN, a->fail_msg);
    if (len > cw) put(y + 3, x + 2, cw, R_WARN, a->fail_msg + cw);
    put(y + 5, x + 2, cw, R_LABEL, "r: reset with a new seed   w: snapshot   q: quit");
}

void tui_draw(tui_app *a, const tui_obs *o)
{
    if (a->need_clear) {
        clear();
        a->need_clear = false;
    } else {
        erase();
    }
    if (COLS < TUI_MIN_COLS || LINES < TUI_MIN_ROWS) {
        char m[96];
        snprintf(m, sizeof m, "terminal too small: %dx%d, need %dx%d", COLS, LINES, TUI_MIN_COLS,
                 TUI_MIN_ROWS);
        put(LINES / 2, (COLS - (int)strlen(m)) / 2 > 0 ? (COLS - (int)strlen(m)) / 2 : 0, COLS,
            R_WARN, m);
        put(LINES / 2 + 1, 0, COLS, R_LABEL, "q quits");
        refresh();
        return;
    }
    const vl_scene *s = vl_world_scene(a->w);
    draw_status(a);
    int body_y = 1, body_h = LINES - 2;

    if (a->side_view) {
        /* a full-width band, as high as the x-z aspect needs */
        double omega = 2.0 * M_PI * vl_world_param(a->w, VL_PARAM_FREQUENCY);
        double amp = vl_world_param(a->w, VL_PARAM_GAMMA) * s->gravity_m_s2 / (omega * omega);
        double zr = s->gap_m + 2.0 * amp;
        int rows = (int)ceil((COLS - 2) * CELL_DOTS_X * zr / s->lx_m / CELL_DOTS_Y) + 2;
        int maxr = (int)(body_h * SIDE_MAX_BODY_FRACTION);
        if (rows > maxr) rows = maxr;
        draw_side(a, body_y, 0, rows, COLS);
        body_y += rows;
        body_h -= rows;
    }

    /* top view: square dots, so columns = 2 rows lx/ly */
    int ch = body_h - 2;
    int cw = (int)lround(ch * (double)CELL_DOTS_Y / CELL_DOTS_X * s->lx_m / s->ly_m);
    if (cw > COLS - RIGHT_MIN_COLS - 2) {
        cw = COLS - RIGHT_MIN_COLS - 2;
        ch = (int)lround(cw * (double)CELL_DOTS_X / CELL_DOTS_Y * s->ly_m / s->lx_m);
    }
    int lw = cw + 2;
    draw_top(a, body_y, 0, ch + 2, lw);

    int rx = lw, rw = COLS - lw;
    int temps_h = TEMPS_ROWS;
    int rest = body_h - temps_h;
    int seg_h = 0, gr_h = rest;
    if (rest >= 2 * SEG_MIN_ROWS) { /* with the side view on, the trace may not fit */
        seg_h = rest / 3 > SEG_MIN_ROWS ? rest / 3 : SEG_MIN_ROWS;
        gr_h = rest - seg_h;
    }
    draw_gr(a, o, body_y, rx, gr_h, rw);
    draw_temps(a, o, body_y + gr_h, rx, temps_h, rw);
    if (seg_h) draw_trace(a, o, body_y + gr_h + temps_h, rx, seg_h, rw);

    if (a->note[0] && tui_now() < a->note_until) put(LINES - 2, 2, COLS - 4, R_TITLE, a->note);
    draw_keybar(a, LINES - 1);
    if (a->failed) draw_failure(a);
    if (a->help) draw_help();
    refresh();
}
