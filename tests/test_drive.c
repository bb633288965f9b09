/* test_drive.c -- the plates' motion (core/drive.c).
 *
 * Changes of Gamma and nu (vl_world_set_param) at many phases of the drive,
 * alone and together, small (the TUI's steps: 0.1 in Gamma, 1 Hz in nu) and
 * large (stopping the drive, doubling nu), most of them while the blend of
 * the change before is still running: across each change the plate's
 * position and velocity must not jump by more than a millionth of their
 * one-step motion (A omega dt, A omega^2 dt), where a jump of the amplitude
 * alone moves the plate by up to |dA| (28 um for 0.1 in Gamma at 30 Hz:
 * 150 times the one-step motion). Over the blend that follows, each step's
 * change of position must match the velocity (trapezoid rule), so the blend
 * neither jumps at its end nor has a velocity other than its slope; after
 * it the plate is on the new sinusoid, centred on zero. The step before
 * step 0, which the edge correction asks for, is the motion at t = -dt. */
#include "helpers.h"
#include "internal.h"
#include "elementary.h"

#include <float.h>

#define VT_CHANGES 96            /* changes of the drive in the run */
#define VT_JUMP_FRACTION 1e-6    /* largest jump across a change / one-step motion */
/* trapezoid rule over one step: |z(n+1) - z(n) - dt (v(n) + v(n+1))/2| <=
 * dt^3 max|z'''| / 12; with |z'''| <= A omega^3 + the blend's 18|a|/T^3 +
 * 6|c|/T^2 (of d = (a + c s)(1 - s/T)^2), times this margin */
#define VT_TRAPEZOID_MARGIN 4.0
/* |mean z over the steps of a period after the blend| / A: the steps cover
 * the period to within a step, so up to about 1/steps per period; this
 * many times that (a blend left on would leave |a|/A, a few per cent) */
#define VT_MEAN_STEPS 2.0

typedef struct vt_change {
    double gamma, freq_Hz; /* the new values */
    uint64_t after_steps;  /* steps from the change before */
} vt_change;

/* The i-th change: Gamma and nu up and down in the TUI's steps, both at
 * once, the drive stopped and restarted, nu doubled; at phases spread over
 * the period (the steps between changes are not a divisor of it). */
static vt_change change_of(int i, double gamma, double freq, uint64_t period_steps)
{
    vt_change c = { gamma, freq, 0 };
    switch (i % 8) {
    case 0: c.gamma = gamma + 0.1; break;
    case 1: c.freq_Hz = freq + 1.0; break;
    case 2: c.gamma = gamma - 0.1; c.freq_Hz = freq - 1.0; break;
    case 3: c.gamma = gamma - 0.1; break;
    case 4: c.freq_Hz = freq - 1.0; c.gamma = gamma + 0.1; break;
    case 5: c.gamma = 0.0; break;      /* stop */
    case 6: c.gamma = 3.5; c.freq_Hz = 2.0 * freq; break; /* restart at twice nu */
    default: c.freq_Hz = 30.0; break;
    }
    /* mostly within the blend of the change before, every fourth after it */
    c.after_steps = (i % 4 == 3) ? period_steps + 2 * period_steps / 3 + (uint64_t)i * 37
                                 : (uint64_t)(period_steps * (0.13 + 0.071 * (i % 11)));
    return c;
}

static void test_drive_changes_keep_the_plates_continuous(void **state)
{
    (void)state;
    vl_scene s = vt_scene_counts(1, 0);
    vt_world t = vt_world_must(&s);
    vl_world *w = t.w;
    const double dt = vl_world_dt(w), g = s.gravity_m_s2;
    double worst_z = 0.0, worst_v = 0.0, worst_amp_jump = 0.0, worst_trap = 0.0, worst_mean = 0.0;
    uint64_t checked_steps = 0;
    for (int i = 0; i < VT_CHANGES; i++) {
        const double gamma = vl_world_param(w, VL_PARAM_GAMMA);
        const double freq = vl_world_param(w, VL_PARAM_FREQUENCY);
        const uint64_t period = (uint64_t)(1.0 / (freq * dt));
        vt_change c = change_of(i, gamma, freq, period);
        assert_int_equal(vl_world_step(w, c.after_steps), VL_OK);
        double z0, v0, z1, v1;
        vl_world_plates(w, &z0, &v0);
        assert_int_equal(vl_world_set_param(w, VL_PARAM_GAMMA, c.gamma), VL_OK);
        assert_int_equal(vl_world_set_param(w, VL_PARAM_FREQUENCY, c.freq_Hz), VL_OK);
        vl_world_plates(w, &z1, &v1);
        /* the one-step motion of the larger of the two sinusoids */
        const double om0 = 2.0 * M_PI * freq, om1 = 2.0 * M_PI * c.freq_Hz;
        const double A0 = gamma * g / (om0 * om0), A1 = c.gamma * g / (om1 * om1);
        const double step_z = fmax(A0 * om0, A1 * om1) * dt;
        const double step_v = fmax(A0 * om0 * om0, A1 * om1 * om1) * dt;
        worst_z = fmax(worst_z, fabs(z1 - z0) / step_z);
        worst_v = fmax(worst_v, fabs(v1 - v0) / step_v);
        /* what a jump of the amplitude at the same phase would have moved */
        const vl_drive *d = &w->drive;
        const double theta = 2.0 * M_PI * d->turns0;
        worst_amp_jump = fmax(worst_amp_jump, fabs((A1 - A0) * sin(theta)) / step_z);
        /* the blend: each step's move against its velocities, then the
           sinusoid alone, centred */
        const double T = d->blend_T_s, a = fabs(d->blend_a_m), cc = fabs(d->blend_c_m_s);
        const double jerk = A1 * om1 * om1 * om1 + (T > 0.0 ? 18.0 * a / (T * T * T) + 6.0 * cc / (T * T) : 0.0);
        const double trap_bound = VT_TRAPEZOID_MARGIN * jerk * dt * dt * dt / 12.0 + 4.0 * DBL_EPSILON * (A0 + A1 + a);
        const uint64_t m = vl_world_steps(w), end = m + d->blend_steps + 2;
        double zp, vp;
        vl__plate(w, m - 1, &zp, &vp);
        for (uint64_t n = m; n <= end; n++) {
            double zn, vn;
            vl__plate(w, n, &zn, &vn);
            const double trap = fabs(zn - zp - 0.5 * dt * (vp + vn));
            worst_trap = fmax(worst_trap, trap / trap_bound);
            if (trap > trap_bound)
                fail_msg("change %d at step %llu: step %llu moves %.3g m off its velocities "
                         "(bound %.3g m)", i, (unsigned long long)m, (unsigned long long)n, trap,
                         trap_bound);
            zp = zn;
            vp = vn;
            checked_steps++;
        }
        if (A1 > 0.0) {
            const uint64_t per = (uint64_t)vl_math_rint(1.0 / (c.freq_Hz * dt));
            double sum = 0.0;
            for (uint64_t n = end; n < end + per; n++) {
                double zn, vn;
                vl__plate(w, n, &zn, &vn);
                sum += zn;
            }
            const double mean = fabs(sum / (double)per) / A1;
            worst_mean = fmax(worst_mean, mean * (double)per);
            if (mean > VT_MEAN_STEPS / (double)per)
                fail_msg("change %d: mean z after the blend %.3g A (bound %.3g A)", i, mean,
                         VT_MEAN_STEPS / (double)per);
        }
    }
    printf("  %d changes: largest jump across a change %.2g of the one-step motion in z, %.2g in "
           "vz (bound %g); a jump of the amplitude alone: up to %.0f times it\n",
           VT_CHANGES, worst_z, worst_v, VT_JUMP_FRACTION, worst_amp_jump);
    printf("  %llu blend steps: worst trapezoid residual %.2g of its bound; mean z over the period "
           "after a blend: up to %.2g A / (steps per period)\n",
           (unsigned long long)checked_steps, worst_trap, worst_mean);
    assert_true(worst_z <= VT_JUMP_FRACTION);
    assert_true(worst_v <= VT_JUMP_FRACTION);
    assert_true(worst_amp_jump > 1.0); /* the changes were big enough to see a jump */
    assert_true(worst_mean <= VT_MEAN_STEPS);
    vt_world_free(&t);
}

/* At step 0 the edge correction asks for the plate one step back: the
 * motion at t = -dt, not at step 2^64 - 1. */
static void test_plate_before_step_zero_is_the_motion_at_minus_dt(void **state)
{
    (void)state;
    vl_scene s = vt_scene_counts(1, 0);
    vt_world t = vt_world_must(&s);
    const double dt = vl_world_dt(t.w), om = 2.0 * M_PI * s.frequency_Hz;
    const double A = s.gamma * s.gravity_m_s2 / (om * om);
    double z, vz;
    vl__plate(t.w, UINT64_MAX, &z, &vz);
    printf("  plate at step -1: z = %.6g m (A sin(-omega dt) = %.6g m), vz = %.9g m/s\n", z,
           A * sin(-om * dt), vz);
    assert_true(fabs(z - A * sin(-om * dt)) <= 1e-12 * A);
    assert_true(fabs(vz - A * om * cos(om * dt)) <= 1e-12 * A * om);
    vt_world_free(&t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_drive_changes_keep_the_plates_continuous),
        cmocka_unit_test(test_plate_before_step_zero_is_the_motion_at_minus_dt),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
