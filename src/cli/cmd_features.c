/* cmd_features.c: `gpmgm features`: the exp-map feature matrix as text, and back to BVH.
 *
 * The text is what `gpmgm fit --matrix` reads (rows of numbers; '#' lines are comments). Its
 * header carries what decoding needs, so `features --decode` restores the clip:
 *   # gpmgm-features 1
 *   # frame_time T
 *   # trajectory JOINT
 *   # nfull N
 *   # keep i0 i1 ...          (full-layout indices of the columns)
 *   # mean m0 m1 ...          (nfull values: the constant value of each dropped dim)
 *   # columns name0 name1 ...
 *   # segment ROW CLIP x y z heading   (one per clip: first row, source, start of the root) */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bvh.h"
#include "cli.h"
#include "commands.h"
#include "feature.h"
#include "fileio.h"
#include "matrix_text.h"
#include "mocap_opts.h"
#include "resample.h"
#include "strbuf.h"
#include "textscan.h"

#define CMD "features"
#define CONST_TOL 1e-6

static void usage(FILE *fp)
{
    gpm_mocap_opts_t d;
    gpm_mocap_opts_init(&d);
    fprintf(fp,
            "Usage: gpmgm features [options] CLIP... -o FEATURES.txt\n"
            "       gpmgm features --decode FEATURES.txt --skeleton CLIP [--segment K] -o OUT.bvh\n\n"
            "Write the feature matrix gpmgm learns from (README: \"Feature layout\"): per frame the\n"
            "trajectory joint's height, planar velocity in the heading frame, heading rate and tilt,\n"
            "then each joint's local rotation as an exponential map; dims constant over all clips\n"
            "are dropped (their values kept in the header). Several clips share one layout and\n"
            "are stacked, one '# segment' line each. --decode turns such a file back into a BVH.\n\n"
            "Options:\n"
            "      --fps F         resample the clips to F frames per second first\n"
            "      --decode FILE   decode a features file instead\n"
            "      --skeleton CLIP the clip whose skeleton the features were made from [--decode]\n"
            "      --segment K     which segment to decode, 1-based [1]\n");
    gpm_mocap_opts_help(fp, &d);
    fprintf(fp, "  -o, --output FILE   output file (required)\n  -h, --help          this help\n");
}

static int encode(char **specs, int n, const gpm_mocap_opts_t *mo, double fps, const char *out)
{
    gpm_clip_t **clips = gpm_calloc((size_t)n, sizeof *clips);
    gpm_layout_t L = {0};
    gpm_str_t s = GPM_STR_INIT;
    char name[256];
    int rc = clips ? 0 : GPM_ENOMEM;
    for (int i = 0; rc == 0 && i < n; i++) {
        if ((rc = gpm_mocap_read(specs[i], mo, &clips[i])) < 0) break;
        if (fps > 0) {
            gpm_clip_t *r = NULL;
            if ((rc = gpm_clip_resample(clips[i], fps, &r)) < 0) break;
            gpm_clip_destroy(clips[i]);
            clips[i] = r;
        }
    }
    if (rc == 0) rc = gpm_layout_build((const gpm_clip_t *const *)clips, n, CONST_TOL, &L);
    if (rc == 0) {
        const gpm_skeleton_t *sk = clips[0]->skel;
        rc = gpm_str_printf(&s, "# gpmgm-features 1\n# frame_time %.17g\n# trajectory %s\n# nfull %d\n# keep",
                            L.frame_time, sk->joints[L.traj_joint].name, L.nfull);
        for (int k = 0; rc == 0 && k < L.ndims; k++) rc = gpm_str_printf(&s, " %d", L.keep[k]);
        if (rc == 0) rc = gpm_str_puts(&s, "\n# mean");
        for (int k = 0; rc == 0 && k < L.nfull; k++) {
            if ((rc = gpm_str_putc(&s, ' ')) == 0) rc = gpm_str_putd(&s, L.mean[k]);
        }
        if (rc == 0) rc = gpm_str_puts(&s, "\n# columns");
        for (int k = 0; rc == 0 && k < L.ndims; k++) {
            if ((rc = gpm_layout_dim_name(&L, sk, L.keep[k], name, sizeof name)) == 0) rc = gpm_str_printf(&s, " %s", name);
        }
        if (rc == 0) rc = gpm_str_putc(&s, '\n');
        gpm_mat_t all = GPM_MAT_INIT;
        int total = 0, row = 0;
        for (int i = 0; i < n; i++) total += clips[i]->nframes;
        if (rc == 0) rc = gpm_mat_init(&all, total, L.ndims);
        for (int i = 0; rc == 0 && i < n; i++) {
            gpm_mat_t R = GPM_MAT_INIT;
            gpm_seq_start_t st;
            if ((rc = gpm_feature_encode(&L, clips[i], &R, &st)) < 0) break;
            rc = gpm_str_printf(&s, "# segment %d %s %.17g %.17g %.17g %.17g\n", row, specs[i], st.pos[0], st.pos[1],
                                st.pos[2], st.heading);
            for (int d = 0; d < R.cols; d++)
                for (int r = 0; r < R.rows; r++) GPM_AT(&all, row + r, d) = GPM_AT(&R, r, d);
            row += R.rows;
            gpm_mat_destroy(&R);
        }
        if (rc == 0) rc = gpm_matrix_text_format(&s, &all);
        gpm_mat_destroy(&all);
    }
    if (rc == 0) rc = gpm_file_save(out, s.s, s.l);
    gpm_str_free(&s);
    gpm_layout_destroy(&L);
    for (int i = 0; clips && i < n; i++) gpm_clip_destroy(clips[i]);
    free(clips);
    return rc;
}

/* Parse the '# key ...' header lines of a features file. */
typedef struct {
    double frame_time;
    char traj[256];
    int nfull, nkeep, *keep, nseg, segrow[256];
    double *mean, segstart[256][4];
} header_t;

static int parse_header(const char *path, const char *buf, size_t len, header_t *h)
{
    gpm_scan_t sc;
    const char *tok;
    size_t tl;
    gpm_scan_init(&sc, path, buf, len);
    memset(h, 0, sizeof *h);
    h->nfull = -1;
    while (!gpm_scan_eof(&sc)) {
        gpm_scan_blank(&sc);
        if (sc.p >= sc.end || *sc.p != '#') { gpm_scan_skip_line(&sc); continue; }
        sc.p++;
        if (!gpm_scan_token(&sc, &tok, &tl)) { gpm_scan_skip_line(&sc); continue; }
        long v;
        if (gpm_tok_eq(tok, tl, "frame_time")) {
            if (gpm_scan_double(&sc, &h->frame_time, "a frame time") < 0) return GPM_EDATA;
        } else if (gpm_tok_eq(tok, tl, "trajectory")) {
            if (!gpm_scan_token(&sc, &tok, &tl) || tl >= sizeof h->traj) return gpm_scan_error(&sc, "expected a joint name");
            memcpy(h->traj, tok, tl);
            h->traj[tl] = '\0';
        } else if (gpm_tok_eq(tok, tl, "nfull")) {
            if (gpm_scan_long(&sc, &v, 7, 1000000, "the full layout size") < 0) return GPM_EDATA;
            h->nfull = (int)v;
            if (!(h->keep = gpm_calloc((size_t)v, sizeof(int))) || !(h->mean = gpm_calloc((size_t)v, sizeof(double)))) return GPM_ENOMEM;
        } else if (gpm_tok_eq(tok, tl, "keep") || gpm_tok_eq(tok, tl, "mean")) {
            int is_keep = tok[0] == 'k', k = 0;
            if (h->nfull < 0) return gpm_scan_error(&sc, "expected '# nfull' before '# %s'", is_keep ? "keep" : "mean");
            while (!gpm_scan_at_eol(&sc)) {
                if (k >= h->nfull) return gpm_scan_error(&sc, "more than %d values", h->nfull);
                if (is_keep) {
                    if (gpm_scan_long(&sc, &v, 0, h->nfull - 1, "a layout index") < 0) return GPM_EDATA;
                    h->keep[k++] = (int)v;
                } else if (gpm_scan_double(&sc, &h->mean[k++], "a mean value") < 0) return GPM_EDATA;
            }
            if (is_keep) h->nkeep = k;
            else if (k != h->nfull) return gpm_scan_error(&sc, "expected %d mean values, found %d", h->nfull, k);
        } else if (gpm_tok_eq(tok, tl, "segment")) {
            if (h->nseg >= 256) return gpm_scan_error(&sc, "more than 256 segments");
            if (gpm_scan_long(&sc, &v, 0, 100000000, "a first row") < 0) return GPM_EDATA;
            h->segrow[h->nseg] = (int)v;
            gpm_scan_token(&sc, &tok, &tl);
            for (int k = 0; k < 4; k++)
                if (gpm_scan_double(&sc, &h->segstart[h->nseg][k], "a start coordinate") < 0) return GPM_EDATA;
            h->nseg++;
        }
        gpm_scan_skip_line(&sc);
    }
    if (h->nfull < 0 || h->nseg == 0 || h->frame_time <= 0 || !h->traj[0])
        return gpm_error(GPM_EDATA, "%s: not a gpmgm features file (missing '# nfull', '# frame_time', '# trajectory' or '# segment' lines)", path);
    return 0;
}

static int decode(const char *path, const char *skel_spec, int segment, const gpm_mocap_opts_t *mo, const char *out)
{
    char *buf = NULL;
    size_t len = 0;
    header_t h;
    gpm_mat_t Y = GPM_MAT_INIT;
    gpm_clip_t *like = NULL, *clip = NULL;
    int rc = gpm_file_slurp(path, &buf, &len);
    memset(&h, 0, sizeof h);
    if (rc == 0) rc = parse_header(path, buf, len, &h);
    if (rc == 0) rc = gpm_matrix_text_parse(path, buf, len, &Y);
    if (rc == 0 && Y.cols != h.nkeep) rc = gpm_error(GPM_EDATA, "%s: %d columns but '# keep' lists %d", path, Y.cols, h.nkeep);
    if (rc == 0 && (segment < 1 || segment > h.nseg)) rc = gpm_error(GPM_EUSAGE, "%s: --segment %d out of range [1, %d]", path, segment, h.nseg);
    if (rc == 0) rc = gpm_mocap_read(skel_spec, mo, &like);
    if (rc == 0) {
        int traj = gpm_skeleton_find(like->skel, h.traj);
        int nfull = traj >= 0 ? gpm_layout_nfull(like->skel, traj) : -1;
        if (traj < 0 || nfull != h.nfull)
            rc = gpm_error(GPM_EDATA, "%s: the features were not made from %s's skeleton (trajectory joint %s, %d dims)", path,
                           skel_spec, h.traj, h.nfull);
        else {
            gpm_layout_t L = {h.nfull, h.nkeep, h.keep, h.mean, h.frame_time, traj};
            int r0 = h.segrow[segment - 1], r1 = segment < h.nseg ? h.segrow[segment] : Y.rows;
            gpm_seq_start_t st = {{h.segstart[segment - 1][0], h.segstart[segment - 1][1], h.segstart[segment - 1][2]},
                                  h.segstart[segment - 1][3]};
            if (r0 < 0 || r1 > Y.rows || r1 - r0 < 1) rc = gpm_error(GPM_EDATA, "%s: segment %d has no rows", path, segment);
            else rc = gpm_feature_decode(&L, like->skel, &Y, r0, r1 - r0, &st, &clip);
        }
    }
    if (rc == 0) rc = gpm_bvh_save(out, clip, NULL);
    gpm_clip_destroy(clip);
    gpm_clip_destroy(like);
    gpm_mat_destroy(&Y);
    free(h.keep);
    free(h.mean);
    free(buf);
    return rc;
}

int gpm_cmd_features(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"decode", required_argument, NULL, 3301}, {"skeleton", required_argument, NULL, 3302},
        {"segment", required_argument, NULL, 3303}, {"fps", required_argument, NULL, 3304},
        {"output", required_argument, NULL, 'o'}, GPM_MOCAP_LONGOPTS, {"help", no_argument, NULL, 'h'},
        {NULL, 0, NULL, 0}};
    gpm_mocap_opts_t mo;
    const char *dec = NULL, *skel = NULL, *out = NULL;
    long segment = 1;
    double fps = 0;
    int c, rc;
    gpm_mocap_opts_init(&mo);
    optind = 1;
    while ((c = getopt_long(argc, argv, "o:h", longopts, NULL)) != -1) {
        int r = gpm_mocap_opt(CMD, c, optarg, &mo);
        if (r < 0) return GPM_EXIT_USAGE;
        if (r > 0) continue;
        switch (c) {
        case 3301: dec = optarg; break;
        case 3302: skel = optarg; break;
        case 3303:
            if (gpm_cli_parse_long(optarg, 1, 256, &segment) < 0) return gpm_cli_usage(CMD, "--segment expects 1..256, found '%s'", optarg);
            break;
        case 3304:
            if (gpm_cli_parse_double(optarg, &fps) < 0 || fps <= 0) return gpm_cli_usage(CMD, "--fps expects a positive rate, found '%s'", optarg);
            break;
        case 'o': out = optarg; break;
        case 'h': usage(stdout); return GPM_EXIT_OK;
        default: return gpm_cli_bad_option(CMD, argv);
        }
    }
    if (!out) return gpm_cli_usage(CMD, "an output file is required (-o FILE)");
    if ((rc = gpm_cli_check_out_file(CMD, "-o", out, 0)) != 0) return rc;
    if (dec) {
        if (!skel) return gpm_cli_usage(CMD, "--decode needs --skeleton CLIP (the clip the features came from)");
        if (optind != argc) return gpm_cli_usage(CMD, "unexpected argument '%s'", argv[optind]);
        rc = decode(dec, skel, (int)segment, &mo, out);
    } else {
        if (optind >= argc) return gpm_cli_usage(CMD, "expected at least one clip");
        rc = encode(argv + optind, argc - optind, &mo, fps, out);
    }
    return rc < 0 ? gpm_cli_fail(CMD, rc) : GPM_EXIT_OK;
}
