/* cli.c -- vlayer-headless's command line: usage, options, messages.
 *
 *   vlayer-headless PRESET [--set k=v]... [--seed N] [--steps N|--cycles N|--duration S]
 *                   [--out DIR] [--threads N] [--resume FILE] [--replay FILE]
 *                   [--hash-every N] [--dump-every N] [--force] [--quiet]
 *
 * Options are only parsed and checked against each other here; the scene
 * they describe is checked by the run (run.c). */
#define _GNU_SOURCE
#include "headless.h"

#include <errno.h>
#include <getopt.h>
#include <inttypes.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

int hl_fail(int code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("vlayer-headless: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    return code;
}

void hl_usage(FILE *f)
{
    fprintf(f,
            "usage: vlayer-headless PRESET [options]\n"
            "       vlayer-headless [PRESET] --replay FILE [options]\n"
            "       vlayer-headless --sweep FILE --list | --task I | --slurm | --aggregate\n"
            "                       [--set K=V]... [--steps N|--cycles C|--duration S] [--out DIR]\n"
            "\n"
            "Runs the scene of PRESET and writes its outputs into DIR: manifest.json,\n"
            "thermo.tsv, gr.tsv, vdist.tsv, msd.tsv, drag.tsv (those measured), final.xyz,\n"
            "checkpoint.bin; record.txt with --hash-every, trajectory.xyz with\n"
            "--dump-every. The log goes to stdout, progress to stderr.\n"
            "PRESET is a file, or a name looked for in ./presets, $VLAYER_DATA/presets\n"
            "and %s/presets (.ini may be left out).\n"
            "\n"
            "options:\n"
            "  --set SECTION.KEY=VALUE  override one preset key (repeatable; later wins)\n"
            "  --seed N                 placement seed (overrides run.seed)\n"
            "  --steps N                run until step N (total, counted from step 0)\n"
            "  --cycles C               run for C drive periods (total)\n"
            "  --duration S             run for S seconds of simulated time (total)\n"
            "                           (one of the three; default: run.duration or run.cycles)\n"
            "  --out DIR                output directory (default runs/<preset>-<seed>/)\n"
            "  --threads N              worker threads (run.threads; same bits at any count)\n"
            "  --resume FILE            continue from a checkpoint.bin of the same scene\n"
            "  --replay FILE            re-run a recording (writes no files); exit 3 at the\n"
            "                           first hash that differs, naming the step\n"
            "  --hash-every N           write record.txt with the state hash every N steps\n"
            "  --dump-every N           append a frame to trajectory.xyz every N steps (and\n"
            "                           at the first step; the final.xyz format: OVITO and\n"
            "                           ASE read it as one trajectory)\n"
            "  --force                  replace outputs that already exist in DIR\n"
            "  --checkpoint-every S     also write DIR/checkpoint.bin every S wall seconds\n"
            "                           (a kill loses at most S seconds of work)\n"
            "  --quiet                  no progress on stderr\n"
            "  --help                   this text\n"
            "\n"
            "sweeps (docs/sweeps.md): FILE has [sweep] preset, seeds (1-8 or 1, 2, 7), one of\n"
            "steps | cycles | duration, out, time; [vary] preset keys with comma-separated\n"
            "values (the grid is their product); [set] fixed overrides.\n"
            "  --list                   one line per task: index, overrides, seed, directory\n"
            "  --task I                 run task I (exits 0 at once if complete, continues\n"
            "                           from its checkpoint if interrupted)\n"
            "  --slurm                  print an sbatch array script of the tasks\n"
            "  --aggregate              write OUT/summary.tsv and OUT/summary.json: per point\n"
            "                           the mean and standard error over seeds; exit 4 when\n"
            "                           seeds are missing or failed (named on stderr)\n"
            "  --set, --steps/--cycles/--duration and --out apply to every task\n"
            "\n"
            "exit status: 0 ok, 2 bad input, 3 numerical failure or replay divergence,\n"
            "4 --aggregate with seeds missing or failed, 130 interrupted (SIGINT/SIGTERM;\n"
            "a checkpoint was written: continue with --resume DIR/checkpoint.bin and the\n"
            "same arguments).\n"
            "\n"
            "preset keys (SI units; suffixes mm um cm ms us Hz g/cm3 ... accepted):\n%s",
            vl_front_datadir(), vl_preset_keys());
}


static int parse_u64_arg(const char *opt, const char *v, uint64_t lo, uint64_t *out)
{
    char *end;
    errno = 0;
    if (!*v || *v == '-' || *v == '+') return hl_fail(HL_EXIT_INPUT, "%s %s: not an unsigned integer", opt, v);
    unsigned long long x = strtoull(v, &end, 10);
    if (*end || errno == ERANGE) return hl_fail(HL_EXIT_INPUT, "%s %s: not an unsigned integer", opt, v);
    if (x < lo) return hl_fail(HL_EXIT_INPUT, "%s %s: must be >= %" PRIu64, opt, v, lo);
    *out = x;
    return 0;
}

static int parse_pos_real_arg(const char *opt, const char *v, double *out)
{
    char *end;
    double x = strtod(v, &end);
    if (end == v || *end || !isfinite(x) || x <= 0.0)
        return hl_fail(HL_EXIT_INPUT, "%s %s: not a positive number", opt, v);
    *out = x;
    return 0;
}

int hl_parse_args(int argc, char **argv, hl_args *a)
{
    enum { O_SET = 1000, O_SEED, O_STEPS, O_CYCLES, O_DURATION, O_OUT, O_THREADS, O_RESUME,
           O_REPLAY, O_HASH, O_DUMP, O_FORCE, O_QUIET, O_HELP, O_CKPT_EVERY, O_SWEEP, O_LIST,
           O_TASK, O_SLURM, O_AGGREGATE };
    static const struct option opts[] = {
        { "set", required_argument, 0, O_SET }, { "seed", required_argument, 0, O_SEED },
        { "steps", required_argument, 0, O_STEPS }, { "cycles", required_argument, 0, O_CYCLES },
        { "duration", required_argument, 0, O_DURATION }, { "out", required_argument, 0, O_OUT },
        { "threads", required_argument, 0, O_THREADS }, { "resume", required_argument, 0, O_RESUME },
        { "replay", required_argument, 0, O_REPLAY }, { "hash-every", required_argument, 0, O_HASH },
        { "dump-every", required_argument, 0, O_DUMP },
        { "force", no_argument, 0, O_FORCE }, { "quiet", no_argument, 0, O_QUIET },
        { "help", no_argument, 0, O_HELP },
        { "checkpoint-every", required_argument, 0, O_CKPT_EVERY },
        { "sweep", required_argument, 0, O_SWEEP }, { "list", no_argument, 0, O_LIST },
        { "task", required_argument, 0, O_TASK }, { "slurm", no_argument, 0, O_SLURM },
        { "aggregate", no_argument, 0, O_AGGREGATE }, { 0, 0, 0, 0 }
    };
    memset(a, 0, sizeof *a);
    opterr = 0;
    int c;
    uint64_t u;
    while ((c = getopt_long(argc, argv, ":h", opts, NULL)) != -1) {
        switch (c) {
        case O_SET:
            if (a->n_sets == HL_MAX_SETS) return hl_fail(HL_EXIT_INPUT, "--set: more than %d overrides", HL_MAX_SETS);
            a->sets[a->n_sets++] = optarg;
            break;
        case O_SEED:
            if (parse_u64_arg("--seed", optarg, 0, &a->seed)) return HL_EXIT_INPUT;
            a->have_seed = 1;
            break;
        case O_STEPS:
            if (parse_u64_arg("--steps", optarg, 1, &a->steps)) return HL_EXIT_INPUT;
            a->n_lengths++;
            break;
        case O_CYCLES:
            if (parse_pos_real_arg("--cycles", optarg, &a->cycles)) return HL_EXIT_INPUT;
            a->n_lengths++;
            break;
        case O_DURATION:
            if (parse_pos_real_arg("--duration", optarg, &a->duration_s)) return HL_EXIT_INPUT;
            a->n_lengths++;
            break;
        case O_OUT: a->out = optarg; break;
        case O_THREADS:
            if (parse_u64_arg("--threads", optarg, 1, &u)) return HL_EXIT_INPUT;
            if (u > 1024) return hl_fail(HL_EXIT_INPUT, "--threads %s: too many", optarg);
            a->threads = (int)u;
            break;
        case O_RESUME: a->resume = optarg; break;
        case O_REPLAY: a->replay = optarg; break;
        case O_HASH:
            if (parse_u64_arg("--hash-every", optarg, 1, &a->hash_every)) return HL_EXIT_INPUT;
            break;
        case O_DUMP:
            if (parse_u64_arg("--dump-every", optarg, 1, &a->dump_every)) return HL_EXIT_INPUT;
            break;
        case O_FORCE: a->force = 1; break;
        case O_QUIET: a->quiet = 1; break;
        case O_CKPT_EVERY:
            if (parse_pos_real_arg("--checkpoint-every", optarg, &a->checkpoint_every_s)) return HL_EXIT_INPUT;
            break;
        case O_SWEEP: a->sweep = optarg; break;
        case O_LIST:
        case O_TASK:
        case O_SLURM:
        case O_AGGREGATE:
            if (a->sweep_mode != HL_SWEEP_NONE)
                return hl_fail(HL_EXIT_INPUT, "give one of --list, --task, --slurm, --aggregate");
            a->sweep_mode = c == O_LIST ? HL_SWEEP_LIST : c == O_TASK ? HL_SWEEP_TASK
                          : c == O_SLURM ? HL_SWEEP_SLURM : HL_SWEEP_AGGREGATE;
            if (c == O_TASK && parse_u64_arg("--task", optarg, 0, &a->task)) return HL_EXIT_INPUT;
            break;
        case 'h':
        case O_HELP: hl_usage(stdout); exit(HL_EXIT_OK);
        case ':': return hl_fail(HL_EXIT_INPUT, "option %s needs a value (see --help)", argv[optind - 1]);
        default: return hl_fail(HL_EXIT_INPUT, "unknown option %s (see --help)", argv[optind - 1]);
        }
    }
    if (a->sweep || a->sweep_mode != HL_SWEEP_NONE) {
        if (!a->sweep) return hl_fail(HL_EXIT_INPUT, "--list, --task, --slurm and --aggregate go with --sweep FILE");
        if (a->sweep_mode == HL_SWEEP_NONE)
            return hl_fail(HL_EXIT_INPUT, "--sweep %s: give one of --list, --task I, --slurm, --aggregate", a->sweep);
        if (optind < argc)
            return hl_fail(HL_EXIT_INPUT, "unexpected argument '%s' (the sweep file names the preset)", argv[optind]);
        if (a->n_lengths > 1)
            return hl_fail(HL_EXIT_INPUT, "conflicting run lengths: give one of --steps, --cycles, --duration");
        if (a->have_seed || a->resume || a->replay || a->hash_every || a->force)
            return hl_fail(HL_EXIT_INPUT, "--sweep takes its seeds from the file and resumes a task "
                           "by itself: no --seed/--resume/--replay/--hash-every/--force with it");
        return 0;
    }
    if (a->replay && a->checkpoint_every_s > 0.0)
        return hl_fail(HL_EXIT_INPUT, "--replay writes no files: no --checkpoint-every with it");
    if (optind < argc) a->preset = argv[optind++];
    if (optind < argc) return hl_fail(HL_EXIT_INPUT, "unexpected argument '%s' (one preset only)", argv[optind]);
    if (!a->preset && !a->replay) return hl_fail(HL_EXIT_INPUT, "no preset given (see --help)");
    if (a->n_lengths > 1)
        return hl_fail(HL_EXIT_INPUT, "conflicting run lengths: give one of --steps, --cycles, --duration");
    if (a->replay && (a->n_lengths || a->resume || a->hash_every || a->dump_every || a->out || a->force))
        return hl_fail(HL_EXIT_INPUT, "--replay takes its run length and hashes from the recording "
                    "and writes no files: no --steps/--cycles/--duration/--resume/--hash-every/"
                    "--dump-every/--out/--force with it");
    return 0;
}

