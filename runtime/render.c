/*
 * The renderer object: options, creation (the depth planes from the bounds, or by tests), steps,
 * statistics and snapshots.  The progressive refinement renderer (Gamito & Maddock 2005, sections 2.2
 * to 2.5) and the ray-casting baseline share it; render_internal.h says which file holds each role.
 */
#include "render_internal.h"
#include "isf_api_internal.h"

#include "isf/noise.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

double now_seconds(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

void isf_render_options_default(isf_render_options *o) {
    memset(o, 0, sizeof *o);
    o->method = ISF_METHOD_PROGRESSIVE;
    o->leaf_depth = 1.0;
    o->refine_leaves = 2;
    o->ray_tolerance = 1.0 / 16;
}

const isf_camera *isf_renderer_camera(const isf_renderer *r) { return &r->cam; }

/* ---------------------------------------------------------------------------------------------- */
/* depth planes                                                                                   */

/* From the bounds: the range of depths along the view direction of the bounding sphere or box. */
static int planes_from_bounds(isf_renderer *r, const isf_bounds *b) {
    const double *f = r->cam.forward, *o = r->cam.o;
    double lo, hi, scale;
    if (b->kind == ISF_BOUNDS_SPHERE) {
        double c[3] = {b->center[0] - o[0], b->center[1] - o[1], b->center[2] - o[2]};
        double d = dot3(c, f);
        lo = d - b->radius;
        hi = d + b->radius;
        scale = b->radius;
    } else if (b->kind == ISF_BOUNDS_BOX) {
        lo = INFINITY, hi = -INFINITY;
        for (int k = 0; k < 8; k++) {
            double c[3] = {((k & 1) ? b->max[0] : b->min[0]) - o[0], ((k & 2) ? b->max[1] : b->min[1]) - o[1],
                           ((k & 4) ? b->max[2] : b->min[2]) - o[2]};
            double d = dot3(c, f);
            if (d < lo) lo = d;
            if (d > hi) hi = d;
        }
        scale = 0;
        for (int i = 0; i < 3; i++) scale += b->max[i] - b->min[i];
    } else {
        return 0;
    }
    /* widen a little for the rounding of the projection; never at or behind the eye */
    double pad = 1e-9 * (fabs(lo) + fabs(hi) + scale);
    lo -= pad;
    hi += pad;
    double eps = 1e-7 * scale;
    if (lo < eps) lo = eps;
    if (!(hi > lo)) {
        r->empty = 1; /* behind the eye */
        hi = lo * 2;
    }
    r->t_near = lo;
    r->t_far = hi;
    return 1;
}

/* Without bounds: rAA tests of the whole frustum in depth slices, a quarter octave each, from 1e-4 to
 * 1e4 times the distance to the target.  A slice is empty when its frustum slab, or each of its tiles
 * (the image cut into up to 8 x 8), excludes 0.  The planes bracket the slices that are not empty. */
static void planes_from_slices(isf_renderer *r, const isf_view *view) {
    double D = 0;
    for (int i = 0; i < 3; i++) D += (view->target[i] - view->eye[i]) * (view->target[i] - view->eye[i]);
    D = sqrt(D);
    double lo_t = 1e-4 * D, ratio = pow(2.0, 0.25);
    int nslices = (int)ceil(log(1e8) / log(ratio));
    double first = -1, last = -1;
    double W = r->cam.width, H = r->cam.height;
    for (int s = 0; s < nslices; s++) {
        double ta = lo_t * pow(ratio, s), tb = lo_t * pow(ratio, s + 1);
        int occupied = 0;
        for (int level = 0; level <= 3 && !occupied; level++) {
            int n = 1 << level, any = 0;
            for (int a = 0; a < n; a++)
                for (int b = 0; b < n; b++) {
                    float var;
                    if (test_cell(&r->w[0], PLAIN, W * a / n, W * (a + 1) / n, H * b / n, H * (b + 1) / n, ta, tb, &var, NULL))
                        any = 1;
                }
            if (!any) break;      /* every tile excludes 0: empty */
            if (level == 3) occupied = 1;
        }
        if (occupied) {
            if (first < 0) first = ta;
            last = tb;
        }
    }
    if (first < 0) {
        r->empty = 1;
        r->t_near = lo_t;
        r->t_far = 2 * lo_t;
        return;
    }
    r->t_near = first;
    r->t_far = last;
}

/* ---------------------------------------------------------------------------------------------- */
/* the renderer                                                                                   */

isf_renderer *isf_renderer_create(const isf_view *view, const isf_shading *shading, const isf_bounds *bounds,
                                  const isf_kernels *surface, const isf_render_options *options, char *err,
                                  size_t errlen) {
    char dummy[8];
    if (!err || errlen == 0) err = dummy, errlen = sizeof dummy;
    err[0] = 0;
    if (!view || !shading || !surface || !surface->point || (!surface->raa && !(surface->raa_spec && surface->prune))) {
        snprintf(err, errlen, "a renderer needs a view, shading and both kernels of a surface");
        return NULL;
    }
    isf_render_options o;
    if (options)
        o = *options;
    else
        isf_render_options_default(&o);
    if (o.method != ISF_METHOD_PROGRESSIVE && o.method != ISF_METHOD_RAYCAST && o.method != ISF_METHOD_REFERENCE) {
        snprintf(err, errlen, "unknown rendering method %d", o.method);
        return NULL;
    }
    if (!(o.ray_tolerance > 0) || !isfinite(o.ray_tolerance) || !(o.leaf_depth >= 0) || !isfinite(o.leaf_depth)) {
        snprintf(err, errlen, "invalid renderer options (ray tolerance %g, leaf depth %g)", o.ray_tolerance, o.leaf_depth);
        return NULL;
    }
    if (o.refine_leaves < 0 || o.refine_leaves > 2) {
        snprintf(err, errlen, "invalid refine_leaves %d (0, 1 or 2)", o.refine_leaves);
        return NULL;
    }
    if (o.samples < 0 || o.samples > ISF_MAX_SAMPLES) {
        snprintf(err, errlen, "invalid samples per pixel side %d (1 to %d)", o.samples, ISF_MAX_SAMPLES);
        return NULL;
    }
    if (o.samples == 0) o.samples = 1;
    if (o.threads < 0 || o.threads > MAX_THREADS) {
        snprintf(err, errlen, "invalid threads %d (0 for every core, or 1 to %d)", o.threads, MAX_THREADS);
        return NULL;
    }
    if (o.threads == 0) {
        long n = sysconf(_SC_NPROCESSORS_ONLN);
        o.threads = n < 1 ? 1 : n > MAX_THREADS ? MAX_THREADS : (int)n;
    }
    if (!(o.lod >= 0) || !isfinite(o.lod)) {
        snprintf(err, errlen, "invalid level of detail %g (0 for none, or a positive number of pixel footprints)", o.lod);
        return NULL;
    }
    if (surface->nparams < 0 || (surface->nparams > 0 && !surface->params) || (surface->lod && surface->lod_index < 0)) {
        snprintf(err, errlen, "invalid params");
        return NULL;
    }
    isf_renderer *r = aligned_alloc(_Alignof(isf_renderer), sizeof *r); /* (its shared fields on lines of their own) */
    if (r) memset(r, 0, sizeof *r);
    if (!r) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    if (isf_camera_make(view, &r->cam, err, errlen) != 0) {
        free(r);
        return NULL;
    }
    r->shade = *shading;
    r->opt = o;
    r->point = surface->point;
    r->raa = surface->raa;
    r->raa_batch = o.no_batch ? NULL : surface->raa_batch;
    r->value = surface->value;
    if (!o.no_batch && surface->point_batch && surface->value_batch)
        r->point_batch = surface->point_batch, r->value_batch = surface->value_batch;
    r->band_leaves = !o.no_band_leaves && o.method == ISF_METHOD_PROGRESSIVE && o.refine_leaves >= 2 && o.leaf_depth > 0;
    r->root_spec = PLAIN;
    const isf_prune_info *pi = surface->prune;
    int can_prune = pi && pi->nchoices > 0 && pi->nodes > 0 && pi->nsegments > 0 && surface->raa_spec && surface->point_spec && surface->value_spec;
    if (can_prune) {
        uint8_t *c = calloc(pi->nchoices, 1), *live = malloc(((size_t)pi->nodes + 7) / 8);
        if (c && live) r->root_live = isf_prune_live(pi, c, live, 0);
        free(c);
        free(live);
        r->st.graph_nodes = pi->nodes;
    }
    if (can_prune && !o.no_prune) { /* (the ray caster and the reference prune along their rays too) */
        r->prune = pi;
        r->raa_spec = surface->raa_spec;
        r->point_spec = surface->point_spec;
        r->value_spec = surface->value_spec;
        r->root_spec = 0;
        r->raa_batch_spec = o.no_batch ? NULL : surface->raa_batch_spec;
        if (r->point_batch && surface->point_batch_spec && surface->value_batch_spec)
            r->point_batch_spec = surface->point_batch_spec, r->value_batch_spec = surface->value_batch_spec;
        /* (the straight-line form, of small graphs, is faster than the plain kernels under any
         * specialisation: it is always used) */
        r->many_segs = pi->nodes > ISF_SPEC_LOOP_NODES ? pi->nsegments / 10 + 1 : UINT32_MAX;
    }
    r->batched = r->raa_batch || r->raa_batch_spec;
    if (!r->raa) { /* (the plain ranges from the specialised kernel under the root: the same doubles) */
        r->plain_raa = surface->raa_spec;
        if (!can_prune || !(r->plain_specs = isf_specs_create(pi, 1))) {
            snprintf(err, errlen, can_prune ? "out of memory" : "a renderer needs a view, shading and both kernels of a surface");
            free(r);
            return NULL;
        }
    }
    pthread_mutex_init(&r->mu, NULL);
    r->locks_made = 1;
    pthread_mutex_init(&r->rec_mu, NULL);
    pthread_mutex_init(&r->curve_mu, NULL);
    pthread_mutex_init(&r->pool_mu, NULL);
    pthread_cond_init(&r->pool_cv, NULL);
    pthread_mutex_init(&r->gang_mu, NULL);
    pthread_cond_init(&r->gang_go, NULL);
    pthread_cond_init(&r->gang_end, NULL);
    atomic_init(&r->cancel, 0);
    atomic_init(&r->stop, STOP_NONE);
    atomic_init(&r->idle, 0);
    atomic_init(&r->active, 0);
    atomic_init(&r->step_iterations, 0);
    atomic_init(&r->curve_iterations, 0);
    atomic_init(&r->ray_next, 0);
    r->nworkers = o.threads;
    r->w = aligned_alloc(_Alignof(worker), (size_t)r->nworkers * sizeof *r->w);
    r->chunks = calloc(MAX_CHUNKS, sizeof *r->chunks);
    if (!r->w || !r->chunks) {
        snprintf(err, errlen, "out of memory");
        isf_renderer_destroy(r);
        return NULL;
    }
    for (int i = 0; i < r->nworkers; i++) {
        int bad = worker_init(r, &r->w[i], i) != 0;
        r->nworkers_made = i + 1;
        if (bad) {
            snprintf(err, errlen, "out of memory for the specialisations of the surface");
            isf_renderer_destroy(r);
            return NULL;
        }
    }
    size_t np = (size_t)surface->nparams;
    if (surface->lod && (size_t)surface->lod_index + 4 > np) np = (size_t)surface->lod_index + 4;
    r->params = calloc(np + 1, sizeof(double));
    size_t npix = (size_t)r->cam.width * r->cam.height;
    r->pix = calloc(npix, sizeof *r->pix);
    if (o.method == ISF_METHOD_REFERENCE && o.samples > 1) r->ss_rgb = malloc(3 * npix * sizeof(float));
    if (!r->params || !r->pix || (o.method == ISF_METHOD_REFERENCE && o.samples > 1 && !r->ss_rgb)) {
        snprintf(err, errlen, "out of memory for a %d x %d image", r->cam.width, r->cam.height);
        isf_renderer_destroy(r);
        return NULL;
    }
    if (surface->nparams) memcpy(r->params, surface->params, surface->nparams * sizeof(double));
    r->pu_len = norm3(r->cam.pu);
    if (surface->lod) {
        /* g . p - c = lod pixel footprints at p's depth (t = forward . (p - eye); a pixel at depth t is
         * t * pu_len wide); all 0 without a level of detail: the exact surface */
        double *g = r->params + surface->lod_index, k = o.lod * r->pu_len;
        for (int i = 0; i < 3; i++) g[i] = k * r->cam.forward[i];
        g[3] = g[0] * r->cam.o[0] + g[1] * r->cam.o[1] + g[2] * r->cam.o[2];
    }
    double ll = norm3(shading->light_dir);
    for (int i = 0; i < 3; i++) r->light[i] = ll > 0 ? shading->light_dir[i] / ll : -r->cam.forward[i];
    r->max_queue = o.max_queue ? o.max_queue : 8 * npix + 4096;
    r->compact_at = o.max_records ? o.max_records : 2 * npix > (1u << 17) ? 2 * npix : (1u << 17);
    {
        uint64_t bytes = o.max_queue_bytes ? o.max_queue_bytes : ISF_DEFAULT_QUEUE_BYTES;
        if (bytes / sizeof(cell) < r->max_queue) r->max_queue = bytes / sizeof(cell);
        if (r->max_queue < 1) r->max_queue = 1;
    }
    for (int i = 0; i < r->nworkers; i++) {
        r->w[i].max_cells = r->max_queue / (size_t)r->nworkers;
        if (r->w[i].max_cells < 1) r->w[i].max_cells = 1;
    }
    /* record 0: the background */
    rec_new(&r->w[0]);
    if (r->nrecords < 1) {
        snprintf(err, errlen, "out of memory");
        isf_renderer_destroy(r);
        return NULL;
    }
    record *bg = rec_at(r, 0);
    for (int i = 0; i < 3; i++) {
        bg->rgb[i] = (float)shading->background[i];
        bg->normal[i] = 0;
    }
    bg->depth = INFINITY;
    bg->variance = 0;

    r->st.method = o.method;
    r->st.width = r->cam.width;
    r->st.height = r->cam.height;
    r->st.cell_bytes = sizeof(cell);
    if (o.t_far > o.t_near && o.t_near > 0) {
        r->t_near = o.t_near;
        r->t_far = o.t_far;
    } else if (!bounds || !planes_from_bounds(r, bounds)) {
        planes_from_slices(r, view);
    }
    r->st.t_near = r->t_near;
    r->st.t_far = r->t_far;
    for (int l = 0; l <= MAX_LEVEL; l++) r->t_h[l] = ldexp(r->t_far - r->t_near, -l);
    /* the tests of the planes are not the renderer's */
    r->w[0].c.raa_evals = r->w[0].c.cells_discarded = r->w[0].c.live_nodes = 0;
    r->st.threads = r->nworkers;
    r->st.lod = surface->lod ? o.lod : 0;
    gang_start(r);
    return r;
}

void isf_renderer_destroy(isf_renderer *r) {
    if (!r) return;
    if (r->locks_made) gang_stop(r);
    if (r->chunks)
        for (size_t i = 0; i < MAX_CHUNKS; i++) free(r->chunks[i]);
    free(r->chunks);
    for (int i = 0; i < r->nworkers_made; i++) worker_free(&r->w[i]);
    free(r->w);
    free(r->pix);
    free(r->ss_rgb);
    free(r->params);
    free(r->curve);
    isf_specs_destroy(r->plain_specs);
    if (r->locks_made) {
        pthread_mutex_destroy(&r->mu);
        pthread_mutex_destroy(&r->rec_mu);
        pthread_mutex_destroy(&r->curve_mu);
        pthread_mutex_destroy(&r->pool_mu);
        pthread_cond_destroy(&r->pool_cv);
        pthread_mutex_destroy(&r->gang_mu);
        pthread_cond_destroy(&r->gang_go);
        pthread_cond_destroy(&r->gang_end);
    }
    void (*on_destroy)(void *) = r->on_destroy;
    void *arg = r->on_destroy_arg;
    free(r);
    if (on_destroy) on_destroy(arg);
}

void isf__renderer_on_destroy(isf_renderer *r, void (*fn)(void *), void *arg) {
    r->on_destroy = fn;
    r->on_destroy_arg = arg;
}

char *isf__renderer_message(isf_renderer *r) { return r->message; }

/* Adds the refiners' counters of a step into the stats. */
static void merge_counters(isf_renderer *r) {
    isf_stats *st = &r->st;
    uint64_t peak = 0;
    for (int i = 0; i < r->nworkers; i++) {
        worker *w = &r->w[i];
        counters *c = &w->c;
        st->iterations += c->iterations;
        st->cells_pushed += c->cells_pushed;
        st->cells_discarded += c->cells_discarded;
        st->leaves += c->leaves;
        st->march_steps += c->march_steps;
        st->raa_evals += c->raa_evals;
        st->point_evals += c->point_evals;
        st->value_evals += c->value_evals;
        st->records += c->records;
        st->queue_dropped += c->queue_dropped;
        st->marches_cut += c->marches_cut;
        st->band_leaves += c->band_leaves;
        st->band_searches += c->band_searches;
        st->halves_excluded += c->halves_excluded;
        st->live_nodes += c->live_nodes;
        st->steals += c->steals;
        st->cells_stolen += c->cells_stolen;
        if (c->max_level > st->max_level) st->max_level = c->max_level;
        if (c->max_t_level > st->max_t_level) st->max_t_level = c->max_t_level;
        memset(c, 0, sizeof *c);
        peak += w->peak_queue;
    }
    /* (several refiners: the sum of their peaks, at most max_queue) */
    if (peak > st->peak_queue) st->peak_queue = peak;
    st->peak_queue_bytes = st->peak_queue * sizeof(cell);
}

int isf_renderer_step(isf_renderer *r, uint64_t max_iterations, double max_seconds) {
    if (!r) return 1;
    pthread_mutex_lock(&r->mu);
    double t0 = now_seconds();
    uint64_t oct0, skip0;
    isf_noise_counters(&oct0, &skip0);
    if (!r->started) {
        r->started = 1;
        if (r->opt.method == ISF_METHOD_PROGRESSIVE && !r->empty) start_progressive(&r->w[0]);
    }
    int done = r->st.done;
    r->step_budget = max_iterations;
    r->step_deadline = max_seconds > 0 ? t0 + max_seconds : 0;
    atomic_store(&r->step_iterations, 0);
    while (!done) {
        atomic_store(&r->stop, STOP_NONE);
        int why = run_workers(r);
        if (why == STOP_COMPACT) {
            compact_records(r);
            continue;
        }
        if (why == STOP_DONE) done = 1;
        break;
    }
    uint64_t npix = (uint64_t)r->cam.width * r->cam.height;
    size_t queued = 0;
    for (int i = 0; i < r->nworkers; i++) queued += r->w[i].ncells;
    if (r->opt.method == ISF_METHOD_PROGRESSIVE ? queued == 0 : atomic_load(&r->ray_next) >= npix) done = 1;
    if (r->empty) done = 1;
    if (atomic_load(&r->cancel)) r->st.cancelled = 1;
    merge_counters(r);
    r->st.done = done;
    float top = 0;
    uint64_t queue_bytes = 0, spec_bytes = 0, tnode_bytes = 0;
    r->st.specs = r->st.spec_bytes = r->st.specs_refused = 0;
    for (int i = 0; i < r->nworkers; i++) {
        worker *w = &r->w[i];
        if (queue_top(w) > top) top = queue_top(w);
        queue_bytes += w->nchunks * sizeof(qchunk);
        tnode_bytes += w->ntchunks * TNODE_CHUNK * sizeof(tnode);
        if (w->specs) {
            r->st.specs += isf_specs_count(w->specs);
            r->st.spec_bytes += isf_specs_bytes(w->specs);
            r->st.specs_refused += isf_specs_refused(w->specs);
            spec_bytes += isf_specs_bytes(w->specs);
        }
    }
    r->st.top_variance = top;
    r->st.records_live = r->nrecords; /* less the indices the refiners hold and have not used */
    for (int i = 0; i < r->nworkers; i++) r->st.records_live -= r->w[i].rec_end - r->w[i].rec_next;
    uint64_t mem = npix * sizeof(uint32_t) + (uint64_t)((r->nrecords + CHUNK - 1) / CHUNK) * CHUNK * sizeof(record) +
                   (uint64_t)((r->nrecords + CHUNK - 1) / CHUNK) * sizeof(record *) + queue_bytes + r->curve_cap * sizeof(float) +
                   (r->ss_rgb ? 3 * npix * sizeof(float) : 0) + spec_bytes + tnode_bytes;
    if (mem > r->st.memory_bytes) r->st.memory_bytes = mem;
    r->st.seconds += now_seconds() - t0;
    uint64_t oct1, skip1;
    isf_noise_counters(&oct1, &skip1);
    r->st.octaves_evaluated += oct1 - oct0;
    r->st.octaves_skipped += skip1 - skip0;
    pthread_mutex_unlock(&r->mu);
    return done;
}

void isf_renderer_cancel(isf_renderer *r) {
    if (r) atomic_store(&r->cancel, 1);
}

isf_status isf_renderer_stats(isf_renderer *r, isf_stats *s) {
    if (!r || !s) return ISF_ERROR_ARGUMENT;
    pthread_mutex_lock(&r->mu);
    *s = r->st;
    pthread_mutex_unlock(&r->mu);
    return ISF_OK;
}

const float *isf_renderer_variance_curve(isf_renderer *r, size_t *n) {
    *n = r->curve_n;
    return r->curve;
}

void isf_renderer_snapshot(isf_renderer *r, const isf_image *out) {
    pthread_mutex_lock(&r->mu);
    show_queued(r); /* (the queued cells' pixels: rendered when first looked at) */
    merge_counters(r);
    size_t npix = (size_t)r->cam.width * r->cam.height;
    for (size_t p = 0; p < npix; p++) {
        uint32_t idx = r->pix[p];
        const record *rec = rec_at(r, idx);
        if (out->rgb) {
            const float *c = r->ss_rgb && p < r->ray_next ? r->ss_rgb + 3 * p : rec->rgb;
            for (int i = 0; i < 3; i++) out->rgb[3 * p + i] = c[i];
        }
        if (out->depth) out->depth[p] = rec->depth;
        if (out->normal)
            for (int i = 0; i < 3; i++) out->normal[3 * p + i] = rec->normal[i];
        if (out->variance) out->variance[p] = rec->variance;
        if (out->coverage) out->coverage[p] = idx != 0 ? 1.0f : 0.0f;
    }
    pthread_mutex_unlock(&r->mu);
}
