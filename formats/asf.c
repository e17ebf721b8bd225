#include "asf.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fileio.h"
#include "rotation.h"
#include "textscan.h"


typedef struct {
    char *name;
    long line;               /* line of its `begin`, for messages */
    double dir[3], len;
    int has_dir, has_len;
    double axis_ang[3];      /* as read (file angle units) */
    int axis_order[3];
    int ndof;
    gpm_chan_t dof[GPM_MAX_CHAN];
    int nlim;
    double lim[GPM_MAX_CHAN][2]; /* file units */
    int parent;              /* node index (0 = root), -1 while unattached */
    int first_child, last_child, next_sibling; /* node indices, -1 = none */
} bone_t;

typedef struct {
    gpm_scan_t sc;
    int deg;                 /* angle deg (default) or rad */
    double length_factor;    /* :units length (inches per file unit * factor; default 1) */
    char *name;
    /* root */
    int root_seen;
    int nroot_chan;
    gpm_chan_t root_chan[6];
    int root_axis_order[3];
    double root_pos[3], root_orient[3];
    /* nodes: 0 is the root, 1..nbones the bones */
    bone_t *nodes;
    int nnodes, cap;
    int hier_seen;
} asf_t;

void gpm_asf_read_opts_init(gpm_asf_read_opts_t *o)
{
    o->up = -1;
}

static int expect_eol(gpm_scan_t *sc, const char *after)
{
    const char *tok;
    size_t len;
    char q[48];
    if (gpm_scan_at_eol(sc)) return 0;
    gpm_scan_token(sc, &tok, &len);
    return gpm_scan_error(sc, "expected end of line after %s, found %s", after,
                          gpm_tok_quote(tok, len, q, sizeof q));
}

static int axis_of_letter(char c)
{
    if (c == 'x' || c == 'X') return 0;
    if (c == 'y' || c == 'Y') return 1;
    if (c == 'z' || c == 'Z') return 2;
    return -1;
}

/* An axis order token: a permutation of X, Y, Z. */
static int read_axis_order(gpm_scan_t *sc, int order[3])
{
    const char *tok;
    size_t len;
    char q[48];
    gpm_scan_token(sc, &tok, &len);
    if (len == 3) {
        int seen = 0, ok = 1;
        for (int i = 0; i < 3; i++) {
            int a = axis_of_letter(tok[i]);
            if (a < 0 || (seen & (1 << a))) { ok = 0; break; }
            seen |= 1 << a;
            order[i] = a;
        }
        if (ok) return 0;
    }
    return gpm_scan_error(sc, "expected an axis order (a permutation of XYZ), found %s",
                          gpm_tok_quote(tok, len, q, sizeof q));
}

static int read3(gpm_scan_t *sc, double v[3], const char *what)
{
    for (int i = 0; i < 3; i++)
        if (gpm_scan_double(sc, &v[i], what) < 0) return GPM_EDATA;
    return 0;
}

static int find_node(const asf_t *a, const char *tok, size_t len)
{
    if (gpm_tok_eq(tok, len, "root")) return 0;
    for (int i = 1; i < a->nnodes; i++)
        if (a->nodes[i].name && strlen(a->nodes[i].name) == len &&
            memcmp(a->nodes[i].name, tok, len) == 0)
            return i;
    return -1;
}

static int parse_units(asf_t *a)
{
    gpm_scan_t *sc = &a->sc;
    const char *tok;
    size_t len;
    char q[48];
    while (gpm_scan_next_content(sc) && *sc->p != ':') {
        gpm_scan_token(sc, &tok, &len);
        if (gpm_tok_eq_nocase(tok, len, "mass")) {
            double m;
            if (gpm_scan_double(sc, &m, "a mass unit") < 0) return GPM_EDATA;
        } else if (gpm_tok_eq_nocase(tok, len, "length")) {
            double f;
            if (gpm_scan_double(sc, &f, "a length factor") < 0) return GPM_EDATA;
            /* the unit is 0.0254 / f metres: a tiny f would make it infinite */
            if (!(f >= 1e-12 && f <= 1e12))
                return gpm_scan_error(sc, "expected a length factor in [1e-12, 1e12], found %g", f);
            a->length_factor = f;
        } else if (gpm_tok_eq_nocase(tok, len, "angle")) {
            gpm_scan_token(sc, &tok, &len);
            if (gpm_tok_eq_nocase(tok, len, "deg")) a->deg = 1;
            else if (gpm_tok_eq_nocase(tok, len, "rad")) a->deg = 0;
            else return gpm_scan_error(sc, "expected angle deg or rad, found %s",
                                       gpm_tok_quote(tok, len, q, sizeof q));
        } else {
            return gpm_scan_error(sc, "expected mass, length or angle in :units, found %s",
                                  gpm_tok_quote(tok, len, q, sizeof q));
        }
        if (expect_eol(sc, "the unit") < 0) return GPM_EDATA;
    }
    return 0;
}

static int chan_of_token(const char *tok, size_t len, gpm_chan_t *c)
{
    static const char *const names[] = {"tx", "ty", "tz", "rx", "ry", "rz", "l"};
    for (int i = 0; i < 7; i++)
        if (gpm_tok_eq_nocase(tok, len, names[i])) {
            *c = (gpm_chan_t)i;
            return 0;
        }
    return -1;
}

static int parse_root(asf_t *a)
{
    gpm_scan_t *sc = &a->sc;
    const char *tok;
    size_t len;
    char q[48];
    a->root_seen = 1;
    while (gpm_scan_next_content(sc) && *sc->p != ':') {
        gpm_scan_token(sc, &tok, &len);
        if (gpm_tok_eq_nocase(tok, len, "order")) {
            int seen = 0;
            a->nroot_chan = 0;
            while (gpm_scan_token(sc, &tok, &len)) {
                gpm_chan_t c;
                if (chan_of_token(tok, len, &c) < 0 || c == GPM_CH_LEN || (seen & (1 << c)))
                    return gpm_scan_error(sc, "expected one of TX TY TZ RX RY RZ (each once) in "
                                          "root order, found %s", gpm_tok_quote(tok, len, q, sizeof q));
                seen |= 1 << c;
                a->root_chan[a->nroot_chan++] = c;
            }
        } else if (gpm_tok_eq_nocase(tok, len, "axis")) {
            if (read_axis_order(sc, a->root_axis_order) < 0) return GPM_EDATA;
        } else if (gpm_tok_eq_nocase(tok, len, "position")) {
            if (read3(sc, a->root_pos, "a root position coordinate") < 0) return GPM_EDATA;
        } else if (gpm_tok_eq_nocase(tok, len, "orientation")) {
            if (read3(sc, a->root_orient, "a root orientation angle") < 0) return GPM_EDATA;
        } else {
            return gpm_scan_error(sc, "expected order, axis, position or orientation in :root, "
                                  "found %s", gpm_tok_quote(tok, len, q, sizeof q));
        }
        if (expect_eol(sc, "the root entry") < 0) return GPM_EDATA;
    }
    return 0;
}

/* One "(lo hi)" pair; may start on a later line than the previous pair. */
static int read_limit(gpm_scan_t *sc, double lim[2], int k)
{
    char q[48];
    if (!gpm_scan_next_content(sc)) return gpm_scan_error(sc, "expected limit pair %d, found end of file", k + 1);
    if (*sc->p != '(') {
        const char *tok;
        size_t len;
        gpm_scan_token(sc, &tok, &len);
        return gpm_scan_error(sc, "expected '(' starting limit pair %d, found %s", k + 1,
                              gpm_tok_quote(tok, len, q, sizeof q));
    }
    sc->p++;
    for (int i = 0; i < 2; i++) {
        gpm_scan_blank(sc);
        const char *s = sc->p;
        while (sc->p < sc->end && *sc->p != ')' && *sc->p != ' ' && *sc->p != '\t' &&
               *sc->p != '\r' && *sc->p != '\n')
            sc->p++;
        size_t len = (size_t)(sc->p - s);
        if (gpm_tok_eq_nocase(s, len, "inf") || gpm_tok_eq_nocase(s, len, "+inf")) lim[i] = INFINITY;
        else if (gpm_tok_eq_nocase(s, len, "-inf")) lim[i] = -INFINITY;
        else if (gpm_parse_double(s, len, &lim[i]) < 0)
            return gpm_scan_error(sc, "expected a number in limit pair %d, found %s", k + 1,
                                  gpm_tok_quote(s, len, q, sizeof q));
    }
    gpm_scan_blank(sc);
    if (sc->p >= sc->end || *sc->p != ')')
        return gpm_scan_error(sc, "expected ')' closing limit pair %d", k + 1);
    sc->p++;
    if (lim[0] > lim[1])
        return gpm_scan_error(sc, "expected limits (lo hi) with lo <= hi, found (%g %g)", lim[0], lim[1]);
    return 0;
}

static int add_node(asf_t *a)
{
    if (a->nnodes >= a->cap) {
        int nc = a->cap ? a->cap * 2 : 32;
        bone_t *n = gpm_realloc(a->nodes, (size_t)nc, sizeof *n);
        if (!n) return GPM_ENOMEM;
        a->nodes = n;
        a->cap = nc;
    }
    bone_t *b = &a->nodes[a->nnodes];
    memset(b, 0, sizeof *b);
    b->parent = -1;
    b->first_child = b->last_child = b->next_sibling = -1;
    b->axis_order[0] = 0, b->axis_order[1] = 1, b->axis_order[2] = 2;
    return a->nnodes++;
}

static int parse_bone(asf_t *a)
{
    gpm_scan_t *sc = &a->sc;
    const char *tok;
    size_t len;
    char q[48];
    long begin_line = sc->line;
    if (a->nnodes - 1 >= GPM_ASF_MAX_BONES)
        return gpm_scan_error(sc, "more than %d bones", GPM_ASF_MAX_BONES);
    int bi = add_node(a);
    if (bi < 0) return bi;
    bone_t *b = &a->nodes[bi];
    b->line = begin_line;
    for (;;) {
        if (!gpm_scan_next_content(sc))
            return gpm_scan_error(sc, "expected 'end' of the bone begun at line %ld, found end of file",
                                  begin_line);
        gpm_scan_token(sc, &tok, &len);
        if (gpm_tok_eq_nocase(tok, len, "end")) break;
        if (gpm_tok_eq_nocase(tok, len, "id")) {
            long id;
            if (gpm_scan_long(sc, &id, 0, 1000000000L, "a bone id") < 0) return GPM_EDATA;
        } else if (gpm_tok_eq_nocase(tok, len, "name")) {
            if (b->name) return gpm_scan_error(sc, "bone has two names");
            gpm_scan_token(sc, &tok, &len);
            if (len == 0) return gpm_scan_error(sc, "expected a bone name, found end of line");
            if (len > GPM_ASF_MAX_NAME)
                return gpm_scan_error(sc, "bone name longer than %d bytes", GPM_ASF_MAX_NAME);
            /* An AMC line starting with these would read as a comment, a header or a frame
             * number, so such a bone could never be animated. */
            size_t digits = 0;
            while (digits < len && tok[digits] >= '0' && tok[digits] <= '9') digits++;
            if (tok[0] == '#' || tok[0] == ':' || digits == len)
                return gpm_scan_error(sc, "expected a bone name not starting with '#' or ':' and "
                                      "not a number, found %s", gpm_tok_quote(tok, len, q, sizeof q));
            if (find_node(a, tok, len) >= 0)
                return gpm_scan_error(sc, "bone name %s used twice (or reserved)",
                                      gpm_tok_quote(tok, len, q, sizeof q));
            b->name = gpm_malloc(len + 1, 1);
            if (!b->name) return GPM_ENOMEM;
            memcpy(b->name, tok, len);
            b->name[len] = '\0';
        } else if (gpm_tok_eq_nocase(tok, len, "direction")) {
            if (read3(sc, b->dir, "a direction component") < 0) return GPM_EDATA;
            b->has_dir = 1;
        } else if (gpm_tok_eq_nocase(tok, len, "length")) {
            if (gpm_scan_double(sc, &b->len, "a bone length") < 0) return GPM_EDATA;
            if (b->len < 0) return gpm_scan_error(sc, "expected a bone length >= 0, found %g", b->len);
            b->has_len = 1;
        } else if (gpm_tok_eq_nocase(tok, len, "axis")) {
            if (read3(sc, b->axis_ang, "an axis angle") < 0) return GPM_EDATA;
            if (read_axis_order(sc, b->axis_order) < 0) return GPM_EDATA;
        } else if (gpm_tok_eq_nocase(tok, len, "dof")) {
            int seen = 0;
            if (b->ndof) return gpm_scan_error(sc, "bone has two dof lines");
            while (gpm_scan_token(sc, &tok, &len)) {
                gpm_chan_t c;
                if (chan_of_token(tok, len, &c) < 0 || (seen & (1 << c)))
                    return gpm_scan_error(sc, "expected one of rx ry rz tx ty tz l (each once) in "
                                          "dof, found %s", gpm_tok_quote(tok, len, q, sizeof q));
                seen |= 1 << c;
                b->dof[b->ndof++] = c;
            }
            if (b->ndof == 0) return gpm_scan_error(sc, "expected at least one dof, found end of line");
        } else if (gpm_tok_eq_nocase(tok, len, "limits")) {
            if (b->ndof == 0) return gpm_scan_error(sc, "limits before dof");
            if (b->nlim) return gpm_scan_error(sc, "bone has two limits entries");
            for (int k = 0; k < b->ndof; k++)
                if (read_limit(sc, b->lim[k], k) < 0) return GPM_EDATA;
            b->nlim = b->ndof;
        } else if (gpm_tok_eq_nocase(tok, len, "bodymass") || gpm_tok_eq_nocase(tok, len, "cofmass")) {
            double m; /* Acclaim dynamics data we have no use for */
            if (gpm_scan_double(sc, &m, "a mass value") < 0) return GPM_EDATA;
        } else {
            return gpm_scan_error(sc, "expected a bone keyword (id name direction length axis dof "
                                  "limits), found %s", gpm_tok_quote(tok, len, q, sizeof q));
        }
        if (expect_eol(sc, "the bone entry") < 0) return GPM_EDATA;
    }
    if (expect_eol(sc, "end") < 0) return GPM_EDATA;
    b = &a->nodes[bi];
    if (!b->name) return gpm_error(GPM_EDATA, "%s:%ld: bone has no name", sc->path, begin_line);
    if (!b->has_dir || !b->has_len)
        return gpm_error(GPM_EDATA, "%s:%ld: bone '%s' lacks %s", sc->path, begin_line, b->name,
                         b->has_dir ? "a length" : "a direction");
    return 0;
}

static int parse_bonedata(asf_t *a)
{
    gpm_scan_t *sc = &a->sc;
    const char *tok;
    size_t len;
    char q[48];
    while (gpm_scan_next_content(sc) && *sc->p != ':') {
        gpm_scan_token(sc, &tok, &len);
        if (!gpm_tok_eq_nocase(tok, len, "begin"))
            return gpm_scan_error(sc, "expected 'begin' of a bone in :bonedata, found %s",
                                  gpm_tok_quote(tok, len, q, sizeof q));
        if (expect_eol(sc, "begin") < 0) return GPM_EDATA;
        int rc = parse_bone(a);
        if (rc < 0) return rc;
    }
    return 0;
}

static int parse_hierarchy(asf_t *a)
{
    gpm_scan_t *sc = &a->sc;
    const char *tok;
    size_t len;
    char q[48];
    if (a->hier_seen) return gpm_scan_error(sc, "second :hierarchy section");
    a->hier_seen = 1;
    if (!gpm_scan_next_content(sc)) return gpm_scan_error(sc, "expected 'begin' of :hierarchy, found end of file");
    gpm_scan_token(sc, &tok, &len);
    if (!gpm_tok_eq_nocase(tok, len, "begin"))
        return gpm_scan_error(sc, "expected 'begin' of :hierarchy, found %s",
                              gpm_tok_quote(tok, len, q, sizeof q));
    if (expect_eol(sc, "begin") < 0) return GPM_EDATA;
    for (;;) {
        if (!gpm_scan_next_content(sc))
            return gpm_scan_error(sc, "expected 'end' of :hierarchy, found end of file");
        gpm_scan_token(sc, &tok, &len);
        if (gpm_tok_eq_nocase(tok, len, "end")) break;
        int p = find_node(a, tok, len);
        if (p < 0)
            return gpm_scan_error(sc, "unknown parent %s in :hierarchy (no bone of that name in "
                                  ":bonedata)", gpm_tok_quote(tok, len, q, sizeof q));
        int nchild = 0;
        while (gpm_scan_token(sc, &tok, &len)) {
            int c = find_node(a, tok, len);
            if (c < 0)
                return gpm_scan_error(sc, "unknown child %s in :hierarchy (no bone of that name "
                                      "in :bonedata)", gpm_tok_quote(tok, len, q, sizeof q));
            if (c == 0) return gpm_scan_error(sc, "root listed as a child in :hierarchy");
            if (a->nodes[c].parent >= 0 || c == p)
                return gpm_scan_error(sc, "bone '%s' given a second parent in :hierarchy",
                                      a->nodes[c].name);
            a->nodes[c].parent = p;
            if (a->nodes[p].last_child < 0) a->nodes[p].first_child = c;
            else a->nodes[a->nodes[p].last_child].next_sibling = c;
            a->nodes[p].last_child = c;
            nchild++;
        }
        if (nchild == 0)
            return gpm_scan_error(sc, "expected children after parent '%s' in :hierarchy",
                                  p ? a->nodes[p].name : "root");
    }
    return expect_eol(sc, "end");
}

static void set_chans(gpm_joint_t *j, const gpm_chan_t *c, int n)
{
    j->nchan = n;
    for (int i = 0; i < n; i++) j->chan[i] = c[i];
    j->euler = GPM_EULER_ASF;
}

/* Depth-first, children in :hierarchy order, so parents precede children. depth bounds recursion
 * (a cycle cannot reach here: every bone has one parent and we start from the root). */
static int emit(asf_t *a, gpm_skeleton_t *s, int node, int parent_joint, const double *at)
{
    bone_t *b = &a->nodes[node];
    double ang[3];
    double f = a->deg ? GPM_DEG2RAD : 1.0;
    int j = gpm_skeleton_add_joint(s, node ? b->name : "root", parent_joint);
    if (j < 0) return j;
    gpm_joint_t *jt = &s->joints[j];
    if (node == 0) {
        for (int i = 0; i < 3; i++) jt->offset[i] = a->root_pos[i], ang[i] = a->root_orient[i] * f;
        gpm_euler_to_mat(a->root_axis_order, GPM_EULER_ASF, ang, jt->axis);
        set_chans(jt, a->root_chan, a->nroot_chan);
    } else {
        for (int i = 0; i < 3; i++) jt->offset[i] = at[i], ang[i] = b->axis_ang[i] * f;
        gpm_euler_to_mat(b->axis_order, GPM_EULER_ASF, ang, jt->axis);
        set_chans(jt, b->dof, b->ndof);
        for (int k = 0; k < b->nlim; k++) {
            double lf = b->dof[k] >= GPM_CH_XROT && b->dof[k] <= GPM_CH_ZROT ? f : 1.0;
            jt->limits[k][0] = b->lim[k][0] * lf;
            jt->limits[k][1] = b->lim[k][1] * lf;
        }
    }
    double tip[3] = {0, 0, 0};
    if (node)
        for (int i = 0; i < 3; i++) {
            tip[i] = b->dir[i] * b->len;
            if (!isfinite(tip[i]))
                return gpm_error(GPM_EDATA, "%s:%ld: bone '%s': direction * length is not a finite offset",
                                 a->sc.path, b->line, b->name);
        }
    for (int c = b->first_child; c >= 0; c = a->nodes[c].next_sibling) {
        int rc = emit(a, s, c, j, tip);
        if (rc < 0) return rc;
    }
    if (node && b->first_child < 0) {
        char name[GPM_ASF_MAX_NAME + 8];
        snprintf(name, sizeof name, "%s_End", b->name);
        int e = gpm_skeleton_add_joint(s, name, j);
        if (e < 0) return e;
        s->joints[e].end_site = 1;
        s->joints[e].nchan = 0;
        s->joints[e].euler = GPM_EULER_ASF;
        for (int i = 0; i < 3; i++) s->joints[e].offset[i] = tip[i];
    }
    return 0;
}

/* The up axis: the axis carrying the most bone length, sum over joints of |offset component|.
 * Not the tallest rest extent: CMU rest poses are T-poses whose arm span (29.5 units for subject
 * 01) exceeds the height (27.7), while legs, pelvis and spine all run along Y (44 units against
 * 33 along X). Ties go to Y. */
static int detect_up(const gpm_skeleton_t *s)
{
    double sum[3] = {0, 0, 0};
    for (int j = 0; j < s->njoints; j++)
        for (int i = 0; i < 3; i++) sum[i] += fabs(s->joints[j].offset[i]);
    int up = 1;
    for (int i = 0; i < 3; i++)
        if (sum[i] > sum[up] * (1.0 + 1e-9)) up = i;
    return up;
}

static void asf_free(asf_t *a)
{
    for (int i = 0; i < a->nnodes; i++) free(a->nodes[i].name);
    free(a->nodes);
    free(a->name);
}

static int parse_all(asf_t *a)
{
    gpm_scan_t *sc = &a->sc;
    const char *tok;
    size_t len;
    char q[48];
    int rc;
    if (!gpm_scan_next_content(sc)) return gpm_scan_error(sc, "expected ASF sections, found an empty file");
    while (!gpm_scan_eof(sc)) {
        long line = sc->line;
        gpm_scan_token(sc, &tok, &len);
        if (len == 0 || tok[0] != ':')
            return gpm_scan_error(sc, "expected an ASF section (:version, :units, :root, :bonedata, "
                                  ":hierarchy...), found %s", gpm_tok_quote(tok, len, q, sizeof q));
        if (gpm_tok_eq_nocase(tok, len, ":version")) {
            gpm_scan_skip_line(sc);
            if (!gpm_scan_next_content(sc)) break;
        } else if (gpm_tok_eq_nocase(tok, len, ":name")) {
            gpm_scan_token(sc, &tok, &len);
            if (len > GPM_ASF_MAX_NAME) return gpm_scan_error(sc, "skeleton name too long");
            free(a->name);
            a->name = gpm_malloc(len + 1, 1);
            if (!a->name) return GPM_ENOMEM;
            memcpy(a->name, tok, len);
            a->name[len] = '\0';
            gpm_scan_skip_line(sc);
            if (!gpm_scan_next_content(sc)) break;
        } else if (gpm_tok_eq_nocase(tok, len, ":units")) {
            if (expect_eol(sc, ":units") < 0 || (rc = parse_units(a)) < 0) return GPM_EDATA;
        } else if (gpm_tok_eq_nocase(tok, len, ":root")) {
            if (expect_eol(sc, ":root") < 0 || (rc = parse_root(a)) < 0) return GPM_EDATA;
        } else if (gpm_tok_eq_nocase(tok, len, ":bonedata")) {
            if (expect_eol(sc, ":bonedata") < 0) return GPM_EDATA;
            if ((rc = parse_bonedata(a)) < 0) return rc;
        } else if (gpm_tok_eq_nocase(tok, len, ":hierarchy")) {
            if (expect_eol(sc, ":hierarchy") < 0) return GPM_EDATA;
            if ((rc = parse_hierarchy(a)) < 0) return rc;
            if (!gpm_scan_next_content(sc)) break;
        } else {
            /* :documentation and sections we do not use (e.g. :skin): free text up to the next
             * section. Only :documentation is expected; say so for others. */
            if (!gpm_tok_eq_nocase(tok, len, ":documentation"))
                gpm_log(GPM_LOG_WARN, "%s:%ld: skipping ASF section %s", sc->path, line,
                        gpm_tok_quote(tok, len, q, sizeof q));
            gpm_scan_skip_line(sc);
            while (gpm_scan_next_content(sc) && *sc->p != ':') gpm_scan_skip_line(sc);
        }
    }
    return 0;
}

int gpm_asf_parse(const char *path, const char *buf, size_t len, const gpm_asf_read_opts_t *opts,
                  gpm_skeleton_t **out)
{
    gpm_asf_read_opts_t def;
    asf_t a;
    int rc;
    *out = NULL;
    if (!opts) {
        gpm_asf_read_opts_init(&def);
        opts = &def;
    }
    if (opts->up < -1 || opts->up > 2) return gpm_error(GPM_EUSAGE, "ASF up axis must be -1, 0, 1 or 2");
    memset(&a, 0, sizeof a);
    gpm_scan_init(&a.sc, path, buf, len);
    a.deg = 1;
    a.length_factor = 1.0;
    a.root_axis_order[0] = 0, a.root_axis_order[1] = 1, a.root_axis_order[2] = 2;
    if ((rc = add_node(&a)) < 0) goto fail; /* node 0: root */
    if (memchr(buf, '\0', len)) {
        rc = gpm_error(GPM_EDATA, "%s:1: expected ASF text, found NUL bytes (binary file?)", path);
        goto fail;
    }
    if ((rc = parse_all(&a)) < 0) goto fail;
    if (!a.root_seen) {
        rc = gpm_error(GPM_EDATA, "%s:%ld: expected a :root section, found none", path, a.sc.line);
        goto fail;
    }
    if (!a.hier_seen) {
        rc = gpm_error(GPM_EDATA, "%s:%ld: expected a :hierarchy section, found none", path, a.sc.line);
        goto fail;
    }
    for (int i = 1; i < a.nnodes; i++)
        if (a.nodes[i].parent < 0) {
            rc = gpm_error(GPM_EDATA, "%s:%ld: bone '%s' is not attached to the root in :hierarchy",
                           path, a.nodes[i].line, a.nodes[i].name);
            goto fail;
        }

    gpm_skeleton_t *s = gpm_skeleton_init();
    if (!s) { rc = GPM_ENOMEM; goto fail; }
    static const double zero[3] = {0, 0, 0};
    if ((rc = emit(&a, s, 0, -1, zero)) < 0 || (rc = gpm_skeleton_finish(s)) < 0) {
        gpm_skeleton_destroy(s);
        goto fail;
    }
    s->source = GPM_SRC_ASF;
    /* CMU: length 0.45 means a file unit is 1/0.45 inch, so metres per unit = 0.0254 / 0.45. */
    s->unit_m = 0.0254 / a.length_factor;
    s->name = a.name;
    a.name = NULL;
    s->up = opts->up >= 0 ? opts->up : detect_up(s);
    asf_free(&a);
    *out = s;
    return 0;
fail:
    asf_free(&a);
    return rc;
}

int gpm_asf_read(const char *path, const gpm_asf_read_opts_t *opts, gpm_skeleton_t **out)
{
    char *buf;
    size_t len;
    *out = NULL;
    int rc = gpm_file_slurp(path, &buf, &len);
    if (rc < 0) return rc;
    rc = gpm_asf_parse(path, buf, len, opts, out);
    free(buf);
    return rc;
}
