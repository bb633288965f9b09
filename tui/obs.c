/* obs.c -- the one place that reads the core's observables for the panels.
 * Until the core's observables interface exists every quantity is reported
 * as not measured and the panels say so. */
#include "tui.h"

#include <string.h>

void tui_obs_pull(const tui_app *a, tui_obs *o)
{
    memset(o, 0, sizeof *o);
    (void)a;
}

void tui_obs_reset(tui_app *a)
{
    a->trace_n = 0;
}
