/*
 * The progressive refinement renderer (Gamito & Maddock 2005, sections 2.2 to 2.5) and the ray-casting
 * baseline.
 *
 * Buffers: each pixel holds the index of a shading record (4 bytes a pixel); a record is written once,
 * for every cell that is rendered (its shade, depth, normal and variance at its centre), and record 0 is
 * the background.  Rendering a cell writes its record's index into the pixels whose centres lie in its
 * projection, so children overwrite their parent and the buffer always holds the best image so far; a
 * snapshot resolves indices into the AOVs.  Records live in chunks that never move, so a reader needs
 * only the index buffer to be consistent.
 *
 * Cells (40 bytes): the image-plane intervals [ua, ub] x [va, vb] as floats (they are dyadic fractions of
 * the image size, exact in a float), the variance <f> (the priority), three ids for pruning (below) and
 * the depth as a node of the binary tree of t-splits: level L, index i (8 and 56 bits of one word),
 * t in [t_near + i h, t_near + (i + 1) h], h = (t_far - t_near) / 2^L.  Depth marching walks that tree (fig. 3) without rounding drift.
 *
 * Pruning (isf/spec.h, docs/renderer.md "Pruning"): each cell carries two specialisations of the
 * surface: spec, which holds over the cell, and col, which holds over its column behind it (its image
 * rectangle from its near depth to t_far).  A cell is tested with its parent's spec and keeps what the
 * test decides; marching and the rays of leaves leave the cell, so they use col (refined per block as
 * the march descends).  A cell that reaches t_far has col = spec.
 */
#include "isf/render.h"
#include "isf_api_internal.h"

#include "isf/noise.h"
#include "isf/spec.h"

#include <float.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* The phases of a render that a profile tells apart (BENCHMARKS.md, "Where the time goes"): kernel
 * calls (test_cell, value_at, the point kernel), queue operations, marching, shading, pixel writes.
 * Kept out of line so that perf attributes their own time to them; a call costs nanoseconds against
 * the microseconds of a kernel. */
#define PROFILED __attribute__((noinline))

#define MAX_LEVEL ISF_MAX_T_LEVEL /* t-tree depth: index * h stays exact in a double */
#define MARCH_BUDGET 4096 /* tests in one march (march, below) */
#define CHUNK_BITS 16
#define CHUNK (1u << CHUNK_BITS)

typedef struct cell {
    float ua, ub, va, vb;
    float var;
    uint32_t spec, col;   /* specialisations (PLAIN: the plain kernels) */
    uint32_t tnode;       /* its t-ancestry (below) */
    uint64_t index : 56;  /* < 2^52 */
    uint64_t level : 8;   /* <= 52 */
} cell;

/* The t-ancestry of the cells: a node per t-split, the split cell's t-block (level, index) and its
 * specialisation, which holds over its image rectangle and every block inside; a cell's node is the
 * deepest whose block holds the cell's and whose rectangle holds its own.  A march tests a block behind
 * its cell under the deepest ancestor that holds the block.  Node 0 is the root (the whole depth).  The
 * nodes live for the render, bounded (then cells keep their parent's node). */
typedef struct tnode {
    uint64_t index;
    uint32_t level, spec;
    uint32_t parent; /* UINT32_MAX for the root */
} tnode;

#define PLAIN UINT32_MAX /* no specialisation: the plain kernels */

typedef struct record {
    float rgb[3];
    float depth;
    float normal[3];
    float variance;
} record;

struct isf_renderer {
    isf_camera cam;
    isf_shading shade;
    isf_render_options opt;
    isf_point_fn point;
    isf_raa_fn raa;
    isf_value_fn value;
    isf_raa_spec_fn raa_spec;
    isf_point_spec_fn point_spec;
    isf_value_spec_fn value_spec;
    isf_specs *specs;   /* NULL: no pruning */
    uint8_t *decided;   /* the rAA kernel's decisions, ISF_CHOICE_BOTH between tests */
    uint32_t root_spec; /* 0 with pruning, else PLAIN */
    uint32_t root_live; /* the nodes the output uses (for live_nodes without pruning) */
    tnode *tnodes;      /* with pruning */
    size_t ntnodes, tnodes_cap, max_tnodes;
    double *params;
    double pu_len;     /* |pu|: a pixel's width at depth 1 */
    double light[3];   /* unit, towards the light */
    double t_near, t_far;
    int empty;         /* nothing can be in view */

    uint32_t *pix;     /* record index per pixel */
    record **chunks;
    size_t nchunks, nrecords;
    size_t compact_at; /* progressive: records kept before the unreferenced ones are dropped */

    cell *heap;
    size_t heap_n, heap_cap, max_queue;

    uint64_t ray_next; /* ray caster: the next pixel */
    float *ss_rgb;     /* the reference's supersampled colour (samples > 1), 3 floats a pixel */

    float *curve;
    size_t curve_n, curve_cap;

    isf_stats st;
    pthread_mutex_t mu;
    atomic_int cancel;
    /* the C API (api.c): the message of its last failure on this renderer, and what to call when it
     * is destroyed (the surface's reference) */
    char message[ISF_RENDERER_MESSAGE_SIZE];
    void (*on_destroy)(void *);
    void *on_destroy_arg;
    int started;
};

/* ---------------------------------------------------------------------------------------------- */
/* small helpers                                                                                  */

static double now_seconds(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}
static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static double norm3(const double a[3]) { return sqrt(dot3(a, a)); }

void isf_render_options_default(isf_render_options *o) {
    memset(o, 0, sizeof *o);
    o->method = ISF_METHOD_PROGRESSIVE;
    o->leaf_depth = 1.0;
    o->refine_leaves = 2;
    o->ray_tolerance = 1.0 / 16;
}

const isf_camera *isf_renderer_camera(const isf_renderer *r) { return &r->cam; }

/* ---------------------------------------------------------------------------------------------- */
/* records and pixels                                                                             */

static record *rec_at(isf_renderer *r, uint32_t i) { return &r->chunks[i >> CHUNK_BITS][i & (CHUNK - 1)]; }

/* A new record; returns its index, or 0 (the background) when out of memory or indices. */
static uint32_t rec_new(isf_renderer *r) {
    if (r->nrecords >= 0xFFFFFFF0u) return 0;
    size_t c = r->nrecords >> CHUNK_BITS;
    if (c >= r->nchunks) {
        record **n = realloc(r->chunks, (r->nchunks * 2 + 16) * sizeof *n);
        if (!n) return 0;
        memset(n + r->nchunks, 0, (r->nchunks + 16) * sizeof *n);
        r->chunks = n;
        r->nchunks = r->nchunks * 2 + 16;
    }
    if (!r->chunks[c]) {
        /* the chunk array is read by snapshots under the lock only, so growing it here is safe */
        r->chunks[c] = malloc(CHUNK * sizeof(record));
        if (!r->chunks[c]) return 0;
    }
    r->st.records++;
    return (uint32_t)r->nrecords++;
}

/* Records that no pixel shows any more (children overwrote their cell) are dropped once there are
 * compact_at records: the live ones are copied, in pixel order, into fresh chunks and the pixels
 * renumbered.  A record shared by a rectangle of pixels stays shared (its pixel's left or upper
 * neighbour has the same record); one whose pixels were split apart by its children's may be copied
 * more than once, so at most one record a pixel survives.  Only between iterations, when no index
 * is held anywhere but in the pixels, under the lock (snapshots wait).  When memory for the copy is
 * missing, the records are kept as they are and a compaction is tried again later. */
static void compact_records(isf_renderer *r) {
    size_t w = (size_t)r->cam.width, npix = w * (size_t)r->cam.height;
    size_t most = npix + 1 < r->nrecords ? npix + 1 : r->nrecords;
    size_t need = (most + CHUNK - 1) / CHUNK;
    record **nc = calloc(r->nchunks, sizeof *nc);
    uint32_t *row = malloc(2 * w * sizeof *row); /* the row above: old and new index per column */
    int ok = nc && row && need <= r->nchunks;
    for (size_t c = 0; ok && c < need; c++) ok = (nc[c] = malloc(CHUNK * sizeof(record))) != NULL;
    if (!ok) {
        if (nc)
            for (size_t c = 0; c < r->nchunks; c++) free(nc[c]);
        free(nc);
        free(row);
        r->compact_at += r->compact_at / 2;
        return;
    }
    uint32_t *up_old = row, *up_new = row + w, left_old = 0, left_new = 0;
    size_t n = 1;
    nc[0][0] = *rec_at(r, 0); /* the background */
    for (size_t p = 0; p < npix; p++) {
        size_t x = p % w;
        uint32_t old = r->pix[p], nw;
        if (old == 0)
            nw = 0;
        else if (x > 0 && old == left_old)
            nw = left_new;
        else if (p >= w && old == up_old[x])
            nw = up_new[x];
        else {
            nc[n >> CHUNK_BITS][n & (CHUNK - 1)] = *rec_at(r, old);
            nw = (uint32_t)n++;
        }
        r->pix[p] = nw;
        left_old = up_old[x] = old;
        left_new = up_new[x] = nw;
    }
    for (size_t c = 0; c < r->nchunks; c++) free(r->chunks[c]);
    free(r->chunks);
    free(row);
    r->chunks = nc;
    r->nrecords = n;
    if (r->compact_at < 2 * n) r->compact_at = 2 * n;
    r->st.compactions++;
}

/* pixels whose centres (i + 1/2) lie in [a, b) */
static void pixel_span(double a, double b, int n, int *lo, int *hi) {
    int l = (int)ceil(a - 0.5), h = (int)ceil(b - 0.5);
    if (l < 0) l = 0;
    if (h > n) h = n;
    *lo = l;
    *hi = h;
}

static PROFILED void fill(isf_renderer *r, double ua, double ub, double va, double vb, uint32_t rec) {
    int i0, i1, j0, j1;
    pixel_span(ua, ub, r->cam.width, &i0, &i1);
    pixel_span(va, vb, r->cam.height, &j0, &j1);
    for (int j = j0; j < j1; j++) {
        uint32_t *row = r->pix + (size_t)j * r->cam.width;
        for (int i = i0; i < i1; i++) row[i] = rec;
    }
}

/* ---------------------------------------------------------------------------------------------- */
/* values along a ray                                                                             */

/* The point kernel at x under the specialisation spec (which must hold at x). */
static void point_at(isf_renderer *r, uint32_t spec, const double x[3], double out[4]) {
    r->st.point_evals++;
    if (spec == PLAIN)
        r->point(x, r->params, out);
    else
        r->point_spec(x, r->params, isf_specs_get(r->specs, spec), out);
}

/* f at o + t d, by the value kernel (or the point kernel's value), under spec. */
static PROFILED double value_at(isf_renderer *r, uint32_t spec, const double d[3], double t) {
    double x[3] = {r->cam.o[0] + t * d[0], r->cam.o[1] + t * d[1], r->cam.o[2] + t * d[2]};
    if (spec != PLAIN) {
        r->st.value_evals++;
        return r->value_spec(x, r->params, isf_specs_get(r->specs, spec));
    }
    if (r->value) {
        r->st.value_evals++;
        return r->value(x, r->params);
    }
    double out[4];
    point_at(r, spec, x, out);
    return out[0];
}

/* A root of f along o + t d in [a, b], where fa = f(a) and fb = f(b) have opposite signs: the Illinois
 * variant of regula falsi (bisection where the secant leaves the bracket), until the bracket is at
 * most tol long or after maxit evaluations. */
static PROFILED double refine_root(isf_renderer *r, uint32_t spec, const double d[3], double a, double b, double fa,
                                   double fb, double tol, int maxit) {
    int side = 0;
    double c = 0.5 * (a + b);
    for (int it = 0; it < maxit && b - a > tol; it++) {
        c = (a * fb - b * fa) / (fb - fa);
        if (!(c > a && c < b)) c = 0.5 * (a + b);
        if (!(c > a && c < b)) break; /* the bracket is down to adjacent doubles */
        double fc = value_at(r, spec, d, c);
        if (fc == 0 || isnan(fc)) return c;
        if ((fc < 0) == (fb < 0)) {
            b = c, fb = fc;
            if (side == -1) fa *= 0.5;
            side = -1;
        } else {
            a = c, fa = fc;
            if (side == 1) fb *= 0.5;
            side = 1;
        }
    }
    return fabs(fa) < fabs(fb) ? a : b;
}

/* ---------------------------------------------------------------------------------------------- */
/* shading (section 2.4)                                                                          */

/* The colour (Blinn-Phong, two-sided) of the point x with the gradient g, and the unit normal (0 when
 * the gradient is unusable). */
static PROFILED void shade_color(const isf_renderer *r, const double x[3], const double g[3], float rgb[3], float normal[3]) {
    double to_eye[3] = {r->cam.o[0] - x[0], r->cam.o[1] - x[1], r->cam.o[2] - x[2]};
    double dist = norm3(to_eye);
    double V[3];
    for (int i = 0; i < 3; i++) V[i] = dist > 0 ? to_eye[i] / dist : -r->cam.forward[i];
    double gl = norm3(g);
    double n[3] = {0, 0, 0};
    double ns[3];
    if (gl > 0 && isfinite(gl)) {
        for (int i = 0; i < 3; i++) n[i] = g[i] / gl;
        double s = dot3(n, V) < 0 ? -1.0 : 1.0; /* two-sided: the side that faces the eye */
        for (int i = 0; i < 3; i++) ns[i] = s * n[i];
    } else {
        for (int i = 0; i < 3; i++) ns[i] = V[i]; /* no usable gradient: face the eye */
    }
    double diff = dot3(ns, r->light);
    if (diff < 0) diff = 0;
    double spec = 0;
    if (r->shade.specular > 0 && diff > 0) {
        double h[3] = {r->light[0] + V[0], r->light[1] + V[1], r->light[2] + V[2]};
        double hl = norm3(h);
        double nh = hl > 0 ? dot3(ns, h) / hl : 0;
        if (nh > 0) spec = r->shade.specular * pow(nh, r->shade.shininess);
    }
    for (int i = 0; i < 3; i++) {
        double c = r->shade.albedo[i] * (r->shade.ambient + diff * r->shade.light_color[i]) + spec * r->shade.light_color[i];
        rgb[i] = isfinite(c) ? (float)c : 0.0f;
        if (normal) normal[i] = (float)n[i];
    }
}

/* Shades the point x with the gradient g; writes a record. */
static PROFILED uint32_t shade_point(isf_renderer *r, const double x[3], const double g[3], double variance) {
    uint32_t idx = rec_new(r);
    if (idx == 0) return 0;
    record *rec = rec_at(r, idx);
    shade_color(r, x, g, rec->rgb, rec->normal);
    double to_eye[3] = {r->cam.o[0] - x[0], r->cam.o[1] - x[1], r->cam.o[2] - x[2]};
    rec->depth = (float)norm3(to_eye);
    rec->variance = isfinite(variance) ? (float)variance : FLT_MAX;
    return idx;
}

/* ---------------------------------------------------------------------------------------------- */
/* cells                                                                                          */

static void cell_t(const isf_renderer *r, uint32_t level, uint64_t index, double *ta, double *tb) {
    double h = ldexp(r->t_far - r->t_near, -(int)level);
    *ta = r->t_near + (double)index * h;
    *tb = (index + 1 == (1ull << level)) ? r->t_far : r->t_near + (double)(index + 1) * h;
}

/* Evaluates the rAA kernel over a cell under the specialisation spec (which must hold over it); returns
 * 1 when 0 may lie in the range; *var = <f>.  With refined, *refined = spec refined by what this test
 * decided when it returns 1 (it holds over this cell; a cell that is excluded needs none), else spec. */
static PROFILED int test_cell(isf_renderer *r, uint32_t spec, double ua, double ub, double va, double vb, double ta,
                              double tb, float *var, uint32_t *refined) {
    isf_raa xyz[3], f;
    isf_cell_coords(&r->cam, ua, ub, va, vb, ta, tb, xyz);
    int decided = 0;
    if (spec == PLAIN) {
        r->raa(xyz, r->params, &f);
        r->st.live_nodes += r->root_live;
    } else {
        decided = r->raa_spec(xyz, r->params, isf_specs_get(r->specs, spec), r->decided, &f);
        r->st.live_nodes += isf_specs_live(r->specs, spec);
    }
    r->st.raa_evals++;
    double rad = isf_raa_radius(&f);
    *var = (float)rad;
    int hit = isf_raa_may_contain_zero(&f);
    if (refined) *refined = spec;
    if (decided) {
        if (hit && refined)
            *refined = isf_specs_refine(r->specs, spec, r->decided); /* (clears r->decided) */
        else
            memset(r->decided, ISF_CHOICE_BOTH, isf_specs_nchoices(r->specs));
    }
    if (hit) return 1;
    r->st.cells_discarded++;
    return 0;
}

/* The last cell of its level in depth: it reaches t_far. */
static int reaches_far(const cell *c) { return c->index + 1 == (1ull << c->level); }

/* The deepest ancestor at or above node n whose block holds the block (level, index). */
static uint32_t tnode_holding(const isf_renderer *r, uint32_t n, uint32_t level, uint64_t index) {
    while (n != UINT32_MAX) {
        const tnode *t = &r->tnodes[n];
        if (t->level <= level && (index >> (level - t->level)) == t->index) return n;
        n = t->parent;
    }
    return 0;
}

/* A node for the t-split of c (its children's); c's own when the ancestry is full. */
static uint32_t tnode_split(isf_renderer *r, const cell *c) {
    if (!r->tnodes || c->spec == PLAIN) return c->tnode;
    if (r->ntnodes == r->tnodes_cap) {
        if (r->tnodes_cap >= r->max_tnodes) return c->tnode;
        size_t cap = r->tnodes_cap * 2;
        if (cap > r->max_tnodes) cap = r->max_tnodes;
        tnode *t = realloc(r->tnodes, cap * sizeof *t);
        if (!t) return c->tnode;
        r->tnodes = t;
        r->tnodes_cap = cap;
    }
    tnode *t = &r->tnodes[r->ntnodes];
    t->index = c->index;
    t->level = c->level;
    t->spec = c->spec;
    t->parent = c->tnode;
    return (uint32_t)r->ntnodes++;
}

/* Tests c under its spec (its parent's), which it refines; a cell that reaches t_far has its column's. */
static int test(isf_renderer *r, cell *c) {
    double ta, tb;
    cell_t(r, c->level, c->index, &ta, &tb);
    int hit = test_cell(r, c->spec, c->ua, c->ub, c->va, c->vb, ta, tb, &c->var, &c->spec);
    if (reaches_far(c)) c->col = c->spec;
    return hit;
}

/* How first_root (the ray caster, below) accepts an interval. */
enum {
    ROOT_RAY,   /* the ray caster: the first interval of ray_tolerance footprints */
    ROOT_LEAF,  /* a progressive leaf without a sign change near it: the ray caster's rule at 1/16 of
                   a footprint (an exact rule costs twice as much where the surface has detail finer
                   than a pixel, for a coverage that differs at a few silhouette pixels in 10^4) */
    ROOT_EXACT  /* the reference: a sign change within 2^-16 footprints, or 2^-40 of the depth */
};

static int first_root(isf_renderer *r, uint32_t spec, double u, double v, int mode, const double d[3], double t_start,
                      double *t_hit, float *var_hit);

/* Renders a cell into a record that its pixels then show: shaded at its centre (eq. 11); a leaf (with
 * refine_leaves) where the ray through the one pixel centre it covers meets the surface. */
/* Shades the point x (the point kernel's gradient, under spec, which holds at x) and shows it in the
 * pixels of c. */
static void shade_cell_at(isf_renderer *r, const cell *c, uint32_t spec, const double x[3], double variance) {
    double out[4];
    point_at(r, spec, x, out);
    fill(r, c->ua, c->ub, c->va, c->vb, shade_point(r, x, out + 1, variance));
}

static void render_cell(isf_renderer *r, const cell *c, int leaf) {
    int i0, i1, j0, j1;
    pixel_span(c->ua, c->ub, r->cam.width, &i0, &i1);
    pixel_span(c->va, c->vb, r->cam.height, &j0, &j1);
    if (i0 >= i1 || j0 >= j1) return; /* no pixel centre inside: nothing to show */
    double ta, tb;
    cell_t(r, c->level, c->index, &ta, &tb);
    double u0 = 0.5 * ((double)c->ua + c->ub), v0 = 0.5 * ((double)c->va + c->vb), t0 = 0.5 * (ta + tb);
    uint32_t spec = c->spec; /* holds at the point shaded: the cell's centre, or where its pixel's ray meets f */
    if (leaf && r->opt.refine_leaves && i1 == i0 + 1 && j1 == j0 + 1) {
        u0 = i0 + 0.5;
        v0 = j0 + 0.5;
        double d[3];
        for (int i = 0; i < 3; i++) d[i] = u0 * r->cam.pu[i] + v0 * r->cam.pv[i] + r->cam.pt[i];
        /* Every depth in front of the leaf was excluded, so the first root along this ray lies at
         * ta or behind; as ranges are conservative, a leaf that passes its test often lies a little in
         * front of the surface.  Look for the sign change in the leaf, then in 1, 2 and 4 leaf depths
         * behind it. */
        double len = tb - ta, a = ta, fa = value_at(r, c->col, d, ta);
        int found = 0;
        for (int k = 0; k < 4 && !isnan(fa); k++) {
            double b = ta + len * (double)(1 << k), fb = value_at(r, c->col, d, b);
            if (isnan(fb)) break;
            if ((fa < 0) != (fb < 0)) {
                t0 = refine_root(r, c->col, d, a, b, fa, fb, 1e-3 * len, 8);
                found = 1;
                break;
            }
            a = b, fa = fb;
        }
        if (!found && r->opt.refine_leaves >= 2) {
            /* No sign change near the leaf: the pixel's ray may graze the surface, meet it farther
             * behind, or miss it (a leaf that passes its test is only "may hold the surface").  The
             * ray caster's test from the leaf on decides: shaded at the first root, or background;
             * so that the finished image covers what the ray caster's does.  It runs where the leaves
             * miss the surface: at silhouettes, and where it has detail finer than a pixel. */
            double t;
            float var;
            if (!first_root(r, c->col, u0, v0, ROOT_LEAF, d, ta, &t, &var)) {
                fill(r, c->ua, c->ub, c->va, c->vb, 0);
                return;
            }
            t0 = t;
        }
        if (!(t0 >= ta && t0 <= tb)) spec = c->col; /* behind the leaf: its column's */
    }
    double x[3];
    for (int i = 0; i < 3; i++) x[i] = r->cam.o[i] + t0 * (u0 * r->cam.pu[i] + v0 * r->cam.pv[i] + r->cam.pt[i]);
    shade_cell_at(r, c, spec, x, c->var);
}

/* The extents of eq. 9 (without the factors of 2), and the pixel footprint at the cell's depth. */
static void extents(const isf_renderer *r, const cell *c, double *wu, double *wv, double *wt, double *foot) {
    double ta, tb;
    cell_t(r, c->level, c->index, &ta, &tb);
    double u0 = 0.5 * ((double)c->ua + c->ub), v0 = 0.5 * ((double)c->va + c->vb);
    double t0 = 0.5 * (ta + tb), te = 0.5 * (tb - ta);
    double d0[3];
    for (int i = 0; i < 3; i++) d0[i] = u0 * r->cam.pu[i] + v0 * r->cam.pv[i] + r->cam.pt[i];
    *wu = t0 * 0.5 * ((double)c->ub - c->ua) * r->pu_len;
    *wv = t0 * 0.5 * ((double)c->vb - c->va) * r->pu_len; /* |pv| = |pu| */
    *wt = te * norm3(d0);
    *foot = t0 * r->pu_len;
}

/* ---------------------------------------------------------------------------------------------- */
/* the priority queue: a binary max-heap on <f>                                                   */

static PROFILED void heap_push(isf_renderer *r, const cell *c) {
    if (r->heap_n >= r->max_queue) {
        r->st.queue_dropped++; /* full: the cell stays as it was rendered, at its coarser level */
        return;
    }
    if (r->heap_n == r->heap_cap) {
        size_t cap = r->heap_cap ? r->heap_cap * 2 : 1024;
        if (cap > r->max_queue) cap = r->max_queue;
        cell *h = realloc(r->heap, cap * sizeof *h);
        if (!h) {
            r->st.queue_dropped++;
            return;
        }
        r->heap = h;
        r->heap_cap = cap;
    }
    size_t i = r->heap_n++;
    while (i > 0) {
        size_t p = (i - 1) / 2;
        if (!(r->heap[p].var < c->var)) break;
        r->heap[i] = r->heap[p];
        i = p;
    }
    r->heap[i] = *c;
    r->st.cells_pushed++;
    if (r->heap_n > r->st.peak_queue) {
        r->st.peak_queue = r->heap_n;
        r->st.peak_queue_bytes = r->heap_n * sizeof(cell);
    }
}

static PROFILED cell heap_pop(isf_renderer *r) {
    cell top = r->heap[0];
    cell last = r->heap[--r->heap_n];
    size_t i = 0, n = r->heap_n;
    while (1) {
        size_t l = 2 * i + 1;
        if (l >= n) break;
        size_t m = (l + 1 < n && r->heap[l + 1].var > r->heap[l].var) ? l + 1 : l;
        if (!(r->heap[m].var > last.var)) break;
        r->heap[i] = r->heap[m];
        i = m;
    }
    if (n > 0) r->heap[i] = last;
    return top;
}

/* ---------------------------------------------------------------------------------------------- */
/* depth marching (section 2.3, fig. 3)                                                           */

/* c, at level L and index i, cannot hold the surface.  Finds the first cell behind it, at the same
 * level and with the same image-plane extent, that may: depth first along the t-tree, testing the
 * largest block that starts where the search stands and skipping the whole block when it is empty.
 * At most MARCH_BUDGET tests: where the ranges of the blocks stay loose (a cell wide in the image
 * plane and thin in depth, whose affine form loses the product of the two extents, with the surface
 * barely outside it: a plane seen edge-on), a march could walk the whole depth in cells of the first
 * cell's thinness, 10^8 tests and more (docs/robustness.md, "Deep subdivision").  Then it stops at
 * index j, the first cell not yet excluded, and returns 2 with c->index = j. Returns 1 with c updated, or 0 when nothing lies behind. */
static PROFILED int march(isf_renderer *r, cell *c) {
    uint32_t k = c->level;
    uint64_t end = 1ull << k;
    uint64_t j = c->index + 1;
    uint64_t steps = 0;
    /* the blocks that passed, per level, with their refined specialisations: a block inside one of them
     * is tested under it (else under c's column's) */
    uint64_t pass_index[MAX_LEVEL + 1];
    uint32_t pass_spec[MAX_LEVEL + 1];
    uint8_t pass_valid[MAX_LEVEL + 1];
    memset(pass_valid, 0, sizeof pass_valid);
    uint32_t col = c->col; /* holds behind c; the found cell's */
    while (j < end) {
        if (steps >= MARCH_BUDGET) {
            c->index = j;
            r->st.marches_cut++;
            return 2;
        }
        uint32_t l = k;
        uint64_t jj = j;
        while (l > 0 && (jj & 1) == 0) {
            jj >>= 1;
            l--;
        }
        while (1) {
            double ta, tb;
            cell_t(r, l, jj, &ta, &tb);
            float var;
            /* behind c: its column's, or its deepest t-ancestor's that holds the block; refined inside
             * each block that passes */
            uint32_t spec = c->col;
            uint32_t anc = r->tnodes ? tnode_holding(r, c->tnode, l, jj) : 0;
            int anc_level = anc ? (int)r->tnodes[anc].level : -1;
            if (anc) spec = r->tnodes[anc].spec;
            for (uint32_t m = l; m-- > 0 && (int)m > anc_level;)
                if (pass_valid[m] && pass_index[m] == jj >> (l - m)) {
                    spec = pass_spec[m];
                    break;
                }
            r->st.march_steps++;
            steps++;
            if (test_cell(r, spec, c->ua, c->ub, c->va, c->vb, ta, tb, &var, &spec)) {
                pass_valid[l] = 1, pass_index[l] = jj, pass_spec[l] = spec;
                if (jj + 1 == (1ull << l)) col = spec; /* a block that reaches t_far: its column's */
                if (l == k) {
                    if (r->tnodes) c->tnode = tnode_holding(r, c->tnode, k, jj);
                    c->index = jj;
                    c->var = var;
                    c->spec = spec;
                    c->col = col;
                    return 1;
                }
                l++;
                jj <<= 1;
            } else {
                j = (jj + 1) << (k - l);
                break;
            }
        }
    }
    return 0;
}

/* A child that passed its test, or that marching found: render it, then queue it unless it is a leaf. */
static void accept(isf_renderer *r, cell *c) {
    /* its k-d level: the widths are the image's halved an exact number of times */
    uint32_t depth = c->level + (uint32_t)ilogb((double)r->cam.width / ((double)c->ub - c->ua)) +
                     (uint32_t)ilogb((double)r->cam.height / ((double)c->vb - c->va));
    if (depth > r->st.max_level) r->st.max_level = depth;
    if (c->level > r->st.max_t_level) r->st.max_t_level = c->level;
    double wu, wv, wt, foot;
    extents(r, c, &wu, &wv, &wt, &foot);
    int uv_leaf = (c->ub - c->ua) <= 1.0f && (c->vb - c->va) <= 1.0f;
    int t_leaf = r->opt.leaf_depth <= 0 || 2 * wt <= r->opt.leaf_depth * foot || c->level >= MAX_LEVEL;
    int leaf = uv_leaf && t_leaf;
    render_cell(r, c, leaf);
    if (leaf)
        r->st.leaves++;
    else
        heap_push(r, c);
}

static void reject(isf_renderer *r, cell *c);

/* Halves c in the image plane (along u, or else v) and processes both halves, side by side: each that
 * passes its test is accepted, each that fails is marched behind. */
static void split_in_plane(isf_renderer *r, const cell *c, int along_u) {
    cell a = *c, b = *c;
    if (along_u) {
        float m = 0.5f * (c->ua + c->ub);
        a.ub = m;
        b.ua = m;
    } else {
        float m = 0.5f * (c->va + c->vb);
        a.vb = m;
        b.va = m;
    }
    if (test(r, &a)) accept(r, &a);
    else reject(r, &a);
    if (test(r, &b)) accept(r, &b);
    else reject(r, &b);
}

/* A cell whose march was cut (march returned 2) at c->index, everything in front excluded: one that
 * covers at most a pixel is decided by the ray caster's test along that pixel's ray from there (shaded
 * at the first root, or background); a larger one is halved in the image plane and each half processed
 * from there (its ranges are tighter). */
static void march_cut(isf_renderer *r, cell *c) {
    int i0, i1, j0, j1;
    pixel_span(c->ua, c->ub, r->cam.width, &i0, &i1);
    pixel_span(c->va, c->vb, r->cam.height, &j0, &j1);
    if (i0 >= i1 || j0 >= j1) return; /* no pixel centre: nothing to decide */
    if ((c->ub - c->ua) <= 1.0f && (c->vb - c->va) <= 1.0f) {
        double ta, tb, t, d[3], u0 = i0 + 0.5, v0 = j0 + 0.5;
        float var;
        cell_t(r, c->level, c->index, &ta, &tb);
        for (int i = 0; i < 3; i++) d[i] = u0 * r->cam.pu[i] + v0 * r->cam.pv[i] + r->cam.pt[i];
        r->st.leaves++;
        if (first_root(r, c->col, u0, v0, ROOT_LEAF, d, ta, &t, &var)) {
            double x[3];
            for (int i = 0; i < 3; i++) x[i] = r->cam.o[i] + t * d[i];
            shade_cell_at(r, c, c->col, x, var);
        } else {
            fill(r, c->ua, c->ub, c->va, c->vb, 0);
        }
        return;
    }
    split_in_plane(r, c, (c->ub - c->ua) >= (c->vb - c->va));
}

/* A child that failed its test: march behind it; paint the background where nothing is found. */
static void reject(isf_renderer *r, cell *c) {
    int found = march(r, c);
    if (found == 1)
        accept(r, c);
    else if (found == 2)
        march_cut(r, c);
    else
        fill(r, c->ua, c->ub, c->va, c->vb, 0);
}

/* One iteration: the cell at the top of the queue, split (eq. 9), its children processed. */
static void iterate(isf_renderer *r) {
    if (r->opt.variance_every && r->st.iterations % r->opt.variance_every == 0) {
        if (r->curve_n == r->curve_cap) {
            size_t cap = r->curve_cap ? 2 * r->curve_cap : 256;
            float *c = realloc(r->curve, cap * sizeof *c);
            if (c) r->curve = c, r->curve_cap = cap;
        }
        if (r->curve_n < r->curve_cap) r->curve[r->curve_n++] = r->heap[0].var;
    }
    cell c = heap_pop(r);
    r->st.iterations++;
    double wu, wv, wt, foot;
    extents(r, &c, &wu, &wv, &wt, &foot);
    int split_u = 0, split_v = 0;
    int uv_leaf = (c.ub - c.ua) <= 1.0f && (c.vb - c.va) <= 1.0f;
    if (uv_leaf || c.level >= MAX_LEVEL) {
        /* queued only for its depth (or at the level cap): split in t, or in the image plane when the
         * tree is at its deepest */
        if (c.level >= MAX_LEVEL) {
            if (uv_leaf) {
                r->st.leaves++;
                return;
            }
            split_u = wu >= wv;
            split_v = !split_u;
        }
    } else if (wt >= wu && wt >= wv) {
        /* t */
    } else if (wu >= wv) {
        split_u = 1;
    } else {
        split_v = 1;
    }
    if (split_u || split_v) {
        split_in_plane(r, &c, split_u);
    } else {
        cell front = c, back = c;
        front.tnode = back.tnode = tnode_split(r, &c);
        front.level = back.level = c.level + 1;
        front.index = 2 * c.index;
        back.index = 2 * c.index + 1;
        /* the front occludes the back: the back is looked at only when the front is empty */
        if (test(r, &front)) accept(r, &front);
        else if (test(r, &back)) accept(r, &back);
        else reject(r, &back);
    }
}

/* ---------------------------------------------------------------------------------------------- */
/* the ray caster                                                                                 */

/* The first root along the ray through the image point (u, v): o + t d, t in [t_start, t_far].
 * Intervals are taken front to back; one that the rAA kernel excludes holds no root, the others are
 * halved.  The ray caster (and a leaf) accepts the first interval that is at most ray_tolerance (1/16)
 * pixel footprints long.  The reference only accepts one whose ends have opposite signs once it is at
 * most 2^-16 footprints long, and halves the others on, down to 2^-40 of the depth (then a tangent:
 * the ranges cannot tell the surface from the ray): an early exit can miss neither a thin feature nor
 * a root in front of another.  A sign change is then refined with the value kernel to near machine
 * precision.  Returns 1 on a hit, with t and
 * the variance of the interval. */
static int first_root(isf_renderer *r, uint32_t spec, double u, double v, int mode, const double d[3], double t_start,
                      double *t_hit, float *var_hit) {
    struct {
        double a, b;
        uint32_t spec; /* holds over the interval (refined by its parent interval's test) */
    } stack[2 * MAX_LEVEL + 8];
    int sp = 0;
    stack[sp].a = t_start;
    stack[sp].b = r->t_far;
    stack[sp].spec = spec;
    sp++;
    double tol_px = mode == ROOT_RAY ? r->opt.ray_tolerance : mode == ROOT_LEAF ? 1.0 / 16 : 0x1p-16;
    int exact = mode == ROOT_EXACT;
    while (sp > 0) {
        sp--;
        double ta = stack[sp].a, tb = stack[sp].b;
        float var;
        uint32_t held; /* the interval's, refined by its test */
        if (!test_cell(r, stack[sp].spec, u, u, v, v, ta, tb, &var, &held)) continue;
        double tol = tol_px * tb * r->pu_len;
        double mid = 0.5 * (ta + tb);
        int last = !(mid > ta && mid < tb) || sp + 2 > (int)(sizeof stack / sizeof stack[0]) ||
                   (exact && tb - ta <= 0x1p-40 * tb);
        if (tb - ta <= tol || last) {
            double fa = value_at(r, held, d, ta), fb = value_at(r, held, d, tb);
            int change = (fa < 0) != (fb < 0) && !isnan(fa) && !isnan(fb);
            if (change || !exact || last) {
                *t_hit = change ? refine_root(r, held, d, ta, tb, fa, fb, 0x1p-50 * tb, 200) : mid;
                *var_hit = var;
                return 1;
            }
        }
        stack[sp].a = mid;
        stack[sp].b = tb;
        stack[sp].spec = held;
        sp++;
        stack[sp].a = ta;
        stack[sp].b = mid;
        stack[sp].spec = held;
        sp++;
    }
    return 0;
}

static void ray_dir(const isf_renderer *r, double u, double v, double d[3]) {
    for (int k = 0; k < 3; k++) d[k] = u * r->cam.pu[k] + v * r->cam.pv[k] + r->cam.pt[k];
}

/* One ray through the centre of pixel p; the reference with samples > 1 also averages the colour of
 * k x k rays over the pixel (its depth, normal and coverage stay those of the centre ray). */
static void cast_ray(isf_renderer *r, uint64_t p) {
    int i = (int)(p % r->cam.width), j = (int)(p / r->cam.width);
    int exact = r->opt.method == ISF_METHOD_REFERENCE;
    double u = i + 0.5, v = j + 0.5;
    double d[3], t;
    float var;
    ray_dir(r, u, v, d);
    uint32_t rec = 0;
    if (first_root(r, r->root_spec, u, v, exact ? ROOT_EXACT : ROOT_RAY, d, r->t_near, &t, &var)) {
        double x[3] = {r->cam.o[0] + t * d[0], r->cam.o[1] + t * d[1], r->cam.o[2] + t * d[2]};
        double out[4];
        point_at(r, PLAIN, x, out);
        rec = shade_point(r, x, out + 1, var);
        if (rec) rec_at(r, rec)->depth = (float)(t * norm3(d));
    }
    r->pix[p] = rec;
    if (r->ss_rgb) {
        /* the reference's supersampled colour: k x k rays spread evenly over the pixel */
        int k = r->opt.samples;
        double sum[3] = {0, 0, 0};
        for (int a = 0; a < k; a++)
            for (int b = 0; b < k; b++) {
                double us = i + (b + 0.5) / k, vs = j + (a + 0.5) / k;
                double ds[3], ts;
                float vars, rgb[3];
                ray_dir(r, us, vs, ds);
                if (first_root(r, r->root_spec, us, vs, ROOT_EXACT, ds, r->t_near, &ts, &vars)) {
                    double x[3] = {r->cam.o[0] + ts * ds[0], r->cam.o[1] + ts * ds[1], r->cam.o[2] + ts * ds[2]};
                    double out[4];
                    point_at(r, PLAIN, x, out);
                    shade_color(r, x, out + 1, rgb, NULL);
                } else {
                    for (int c = 0; c < 3; c++) rgb[c] = (float)r->shade.background[c];
                }
                for (int c = 0; c < 3; c++) sum[c] += rgb[c];
            }
        for (int c = 0; c < 3; c++) r->ss_rgb[3 * p + c] = (float)(sum[c] / (k * k));
    }
}

int isf_renderer_pick(isf_renderer *r, double u, double v, double *distance, double point[3]) {
    if (!r) return 0;
    pthread_mutex_lock(&r->mu);
    int hit = 0;
    if (!r->empty && isfinite(u) && isfinite(v)) {
        double d[3], t;
        float var;
        ray_dir(r, u, v, d);
        hit = first_root(r, r->root_spec, u, v, ROOT_EXACT, d, r->t_near, &t, &var);
        if (hit) {
            if (distance) *distance = t * norm3(d);
            if (point)
                for (int k = 0; k < 3; k++) point[k] = r->cam.o[k] + t * d[k];
        }
    }
    pthread_mutex_unlock(&r->mu);
    return hit;
}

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
                    if (test_cell(r, PLAIN, W * a / n, W * (a + 1) / n, H * b / n, H * (b + 1) / n, ta, tb, &var, NULL))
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
    r->st.cells_discarded = 0; /* these tests are not the renderer's */
    r->st.live_nodes = 0;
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
    if (!view || !shading || !surface || !surface->point || !surface->raa) {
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
    if (surface->nparams < 0 || (surface->nparams > 0 && !surface->params)) {
        snprintf(err, errlen, "invalid params");
        return NULL;
    }
    isf_renderer *r = calloc(1, sizeof *r);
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
    r->value = surface->value;
    r->root_spec = PLAIN;
    const isf_prune_info *pi = surface->prune;
    int can_prune = pi && pi->nchoices > 0 && pi->nodes > 0 && surface->raa_spec && surface->point_spec && surface->value_spec;
    if (can_prune) {
        uint8_t *c = calloc(pi->nchoices, 1), *live = malloc(((size_t)pi->nodes + 7) / 8);
        if (c && live) r->root_live = isf_prune_live(pi, c, live, 0);
        free(c);
        free(live);
        r->st.graph_nodes = pi->nodes;
    }
    if (can_prune && !o.no_prune) { /* (the ray caster and the reference prune along their rays too) */
        r->specs = isf_specs_create(pi, o.max_spec_bytes);
        r->decided = calloc(pi->nchoices, 1);
        if (!r->specs || !r->decided) {
            snprintf(err, errlen, "out of memory for the specialisations of the surface");
            isf_renderer_destroy(r);
            return NULL;
        }
        r->raa_spec = surface->raa_spec;
        r->point_spec = surface->point_spec;
        r->value_spec = surface->value_spec;
        r->root_spec = 0;
        r->tnodes_cap = 1024;
        r->tnodes = malloc(r->tnodes_cap * sizeof *r->tnodes);
        r->max_tnodes = (o.max_spec_bytes ? o.max_spec_bytes : (64ull << 20)) / sizeof(tnode);
        if (r->max_tnodes < 1) r->max_tnodes = 1;
        if (!r->tnodes) {
            snprintf(err, errlen, "out of memory for the specialisations of the surface");
            isf_renderer_destroy(r);
            return NULL;
        }
        r->tnodes[0] = (tnode){0, 0, 0, UINT32_MAX};
        r->ntnodes = 1;
    }
    r->params = calloc((size_t)surface->nparams + 1, sizeof(double));
    size_t npix = (size_t)r->cam.width * r->cam.height;
    r->pix = calloc(npix, sizeof *r->pix);
    if (o.method == ISF_METHOD_REFERENCE && o.samples > 1) r->ss_rgb = malloc(3 * npix * sizeof(float));
    if (!r->params || !r->pix || (o.method == ISF_METHOD_REFERENCE && o.samples > 1 && !r->ss_rgb)) {
        snprintf(err, errlen, "out of memory for a %d x %d image", r->cam.width, r->cam.height);
        isf_renderer_destroy(r);
        return NULL;
    }
    if (surface->nparams) memcpy(r->params, surface->params, surface->nparams * sizeof(double));
    pthread_mutex_init(&r->mu, NULL);
    atomic_init(&r->cancel, 0);
    r->pu_len = norm3(r->cam.pu);
    double ll = norm3(shading->light_dir);
    for (int i = 0; i < 3; i++) r->light[i] = ll > 0 ? shading->light_dir[i] / ll : -r->cam.forward[i];
    r->max_queue = o.max_queue ? o.max_queue : 8 * npix + 4096;
    r->compact_at = o.max_records ? o.max_records : 2 * npix > (1u << 17) ? 2 * npix : (1u << 17);
    {
        uint64_t bytes = o.max_queue_bytes ? o.max_queue_bytes : ISF_DEFAULT_QUEUE_BYTES;
        if (bytes / sizeof(cell) < r->max_queue) r->max_queue = bytes / sizeof(cell);
        if (r->max_queue < 1) r->max_queue = 1;
    }
    /* record 0: the background */
    rec_new(r);
    if (r->nrecords != 1) {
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
    r->st.raa_evals = 0;
    return r;
}

void isf_renderer_destroy(isf_renderer *r) {
    if (!r) return;
    for (size_t i = 0; i < r->nchunks; i++) free(r->chunks[i]);
    free(r->chunks);
    free(r->heap);
    free(r->pix);
    free(r->ss_rgb);
    free(r->params);
    free(r->curve);
    isf_specs_destroy(r->specs);
    free(r->decided);
    free(r->tnodes);
    if (r->st.width) pthread_mutex_destroy(&r->mu);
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

/* The first iteration's set-up: the root cell (the whole frustum). */
static void start(isf_renderer *r) {
    r->started = 1;
    if (r->opt.method != ISF_METHOD_PROGRESSIVE || r->empty) return;
    cell root = {.ua = 0.0f, .ub = (float)r->cam.width, .va = 0.0f, .vb = (float)r->cam.height, .var = 0.0f,
                 .spec = r->root_spec, .col = r->root_spec, .tnode = 0, .index = 0, .level = 0};
    if (test(r, &root)) accept(r, &root);
}

int isf_renderer_step(isf_renderer *r, uint64_t max_iterations, double max_seconds) {
    if (!r) return 1;
    pthread_mutex_lock(&r->mu);
    double t0 = now_seconds();
    uint64_t oct0, skip0;
    isf_noise_counters(&oct0, &skip0);
    if (!r->started) start(r);
    uint64_t n = 0;
    int done = r->st.done;
    while (!done) {
        if (r->opt.method == ISF_METHOD_PROGRESSIVE) {
            if (r->heap_n == 0) {
                done = 1;
                break;
            }
            if (r->nrecords >= r->compact_at) compact_records(r);
            iterate(r);
        } else {
            if (r->empty || r->ray_next >= (uint64_t)r->cam.width * r->cam.height) {
                done = 1;
                break;
            }
            cast_ray(r, r->ray_next++);
            r->st.iterations++;
        }
        n++;
        if (max_iterations && n >= max_iterations) break;
        if ((n & 63) == 0) {
            if (atomic_load(&r->cancel)) {
                r->st.cancelled = 1;
                break;
            }
            if (max_seconds > 0 && now_seconds() - t0 >= max_seconds) break;
        }
    }
    if (r->opt.method == ISF_METHOD_PROGRESSIVE && r->heap_n == 0) done = 1;
    if (atomic_load(&r->cancel)) r->st.cancelled = 1;
    r->st.done = done;
    r->st.top_variance = r->heap_n ? r->heap[0].var : 0;
    r->st.records_live = r->nrecords;
    uint64_t mem = (uint64_t)r->cam.width * r->cam.height * sizeof(uint32_t) +
                   (uint64_t)((r->nrecords + CHUNK - 1) / CHUNK) * CHUNK * sizeof(record) + r->nchunks * sizeof(record *) +
                   r->heap_cap * sizeof(cell) + r->curve_cap * sizeof(float) +
                   (r->ss_rgb ? 3 * (uint64_t)r->cam.width * r->cam.height * sizeof(float) : 0) +
                   (r->specs ? isf_specs_bytes(r->specs) : 0) + r->tnodes_cap * sizeof(tnode);
    if (r->specs) {
        r->st.specs = isf_specs_count(r->specs);
        r->st.spec_bytes = isf_specs_bytes(r->specs);
        r->st.specs_refused = isf_specs_refused(r->specs);
    }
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
