/* xyz.c -- extended XYZ snapshot (OVITO and ASE read Lattice, Properties and
 * pbc). Positions are wrapped into the periodic box; z is in the lab frame. */
#include "tui.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>

/* x wrapped into [0, l) [m] */
static double wrap(double x, double l)
{
    double r = fmod(x, l);
    return r < 0.0 ? r + l : r;
}

int tui_write_xyz(const vl_world *w, const char *path)
{
    const vl_scene *s = vl_world_scene(w);
    vl_particles p = vl_world_particles(w);
    double zb, vzb;
    vl_world_plates(w, &zb, &vzb);
    char tmp[4096];
    if (snprintf(tmp, sizeof tmp, "%s.tmp", path) >= (int)sizeof tmp) return ENAMETOOLONG;
    FILE *f = fopen(tmp, "w");
    if (!f) return errno;
    fprintf(f, "%zu\n", p.n);
    /* the third lattice vector is the gap (not periodic: pbc F); the
     * bottom plate's current height is given as z_bottom [m] */
    fprintf(f,
            "Lattice=\"%.17g 0 0 0 %.17g 0 0 0 %.17g\" "
            "Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1:id:I:1 pbc=\"T T F\" "
            "Time=%.17g Step=%llu Seed=%llu Gamma=%.17g Frequency=%.17g z_bottom=%.17g\n",
            s->lx_m, s->ly_m, s->gap_m, vl_world_time(w), (unsigned long long)vl_world_steps(w),
            (unsigned long long)s->seed, vl_world_param(w, VL_PARAM_GAMMA),
            vl_world_param(w, VL_PARAM_FREQUENCY), zb);
    for (size_t i = 0; i < p.n; i++) {
        /* species names: L for the first (large), s for the second, then S2, S3 */
        const char *name = p.species[i] == 0 ? "L" : p.species[i] == 1 ? "s"
                           : p.species[i] == 2 ? "S2" : "S3";
        fprintf(f, "%s %.10g %.10g %.10g %.10g %.10g %.10g %.10g %u\n", name,
                wrap(p.x[i], s->lx_m), wrap(p.y[i], s->ly_m), p.z[i], p.vx[i], p.vy[i], p.vz[i],
                p.radius[i], p.id[i]);
    }
    int err = ferror(f) ? EIO : 0;
    if (fclose(f) != 0 && !err) err = errno;
    if (!err && rename(tmp, path) != 0) err = errno;
    if (err) remove(tmp);
    return err;
}
