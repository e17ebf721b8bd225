/* cmd_plot.c: `gpmgm plot MODEL --latent OUT.svg | --strip OUT.svg [--path K]` (pipeline/plot.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bvh.h"
#include "cli.h"
#include "commands.h"
#include "compose.h"
#include "export.h"
#include "fileio.h"
#include "model.h"
#include "plot.h"
#include "tsv.h"

#define CMD "plot"

static void usage(FILE *fp)
{
    gpm_plot_opts_t d;
    gpm_plot_opts_init(&d);
    fprintf(fp,
            "Usage: gpmgm plot [options] MODEL (--latent OUT.svg | --strip OUT.svg [--path K | --clip C.bvh])...\n\n"
            "SVG figures of a model, written atomically:\n"
            "  --latent: the latent space projected on the first two principal axes of the sample\n"
            "    points: each action's samples (one colour per action), the interpolated candidates\n"
            "    (thin grey) and the kept paths (thick, arrow at the end), as in the paper's Fig. 10;\n"
            "  --strip: stick figures along kept path K with source and target frames around it,\n"
            "    side view in each pose's heading frame, every N-th frame, seams dashed (Fig. 11):\n"
            "    the clip as written, feet as exported: with -d DIR the BVH DIR/index.tsv lists for\n"
            "    path K, else for a refit model the clip `gpmgm export` writes with its defaults;\n"
            "    an earlier stage's model has no clips yet, and its path's poses are drawn;\n"
            "    with --clip C.bvh (gpmgm compose's clip, its timing report C.tsv beside it) the\n"
            "    whole composed clip in rows, each step's frames in its action's colour, every\n"
            "    transition and loop black, its seams dashed.\n"
            "A pruned model keeps only the candidates its paths run through; --candidates-from names\n"
            "an earlier stage's model of the same run (project.xml, graph.xml) to draw all of them.\n\n"
            "Options:\n"
            "      --latent FILE   write the latent-space plot to FILE\n"
            "      --strip FILE    write the pose strip of path K to FILE\n"
            "      --path K        kept path for --strip, from 1 (index.tsv's order) [1]\n"
            "  -d, --dir DIR       strip: draw the clip export wrote into DIR (its index.tsv)\n"
            "      --clip FILE     strip: draw the composed clip FILE (FILE.tsv beside it) [none]\n"
            "      --per-row N     strip --clip: figures per row [%d]\n"
            "      --every N       strip: draw every N-th frame [%d]\n"
            "      --lead N|Ts     strip: source / target frames shown around the path, or\n"
            "                      seconds (0.5s, at the model's frame rate) [%d]\n"
            "      --figure-height PX  strip: pixels per skeleton height [%g]\n"
            "      --size WxH      latent plot size in pixels [%dx%d]\n"
            "      --candidates-from MODEL  latent: draw MODEL's candidates (same sample points)\n"
            "                      instead of the plotted model's own\n"
            "  -v, --verbose / -q, --quiet\n"
            "  -h, --help          this help\n",
            d.per_row, d.every, d.lead, d.figure_height, d.width, d.height);
}

enum { O_LATENT = 3200, O_STRIP, O_PATH, O_EVERY, O_LEAD, O_FIGH, O_SIZE, O_CANDS, O_CLIP, O_PERROW };

/* Path p's clip as export wrote it into dir: the BVH its index.tsv lists under the clip name
 * export gives path p, and that row's lead-in. *clip NULL with 0 when the index does not list it. */
static int written_clip(const gpm_model_t *m, int p, const char *dir, gpm_clip_t **clip, int *lead_in,
                        char *name, size_t nsize)
{
    gpm_tsv_t t;
    char path[4096 + 256];
    int rc;
    *clip = NULL;
    if ((rc = gpm_export_clip_name(m, p, name, nsize)) < 0) return rc;
    snprintf(path, sizeof path, "%s/index.tsv", dir);
    if ((rc = gpm_tsv_load(path, &t)) < 0) return rc;
    int kc = gpm_tsv_col(&t, "clip"), row = -1;
    if (kc < 0) rc = gpm_error(GPM_EDATA, "%s:1: expected a header with a 'clip' column", path);
    for (int r = 0; rc >= 0 && r < t.nrows && row < 0; r++)
        if (strcmp(gpm_tsv_get(&t, r, kc), name) == 0) row = r;
    if (rc >= 0 && row < 0) rc = gpm_error(GPM_EDATA, "%s: lists no clip %s for path %d", path, name, p + 1);
    if (rc >= 0) rc = gpm_tsv_int(&t, row, "lead_in", -1, lead_in);
    if (rc >= 0 && *lead_in < 0)
        rc = gpm_error(GPM_EDATA, "%s:%d: no lead_in column for %s", path, t.line[row + 1], name);
    gpm_tsv_free(&t);
    if (rc < 0) return rc;
    gpm_bvh_read_opts_t ro;
    gpm_bvh_read_opts_init(&ro);
    ro.up = m->skel ? m->skel->up : -1;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    return gpm_bvh_read(path, &ro, clip);
}

/* The strip of the composed clip at path (its timing report beside it, as gpmgm eval reads it). */
static int strip_composed(const gpm_model_t *m, const char *path, gpm_plot_opts_t *o, gpm_str_t *s)
{
    int rc, *seq_at = NULL, *path_at = NULL;
    if (gpm_path_stem_len(path, ".bvh") == strlen(path))
        return gpm_error(GPM_EUSAGE, "%s: expected a composed clip C.bvh (its timing report C.tsv beside it)", path);
    char *tsv = gpm_path_swap_ext(path, ".bvh", ".tsv");
    if (!tsv) return GPM_ENOMEM;
    gpm_bvh_read_opts_t ro;
    gpm_bvh_read_opts_init(&ro);
    ro.up = m->skel ? m->skel->up : -1;
    gpm_clip_t *c = NULL;
    if ((rc = gpm_bvh_read(path, &ro, &c)) < 0) {
        free(tsv);
        return rc;
    }
    if (!(seq_at = malloc(((size_t)c->nframes + 1) * sizeof *seq_at)) ||
        !(path_at = malloc(((size_t)c->nframes + 1) * sizeof *path_at)))
        rc = gpm_error(GPM_ENOMEM, "out of memory");
    if (rc >= 0) rc = gpm_compose_frames(m, c, tsv, seq_at, path_at);
    const char *base = strrchr(path, '/');
    o->clip_name = base ? base + 1 : path;
    if (rc >= 0) rc = gpm_plot_strip_clip(m, c, seq_at, path_at, o, s);
    free(seq_at);
    free(path_at);
    free(tsv);
    gpm_clip_destroy(c);
    return rc;
}

int gpm_cmd_plot(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"latent", required_argument, NULL, O_LATENT}, {"strip", required_argument, NULL, O_STRIP},
        {"path", required_argument, NULL, O_PATH},     {"every", required_argument, NULL, O_EVERY},
        {"lead", required_argument, NULL, O_LEAD},     {"figure-height", required_argument, NULL, O_FIGH},
        {"size", required_argument, NULL, O_SIZE},     {"candidates-from", required_argument, NULL, O_CANDS},
        {"dir", required_argument, NULL, 'd'},         {"clip", required_argument, NULL, O_CLIP},
        {"per-row", required_argument, NULL, O_PERROW},
        GPM_COMMON_LONGOPTS,
        {NULL, 0, NULL, 0}};
    gpm_common_opts_t co;
    gpm_plot_opts_t o;
    const char *latent = NULL, *strip = NULL, *cands = NULL, *dir = NULL, *composed = NULL;
    int path_given = 0;
    long path = 1; /* 1-based, as clip names and index.tsv count paths */
    double lead_s = -1; /* --lead in seconds, resolved at the model's rate */
    int c, r;
    gpm_common_opts_init(&co);
    gpm_plot_opts_init(&o);
    optind = 1;
    while ((c = getopt_long(argc, argv, GPM_COMMON_SHORTOPTS "d:", longopts, NULL)) != -1) {
        if ((r = gpm_cli_common_opt(CMD, c, optarg, &co)) > 0) continue;
        if (r < 0) return GPM_EXIT_USAGE;
        switch (c) {
        case 'h': usage(stdout); return GPM_EXIT_OK;
        case O_LATENT: latent = optarg; break;
        case O_STRIP: strip = optarg; break;
        case O_CANDS: cands = optarg; break;
        case 'd': dir = optarg; break;
        case O_CLIP: composed = optarg; break;
        case O_PERROW:
            if (gpm_cli_int_opt(CMD, "per-row", optarg, 1, 10000, &o.per_row) < 0) return GPM_EXIT_USAGE;
            break;
        case O_PATH:
            path_given = 1;
            if (gpm_cli_parse_long(optarg, 1, 1000000000L, &path) < 0)
                return gpm_cli_usage(CMD, "--path expects a path number from 1, found '%s'", optarg);
            break;
        case O_EVERY:
            if (gpm_cli_int_opt(CMD, "every", optarg, 1, 10000, &o.every) < 0) return GPM_EXIT_USAGE;
            break;
        case O_LEAD:
            if (gpm_cli_time_opt(CMD, "lead", optarg, 0, 10000, 300, &o.lead, &lead_s) < 0) return GPM_EXIT_USAGE;
            break;
        case O_FIGH:
            if (gpm_cli_parse_double(optarg, &o.figure_height) < 0 || !(o.figure_height >= 20 && o.figure_height <= 2000))
                return gpm_cli_usage(CMD, "--figure-height expects a number in [20, 2000], found '%s'", optarg);
            break;
        case O_SIZE: {
            int w, h;
            char tail;
            if (sscanf(optarg, "%dx%d%c", &w, &h, &tail) != 2 || w < 200 || h < 200 || w > 20000 || h > 20000)
                return gpm_cli_usage(CMD, "--size expects WxH with both in [200, 20000], found '%s'", optarg);
            o.width = w;
            o.height = h;
            break;
        }
        default: return gpm_cli_bad_option(CMD, argv);
        }
    }
    if (argc - optind != 1) return gpm_cli_usage(CMD, "expected one model file, found %d argument(s)", argc - optind);
    if (!latent && !strip) return gpm_cli_usage(CMD, "nothing to do: give --latent FILE and/or --strip FILE");
    if (co.out) return gpm_cli_usage(CMD, "-o is not used: name the outputs with --latent / --strip");
    if (cands && !latent) return gpm_cli_usage(CMD, "--candidates-from is for --latent");
    if (dir && !strip) return gpm_cli_usage(CMD, "-d is for --strip");
    if (composed && (!strip || dir || path_given))
        return gpm_cli_usage(CMD, "--clip is for --strip, instead of --path and -d");
    if ((latent && (r = gpm_cli_check_out_file(CMD, "--latent", latent, 0)) != 0) ||
        (strip && (r = gpm_cli_check_out_file(CMD, "--strip", strip, 0)) != 0))
        return r;
    gpm_cli_apply(&co);

    gpm_model_t *m = NULL, *cm = NULL;
    gpm_clip_t *wc = NULL;
    char wname[256];
    gpm_str_t s = GPM_STR_INIT;
    if ((r = gpm_model_load(argv[optind], &m)) < 0) goto fail;
    if (gpm_cli_time_frames(lead_s, m->layout.frame_time, 0, &o.lead) < 0) {
        gpm_model_destroy(&m);
        return gpm_cli_usage(CMD, "--lead in seconds needs the model's frame rate, which it does not record");
    }
    if (cands) {
        if ((r = gpm_model_load(cands, &cm)) < 0) goto fail;
        o.context = cm;
    }
    if (latent) {
        if ((r = gpm_plot_latent(m, &o, &s)) < 0 || (r = gpm_file_save(latent, s.s, s.l)) < 0) goto fail;
        s.l = 0;
    }
    if (strip && composed) {
        if ((r = strip_composed(m, composed, &o, &s)) < 0 || (r = gpm_file_save(strip, s.s, s.l)) < 0) goto fail;
    } else if (strip) {
        if ((r = gpm_cli_need_stage(argv[optind], m, GPM_STAGE_GRAPH, 1, "plot --strip")) < 0) goto fail;
        if (path > m->npaths) {
            int n = m->npaths;
            gpm_model_destroy(&m);
            gpm_model_destroy(&cm);
            gpm_str_free(&s);
            return gpm_cli_usage(CMD, "--path %ld: the model keeps %d path%s", path, n, n == 1 ? "" : "s");
        }
        /* what the user gets: the clip as written */
        if (dir) {
            if ((r = written_clip(m, (int)path - 1, dir, &wc, &o.clip_lead_in, wname, sizeof wname)) < 0) goto fail;
            o.clip_name = wname;
        } else if (m->stage == GPM_STAGE_REFIT) {
            gpm_export_info_t in;
            if ((r = gpm_export_written_clip(m, (int)path - 1, NULL, &wc, &in)) < 0) goto fail;
            o.clip_lead_in = in.lead_in;
            if (gpm_export_clip_name(m, (int)path - 1, wname, sizeof wname) >= 0) o.clip_name = wname;
        }
        o.clip = wc;
        if ((r = gpm_plot_strip(m, (int)path - 1, &o, &s)) < 0 || (r = gpm_file_save(strip, s.s, s.l)) < 0) goto fail;
    }
    gpm_clip_destroy(wc);
    gpm_model_destroy(&m);
    gpm_model_destroy(&cm);
    gpm_str_free(&s);
    return GPM_EXIT_OK;
fail:
    gpm_clip_destroy(wc);
    gpm_model_destroy(&m);
    gpm_model_destroy(&cm);
    gpm_str_free(&s);
    return gpm_cli_fail_data(CMD, r);
}
