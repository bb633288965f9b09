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
            "  --quiet                  no progress on stderr\n"
            "  --help                   this text\n"
            "\n"
            "exit status: 0 ok, 2 bad input, 3 numerical failure or replay divergence,\n"
            "130 interrupted (SIGINT/SIGTERM; a checkpoint was written: continue with\n"
            "--resume DIR/checkpoint.bin and the same arguments).\n"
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
           O_REPLAY, O_HASH, O_DUMP, O_FORCE, O_QUIET, O_HELP };
    static const struct option opts[] = {
        { "set", required_argument, 0, O_SET }, { "seed", required_argument, 0, O_SEED },
        { "steps", required_argument, 0, O_STEPS }, { "cycles", required_argument, 0, O_CYCLES },
        { "duration", required_argument, 0, O_DURATION }, { "out", required_argument, 0, O_OUT },
        { "threads", required_argument, 0, O_THREADS }, { "resume", required_argument, 0, O_RESUME },
        { "replay", required_argument, 0, O_REPLAY }, { "hash-every", required_argument, 0, O_HASH },
        { "dump-every", required_argument, 0, O_DUMP },
        { "force", no_argument, 0, O_FORCE }, { "quiet", no_argument, 0, O_QUIET },
        { "help", no_argument, 0, O_HELP }, { 0, 0, 0, 0 }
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
        case 'h':
        case O_HELP: hl_usage(stdout); exit(HL_EXIT_OK);
        case ':': return hl_fail(HL_EXIT_INPUT, "option %s needs a value (see --help)", argv[optind - 1]);
        default: return hl_fail(HL_EXIT_INPUT, "unknown option %s (see --help)", argv[optind - 1]);
        }
    }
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

