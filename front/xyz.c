/* xyz.c -- the extended-XYZ frame both fronts write (final.xyz, the frames
 * of trajectory.xyz, the TUI's snapshot). OVITO takes Lattice, Origin,
 * Properties and pbc; ASE (ase.io.read) takes the species column for
 * chemical symbols, so it holds an element (Fe: the paper's spheres are
 * steel) and the large/small kind is a column of its own. Frames written one
 * after another are a trajectory both read. */
#include "front.h"

#include <inttypes.h>
#include <math.h>
#include <stdlib.h>

#define ELEMENT "Fe"

/* The shortest %g that reads back to x (15 to 17 digits). */
static const char *exact(double x, char buf[40])
{
    for (int digits = 15; digits <= 17; digits++) {
        snprintf(buf, 40, "%.*g", digits, x);
        if (strtod(buf, NULL) == x) break;
    }
    return buf;
}

/* kind column: L for the first species (large), s for the second, then S2, S3 */
static const char *kind_name(unsigned species)
{
    static const char *const names[VL_MAX_SPECIES] = { "L", "s", "S2", "S3" };
    return species < VL_MAX_SPECIES ? names[species] : "S?";
}

int vl_front_xyz_frame(FILE *f, const vl_world *w)
{
    vl_particles p = vl_world_particles(w);
    const vl_scene *s = vl_world_scene(w);
    double zb;
    vl_world_plates(w, &zb, NULL);
    /* by stable id, so files of two runs (and frames of one) compare line by line */
    size_t *order = malloc((p.n ? p.n : 1) * sizeof *order);
    if (!order) return -1;
    for (size_t i = 0; i < p.n; i++) order[p.id[i] < p.n ? p.id[i] : i] = i;
    fprintf(f, "%zu\n", p.n);
    char b[7][40];
    /* the third lattice vector is the gap (not periodic: pbc F); Origin's z
     * is the bottom plate's current height [m] */
    fprintf(f, "Lattice=\"%s 0 0 0 %s 0 0 0 %s\" Origin=\"0 0 %s\" "
            "Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1:kind:S:1:id:I:1 pbc=\"T T F\" "
            "Time=%s Step=%" PRIu64 " Seed=%" PRIu64 " Gamma=%s Frequency=%s\n",
            exact(s->lx_m, b[0]), exact(s->ly_m, b[1]), exact(s->gap_m, b[2]), exact(zb, b[3]),
            exact(vl_world_time(w), b[4]), vl_world_steps(w), s->seed,
            exact(vl_world_param(w, VL_PARAM_GAMMA), b[5]),
            exact(vl_world_param(w, VL_PARAM_FREQUENCY), b[6]));
    for (size_t k = 0; k < p.n; k++) {
        size_t i = order[k];
        double x = fmod(p.x[i], s->lx_m), y = fmod(p.y[i], s->ly_m);
        if (x < 0) x += s->lx_m;
        if (y < 0) y += s->ly_m;
        fprintf(f, ELEMENT " %.17g %.17g %.17g %.17g %.17g %.17g %.17g %s %u\n", x, y, p.z[i],
                p.vx[i], p.vy[i], p.vz[i], p.radius[i], kind_name(p.species[i]), p.id[i]);
    }
    free(order);
    return ferror(f) ? -1 : 0;
}
