#include "mocap.h"

#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "amc.h"
#include "asf.h"
#include "bvh.h"

void gpm_mocap_opts_init(gpm_mocap_opts_t *o)
{
    o->asf = NULL;
    o->input_fps = 120.0;
    o->unit_m = 0.0;
    o->up = -1;
}

static int ends_with_nocase(const char *s, size_t n, const char *suffix)
{
    size_t k = strlen(suffix);
    if (n < k) return 0;
    for (size_t i = 0; i < k; i++)
        if (tolower((unsigned char)s[n - k + i]) != tolower((unsigned char)suffix[i])) return 0;
    return 1;
}

int gpm_mocap_kind(const char *path)
{
    size_t n = strlen(path);
    if (ends_with_nocase(path, n, ".gz")) n -= 3;
    if (ends_with_nocase(path, n, ".bvh")) return GPM_MOCAP_BVH;
    if (ends_with_nocase(path, n, ".amc")) return GPM_MOCAP_AMC;
    if (ends_with_nocase(path, n, ".asf")) return GPM_MOCAP_ASF;
    if (ends_with_nocase(path, n, ".xml")) return GPM_MOCAP_MODEL;
    return GPM_MOCAP_UNKNOWN;
}

/* Parse digits at *p into *v (no sign); returns 1 if any digit was read. */
static int digits(const char **p, long *v)
{
    const char *s = *p;
    long x = 0;
    while (isdigit((unsigned char)*s)) {
        if (x > 100000000L) return 0;
        x = x * 10 + (*s - '0');
        s++;
    }
    if (s == *p) return 0;
    *p = s;
    *v = x;
    return 1;
}

int gpm_clipspec_parse(const char *spec, char *buf, size_t size, long *first, long *last)
{
    const char *colon = strrchr(spec, ':');
    size_t plen = strlen(spec);
    *first = 1;
    *last = 0;
    if (colon) {
        const char *p = colon + 1;
        long a = 0, b = 0;
        int is_range = 0;
        if (digits(&p, &a)) {
            if (*p == '\0') { b = a; is_range = 1; }
            else if (*p == '-') {
                p++;
                if (*p == '\0') { b = 0; is_range = 1; }
                else if (digits(&p, &b) && *p == '\0') is_range = 1;
            }
        }
        if (is_range) {
            if (a < 1 || (b != 0 && b < a))
                return gpm_error(GPM_EUSAGE, "%s: bad frame range '%s' (1-based FIRST-LAST, FIRST <= LAST)",
                                 spec, colon + 1);
            *first = a;
            *last = b;
            plen = (size_t)(colon - spec);
        }
    }
    if (plen + 1 > size) return gpm_error(GPM_EUSAGE, "%s: path too long", spec);
    memcpy(buf, spec, plen);
    buf[plen] = '\0';
    return 0;
}

int gpm_mocap_read(const char *spec, const gpm_mocap_opts_t *opts, gpm_clip_t **out)
{
    gpm_mocap_opts_t defaults;
    char path[4096], asf_path[4096];
    long first, last;
    int rc;

    *out = NULL;
    if (!opts) {
        gpm_mocap_opts_init(&defaults);
        opts = &defaults;
    }
    if ((rc = gpm_clipspec_parse(spec, path, sizeof path, &first, &last)) < 0) return rc;
    switch (gpm_mocap_kind(path)) {
    case GPM_MOCAP_BVH: {
        gpm_bvh_read_opts_t bo;
        gpm_bvh_read_opts_init(&bo);
        bo.unit_m = opts->unit_m;
        bo.up = opts->up;
        bo.first = first;
        bo.last = last;
        return gpm_bvh_read(path, &bo, out);
    }
    case GPM_MOCAP_AMC: {
        gpm_asf_read_opts_t so;
        gpm_amc_read_opts_t ao;
        gpm_skeleton_t *skel = NULL;
        const char *asf = opts->asf;
        if (!asf) {
            if ((rc = gpm_amc_find_asf(path, asf_path, sizeof asf_path)) < 0) return rc;
            asf = asf_path;
        }
        gpm_asf_read_opts_init(&so);
        so.up = opts->up;
        if ((rc = gpm_asf_read(asf, &so, &skel)) < 0) return rc;
        gpm_amc_read_opts_init(&ao);
        ao.input_fps = opts->input_fps;
        ao.first = first;
        ao.last = last;
        ao.asf_name = asf;
        rc = gpm_amc_read(path, skel, &ao, out);
        gpm_skeleton_destroy(skel);
        return rc;
    }
    case GPM_MOCAP_ASF:
        return gpm_error(GPM_EUSAGE, "%s: an ASF file is a skeleton without motion; name the AMC and pass the ASF with --asf", path);
    default:
        return gpm_error(GPM_EUSAGE, "%s: unknown clip format (expected .bvh or .amc, optionally .gz)", path);
    }
}
