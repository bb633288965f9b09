/* keys.c -- the one key table: dispatch, the key bar and the help screen are
 * all drawn from it, so they cannot disagree. */
#include "tui.h"

#include <curses.h>

#define CTRL_KEY(c) ((c) & 0x1f)

const uint64_t tui_speeds[] = { 1, 3, 10, 30, 100, 300, 1000, 3000, 10000, 30000, 100000,
                                TUI_SPEED_MAX };
const int tui_n_speeds = (int)(sizeof tui_speeds / sizeof tui_speeds[0]);

static void act_pause(tui_app *a)
{
    if (a->failed) return;
    a->paused = !a->paused;
}

static void act_step(tui_app *a)
{
    if (a->failed) return;
    a->paused = true;
    a->step_request = 1;
}

static void act_faster(tui_app *a)
{
    if (a->speed + 1 < tui_n_speeds) a->speed++;
}

static void act_slower(tui_app *a)
{
    if (a->speed > 0) a->speed--;
}

static void act_gamma_up(tui_app *a)
{
    tui_change_param(a, VL_PARAM_GAMMA, vl_world_param(a->w, VL_PARAM_GAMMA) + TUI_GAMMA_STEP);
}

static void act_gamma_down(tui_app *a)
{
    tui_change_param(a, VL_PARAM_GAMMA, vl_world_param(a->w, VL_PARAM_GAMMA) - TUI_GAMMA_STEP);
}

static void act_freq_up(tui_app *a)
{
    tui_change_param(a, VL_PARAM_FREQUENCY,
                     vl_world_param(a->w, VL_PARAM_FREQUENCY) + TUI_FREQUENCY_STEP_HZ);
}

static void act_freq_down(tui_app *a)
{
    tui_change_param(a, VL_PARAM_FREQUENCY,
                     vl_world_param(a->w, VL_PARAM_FREQUENCY) - TUI_FREQUENCY_STEP_HZ);
}

static void act_reset(tui_app *a) { tui_reset(a, vl_world_scene(a->w)->seed + 1); }
static void act_clear(tui_app *a) { tui_clear_stats(a); }
static void act_side(tui_app *a) { a->side_view = !a->side_view; }
static void act_snapshot(tui_app *a) { tui_snapshot(a); }
static void act_record(tui_app *a) { tui_record_toggle(a); }
static void act_help(tui_app *a) { a->help = !a->help; }
static void act_redraw(tui_app *a) { a->need_clear = true; }
static void act_quit(tui_app *a) { a->quit = true; }

const tui_key tui_keys[] = {
    { 'p', ' ', "p", "pause", "pause / resume", act_pause },
    { '.', 0, ".", "step", "advance one frame's worth of steps, then pause", act_step },
    { '+', '=', "+", "faster", "more steps per frame (last: as fast as possible)", act_faster },
    { '-', '_', "-", "slower", "fewer steps per frame", act_slower },
    { 'G', 0, "G", "Gamma+", "raise Gamma by 0.1", act_gamma_up },
    { 'g', 0, "g", "Gamma-", "lower Gamma by 0.1", act_gamma_down },
    { 'F', 0, "F", "nu+", "raise the drive frequency nu by 1 Hz", act_freq_up },
    { 'f', 0, "f", "nu-", "lower the drive frequency nu by 1 Hz", act_freq_down },
    { 'r', 0, "r", "reset", "reset the scene with a new seed (seed + 1)", act_reset },
    { 'c', 0, "c", "clear", "clear the accumulated statistics", act_clear },
    { 'v', 0, "v", "side", "toggle the side view (x-z) with the plates", act_side },
    { 'w', 0, "w", "snap", "write a snapshot (extended XYZ) to the current directory", act_snapshot },
    { 'R', 0, "R", "rec", "start / stop recording (--record FILE, else vlayer-<seed>.rec)", act_record },
    { '?', 'h', "?", "help", "show / hide this help", act_help },
    { CTRL_KEY('l'), 0, "^L", NULL, "redraw the screen", act_redraw },
    { 'q', 'Q', "q", "quit", "quit", act_quit },
};
const int tui_n_keys = (int)(sizeof tui_keys / sizeof tui_keys[0]);

bool tui_key_dispatch(tui_app *a, int key)
{
    for (int i = 0; i < tui_n_keys; i++) {
        if (tui_keys[i].key == key || (tui_keys[i].alt && tui_keys[i].alt == key)) {
            /* on the help screen any key but quit only closes it */
            if (a->help && tui_keys[i].act != act_quit) {
                a->help = false;
                return true;
            }
            tui_keys[i].act(a);
            return true;
        }
    }
    if (a->help) a->help = false;
    return false;
}
