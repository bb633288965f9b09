/* step.c -- the time step, serial and threaded (the same bits), and when
 * samples and contact sums are due. */
#include "internal.h"

#include <assert.h>
#include <math.h>
#include <sched.h>
#include <stdatomic.h>

#ifdef _OPENMP
#include <omp.h>
#else
static inline int omp_get_thread_num(void) { return 0; }
static inline int omp_get_num_threads(void) { return 1; }
#endif

/* After a too-fast move: undo the drift so the state stays finite, and name
 * the fastest sphere. */
static void fail_too_fast(vl_world *w)
{
    vl_arrays *a = &w->a;
    const double dt = w->dt;
    double worst = -1.0;
    size_t wi = 0;
    for (size_t i = 0; i < w->n; i++) {
        a->x[i] -= dt * a->vx[i];
        a->y[i] -= dt * a->vy[i];
        a->z[i] -= dt * a->vz[i];
        double v2 = a->vx[i] * a->vx[i] + a->vy[i] * a->vy[i] + a->vz[i] * a->vz[i];
        if (!(v2 <= worst)) { worst = v2; wi = i; }
        if (!isfinite(a->x[i]) || !isfinite(a->y[i]) || !isfinite(a->z[i]) || !isfinite(v2)) {
            /* not recoverable: put the sphere back where the last rebuild saw it */
            a->x[i] = a->x0[i]; a->y[i] = a->y0[i]; a->z[i] = a->z0[i];
            a->vx[i] = a->vy[i] = a->vz[i] = 0.0;
        }
    }
    vl__fail_in(w, VL_PASS_DRIFT, VL_ERR_NUMERIC, wi, -1, "speed", sqrt(worst), w->step_limit / dt);
}

/* Sample when the step count is a multiple of sample_every, after warmup. */
static bool sample_due(const vl_world *w)
{
    if (w->obs_bytes == 0) return false;
    if (w->step % (uint64_t)w->scene.measure.sample_every) return false;
    return (double)w->step * w->dt >= w->scene.warmup_s;
}

/* Contact sums: every step for the energy balance, sample steps for P. */
static bool accumulate_due(const vl_world *w, bool sample)
{
    return w->scene.measure.energy || (w->scene.measure.pressure && sample);
}

static vl_code step_serial(vl_world *w, uint64_t nsteps)
{
    const bool spin = w->a.tx != NULL;
    bool pending = false; /* the closing half kick of the previous step is due */
    for (uint64_t k = 0; k < nsteps; k++) {
        int f = vl__kick_drift(w, spin, pending, 0, w->n);
        pending = false;
        if (f & VL_DRIFT_FAST) {
            fail_too_fast(w);
            return w->status.code;
        }
        w->step++;
        if ((f & VL_DRIFT_MOVED) || w->need_rebuild) vl__rebuild(w);
        const bool sample = sample_due(w);
        w->accumulate = accumulate_due(w, sample);
        vl_code c = vl__forces(w);
        if (c != VL_OK) {
            vl__kick(w, spin);
            return c;
        }
        if (k + 1 == nsteps || sample) {
            vl__kick(w, spin);
            if (sample) vl__obs_sample(w);
        } else {
            pending = true;
        }
    }
    return VL_OK;
}

/* The same step on several threads, with the same bits: every pass splits
 * the spheres into contiguous ranges; the rows' owners evaluate each pair
 * once, then every sphere collects its force in the serial order (forces.c);
 * what is serial anyway (rebuild, sampling, steps that accumulate contact
 * sums) runs on thread 0 between barriers (barriers, unlike `single`, take
 * no work-share memory from the OpenMP runtime: the step allocates nothing). */
/* A sense-reversing barrier for the threaded step: a few hundred ns where
 * the OpenMP barrier costs ~1.4 us on this kind of machine; it spins, then
 * yields the core, so an oversubscribed machine still makes progress. */
typedef struct spin_barrier {
    _Atomic int count;  /* threads arrived in this round */
    _Atomic int sense;  /* flips when a round completes */
    int n;              /* threads in the team */
} spin_barrier;

static void spin_barrier_init(spin_barrier *b, int n)
{
    atomic_store(&b->count, 0);
    atomic_store(&b->sense, 0);
    b->n = n;
}

static void spin_barrier_wait(spin_barrier *b, int *local_sense)
{
    const int want = !*local_sense;
    *local_sense = want;
    if (atomic_fetch_add(&b->count, 1) == b->n - 1) {
        atomic_store(&b->count, 0);
        atomic_store(&b->sense, want);
        return;
    }
    for (unsigned spins = 0; atomic_load(&b->sense) != want; spins++)
        if (spins > VL_SPIN_BEFORE_YIELD) sched_yield();
}

static vl_code step_threads(vl_world *w, uint64_t nsteps)
{
    const bool spin = w->a.tx != NULL;
    const int nt = w->scene.threads;
    int flags[VL_MAX_THREADS];
    uint64_t contacts[VL_MAX_THREADS];
    double worst[VL_MAX_THREADS];
    bool pending = false, stop = false, serial_forces = false, sample = false;
    spin_barrier bar;
#pragma omp parallel num_threads(nt)
    {
        const int t = omp_get_thread_num(), tn = omp_get_num_threads();
        assert(tn <= VL_MAX_THREADS); /* flags, contacts, worst: one slot per thread */
        if (t == 0) spin_barrier_init(&bar, tn);
#pragma omp barrier
        int sense = 0;
        /* ranges from multiples of VL_PLATE_BLOCK: each thread owns its blocks' move_over */
        const size_t b = w->n * (size_t)t / (size_t)tn / VL_PLATE_BLOCK * VL_PLATE_BLOCK,
                     e = t + 1 == tn ? w->n
                                     : w->n * (size_t)(t + 1) / (size_t)tn / VL_PLATE_BLOCK * VL_PLATE_BLOCK;
        for (uint64_t k = 0; k < nsteps; k++) {
            flags[t] = vl__kick_drift(w, spin, pending, b, e);
            spin_barrier_wait(&bar, &sense);
            if (t == 0) {
                int f = 0;
                for (int u = 0; u < tn; u++) f |= flags[u];
                pending = false;
                if (f & VL_DRIFT_FAST) {
                    fail_too_fast(w);
                    stop = true;
                } else {
                    w->step++;
                    if ((f & VL_DRIFT_MOVED) || w->need_rebuild) vl__rebuild(w);
                    sample = sample_due(w);
                    w->accumulate = accumulate_due(w, sample);
                    serial_forces = w->accumulate;
                    w->n_contact_slots = 0;
                }
            }
            spin_barrier_wait(&bar, &sense);
            if (stop) break;
            if (serial_forces) {
                if (t == 0) vl__forces(w);
            } else {
                worst[t] = 0.0;
                contacts[t] = vl__forces_rows(w, b, e, &worst[t]);
            spin_barrier_wait(&bar, &sense);
                vl__forces_collect(w, b, e);
            }
            spin_barrier_wait(&bar, &sense);
            if (t == 0) {
                if (!serial_forces) {
                    uint64_t c = 0;
                    double m = w->counters.max_overlap_ratio;
                    for (int u = 0; u < tn; u++) {
                        c += contacts[u];
                        if (worst[u] > m) m = worst[u];
                    }
                    w->counters.contacts = c;
                    w->counters.max_overlap_ratio = m;
                }
                if (w->status.code != VL_OK) {
                    vl__kick(w, spin);
                    stop = true;
                } else if (k + 1 == nsteps || sample) {
                    vl__kick(w, spin);
                    if (sample) vl__obs_sample(w);
                } else {
                    pending = true;
                }
            }
            spin_barrier_wait(&bar, &sense);
            if (stop) break;
        }
    }
    return w->status.code;
}

vl_code vl_world_step(vl_world *w, uint64_t nsteps)
{
    if (w->status.code != VL_OK) return w->status.code;
    if (w->scene.threads > 1 && nsteps > 1) return step_threads(w, nsteps);
    return step_serial(w, nsteps);
}

