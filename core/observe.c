/* observe.c -- observables accumulated while stepping (DESIGN section 5). */
#include "internal.h"

size_t vl__obs_size(const vl_scene *s)
{
    (void)s;
    return 0;
}

void vl__obs_init(vl_world *w) { (void)w; }

void vl__obs_sample(vl_world *w) { (void)w; }

uint64_t vl__obs_hash(const vl_world *w, uint64_t h)
{
    (void)w;
    return h;
}
