/* status.c -- failure recording: the first failure the serial loops would
 * meet, whichever thread reports it, and statuses of calls that fail before
 * a world exists. */
#include "internal.h"

#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

/* Keeps the failure the serial loops meet first: an earlier pass, then a lower
 * slot, then a lower partner; threads may report in any order. */
static void record_failure(vl_world *w, int pass, vl_code code, size_t slot, int64_t other_slot,
                           const char *quantity, double value, double limit)
{
    int64_t s = (int64_t)slot;
    if (w->status.code != VL_OK &&
        (w->fail_pass < pass ||
         (w->fail_pass == pass &&
          (w->fail_slot < s || (w->fail_slot == s && w->fail_other <= other_slot)))))
        return;
    w->fail_pass = pass;
    w->fail_slot = s;
    w->fail_other = other_slot;
    vl_status *st = &w->status;
    st->code = code;
    st->step = w->step;
    st->particle = slot < w->n ? (int64_t)w->a.id[slot] : -1;
    st->other = other_slot >= 0 ? (int64_t)w->a.id[other_slot] : -1;
    snprintf(st->quantity, sizeof st->quantity, "%s", quantity);
    st->value = isfinite(value) ? value : 0.0; /* never report a NaN */
    st->limit = limit;
    if (st->other >= 0)
        snprintf(st->message, sizeof st->message,
                 "%s at step %llu: particles %lld and %lld, %s = %.6g (limit %.6g)",
                 vl_code_name(code), (unsigned long long)st->step, (long long)st->particle,
                 (long long)st->other, quantity, st->value, limit);
    else
        snprintf(st->message, sizeof st->message,
                 "%s at step %llu: particle %lld, %s = %.6g (limit %.6g)%s", vl_code_name(code),
                 (unsigned long long)st->step, (long long)st->particle, quantity, st->value,
                 limit, isfinite(value) ? "" : " (not finite)");
}

void vl__fail_in(vl_world *w, int pass, vl_code code, size_t slot, int64_t other_slot,
                 const char *quantity, double value, double limit)
{
    assert(pass >= VL_PASS_DRIFT && pass <= VL_PASS_PAIRS);
#pragma omp critical(vl_fail)
    record_failure(w, pass, code, slot, other_slot, quantity, value, limit);
}

vl_status vl__status_of(vl_code code, const char *fmt, const char *arg)
{
    vl_status st;
    memset(&st, 0, sizeof st);
    st.code = code;
    st.particle = st.other = -1;
    snprintf(st.message, sizeof st.message, fmt, arg);
    return st;
}
