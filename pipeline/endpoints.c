/* endpoints.c: the endpoints stage (pipeline.h) over the minima search of src/endpoint_search.c.
 * Velocities are v = f_D(x) - x with f_D the fit's dynamics map (gpm_prior_init, GPM_PRIOR_FIT),
 * predicted in one batch over X, also at each sequence's last frame (f_D is defined everywhere). The minima found over global rows become (sequence,
 * within-sequence frame) pairs; action indices are the labels' first-seen order. */
#include "pipeline.h"

#include <stdlib.h>

#include "contact.h"
#include "endpoint_search.h"
#include "export.h"
#include "model_lookup.h"
#include "prior.h"

/* --support-ends: keep in allowed only the rows with a foot down, found by contact.h's detector on
 * each source clip as the model holds it, with the floor over all of them (what the export's foot
 * cleanup sees). Action by action: one that has no such row among its allowed ones keeps them all
 * (said in the log), so that an action captured off the ground still gets transitions. */
static int support_rows(const gpm_model_t *m, const gpm_pipeline_opts_t *o, const int *act, unsigned char *allowed)
{
    const int N = m->X.rows;
    gpm_contact_opts_t co;
    gpm_feet_t f;
    double floor[GPM_CONTACT_MAX_POINTS];
    gpm_contact_opts_init(&co);
    if (!m->skel || m->layout.nfull == 0 || m->Y.rows == 0)
        return gpm_error(GPM_EUSAGE, "--support-ends: the model holds no skeleton and poses to find foot contacts in "
                         "(fit it from clips, not from a matrix)");
    int rc = gpm_export_feet(m, o->feet, &co, &f, floor);
    if (rc < 0) return rc;
    if (rc == 0)
        return gpm_error(GPM_EDATA, "--support-ends: the skeleton has no feet to find contacts with "
                         "(name them with --feet ANKLE[+TOE],ANKLE[+TOE])");
    int nact = 0;
    for (int s = 0; s < m->nseq; s++) nact = act[s] + 1 > nact ? act[s] + 1 : nact;
    unsigned char *down = gpm_calloc((size_t)N + 1, 1), *con = NULL;
    int *nall = gpm_calloc((size_t)nact + 1, sizeof(int)), *ndown = gpm_calloc((size_t)nact + 1, sizeof(int));
    double *pts = NULL;
    gpm_clip_t *c = NULL;
    rc = GPM_ENOMEM;
    if (!down || !nall || !ndown) goto done;
    for (int s = 0; s < m->nseq; s++) {
        if ((rc = gpm_export_source_clip(m, s, &c)) < 0) goto done;
        const int nf = c->nframes;
        if (nf != m->seq[s].nframes) {
            rc = gpm_error(GPM_EDATA, "--support-ends: sequence %d decodes to %d frames, it holds %d", s + 1, nf,
                           m->seq[s].nframes);
            goto done;
        }
        if (!(con = gpm_malloc((size_t)nf * (size_t)f.npoints + 1, 1))) {
            rc = GPM_ENOMEM;
            goto done;
        }
        if ((rc = gpm_contact_clip_detect(c, &f, floor, &co, &pts, con)) < 0) goto done;
        for (int t = 0; t < nf; t++) {
            const int r = m->seq[s].start + t;
            for (int p = 0; p < f.npoints; p++) down[r] |= con[(size_t)t * (size_t)f.npoints + (size_t)p];
            nall[act[s]] += allowed[r];
            ndown[act[s]] += allowed[r] && down[r];
        }
        free(pts);
        free(con);
        gpm_clip_destroy(c);
        pts = NULL, con = NULL, c = NULL;
    }
    for (int s = 0; s < m->nseq; s++) {
        if (!ndown[act[s]]) continue;
        for (int t = 0; t < m->seq[s].nframes; t++) allowed[m->seq[s].start + t] &= down[m->seq[s].start + t];
    }
    for (int a = 0; a < nact; a++) {
        int s = 0;
        while (s < m->nseq && act[s] != a) s++;
        if (s == m->nseq) continue;
        if (ndown[a])
            gpm_log(GPM_LOG_INFO, "endpoints: --support-ends: action %s: %d of its %d frames open to end points "
                    "have a foot down and stay open", m->seq[s].action, ndown[a], nall[a]);
        else
            gpm_log(GPM_LOG_WARN, "endpoints: --support-ends: action %s has no frame with a foot down among its %d "
                    "open to end points: its end points stay unrestricted", m->seq[s].action, nall[a]);
    }
    rc = 0;
done:
    free(pts);
    free(con);
    gpm_clip_destroy(c);
    free(down);
    free(nall);
    free(ndown);
    return rc;
}

int gpm_stage_endpoints(gpm_model_t *m, const gpm_pipeline_opts_t *o)
{
    int rc, *act = NULL, *row_act = NULL, *seq_begin = NULL, *row_seq = NULL;
    gpm_prior_t *p = NULL;
    gpm_mat_t V = GPM_MAT_INIT;
    gpm_endpoint_t *ep = NULL;
    gpm_model_endpoint_t *me = NULL;
    unsigned char *allowed = NULL;
    size_t nep = 0;
    if ((rc = gpm_pipeline_opts_check(o)) < 0) return rc;
    if (m->stage != GPM_STAGE_FIT)
        return gpm_error(GPM_EUSAGE, "endpoints: the model is at stage %s, expected fit",
                         gpm_model_stage_name(m->stage));
    const int N = m->X.rows;
    if (m->nseq < 1) return gpm_error(GPM_EDATA, "endpoints: the model has no sequences");
    for (int s = 0, r = 0; s < m->nseq; s++) {
        if (m->seq[s].start != r || m->seq[s].nframes < 1)
            return gpm_error(GPM_EDATA, "endpoints: sequence %d holds rows %d..%d, expected to start at row %d "
                             "and not be empty (sequences must tile X in order)", s, m->seq[s].start,
                             m->seq[s].start + m->seq[s].nframes - 1, r);
        r += m->seq[s].nframes;
        if (s == m->nseq - 1 && r != N)
            return gpm_error(GPM_EDATA, "endpoints: sequences cover %d rows, X has %d", r, N);
    }
    rc = GPM_ENOMEM;
    act = gpm_malloc((size_t)m->nseq, sizeof(int));
    seq_begin = gpm_malloc((size_t)m->nseq + 1, sizeof(int));
    row_act = gpm_malloc((size_t)N + 1, sizeof(int));
    row_seq = gpm_malloc((size_t)N + 1, sizeof(int));
    if (!act || !seq_begin || !row_act || !row_seq) goto done;
    if ((rc = gpm_model_seq_actions(m, act)) < 0) goto done;
    for (int s = 0; s < m->nseq; s++) {
        seq_begin[s] = m->seq[s].start;
        for (int t = 0; t < m->seq[s].nframes; t++) {
            row_act[m->seq[s].start + t] = act[s];
            row_seq[m->seq[s].start + t] = s;
        }
    }
    seq_begin[m->nseq] = N;

    if ((rc = gpm_prior_init(m, GPM_PRIOR_FIT, &p)) < 0) goto done;
    if ((rc = gpm_gp_predict(gpm_prior_gp_step(p), &m->X, &V, NULL)) < 0) goto done;
    for (int d = 0; d < V.cols; d++)
        for (int r = 0; r < N; r++) GPM_AT(&V, r, d) -= GPM_AT(&m->X, r, d);
    /* both actions on screen: no end point within min_action of a clip end */
    if (!(allowed = gpm_calloc((size_t)N + 1, 1))) {
        rc = GPM_ENOMEM;
        goto done;
    }
    for (int s = 0; s < m->nseq; s++) {
        int mg = gpm_pipeline_min_action(m, o, s);
        for (int t = mg; t < m->seq[s].nframes - mg; t++) allowed[m->seq[s].start + t] = 1;
    }
    if (o->endpoints.support_ends && (rc = support_rows(m, o, act, allowed)) < 0) goto done;
    gpm_endpoints_opts_t eo = o->endpoints;
    eo.loop_gap = o->loops ? 2 * o->S + 1 : 0;
    if ((rc = gpm_endpoints_find_in(&m->X, &V, row_act, seq_begin, m->nseq, allowed, &eo, &ep, &nep)) < 0)
        goto done;
    if (nep > (size_t)1 << 30) {
        rc = gpm_error(GPM_ENOMEM, "endpoints: %zu end points", nep);
        goto done;
    }
    if (!(me = gpm_malloc(nep + 1, sizeof *me))) {
        rc = GPM_ENOMEM;
        goto done;
    }
    for (size_t k = 0; k < nep; k++) {
        int sa = row_seq[ep[k].frame_i], sb = row_seq[ep[k].frame_j];
        me[k] = (gpm_model_endpoint_t){sa, ep[k].frame_i - m->seq[sa].start, sb,
                                       ep[k].frame_j - m->seq[sb].start, ep[k].cost};
    }
    free(m->endpoints);
    m->endpoints = nep ? me : NULL;
    m->nendpoints = (int)nep;
    if (!nep) free(me);
    me = NULL;
    m->stage = GPM_STAGE_ENDPOINTS;
    gpm_log(GPM_LOG_INFO, "endpoints: %zu end points over %d sequences", nep, m->nseq);
    rc = 0;
done:
    if (rc < 0) gpm_error_wrap(rc, "endpoints");
    gpm_prior_destroy(p);
    gpm_mat_destroy(&V);
    free(ep);
    free(me);
    free(act);
    free(seq_begin);
    free(row_act);
    free(row_seq);
    free(allowed);
    return rc;
}
