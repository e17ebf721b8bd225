/* compose.c: clips from an action script through the model's kept paths (see compose.h). */
#include "compose.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bvh.h"
#include "eval.h"
#include "export.h"
#include "feature.h"
#include "fileio.h"
#include "footplant.h"
#include "model_lookup.h"
#include "tsv.h"

/* Seconds of motion around a transition when eval judges it: what export gives each transition
 * clip by default, for a loop's own clip (loop_check) and for each seam of a composed clip
 * (gpm_compose_windows) alike. */
#define CONTEXT_S 1.0

void gpm_compose_opts_init(gpm_compose_opts_t *o)
{
    o->seed = 1;
    o->max_seconds = 3600;
    o->foot_fix = 1;
    o->feet = NULL;
    o->loop_check = 1;
}

void gpm_compose_script_destroy(gpm_compose_script_t *s)
{
    if (!s) return;
    free(s->steps);
    free(s);
}

/* ---- the script ---------------------------------------------------------------------------- */

/* Row r of sequence s as a person reads it: the source file's own 1-based frame and its time from
 * the file's first frame (README "Conventions"); *src the file's name without its folder. */
static int source_frame(const gpm_model_t *m, int s, int r, double *t, const char **src)
{
    int f = r + 1;
    const char *slash;
    *t = 0;
    *src = "its clip";
    if (s < 0 || s >= m->nseq) return f;
    gpm_model_seq_frame(&m->seq[s], m->layout.frame_time, r, &f, t);
    if (m->seq[s].source) *src = (slash = strrchr(m->seq[s].source, '/')) ? slash + 1 : m->seq[s].source;
    return f;
}

/* Path p's name as compose's notes and reports write it: export's clip name without ".bvh". */
static int path_name(const gpm_model_t *m, int p, char *buf, size_t size)
{
    int rc = gpm_export_clip_name(m, p, buf, size);
    if (rc >= 0) buf[gpm_path_stem_len(buf, ".bvh")] = '\0';
    return rc;
}

static int is_sep(int c) { return c == ',' || c == ';' || c == '\n'; }

/* A duration token: NUMBER UNIT with UNIT s, sec, ms (into seconds) or f (frames); *unit 's' or 'f'. */
static int parse_duration(const char *tok, double *v, char *unit)
{
    char *end;
    errno = 0;
    double x = strtod(tok, &end);
    if (end == tok || errno || !isfinite(x) || x <= 0) return -1;
    if (strcmp(end, "s") == 0 || strcmp(end, "sec") == 0) {
        *v = x;
        *unit = 's';
    } else if (strcmp(end, "ms") == 0) {
        *v = x / 1000;
        *unit = 's';
    } else if (strcmp(end, "f") == 0) {
        *v = x;
        *unit = 'f';
    } else
        return -1;
    return 0;
}

int gpm_compose_script_parse(const char *name, const char *text, gpm_compose_script_t **out)
{
    *out = NULL;
    if (!name) name = "script";
    gpm_compose_script_t *s = gpm_calloc(1, sizeof *s);
    int cap = 0, rc, line = 1, col = 1;
    if (!s) return GPM_ENOMEM;
    const char *p = text;
    while (*p) {
        /* one step: up to a separator; comments run to the line's end */
        const char *q = p;
        int sline = line, scol = col;
        char tok[3][128];
        int ntok = 0, tline[3] = {0}, tcol[3] = {0};
        while (*q && !is_sep((unsigned char)*q)) {
            if (*q == '#') {
                while (*q && *q != '\n') q++, col++;
                break;
            }
            if (isspace((unsigned char)*q)) {
                q++, col++;
                continue;
            }
            const char *t0 = q;
            int c0 = col;
            while (*q && !is_sep((unsigned char)*q) && !isspace((unsigned char)*q) && *q != '#') q++, col++;
            size_t n = (size_t)(q - t0);
            if (ntok == 3) {
                rc = gpm_error(GPM_EDATA, "%s:%d:%d: expected 'ACTION [DURATION]', found more after '%s %s'", name, line,
                               c0, tok[0], tok[1]);
                goto fail;
            }
            if (n >= sizeof tok[0]) {
                rc = gpm_error(GPM_EDATA, "%s:%d:%d: a word of %zu characters (at most %zu)", name, line, c0, n,
                               sizeof tok[0] - 1);
                goto fail;
            }
            memcpy(tok[ntok], t0, n);
            tok[ntok][n] = '\0';
            tline[ntok] = line;
            tcol[ntok] = c0;
            if (ntok == 0) sline = line, scol = c0;
            ntok++;
        }
        if (*q == '\n') line++, col = 1;
        else if (*q) col++;
        p = *q ? q + 1 : q;
        if (ntok == 0) continue;
        if (ntok == 3) {
            size_t l1 = strlen(tok[1]);
            if (l1 + strlen(tok[2]) >= sizeof tok[1]) {
                rc = gpm_error(GPM_EDATA, "%s:%d:%d: duration too long", name, tline[1], tcol[1]);
                goto fail;
            }
            memcpy(tok[1] + l1, tok[2], strlen(tok[2]) + 1);
        }
        if (strlen(tok[0]) >= sizeof s->steps[0].action) {
            rc = gpm_error(GPM_EDATA, "%s:%d:%d: action label '%s' longer than %zu characters", name, sline, scol,
                           tok[0], sizeof s->steps[0].action - 1);
            goto fail;
        }
        if (isdigit((unsigned char)tok[0][0]) || tok[0][0] == '.') {
            rc = gpm_error(GPM_EDATA, "%s:%d:%d: expected an action label, found '%s'", name, sline, scol, tok[0]);
            goto fail;
        }
        double v = -1;
        char unit = 's';
        if (ntok >= 2 && parse_duration(tok[1], &v, &unit) < 0) {
            rc = gpm_error(GPM_EDATA, "%s:%d:%d: expected a duration with a unit (3s, 2.5s, 500ms, 90f) after '%s', "
                                      "found '%s'", name, tline[1], tcol[1], tok[0], tok[1]);
            goto fail;
        }
        if (s->nsteps == cap) {
            cap = cap ? 2 * cap : 8;
            gpm_compose_step_t *t = gpm_realloc(s->steps, (size_t)cap, sizeof *t);
            if (!t) {
                rc = GPM_ENOMEM;
                goto fail;
            }
            s->steps = t;
        }
        gpm_compose_step_t *st = &s->steps[s->nsteps++];
        memset(st, 0, sizeof *st);
        memcpy(st->action, tok[0], strlen(tok[0]) + 1); /* its length was checked above */
        st->seconds = ntok < 2 || unit == 'f' ? -1 : v;
        st->frames = ntok >= 2 && unit == 'f' ? v : 0;
        st->line = sline;
        st->col = scol;
    }
    if (s->nsteps == 0) {
        rc = gpm_error(GPM_EDATA, "%s:%d: expected at least one step ('walk 3s, jump'), found none", name, line);
        goto fail;
    }
    *out = s;
    return 0;
fail:
    gpm_compose_script_destroy(s);
    return rc;
}

/* ---- the plan -------------------------------------------------------------------------------- */

typedef struct {
    int from, to;      /* sequences */
    int f0, f1;        /* frame of the first node in `from`, of the last in `to` */
    int n;             /* frames (nodes) */
} hop_t;

static uint64_t mix64(uint64_t x)
{
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
}

typedef struct {
    double *cost;
    int64_t *prev;
    int *move;         /* path index; -1 = a start state */
    uint64_t *tie;
} dp_t;

static void relax(dp_t *d, int64_t to, double c, int64_t from, int move, uint64_t seed)
{
    uint64_t h = mix64(seed ^ mix64((uint64_t)(move + 2) * 0x100000001b3ULL ^ (uint64_t)(from + 7)));
    if (c < d->cost[to] - 1e-9 || (fabs(c - d->cost[to]) <= 1e-9 && h > d->tie[to])) {
        d->cost[to] = c;
        d->prev[to] = from;
        d->move[to] = move;
        d->tie[to] = h;
    }
}

void gpm_compose_destroy(gpm_compose_t *c)
{
    if (!c) return;
    free(c->steps);
    free(c->script);
    gpm_clip_destroy(c->clip);
    free(c->seam_first);
    free(c->seam_len);
    free(c->seam_path);
    free(c->loops_dropped);
    free(c);
}

static int find_action(const gpm_model_t *m, const int *act, const char *label)
{
    for (int s = 0; s < m->nseq; s++)
        if (m->seq[s].action && strcmp(m->seq[s].action, label) == 0) return act[s];
    return -1;
}

static const char *action_name(const gpm_model_t *m, const int *act, int a)
{
    for (int s = 0; s < m->nseq; s++)
        if (act[s] == a) return m->seq[s].action;
    return "?";
}

/* What the plan's moves need. A state is (step k, entry e, time t on step k's axis): e < NS is the
 * start of sequence e (the first step only), NS + p "just after kept path p"; t counts frames from
 * the step's anchor (the script's start, or the end of the last open step). */
typedef struct {
    const gpm_model_t *m;
    int K, NS, NP;
    int tol;                 /* frames a start may miss its time before it costs LATE per frame more */
    int open_loop;           /* the cost of a loop inside an open step: only where it must */
    const int *act, *sa, *dur, *R, *H;
    const hop_t *hop;
    const unsigned char *usable; /* per path: 1 = plays; else FLAWED_BIT | the eval checks a loop
                                  * fails, played only where no plan can do without it (flaw_cost) */
} plan_t;

/* One move out of a state: play w frames of the sequence, then path p (a loop inside step k, or
 * the switch into step k + 1). ts is the time the path starts, t2 the state's time after it. */
typedef struct {
    int p, ts, t2, next;
    double c;
} move_t;

#define LATE 100.0
#define FLAWED 1e7
#define FLAWED_BIT 0x80

/* The cost of playing path p once: 0 when it passes; above any timing when it is a flawed loop,
 * and ten times that when it fails the seam, foot, floor or floor-slide check (a visible snap, a
 * skating, sunken or floor-sliding foot) rather than smoothness alone, so that of an action's
 * flawed loops the plan plays one that at least keeps the seam and the feet (bandai3's run:
 * run-run-2, 1.75x in smoothness, rather than run-run-3, whose seam jump is 1.01 of the sources'
 * p99). */
static double flaw_cost(unsigned char u)
{
    if (u == 1) return 0;
    return u & (GPM_EVAL_FAIL_SEAM | GPM_EVAL_FAIL_FOOT | GPM_EVAL_FAIL_FLOOR | GPM_EVAL_FAIL_SLIDE) ? 10 * FLAWED
                                                                                                    : FLAWED;
}

/* A start |x| frames off its time: beyond tol each frame counts LATE times, so the plan keeps every
 * step within tol of its time whenever some plan can, and only then minimises the sum. */
static double start_cost(const plan_t *P, int x)
{
    int ax = x < 0 ? -x : x;
    return ax + (ax > P->tol ? LATE * (ax - P->tol) : 0);
}

/* The moves out of state (k, e, t) into mv (room for NP * (longest sequence + 1)); returns their count. */
static int plan_moves(const plan_t *P, int k, int e, int t, move_t *mv)
{
    int n = 0;
    const int s = e < P->NS ? e : P->hop[e - P->NS].to, f = e < P->NS ? 0 : P->hop[e - P->NS].f1 + 1;
    for (int p = 0; p < P->NP; p++) {
        const hop_t *h = &P->hop[p];
        if (h->from != s || h->f0 < f) continue;
        const int loop = P->act[h->to] == P->sa[k], sw = !loop && k + 1 < P->K && P->act[h->to] == P->sa[k + 1];
        if (!loop && !sw) continue;
        /* a first step with a duration may start at any frame f0 - w of its sequence (frame 0
         * preferred by a thousandth of a frame per frame skipped) */
        const int free_start = e < P->NS && P->dur[0] > 0, wlo = free_start ? 0 : h->f0 - f;
        for (int w = wlo; w <= h->f0 - f; w++) {
            double c = free_start ? 0.001 * (h->f0 - w) : 0;
            int ts = t + w, t2;
            if (loop) { /* an open step loops only to reach a switch it could not reach otherwise */
                t2 = ts + h->n;
                if (t2 > P->H[k]) continue;
                c += (P->dur[k] > 0 ? 0.01 : P->open_loop) + flaw_cost(P->usable[p]);
            } else {
                if (P->dur[k] > 0) {
                    c += start_cost(P, ts - (P->R[k] + P->dur[k])) + 0.01;
                    t2 = ts + h->n;
                } else {
                    c += (P->m->seq[s].nframes - 1 - h->f0) + 0.01;
                    t2 = h->n;
                }
                if (t2 > P->H[k + 1]) continue;
            }
            mv[n++] = (move_t){p, ts, t2, sw, c};
        }
    }
    return n;
}

/* Does action a have a loop (any kept one when all, else one compose plays)? */
static int has_loop(const plan_t *P, int a, int all)
{
    for (int p = 0; p < P->NP; p++)
        if (P->act[P->hop[p].from] == a && P->act[P->hop[p].to] == a && (all || P->usable[p] == 1)) return 1;
    return 0;
}

/* The times (on step k's axis, ascending, distinct) at which step k, entered at state (e0, t0),
 * can start its switch to step k + 1 by the plan's own moves. reach: E * (H[k] + 1) bytes. */
static int switch_times(const plan_t *P, int k, int e0, int t0, move_t *mv, unsigned char *reach, int *out)
{
    const int E = P->NS + P->NP, Hk = P->H[k];
    int n = 0;
    memset(reach, 0, (size_t)E * ((size_t)Hk + 1));
    reach[(size_t)e0 * (size_t)(Hk + 1) + (size_t)t0] = 1;
    for (int t = t0; t <= Hk; t++)
        for (int e = 0; e < E; e++) {
            if (!reach[(size_t)e * (size_t)(Hk + 1) + (size_t)t]) continue;
            int nm = plan_moves(P, k, e, t, mv);
            for (int i = 0; i < nm; i++) {
                if (!mv[i].next) {
                    reach[(size_t)(P->NS + mv[i].p) * (size_t)(Hk + 1) + (size_t)mv[i].t2] = 1;
                    continue;
                }
                int dup = 0;
                for (int j = 0; j < n && !dup; j++) dup = out[j] == mv[i].ts;
                if (!dup && n <= Hk) out[n++] = mv[i].ts;
            }
        }
    for (int i = 1; i < n; i++) /* insertion sort: a few dozen times */
        for (int j = i; j > 0 && out[j - 1] > out[j]; j--) {
            int x = out[j];
            out[j] = out[j - 1];
            out[j - 1] = x;
        }
    return n;
}

/* The times (base + times[i]) x ft of the n ascending frame times around req, as text into t: the
 * two runs (consecutive frames, as a first step that may start anywhere has) before req and two
 * after, "a-b" for a run. run: room for 2n ints. Returns whether earlier runs were left out. */
static int times_text(const int *times, int n, int base, double ft, double req, int *run, gpm_str_t *t)
{
    int nr = 0, rlo = -1;
    for (int i = 0; i < n; i++) {
        if (nr > 0 && times[i] == run[2 * nr - 1] + 1) {
            run[2 * nr - 1] = times[i];
            continue;
        }
        run[2 * nr] = run[2 * nr + 1] = times[i];
        nr++;
    }
    for (int r = 0; r < nr; r++)
        if ((base + run[2 * r]) * ft <= req) rlo = r;
    int i0 = rlo - 1 < 0 ? 0 : rlo - 1, i1 = rlo + 2 >= nr ? nr - 1 : rlo + 2;
    for (int r = i0; r <= i1; r++) {
        if (run[2 * r + 1] > run[2 * r] &&
            gpm_str_printf(t, "%s%.2f-%.2f", t->l ? ", " : "", (base + run[2 * r]) * ft, (base + run[2 * r + 1]) * ft) < 0)
            break;
        if (run[2 * r + 1] == run[2 * r] && gpm_str_printf(t, "%s%.2f", t->l ? ", " : "", (base + run[2 * r]) * ft) < 0)
            break;
    }
    return i0 > 0;
}

/* usable[p] for every kept path: 1 for a switch; for a loop, 1 when its clip as export writes it
 * (1 s either side, feet cleaned) passes eval's seam, smoothness, foot, floor and floor-slide checks, else
 * FLAWED_BIT | the checks it fails (played only where the script cannot be played without it),
 * since a loop plays again and again and its flaws with it. The loops that fail are listed in
 * dropped. */
static int loop_check(const gpm_model_t *m, const gpm_compose_opts_t *o, const int *act, const gpm_feet_t *feet,
                      const double *floor, unsigned char *usable, gpm_str_t *dropped)
{
    int rc = 0, n = 0, *which = NULL;
    gpm_eval_clip_t *ec = NULL;
    gpm_clip_t **clips = NULL;
    char (*names)[256] = NULL;
    gpm_eval_t *e = NULL;
    for (int p = 0; p < m->npaths; p++) usable[p] = 1;
    if (!o->loop_check) return 0;
    const size_t np = (size_t)m->npaths + 1;
    if (!(which = gpm_malloc(np, sizeof *which)) || !(ec = gpm_calloc(np, sizeof *ec)) ||
        !(clips = gpm_calloc(np, sizeof *clips)) || !(names = gpm_malloc(np, sizeof *names))) {
        rc = GPM_ENOMEM;
        goto done;
    }
    const int lead = (int)lround(CONTEXT_S / m->layout.frame_time);
    for (int p = 0; p < m->npaths; p++) {
        if (act[m->paths[p].from] != act[m->paths[p].to]) continue;
        gpm_export_info_t in;
        if ((rc = gpm_export_cleaned_clip(m, p, lead, lead, feet, floor, &clips[n], &in)) < 0 ||
            (rc = gpm_export_clip_name(m, p, names[n], sizeof names[n])) < 0)
            goto done;
        /* eval judges clips in the skeleton form a viewer reads (export's default unit) */
        gpm_clip_t *w = NULL;
        if ((rc = gpm_bvh_reread(clips[n], NULL, "loop", &w)) < 0) goto done;
        gpm_clip_destroy(clips[n]);
        clips[n] = w;
        ec[n] = (gpm_eval_clip_t){names[n], clips[n], in.source_seq, in.target_seq, in.lead_in, in.path_frames,
                                  in.lead_out, 0};
        which[n++] = p;
    }
    if (n == 0) goto done;
    gpm_eval_opts_t eo;
    gpm_eval_opts_init(&eo);
    eo.feet = o->feet;
    if ((rc = gpm_eval_clips(m, &eo, ec, n, &e)) < 0) goto done;
    const unsigned bad =
        GPM_EVAL_FAIL_SEAM | GPM_EVAL_FAIL_SMOOTH | GPM_EVAL_FAIL_FOOT | GPM_EVAL_FAIL_FLOOR | GPM_EVAL_FAIL_SLIDE;
    for (int i = 0; i < n; i++) {
        unsigned f = e->clips[i].fails & bad;
        if (!f) continue;
        usable[which[i]] = (unsigned char)(FLAWED_BIT | f);
        names[i][gpm_path_stem_len(names[i], ".bvh")] = '\0';
        if ((rc = gpm_str_printf(dropped, "%s%s (%s%s%s%s%s", dropped->l ? ", " : "", names[i],
                                 f & GPM_EVAL_FAIL_SEAM ? "seam " : "", f & GPM_EVAL_FAIL_SMOOTH ? "smooth " : "",
                                 f & GPM_EVAL_FAIL_FOOT ? "foot " : "", f & GPM_EVAL_FAIL_FLOOR ? "floor " : "",
                                 f & GPM_EVAL_FAIL_SLIDE ? "slide " : "")) < 0)
            goto done;
        dropped->s[--dropped->l] = '\0'; /* the last reason's space */
        if ((rc = gpm_str_puts(dropped, ")")) < 0) goto done;
    }
    rc = 0;
done:
    if (rc < 0 && rc != GPM_ENOMEM) gpm_error_wrap(rc, "compose: judging the loops");
    gpm_eval_destroy(e);
    for (int i = 0; clips && i < n; i++) gpm_clip_destroy(clips[i]);
    free(clips);
    free(ec);
    free(which);
    free(names);
    return rc;
}

int gpm_compose_run(const gpm_model_t *m, const gpm_compose_script_t *sc, const gpm_compose_opts_t *o,
                    gpm_compose_t **out)
{
    gpm_compose_opts_t dflt;
    *out = NULL;
    if (!o) {
        gpm_compose_opts_init(&dflt);
        o = &dflt;
    }
    if (!m || !sc || sc->nsteps < 1) return gpm_error(GPM_EUSAGE, "compose: a model and a script are needed");
    if (m->stage != GPM_STAGE_REFIT)
        return gpm_error(GPM_EDATA, "compose: the model is at stage %s, expected refit",
                         gpm_model_stage_name(m->stage) ? gpm_model_stage_name(m->stage) : "?");
    if (!m->skel || m->layout.nfull == 0 || m->Y.rows != m->X.rows || m->Y.rows == 0)
        return gpm_error(GPM_EDATA, "compose: the model has no skeleton, layout or training poses");
    const double ft = m->layout.frame_time;
    if (!(ft > 0)) return gpm_error(GPM_EDATA, "compose: the model has no frame rate");
    const int K = sc->nsteps, NS = m->nseq, NP = m->npaths, E = NS + NP;
    int rc = GPM_ENOMEM, *act = NULL, *sa = NULL, *dur = NULL, *R = NULL, *H = NULL;
    int64_t *off = NULL;
    hop_t *hop = NULL;
    dp_t d = {NULL, NULL, NULL, NULL};
    gpm_compose_t *c = NULL;
    int64_t *chain = NULL;
    int *rows_seq = NULL, *rows_node = NULL, *swt = NULL, *run = NULL, *flawed = NULL;
    move_t *mv = NULL;
    unsigned char *reach = NULL, *usable = NULL;
    gpm_str_t dropped = GPM_STR_INIT;
    gpm_mat_t Rm = GPM_MAT_INIT;
    gpm_feet_t feet;
    double floor[GPM_CONTACT_MAX_POINTS];
    feet.nfeet = 0;
    act = gpm_malloc((size_t)NS + 1, sizeof *act);
    sa = gpm_malloc((size_t)K, sizeof *sa);
    dur = gpm_malloc((size_t)K, sizeof *dur);
    R = gpm_malloc((size_t)K, sizeof *R);
    H = gpm_malloc((size_t)K, sizeof *H);
    off = gpm_malloc((size_t)K + 1, sizeof *off);
    hop = gpm_malloc((size_t)NP + 1, sizeof *hop);
    usable = gpm_malloc((size_t)NP + 1, 1);
    flawed = gpm_malloc((size_t)K, sizeof *flawed);
    if (!act || !sa || !dur || !R || !H || !off || !hop || !usable || !flawed) goto done;
    for (int k = 0; k < K; k++) flawed[k] = -1;
    if ((rc = gpm_model_seq_actions(m, act)) < 0) goto done;

    /* the script against the model, before anything is composed */
    double total_s = 0;
    for (int k = 0; k < K; k++) {
        const gpm_compose_step_t *st = &sc->steps[k];
        if ((sa[k] = find_action(m, act, st->action)) < 0) {
            gpm_str_t l = GPM_STR_INIT;
            for (int s = 0; s < NS; s++)
                if (action_name(m, act, act[s]) == m->seq[s].action && /* the label's first sequence */
                    gpm_str_printf(&l, "%s%s", l.l ? ", " : "", m->seq[s].action) < 0)
                    break;
            rc = gpm_error(GPM_EDATA, "step %d ('%s', script %d:%d): the model has no action '%s' (it has %s)", k + 1,
                           st->action, st->line, st->col, st->action, l.s ? l.s : "none");
            gpm_str_free(&l);
            goto done;
        }
        if (k > 0 && sa[k] == sa[k - 1]) {
            rc = gpm_error(GPM_EDATA, "step %d ('%s', script %d:%d) repeats the action of step %d: make them one step",
                           k + 1, st->action, st->line, st->col, k);
            goto done;
        }
        double sec = st->frames > 0 ? st->frames * ft : st->seconds;
        dur[k] = sec < 0 ? -1 : (int)lround(sec / ft);
        if (sec >= 0 && dur[k] < 1) {
            rc = gpm_error(GPM_EDATA, "step %d ('%s', script %d:%d): %g s is shorter than one frame (%g s)", k + 1,
                           st->action, st->line, st->col, sec, ft);
            goto done;
        }
        if (sec > 0) total_s += sec;
    }
    if (total_s > o->max_seconds) {
        rc = gpm_error(GPM_EDATA, "compose: the script asks for %g s, more than the cap of %g s", total_s, o->max_seconds);
        goto done;
    }
    int maxlen = 1, maxpath = 1;
    for (int s = 0; s < NS; s++) maxlen = m->seq[s].nframes > maxlen ? m->seq[s].nframes : maxlen;
    for (int p = 0; p < NP; p++) {
        const gpm_model_path_t *P = &m->paths[p];
        int s0, r0, s1, r1;
        if (P->nnodes < 1 || (rc = gpm_eval_node(m, P->nodes[0], NULL, NULL, &s0, &r0)) < 0 ||
            (rc = gpm_eval_node(m, P->nodes[P->nnodes - 1], NULL, NULL, &s1, &r1)) < 0 || s0 != P->from ||
            s1 != P->to) {
            rc = gpm_error(GPM_EDATA, "compose: path %d does not start and end on frames of its sequences", p + 1);
            goto done;
        }
        hop[p] = (hop_t){s0, s1, r0, r1, P->nnodes};
        maxpath = P->nnodes > maxpath ? P->nnodes : maxpath;
    }
    for (int k = 0; k + 1 < K; k++) {
        int have = 0;
        for (int p = 0; p < NP && !have; p++) have = act[hop[p].from] == sa[k] && act[hop[p].to] == sa[k + 1];
        if (!have) {
            rc = gpm_error(GPM_EDATA, "step %d ('%s', script %d:%d): the model keeps no transition from %s to %s", k + 2,
                           sc->steps[k + 1].action, sc->steps[k + 1].line, sc->steps[k + 1].col, sc->steps[k].action,
                           sc->steps[k + 1].action);
            goto done;
        }
    }
    if (o->foot_fix || o->loop_check) {
        gpm_contact_opts_t co;
        gpm_contact_opts_init(&co);
        if ((rc = gpm_export_feet(m, o->feet, &co, &feet, floor)) < 0) goto done;
    }
    {
        gpm_feet_t nofeet;
        nofeet.nfeet = 0;
        if ((rc = loop_check(m, o, act, o->foot_fix ? &feet : &nofeet, floor, usable, &dropped)) < 0) goto done;
        if (dropped.l) gpm_log(GPM_LOG_DEBUG, "compose: loops failing eval's checks: %s", dropped.s);
    }

    /* time axes: R[k] requested start of step k relative to its anchor, H[k] its horizon */
    const int slack = 4 * (maxlen + maxpath);
    off[0] = 0;
    for (int k = 0; k < K; k++) {
        int anchored = k == 0 || dur[k - 1] < 0;
        R[k] = anchored ? 0 : R[k - 1] + dur[k - 1];
        H[k] = R[k] + (dur[k] > 0 ? dur[k] : 0) + slack;
        if (!anchored && H[k] < H[k - 1] + maxpath + 1) H[k] = H[k - 1] + maxpath + 1;
        off[k + 1] = off[k] + (int64_t)E * (H[k] + 1);
    }
    if (off[K] > 50000000) {
        rc = gpm_error(GPM_ENOMEM, "compose: the plan needs %lld states (script too long for these clips)",
                       (long long)off[K]);
        goto done;
    }
    int Hmax = 0;
    for (int k = 0; k < K; k++) Hmax = H[k] > Hmax ? H[k] : Hmax;
    size_t NT = (size_t)off[K];
    d.cost = gpm_malloc(NT, sizeof *d.cost);
    d.prev = gpm_malloc(NT, sizeof *d.prev);
    d.move = gpm_malloc(NT, sizeof *d.move);
    d.tie = gpm_calloc(NT, sizeof *d.tie);
    mv = gpm_malloc((size_t)NP * ((size_t)maxlen + 1) + 1, sizeof *mv);
    reach = gpm_malloc((size_t)E * ((size_t)Hmax + 1), 1);
    swt = gpm_malloc((size_t)Hmax + 1, sizeof *swt);
    run = gpm_malloc(2 * ((size_t)Hmax + 1), sizeof *run);
    if (!d.cost || !d.prev || !d.move || !d.tie || !mv || !reach || !swt || !run) {
        rc = GPM_ENOMEM;
        goto done;
    }
    plan_t P = {m, K, NS, NP, (int)lround(0.5 / ft), 2 * (maxlen + maxpath), act, sa, dur, R, H, hop, usable};
    for (size_t i = 0; i < NT; i++) d.cost[i] = INFINITY, d.prev[i] = -1, d.move[i] = -1;
    const uint64_t seed = mix64((uint64_t)o->seed);
    for (int s = 0; s < NS; s++)
        if (act[s] == sa[0]) relax(&d, off[0] + (int64_t)s * (H[0] + 1), 0, -1 - s, -1, seed);

    for (int k = 0; k < K; k++) {
        const int Hk = H[k];
        int any = 0;
        for (int t = 0; t <= Hk; t++)
            for (int e = 0; e < E; e++) {
                int64_t id = off[k] + (int64_t)e * (Hk + 1) + t;
                double cst = d.cost[id];
                if (!isfinite(cst)) continue;
                any = 1;
                int nm = plan_moves(&P, k, e, t, mv);
                for (int i = 0; i < nm; i++) {
                    int kk = k + mv[i].next;
                    relax(&d, off[kk] + (int64_t)(NS + mv[i].p) * (H[kk] + 1) + mv[i].t2, cst + mv[i].c, id, mv[i].p,
                          seed);
                }
            }
        if (!any) {
            rc = gpm_error(GPM_EDATA, "step %d ('%s', script %d:%d): no sequence of the model's kept transitions reaches "
                                      "it from step %d ('%s'): no transition to %s leaves %s after it is entered%s",
                           k + 1, sc->steps[k].action, sc->steps[k].line, sc->steps[k].col, k, sc->steps[k - 1].action,
                           sc->steps[k].action, sc->steps[k - 1].action,
                           has_loop(&P, sa[k - 1], 1) ? ", even through its loops"
                                                       : " and it has no loop (build with --loops)");
            goto done;
        }
    }
    /* the end of the last step */
    int64_t best = -1;
    double bestc = INFINITY;
    uint64_t besth = 0;
    int bestx = 0;
    {
        const int k = K - 1, Hk = H[k];
        for (int t = 0; t <= Hk; t++)
            for (int e = 0; e < E; e++) {
                int64_t id = off[k] + (int64_t)e * (Hk + 1) + t;
                if (!isfinite(d.cost[id])) continue;
                int s = e < NS ? e : hop[e - NS].to, f = e < NS ? 0 : hop[e - NS].f1 + 1;
                int avail = m->seq[s].nframes - f, x;
                double cst = d.cost[id];
                if (dur[k] > 0) {
                    int T = R[k] + dur[k];
                    x = T - t < 0 ? 0 : T - t > avail ? avail : T - t;
                    cst += 0.5 * fabs((double)(t + x - T));
                } else
                    x = avail;
                if (t + x == 0) continue;
                uint64_t h = mix64(seed ^ (uint64_t)id);
                if (cst < bestc - 1e-9 || (fabs(cst - bestc) <= 1e-9 && h > besth)) {
                    bestc = cst;
                    best = id;
                    besth = h;
                    bestx = x;
                }
            }
    }
    if (best < 0) {
        rc = gpm_error(GPM_EDATA, "step %d ('%s'): the composed clip would be empty", K, sc->steps[K - 1].action);
        goto done;
    }

    /* back through the chosen states */
    int nchain = 0;
    for (int64_t id = best; id >= 0; id = d.prev[id]) nchain++;
    chain = gpm_malloc((size_t)nchain + 1, sizeof *chain);
    if (!chain) {
        rc = GPM_ENOMEM;
        goto done;
    }
    {
        int k = nchain;
        for (int64_t id = best; id >= 0; id = d.prev[id]) chain[--k] = id;
    }
    /* step of a state id */
#define STEP_OF(id, kk) do { kk = 0; while (kk + 1 < K && (id) >= off[kk + 1]) kk++; } while (0)
    int64_t start_id = chain[0];
    int s0 = (int)(-1 - d.prev[start_id]), fstart = 0;
    if (nchain > 1 && dur[0] > 0) { /* the start frame the first move chose (see free_start) */
        int k1;
        STEP_OF(chain[1], k1);
        const hop_t *h = &hop[d.move[chain[1]]];
        int t1 = (int)((chain[1] - off[k1]) % (H[k1] + 1));
        fstart = h->f0 - (t1 - h->n);
    }
    /* rows: (sequence, frame) or (-1, node) */
    int total = 0;
    {
        int s = s0, f = fstart;
        for (int i = 1; i < nchain; i++) {
            const hop_t *h = &hop[d.move[chain[i]]];
            total += h->f0 - f + h->n;
            s = h->to;
            f = h->f1 + 1;
        }
        (void)s;
        total += bestx;
    }
    if (total < 1) {
        rc = gpm_error(GPM_EDATA, "compose: the composed clip would be empty");
        goto done;
    }
    rows_seq = gpm_malloc((size_t)total, sizeof *rows_seq);
    rows_node = gpm_malloc((size_t)total, sizeof *rows_node);
    if (!(c = gpm_calloc(1, sizeof *c)) || !rows_seq || !rows_node ||
        !(c->steps = gpm_calloc((size_t)K, sizeof *c->steps)) || !(c->script = gpm_malloc((size_t)K, sizeof *c->script)) ||
        !(c->seam_first = gpm_malloc((size_t)nchain + 1, sizeof(int))) ||
        !(c->seam_len = gpm_malloc((size_t)nchain + 1, sizeof(int))) ||
        !(c->seam_path = gpm_malloc((size_t)nchain + 1, sizeof(int)))) {
        rc = GPM_ENOMEM;
        goto done;
    }
    memcpy(c->script, sc->steps, (size_t)K * sizeof *c->script);
    c->nsteps = K;
    c->frame_time = ft;
    for (int k = 0; k < K; k++) {
        c->steps[k].path_in = -1;
        c->steps[k].seq = -1;
        c->steps[k].req_seconds = dur[k] < 0 ? -1 : dur[k] * ft;
    }
    {
        int s = s0, f = fstart, n = 0, kcur = 0;
        c->steps[0].seq = s0;
        c->steps[0].seq_first = fstart;
        for (int i = 1; i < nchain; i++) {
            int p = d.move[chain[i]], kk;
            const hop_t *h = &hop[p];
            STEP_OF(chain[i], kk);
            for (int r = f; r < h->f0; r++, n++) rows_seq[n] = s, rows_node[n] = r;
            if (kk != kcur) {
                c->steps[kcur].seq_last = h->f0;
                c->steps[kk].path_in = p;
                c->steps[kk].first = n;
                c->steps[kk].trans_frames = h->n;
                c->steps[kk].seq = h->to;
                c->steps[kk].seq_first = h->f1 + 1;
                kcur = kk;
            } else {
                c->steps[kk].loops++;
                if (usable[p] != 1) flawed[kk] = p;
            }
            c->seam_first[c->nseams] = n;
            c->seam_path[c->nseams] = p;
            c->seam_len[c->nseams++] = h->n;
            for (int j = 0; j < h->n; j++, n++) rows_seq[n] = -1, rows_node[n] = m->paths[p].nodes[j];
            s = h->to;
            f = h->f1 + 1;
        }
        for (int r = f; r < f + bestx; r++, n++) rows_seq[n] = s, rows_node[n] = r;
        c->steps[kcur].seq_last = f + bestx - 1;
    }
    for (int k = 0; k < K; k++) c->steps[k].nframes = (k + 1 < K ? c->steps[k + 1].first : total) - c->steps[k].first;

    /* the rows, decoded as one sequence from the first sequence's origin */
    if ((rc = gpm_mat_init(&Rm, total, m->D)) < 0) goto done;
    {
        double *pose = gpm_malloc((size_t)m->D, sizeof *pose);
        if (!pose) {
            rc = GPM_ENOMEM;
            goto done;
        }
        for (int t = 0; t < total; t++) {
            if (rows_seq[t] >= 0) {
                for (int dd = 0; dd < m->D; dd++)
                    GPM_AT(&Rm, t, dd) = GPM_AT(&m->Y, m->seq[rows_seq[t]].start + rows_node[t], dd);
                continue;
            }
            int seg, row;
            if ((rc = gpm_eval_node(m, rows_node[t], pose, NULL, &seg, &row)) < 0) {
                free(pose);
                goto done;
            }
            for (int dd = 0; dd < m->D; dd++) GPM_AT(&Rm, t, dd) = pose[dd];
        }
        free(pose);
    }
    if ((rc = gpm_feature_decode(&m->layout, m->skel, &Rm, 0, total, &m->seq[s0].origin, &c->clip)) < 0) goto done;
    if (o->foot_fix) {
        gpm_contact_opts_t co;
        gpm_footplant_opts_t fo;
        gpm_footplant_stats_t fs;
        gpm_contact_opts_init(&co);
        gpm_footplant_opts_init(&fo);
        if (feet.nfeet == 0)
            gpm_log(GPM_LOG_WARN, "compose: no foot joints found by name (foot, ankle), so no foot cleanup; "
                                  "--feet names them");
        else {
            /* the sources' floor slides over every action: a composed clip plays several */
            if ((rc = gpm_export_slide_ref(m, &feet, floor, &co, -1, -1, fo.slide_ref)) < 0 ||
                (rc = gpm_footplant_fix(c->clip, &feet, floor, &co, &fo, &fs)) < 0)
                goto done;
            c->foot_frames = fs.frames_locked;
            c->foot_shift_mm = fs.max_hold_shift * gpm_contact_unit(c->clip->skel) * 1000;
            c->foot_shift_frame = fs.max_hold_frame > 0 ? fs.max_hold_frame : 0;
        }
    }

    /* requested times and notes */
    double req = 0;
    c->max_start_error = 0;
    if (dropped.l && !(c->loops_dropped = gpm_strdup(dropped.s))) {
        rc = GPM_ENOMEM;
        goto done;
    }
    for (int k = 0; k < K; k++) {
        gpm_compose_result_t *S = &c->steps[k];
        double start = S->first * ft;
        if (k > 0) req = dur[k - 1] < 0 ? start : req + dur[k - 1] * ft;
        S->req_start = req;
        double err = start - req;
        if (k > 0 && fabs(err) > c->max_start_error) c->max_start_error = fabs(err);
        if (dur[k] < 0) {
            int s = S->seq, n = s >= 0 ? m->seq[s].nframes : 0;
            double t0, t1;
            const char *src;
            int f0 = source_frame(m, s, S->seq_first, &t0, &src), f1 = source_frame(m, s, S->seq_last, &t1, &src);
            if (S->loops > 0)
                snprintf(S->note, sizeof S->note, "entered %s at frame %d (%.2f s), looped back %d time%s and left "
                         "at frame %d (%.2f s): the transition to %s leaves before the one from %s enters",
                         src, f0, t0, S->loops, S->loops > 1 ? "s" : "", f1, t1,
                         k + 1 < K ? sc->steps[k + 1].action : "?", k > 0 ? sc->steps[k - 1].action : "?");
            else if (S->seq_last >= n - 1)
                snprintf(S->note, sizeof S->note, "played once to the end of its clip (frames %d-%d of %s, "
                         "%.2f-%.2f s)", f0, f1, src, t0, t1);
            else
                snprintf(S->note, sizeof S->note, "played frames %d-%d of %s (%.2f-%.2f s): the latest "
                         "transition to %s leaves there", f0, f1, src, t0, t1,
                         k + 1 < K ? sc->steps[k + 1].action : "?");
        }
        if (flawed[k] >= 0) {
            char pn[256] = "?";
            if (path_name(m, flawed[k], pn, sizeof pn) < 0) snprintf(pn, sizeof pn, "?");
            size_t l = strlen(S->note);
            /* by GPM_EVAL_FAIL_* bit; lead is never among a loop's flaws (loop_check's mask) */
            static const char *what[] = {"seam", "smoothness", "foot", "floor", "lead", "floor-slide"};
            char checks[96] = "";
            int nb = 0, left = 0;
            for (int b = 0; b < 6; b++) left += (usable[flawed[k]] >> b) & 1;
            for (int b = 0; b < 6; b++)
                if (usable[flawed[k]] & (1u << b))
                    snprintf(checks + strlen(checks), sizeof checks - strlen(checks), "%s%s",
                             nb++ == 0 ? "" : --left > 1 ? ", " : " and ", what[b]);
            snprintf(S->note + l, sizeof S->note - l, "%splays loop %s, which fails eval's %s check%s: the script has no "
                     "other way", l ? "; " : "", pn, checks, nb > 1 ? "s" : "");
        }
        if (k > 0 && fabs(err) > 0.5 + 1e-9) {
            /* why: the times at which the step before could switch, from where it was entered */
            const int kp = k - 1, Hp = H[kp];
            int64_t eid = -1;
            for (int i = 0; i < nchain && eid < 0; i++) {
                int kk;
                STEP_OF(chain[i], kk);
                if (kk == kp) eid = chain[i] - off[kp];
            }
            int e0 = (int)(eid / (Hp + 1)), t0 = (int)(eid % (Hp + 1));
            int ns = switch_times(&P, kp, e0, t0, mv, reach, swt);
            const int base = c->steps[kp].first + c->steps[kp].trans_frames - t0; /* output frame of axis time 0 */
            const double from = c->steps[kp].first * ft, want = req - from;
            int near = 0;
            for (int i = 0; i < ns; i++) near |= fabs((base + swt[i]) * ft - req) <= 0.5 + 1e-9;
            size_t l = strlen(S->note);
            l += (size_t)snprintf(S->note + l, sizeof S->note - l, "%sstarts %.2f s %s: ", l ? "; " : "", fabs(err),
                                  err > 0 ? "late" : "early");
            if (l >= sizeof S->note) l = sizeof S->note - 1;
            if (near) {
                l += (size_t)snprintf(S->note + l, sizeof S->note - l, "a switch nearer its time would put a later step "
                                                                      "further off");
                if (l >= sizeof S->note) l = sizeof S->note - 1;
                /* which is so when this step cannot last its duration from where it is entered:
                 * its own switch times to the next step, as durations */
                int64_t ek = -1;
                for (int i = 0; i < nchain && ek < 0 && k + 1 < K && dur[k] > 0; i++) {
                    int kk;
                    STEP_OF(chain[i], kk);
                    if (kk == k) ek = chain[i] - off[k];
                }
                if (ek >= 0) {
                    const int e1 = (int)(ek / (H[k] + 1)), t1 = (int)(ek % (H[k] + 1));
                    int nk = switch_times(&P, k, e1, t1, mv, reach, swt), fits = 0;
                    const int b1 = S->trans_frames - t1; /* the step's frames at its axis time 0 */
                    for (int i = 0; i < nk; i++) fits |= fabs((b1 + swt[i]) * ft - dur[k] * ft) <= 0.5 + 1e-9;
                    gpm_str_t t = GPM_STR_INIT;
                    int more = fits ? 0 : times_text(swt, nk, b1, ft, dur[k] * ft, run, &t);
                    if (!fits && t.s)
                        snprintf(S->note + l, sizeof S->note - l, ": from where it is entered, %s can last only %s%s s "
                                 "before its switch to %s (each loop adds a whole cycle), none within 0.5 s of the %.2f "
                                 "s asked",
                                 sc->steps[k].action, more ? "..., " : "", t.s, sc->steps[k + 1].action, dur[k] * ft);
                    gpm_str_free(&t);
                }
            }
            else if (dur[kp] > 0 && ns > 0 && (base + swt[0]) * ft > req)
                snprintf(S->note + l, sizeof S->note - l,
                         "step %d (%s, %.2f-%.2f s) is shorter than the model's shortest switch interval there: "
                         "its first switch to %s starts %.2f s after the step starts", k, sc->steps[kp].action, from,
                         from + want, sc->steps[k].action, (base + swt[0]) * ft - from);
            else {
                gpm_str_t t = GPM_STR_INIT;
                int more = times_text(swt, ns, base, ft, req, run, &t);
                snprintf(S->note + l, sizeof S->note - l, "%s (from %.2f s) switches to %s only at %s%s s, none within "
                         "0.5 s of %.2f s", sc->steps[kp].action, from, sc->steps[k].action, more ? "..., " : "",
                         t.s ? t.s : "-", req);
                gpm_str_free(&t);
            }
            if (!has_loop(&P, sa[kp], 1) && dur[kp] > 0) {
                l = strlen(S->note);
                snprintf(S->note + l, sizeof S->note - l, " (the model has no %s loop: build with --loops)",
                         sc->steps[kp].action);
            } else if (!has_loop(&P, sa[kp], 0) && dur[kp] > 0) {
                l = strlen(S->note);
                snprintf(S->note + l, sizeof S->note - l, " (its loops fail eval's checks: --any-loop plays them)");
            }
        }
        if (k == K - 1 && dur[k] > 0) {
            double end_err = (S->first + S->nframes) * ft - (req + dur[k] * ft);
            if (fabs(end_err) > 0.5 + 1e-9) {
                size_t l = strlen(S->note);
                snprintf(S->note + l, sizeof S->note - l, "%sends %.2f s %s%s", l ? "; " : "", fabs(end_err),
                         end_err > 0 ? "late" : "early",
                         end_err >= 0 ? ""
                         : has_loop(&P, sa[k], 1) ? ": its clip runs out and no loop of it leaves after the transition enters"
                                                  : ": its clip runs out and the model has no loop for it (--loops)");
            }
        }
    }
    *out = c;
    c = NULL;
    rc = 0;
done:
    if (rc < 0 && rc != GPM_EDATA) gpm_error_wrap(rc, "compose");
    gpm_compose_destroy(c);
    gpm_mat_destroy(&Rm);
    free(rows_seq);
    free(rows_node);
    free(chain);
    free(d.cost);
    free(d.prev);
    free(d.move);
    free(d.tie);
    free(act);
    free(sa);
    free(dur);
    free(R);
    free(H);
    free(off);
    free(hop);
    free(usable);
    free(flawed);
    free(mv);
    free(reach);
    free(swt);
    free(run);
    gpm_str_free(&dropped);
    return rc;
}

int gpm_compose_tsv(const gpm_compose_t *c, const gpm_model_t *m, gpm_str_t *out)
{
    int rc;
    if ((rc = gpm_str_puts(out, "step\taction\trequested_start_s\tstart_s\trequested_duration_s\tduration_s\t"
                                "first_frame\tframes\ttransition\ttransition_frames\tloops\tnote\tpaths\n")) < 0)
        return rc;
    for (int k = 0; k < c->nsteps; k++) {
        const gpm_compose_result_t *S = &c->steps[k];
        char name[256] = "-", rd[32] = "once";
        if (S->path_in >= 0 && path_name(m, S->path_in, name, sizeof name) < 0) snprintf(name, sizeof name, "-");
        if (S->req_seconds >= 0) snprintf(rd, sizeof rd, "%.3f", S->req_seconds);
        if ((rc = gpm_str_printf(out, "%d\t%s\t%.3f\t%.3f\t%s\t%.3f\t%d\t%d\t%s\t%d\t%d\t%s\t", k + 1,
                                 c->script[k].action, S->req_start, S->first * c->frame_time, rd,
                                 S->nframes * c->frame_time, S->first + 1, S->nframes, name, S->trans_frames, S->loops,
                                 S->note[0] ? S->note : "-")) < 0)
            return rc;
        int np = 0;
        for (int j = 0; j < c->nseams; j++) {
            if (c->seam_first[j] < S->first || c->seam_first[j] >= S->first + S->nframes) continue;
            char pn[256];
            if ((rc = path_name(m, c->seam_path[j], pn, sizeof pn)) < 0) return rc;
            if ((rc = gpm_str_printf(out, "%s%d:%d:%s", np++ ? "," : "", c->seam_first[j] + 1, c->seam_len[j], pn)) < 0)
                return rc;
        }
        if ((rc = gpm_str_puts(out, np ? "\n" : "-\n")) < 0) return rc;
    }
    return 0;
}

/* The played path holding output frame t, else -1. */
static int seam_at(const gpm_compose_t *c, int t)
{
    for (int j = 0; j < c->nseams; j++)
        if (t >= c->seam_first[j] && t < c->seam_first[j] + c->seam_len[j]) return j;
    return -1;
}

int gpm_compose_summary(const gpm_compose_t *c, const gpm_model_t *m, gpm_str_t *out)
{
    int loops = 0, rc;
    for (int k = 0; k < c->nsteps; k++) loops += c->steps[k].loops;
    if ((rc = gpm_str_printf(out, "%d steps, %.2f s (%d frames at %g fps), %d transitions of which %d loops, "
                                  "largest start error %.2f s, feet held in %d frames",
                             c->nsteps, c->clip->nframes * c->frame_time, c->clip->nframes, 1 / c->frame_time,
                             c->nseams, loops, c->max_start_error, c->foot_frames)) < 0)
        return rc;
    if (c->foot_frames > 0) {
        /* the correction is how far the played motion would have slid a planted foot (a blend
         * mixes two poses whose feet stand apart): the cleanup holds the foot there instead */
        int j = seam_at(c, c->foot_shift_frame);
        char pn[256] = "";
        if (j >= 0 && path_name(m, c->seam_path[j], pn, sizeof pn) < 0) pn[0] = '\0';
        if ((rc = gpm_str_printf(out, " (the largest correction %.1f mm, at %.2f s%s%s: the motion there slid a "
                                      "planted foot that far)",
                                 c->foot_shift_mm, c->foot_shift_frame * c->frame_time, pn[0] ? ", in " : "", pn)) < 0)
            return rc;
    }
    if (c->loops_dropped &&
        (rc = gpm_str_printf(out, ", loops failing eval's checks (played only where nothing else plays the script): %s",
                                 c->loops_dropped)) < 0)
        return rc;
    return 0;
}

/* Whether kept path p switches between two actions (else it is a loop). */
static int switches(const gpm_model_t *m, int p)
{
    return strcmp(m->seq[m->paths[p].from].action, m->seq[m->paths[p].to].action) != 0;
}

void gpm_compose_windows_free(gpm_compose_window_t *win, int n)
{
    for (int k = 0; win && k < n; k++) {
        gpm_clip_destroy(win[k].clip);
        free(win[k].name);
    }
    free(win);
}

/* The paths a composed clip's timing report t (at tsv_path) lists in its `paths` column, in
 * order: *seam (a new array) of {first frame (0-based), frames, kept path}. Returns how many
 * (>= 0), GPM_EDATA (with path:line) or GPM_ENOMEM. */
static int report_paths(const gpm_model_t *m, const gpm_clip_t *clip, const gpm_tsv_t *t, const char *tsv_path,
                        int (**seamp)[3])
{
    int rc, n = 0, cap = 0;
    int (*seam)[3] = NULL; /* first (0-based), frames, path */
    *seamp = NULL;
    int kp = gpm_tsv_col(t, "paths");
    if (kp < 0)
        return gpm_error(GPM_EDATA, "%s:%d: expected a 'paths' column (gpmgm compose's timing report)", tsv_path,
                         t->line[0]);
    for (int r = 0; r < t->nrows; r++) {
        const char *p = gpm_tsv_get(t, r, kp);
        if (strcmp(p, "-") == 0) continue;
        while (*p) {
            char *e;
            long first = strtol(p, &e, 10), len = -1;
            if (*e == ':') len = strtol(e + 1, &e, 10);
            const char *nm = *e == ':' ? e + 1 : NULL;
            const char *end = nm ? nm + strcspn(nm, ",") : e;
            int path = -1;
            for (int q = 0; nm && q < m->npaths && path < 0; q++) {
                char buf[256];
                if (path_name(m, q, buf, sizeof buf) < 0) continue;
                size_t bl = strlen(buf);
                if (bl == (size_t)(end - nm) && strncmp(buf, nm, bl) == 0) path = q;
            }
            if (first < 1 || len < 1 || !nm || first - 1 + len > clip->nframes || path < 0 ||
                (n > 0 && first - 1 < seam[n - 1][0] + seam[n - 1][1])) {
                rc = gpm_error(GPM_EDATA, "%s:%d: paths: expected FIRST:FRAMES:NAME of a kept path inside the "
                                          "clip's %d frames, after the one before, found '%.*s'",
                               tsv_path, t->line[r + 1], clip->nframes, (int)(end - gpm_tsv_get(t, r, kp)),
                               gpm_tsv_get(t, r, kp));
                goto fail;
            }
            if (n == cap) {
                cap = cap ? 2 * cap : 8;
                int (*ns)[3] = gpm_realloc(seam, (size_t)cap, sizeof *ns);
                if (!ns) {
                    rc = GPM_ENOMEM;
                    goto fail;
                }
                seam = ns;
            }
            seam[n][0] = (int)first - 1;
            seam[n][1] = (int)len;
            seam[n][2] = path;
            n++;
            p = *end == ',' ? end + 1 : end;
        }
    }
    *seamp = seam;
    return n;
fail:
    free(seam);
    return rc;
}

int gpm_compose_frames(const gpm_model_t *m, const gpm_clip_t *clip, const char *tsv_path, int *seq_at, int *path_at)
{
    gpm_tsv_t t;
    int rc, n, ka, kf, kn;
    int (*seam)[3] = NULL;
    if ((rc = gpm_tsv_load(tsv_path, &t)) < 0) return rc;
    if ((n = rc = report_paths(m, clip, &t, tsv_path, &seam)) < 0) goto done;
    ka = gpm_tsv_col(&t, "action");
    kf = gpm_tsv_col(&t, "first_frame");
    kn = gpm_tsv_col(&t, "frames");
    if (ka < 0 || kf < 0 || kn < 0) {
        rc = gpm_error(GPM_EDATA, "%s:%d: expected 'action', 'first_frame' and 'frames' columns (gpmgm compose's "
                                  "timing report)", tsv_path, t.line[0]);
        goto done;
    }
    for (int f = 0; f < clip->nframes; f++) seq_at[f] = path_at[f] = -1;
    for (int r = 0; r < t.nrows; r++) {
        int first, frames, q;
        if ((rc = gpm_tsv_int(&t, r, "first_frame", -1, &first)) < 0 || (rc = gpm_tsv_int(&t, r, "frames", -1, &frames)) < 0)
            goto done;
        const char *a = gpm_tsv_get(&t, r, ka);
        for (q = 0; q < m->nseq && strcmp(m->seq[q].action, a) != 0; q++) {}
        if (q == m->nseq || first < 1 || frames < 1 || first - 1 + frames > clip->nframes) {
            rc = gpm_error(GPM_EDATA, "%s:%d: expected an action of the model and frames inside the clip's %d, found "
                                      "'%s' at frames %d + %d", tsv_path, t.line[r + 1], clip->nframes, a, first, frames);
            goto done;
        }
        for (int f = first - 1; f < first - 1 + frames; f++) seq_at[f] = q;
    }
    for (int k = 0; k < n; k++)
        for (int f = seam[k][0]; f < seam[k][0] + seam[k][1]; f++) path_at[f] = seam[k][2];
    rc = 0;
done:
    gpm_tsv_free(&t);
    free(seam);
    return rc;
}

int gpm_compose_windows(const gpm_model_t *m, const gpm_clip_t *clip, const char *clip_name, const char *tsv_path,
                        gpm_compose_window_t **win)
{
    gpm_tsv_t t;
    int rc, n = 0;
    int (*seam)[3] = NULL; /* first (0-based), frames, path */
    *win = NULL;
    if ((rc = gpm_tsv_load(tsv_path, &t)) < 0) return rc;
    if ((n = rc = report_paths(m, clip, &t, tsv_path, &seam)) < 0) goto done;
    if (!(*win = gpm_calloc((size_t)n + 1, sizeof **win))) {
        rc = GPM_ENOMEM;
        goto done;
    }
    const int nch = clip->skel->nchan, ctx = (int)lround(CONTEXT_S / clip->frame_time);
    for (int k = 0; k < n; k++) {
        /* CONTEXT_S either side, as export gives a transition clip, up to the switches between
         * actions around it: a step's own frames and its loops all show its action. Stopping at
         * the next seam, as before, judged the demo's walk-jog-1 on a window ending 4 frames after
         * it (where a jog loop starts), whose few contact frames let one 3-frame toe touch (toe
         * held, speeds 0.22-0.26 m/s at its ends) set the p95: 2.36x the sources', where the
         * exported walk-jog-1.bvh, the same frames with 1 s around them, passes. */
        int a = seam[k][0] - ctx, b = seam[k][0] + seam[k][1] + ctx;
        for (int j = k - 1; j >= 0; j--)
            if (switches(m, seam[j][2])) {
                a = a > seam[j][0] + seam[j][1] ? a : seam[j][0] + seam[j][1];
                break;
            }
        for (int j = k + 1; j < n; j++)
            if (switches(m, seam[j][2])) {
                b = b < seam[j][0] ? b : seam[j][0];
                break;
            }
        a = a > 0 ? a : 0;
        b = b < clip->nframes ? b : clip->nframes;
        gpm_compose_window_t *W = &(*win)[k];
        gpm_skeleton_t *sk = gpm_skeleton_dup(clip->skel);
        char buf[512], pn[256];
        if (!sk || !(W->clip = gpm_clip_init(sk, b - a, clip->frame_time))) {
            rc = GPM_ENOMEM;
            gpm_compose_windows_free(*win, n);
            *win = NULL;
            goto done;
        }
        memcpy(W->clip->data, clip->data + (size_t)a * (size_t)nch, (size_t)(b - a) * (size_t)nch * sizeof(double));
        if (path_name(m, seam[k][2], pn, sizeof pn) < 0) snprintf(pn, sizeof pn, "?");
        snprintf(buf, sizeof buf, "%s seam %d (%s)", clip_name, k + 1, pn);
        W->name = gpm_strdup(buf);
        W->source_seq = m->paths[seam[k][2]].from;
        W->target_seq = m->paths[seam[k][2]].to;
        W->lead_in = seam[k][0] - a;
        W->path_frames = seam[k][1];
        W->lead_out = b - seam[k][0] - seam[k][1];
        W->no_lead = !switches(m, seam[k][2]);
        if (!W->name) {
            rc = GPM_ENOMEM;
            gpm_compose_windows_free(*win, n);
            *win = NULL;
            goto done;
        }
    }
    rc = n;
done:
    gpm_tsv_free(&t);
    free(seam);
    return rc;
}
