/* xyz.c -- the snapshot key: one extended-XYZ frame (front/xyz.c, the
 * format of the headless final.xyz) written under a temporary name and
 * renamed, so a reader never sees half a file. */
#include "tui.h"
#include "../front/front.h" /* the set-up both fronts share */

#include <errno.h>
#include <stdio.h>

int tui_write_xyz(const vl_world *w, const char *path)
{
    char tmp[4096];
    if (snprintf(tmp, sizeof tmp, "%s.tmp", path) >= (int)sizeof tmp) return ENAMETOOLONG;
    FILE *f = fopen(tmp, "w");
    if (!f) return errno;
    errno = 0;
    int err = vl_front_xyz_frame(f, w) != 0 ? (errno ? errno : EIO) : 0;
    if (fclose(f) != 0 && !err) err = errno;
    if (!err && rename(tmp, path) != 0) err = errno;
    if (err) remove(tmp);
    return err;
}
