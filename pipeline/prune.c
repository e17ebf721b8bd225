/* prune.c: the prune stage (pipeline.h) over the ranking of src/path_rank.c. The action pair of a
 * path is that of its sequences (labels in first-seen order); the kept paths are ordered by (from,
 * to, cost, start node, end node) and ranked from 0 by cost within each action pair (the clip names;
 * loops are kept per clip, see below). Then, unless
 * keep_candidates, the candidates no kept path runs through are dropped: after interpolate the
 * candidates' poses are nearly all of the model file, and no later stage reads an unused one. The
 * kept candidates stay in their order, so node ids remain rows of the augmented set [X; the (kept)
 * candidates' latent rows in order], and each path node is renumbered to the same point and pose. */
#include "pipeline.h"

#include <limits.h>
#include <stdlib.h>
#include <string.h>

#include "model_lookup.h"

/* The renumbering of augmented node ids when only the candidates some path runs through are
 * kept: newoff[c] is candidate c's first id after, -1 for a dropped one. */
typedef struct {
    int nc;
    int *newoff;
} renum_t;

static void renum_free(renum_t *r)
{
    free(r->newoff);
    r->newoff = NULL;
}

/* The renumbering for the candidates paths[0..np) run through. Returns 0, GPM_ENOMEM, or GPM_EDATA
 * for a node outside the augmented set (m is not changed either way). */
static int renum_build(const gpm_model_t *m, const gpm_model_path_t *paths, size_t np, renum_t *r)
{
    const int N = m->X.rows, nc = m->ncandidates;
    long total = N;
    for (int c = 0; c < nc; c++) {
        const gpm_model_candidate_t *C = &m->candidates[c];
        /* ids count latent rows (gpm_model_augmented_points), which the graph stage required */
        if (C->latent.rows != C->length)
            return gpm_error(GPM_EDATA, "candidate %d: %d latent rows for %d poses (run the project stage)", c,
                             C->latent.rows, C->length);
        total += C->length;
        if (total > INT_MAX) return gpm_error(GPM_EDATA, "the augmented latent set exceeds %d points", INT_MAX);
    }
    r->nc = nc;
    if (!(r->newoff = gpm_malloc((size_t)nc + 1, sizeof(int)))) return GPM_ENOMEM;
    for (int c = 0; c < nc; c++) r->newoff[c] = -1;
    for (size_t p = 0; p < np; p++)
        for (int k = 0; k < paths[p].nnodes; k++) {
            int n = paths[p].nodes[k];
            if (n < 0 || n >= total) {
                renum_free(r);
                return gpm_error(GPM_EDATA, "path %zu: node %d is outside the augmented latent set of %ld points", p,
                                 n, total);
            }
            int c, row;
            if (n >= N && gpm_model_node_candidate(m, n, &c, &row) == 0) r->newoff[c] = -2; /* used; numbered below */
        }
    int next = N;
    for (int c = 0; c < nc; c++)
        if (r->newoff[c] == -2) {
            r->newoff[c] = next;
            next += m->candidates[c].length;
        }
    return 0;
}

/* Renumber the nodes of m->paths (validated by renum_build) and drop the unused candidates.
 * Returns the number dropped. */
static int renum_apply(gpm_model_t *m, const renum_t *r)
{
    const int N = m->X.rows;
    for (int p = 0; p < m->npaths; p++)
        for (int k = 0; k < m->paths[p].nnodes; k++) {
            int n = m->paths[p].nodes[k];
            if (n < N) continue;
            int c = 0, row = 0;
            if (gpm_model_node_candidate(m, n, &c, &row) == 0) m->paths[p].nodes[k] = r->newoff[c] + row;
        }
    int kept = 0;
    for (int c = 0; c < r->nc; c++) {
        gpm_model_candidate_t *C = &m->candidates[c];
        if (r->newoff[c] >= 0) {
            m->candidates[kept++] = *C;
            continue;
        }
        free(C->method);
        gpm_mat_destroy(&C->poses);
        gpm_mat_destroy(&C->latent);
    }
    if (!kept) {
        free(m->candidates);
        m->candidates = NULL;
    }
    m->ncandidates = kept;
    return r->nc - kept;
}

typedef struct {
    const gpm_model_path_t *p;
    size_t idx;
} kref_t;

static int path_start(const gpm_model_path_t *p) { return p->nnodes ? p->nodes[0] : -1; }
static int path_end(const gpm_model_path_t *p) { return p->nnodes ? p->nodes[p->nnodes - 1] : -1; }

static int cmp_kref(const void *pa, const void *pb)
{
    const kref_t *ra = pa, *rb = pb;
    const gpm_model_path_t *a = &ra->p[ra->idx], *b = &rb->p[rb->idx];
    if (a->from != b->from) return a->from < b->from ? -1 : 1;
    if (a->to != b->to) return a->to < b->to ? -1 : 1;
    if (a->cost != b->cost) return a->cost < b->cost ? -1 : 1;
    if (path_start(a) != path_start(b)) return path_start(a) < path_start(b) ? -1 : 1;
    if (path_end(a) != path_end(b)) return path_end(a) < path_end(b) ? -1 : 1;
    return (ra->idx > rb->idx) - (ra->idx < rb->idx);
}

/* Is path a cheaper than b (cost, then start and end node, then index)? */
static int path_before(const gpm_model_path_t *paths, int a, int b)
{
    const gpm_model_path_t *A = &paths[a], *B = &paths[b];
    if (A->cost != B->cost) return A->cost < B->cost;
    if (path_start(A) != path_start(B)) return path_start(A) < path_start(B);
    if (path_end(A) != path_end(B)) return path_end(A) < path_end(B);
    return a < b;
}

/* Append to keep (the switches kept so far; room for every path) the loops to keep: per clip up to
 * cap, by cost, but first, where a kept switch enters the clip after a kept switch leaves it, the
 * cheapest loop that leaves after the latest entry and comes back before the earliest exit: a
 * return through that clip (walk / jog / walk) can only go on through such a loop. chosen: npaths
 * bytes of scratch, zero on entry. */
static void keep_loops(const gpm_model_t *m, size_t *keep, size_t *nkeep, int cap, unsigned char *chosen)
{
    const int N = m->X.rows;
    const size_t nsw = *nkeep;
    for (int s = 0; s < m->nseq; s++) {
        const int s0 = m->seq[s].start;
        int lastin = -1, firstout = INT_MAX, nk = 0;
        for (size_t k = 0; k < nsw; k++) { /* frames of s: after the entry's last node, the exit's first */
            const gpm_model_path_t *P = &m->paths[keep[k]];
            if (P->to == s && path_end(P) < N && path_end(P) - s0 + 1 > lastin) lastin = path_end(P) - s0 + 1;
            if (P->from == s && path_start(P) < N && path_start(P) - s0 < firstout) firstout = path_start(P) - s0;
        }
        for (int round = lastin > firstout ? 0 : 1; nk < cap; round++) {
            int best = -1;
            for (int p = 0; p < m->npaths; p++) {
                const gpm_model_path_t *P = &m->paths[p];
                if (P->from != s || P->to != s || chosen[p]) continue;
                if (round == 0 && !(path_start(P) < N && path_end(P) < N && path_start(P) - s0 >= lastin &&
                                    path_end(P) - s0 + 1 <= firstout))
                    continue;
                if (best < 0 || path_before(m->paths, p, best)) best = p;
            }
            if (best < 0 && round > 0) break;
            if (best < 0) continue;
            chosen[best] = 1;
            keep[(*nkeep)++] = (size_t)best;
            nk++;
        }
    }
}

int gpm_stage_prune(gpm_model_t *m, const gpm_pipeline_opts_t *o)
{
    int rc, *act = NULL, nloops = 0;
    gpm_prune_item_t *items = NULL;
    size_t *keep = NULL, nkeep = 0, *map = NULL;
    kref_t *r = NULL;
    gpm_model_path_t *kept = NULL;
    unsigned char *used = NULL;
    renum_t rn = {0, NULL};
    if ((rc = gpm_pipeline_opts_check(o)) < 0) return rc;
    if (m->stage != GPM_STAGE_GRAPH)
        return gpm_error(GPM_EUSAGE, "prune: the model is at stage %s, expected graph",
                         gpm_model_stage_name(m->stage));
    const size_t n = m->npaths > 0 ? (size_t)m->npaths : 0;
    rc = GPM_ENOMEM;
    act = gpm_malloc((size_t)m->nseq + 1, sizeof(int));
    items = gpm_malloc(n + 1, sizeof *items);
    used = gpm_calloc(n + 1, 1);
    map = gpm_malloc(n + 1, sizeof *map);
    if (!act || !items || !used || !map) goto done;
    if ((rc = gpm_model_seq_actions(m, act)) < 0) goto done;
    for (size_t k = 0; k < n; k++) {
        const gpm_model_path_t *P = &m->paths[k];
        if (P->from < 0 || P->from >= m->nseq || P->to < 0 || P->to >= m->nseq) {
            rc = gpm_error(GPM_EDATA, "prune: path %zu joins sequences %d and %d of %d", k, P->from, P->to, m->nseq);
            goto done;
        }
        /* loops (--loops) are kept per clip (keep_loops) */
        nloops += P->from == P->to;
        items[k] = (gpm_prune_item_t){act[P->from], act[P->to], path_start(P), path_end(P), P->cost};
    }
    if (nloops == 0 && (rc = gpm_prune_select(items, n, &o->prune, &keep, &nkeep)) < 0) goto done;
    if (nloops > 0) { /* the switches with N^p per action pair, then the loops per clip */
        size_t nsw = 0;
        for (size_t k = 0; k < n; k++)
            if (m->paths[k].from != m->paths[k].to) items[nsw] = items[k], map[nsw++] = k;
        if ((rc = gpm_prune_select(items, nsw, &o->prune, &keep, &nkeep)) < 0) goto done;
        size_t *all = gpm_realloc(keep, n + 1, sizeof *all);
        if (!all) {
            rc = GPM_ENOMEM;
            goto done;
        }
        keep = all;
        for (size_t k = 0; k < nkeep; k++) keep[k] = map[keep[k]];
        keep_loops(m, keep, &nkeep, o->prune.per_pair > o->endpoints.max_per_pair ? o->prune.per_pair
                                                                                 : o->endpoints.max_per_pair, used);
        memset(used, 0, n + 1);
    }
    rc = GPM_ENOMEM;
    r = gpm_malloc(nkeep + 1, sizeof *r);
    kept = gpm_malloc(nkeep + 1, sizeof *kept);
    if (!r || !kept) goto done;
    for (size_t k = 0; k < nkeep; k++) r[k] = (kref_t){m->paths, keep[k]};
    if (nkeep) qsort(r, nkeep, sizeof *r, cmp_kref);
    for (size_t k = 0; k < nkeep; k++) {
        kept[k] = m->paths[r[k].idx];
        used[r[k].idx] = 1;
    }
    /* ranks by cost within each action pair (the clip names), over every sequence of the two
     * actions: ranks within a sequence pair alone gave two paths of one pair the same name */
    for (size_t k = 0; k < nkeep; k++) {
        kept[k].rank = 0;
        for (size_t j = 0; j < nkeep; j++)
            kept[k].rank += j != k && act[kept[j].from] == act[kept[k].from] && act[kept[j].to] == act[kept[k].to] &&
                            (kept[j].cost < kept[k].cost || (kept[j].cost == kept[k].cost && j < k));
    }
    if (!o->prune.keep_candidates && (rc = renum_build(m, kept, nkeep, &rn)) < 0) goto done;
    for (size_t k = 0; k < n; k++)
        if (!used[k]) {
            free(m->paths[k].nodes);
            gpm_mat_destroy(&m->paths[k].points);
        }
    free(m->paths);
    m->paths = nkeep ? kept : NULL;
    m->npaths = (int)nkeep;
    if (!nkeep) free(kept);
    kept = NULL;
    m->stage = GPM_STAGE_PRUNED;
    gpm_log(GPM_LOG_INFO, "prune: kept %zu of %zu paths (%d per action pair)", nkeep, n, o->prune.per_pair);
    if (!o->prune.keep_candidates) {
        int ncand = m->ncandidates, dropped = renum_apply(m, &rn);
        gpm_log(GPM_LOG_INFO, "prune: kept the %d of %d candidates the paths run through", ncand - dropped, ncand);
    }
    rc = 0;
done:
    if (rc < 0) gpm_error_wrap(rc, "prune");
    free(act);
    free(items);
    free(used);
    free(keep);
    free(map);
    free(r);
    free(kept);
    renum_free(&rn);
    return rc;
}
