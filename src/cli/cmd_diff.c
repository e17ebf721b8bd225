/* cmd_diff.c: `gpmgm diff`: structural and numeric comparison of two model files, or of two
 * other text files (clips, index.tsv, eval lines) line by line, numbers within the tolerance. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "commands.h"
#include "fileio.h"
#include "model.h"
#include "textdiff.h"

#define DIFF_MAX 20 /* differences shown unless --max */

static void usage(FILE *fp)
{
    gpm_model_diff_opts_t d;
    gpm_model_diff_opts_init(&d);
    fprintf(fp,
            "Usage: gpmgm diff [options] A.xml B.xml\n"
            "       gpmgm diff [options] A.bvh B.bvh     (or any other text files)\n\n"
            "Compare two gpmgm model files (plain or .gz) section by section: stage, sizes, labels,\n"
            "indices exactly, numbers within a tolerance: a and b agree when |a - b| <= atol + rtol |b|.\n"
            "Prints every difference, one a line, up to --max, e.g.\n"
            "  a.xml b.xml differ in 1 value:\n"
            "  X[12][1]: 0.5 vs 0.50001 (|diff| 1e-05 > 1e-06 = atol 1e-06 + rtol 0 x |b|)\n"
            "Clip paths that name the same file (after resolving them from here) agree. The command\n"
            "line and tool version are ignored unless --provenance.\n"
            "Files that are not XML (BVH clips, index.tsv, eval lines) are compared line by line:\n"
            "the same lines, the same text (names, keywords, separators) exactly, the numbers in\n"
            "them within the same tolerance; every difference up to --max, e.g.\n"
            "  a.bvh b.bvh differ, 2 differences:\n"
            "  line 212, number 7: 0.5 vs 0.50001 (|diff| 1e-05 > 1e-06 = atol 1e-06 + rtol 0 x |b|)\n"
            "  line 215: 'Hips' vs 'Hip'\n\n"
            "Options:\n"
            "  -t, --tol T         absolute tolerance atol [%g]\n"
            "      --rtol R        relative tolerance rtol [%g]\n"
            "      --max N         differences shown; the comparison stops there [%d]\n"
            "      --ignore provenance  ignore the seed, command line, tool version and clip paths\n"
            "      --provenance    also compare the command line and tool version [%s]\n"
            "  -q, --quiet         print nothing; only the exit status tells\n"
            "  -h, --help          this help\n\n"
            "Exit status: 0 equal within the tolerance, 1 different,\n"
            "             2 usage error, a file that cannot be read, or an XML file that is not a\n"
            "             valid model.\n",
            d.tol, d.rtol, DIFF_MAX, d.provenance ? "on" : "off");
}

/* A model file is XML; the other files gpmgm writes never start with '<'. */
static int is_xml(const char *t)
{
    while (*t == ' ' || *t == '\t' || *t == '\r' || *t == '\n') t++;
    return *t == '<';
}

int gpm_cmd_diff(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"tol", required_argument, NULL, 't'}, {"rtol", required_argument, NULL, 3002},
        {"max", required_argument, NULL, 3003}, {"ignore", required_argument, NULL, 3004},
        {"provenance", no_argument, NULL, 3001}, {"quiet", no_argument, NULL, 'q'},
        {"help", no_argument, NULL, 'h'}, {NULL, 0, NULL, 0}};
    gpm_model_diff_opts_t o;
    gpm_model_t *a = NULL, *b = NULL;
    int c, quiet = 0, rc;

    gpm_model_diff_opts_init(&o);
    o.max = DIFF_MAX;
    optind = 1;
    while ((c = getopt_long(argc, argv, "t:qh", longopts, NULL)) != -1) {
        switch (c) {
        case 't':
            if (gpm_cli_parse_double(optarg, &o.tol) < 0 || o.tol < 0)
                return gpm_cli_usage("diff", "--tol expects a non-negative number, found '%s'", optarg);
            break;
        case 3002:
            if (gpm_cli_parse_double(optarg, &o.rtol) < 0 || o.rtol < 0)
                return gpm_cli_usage("diff", "--rtol expects a non-negative number, found '%s'", optarg);
            break;
        case 3003:
            if (gpm_cli_int_opt("diff", "max", optarg, 1, 1000000L, &o.max) < 0) return GPM_EXIT_USAGE;
            break;
        case 3004:
            if (strcmp(optarg, "provenance") != 0)
                return gpm_cli_usage("diff", "--ignore expects provenance, found '%s'", optarg);
            o.ignore_provenance = 1;
            break;
        case 3001: o.provenance = 1; break;
        case 'q': quiet = 1; break;
        case 'h': usage(stdout); return GPM_EXIT_OK;
        default: return gpm_cli_bad_option("diff", argv);
        }
    }
    if (argc - optind != 2) return gpm_cli_usage("diff", "expected two files, found %d argument(s)", argc - optind);
    const char *pa = argv[optind], *pb = argv[optind + 1];
    char *ta = NULL, *tb = NULL;
    size_t la = 0, lb = 0;
    /* An unreadable file is exit 2, not 1: 1 must mean "read both, they differ". */
    if (gpm_file_slurp(pa, &ta, &la) < 0 || gpm_file_slurp(pb, &tb, &lb) < 0) {
        gpm_cli_error("diff", "%s", gpm_last_error());
        free(ta);
        return GPM_EXIT_USAGE;
    }
    size_t size = (size_t)o.max * 256 + 1;
    char *msg = malloc(size);
    if (!msg) {
        free(ta);
        free(tb);
        return gpm_cli_fail("diff", GPM_ENOMEM);
    }
    int xa = is_xml(ta), xb = is_xml(tb);
    if (xa != xb) {
        rc = 1;
        snprintf(msg, size, "%s is a model (XML) file, %s is not", xa ? pa : pb, xa ? pb : pa);
    } else if (!xa) {
        rc = gpm_text_diff(ta, la, tb, lb, o.tol, o.rtol, o.max, msg, size);
    } else if ((rc = gpm_model_parse(pa, ta, la, &a)) < 0 || (rc = gpm_model_parse(pb, tb, lb, &b)) < 0) {
        gpm_cli_error("diff", "%s", gpm_last_error());
        gpm_model_destroy(&a);
        free(ta);
        free(tb);
        free(msg);
        return GPM_EXIT_USAGE;
    } else {
        rc = gpm_model_diff_opts(a, b, &o, msg, size);
    }
    gpm_model_destroy(&a);
    gpm_model_destroy(&b);
    free(ta);
    free(tb);
    if (rc < 0) {
        free(msg);
        gpm_cli_error("diff", "%s", gpm_last_error());
        return GPM_EXIT_USAGE;
    }
    if (rc > 0 && !quiet) {
        if (rc >= o.max && o.max > 1) printf("%s %s differ: the first %d differences (--max %d):\n%s\n", pa, pb, rc, o.max, msg);
        else if (rc == 1 && o.max == 1) printf("%s %s differ: %s\n", pa, pb, msg);
        else if (xa) printf("%s %s differ in %d value%s:\n%s\n", pa, pb, rc, rc == 1 ? "" : "s", msg);
        else printf("%s %s differ, %d difference%s:\n%s\n", pa, pb, rc, rc == 1 ? "" : "s", msg);
    }
    free(msg);
    return rc == 0 ? GPM_EXIT_OK : GPM_EXIT_DATA;
}
