/*
 * The renderer's internals, shared by its files (not installed).  Each file has one role:
 *
 *   render.c       the renderer object: options, create and destroy, steps, stats, snapshots, depth planes
 *   workers.c      the refiners of a step: one per thread, work stealing, budgets, the stop of a step
 *   queue.c        a refiner's priority queue (buckets on the log of <f>) and stealing half of another's
 *   records.c      shading records and the pixel buffer, their compaction
 *   cells.c        cells and their rAA tests, the t-ancestry, values along a ray (value and point kernels)
 *   shade.c        shading (section 2.4)
 *   march.c        depth marching (section 2.3, fig. 3)
 *   progressive.c  the progressive loop: an iteration, splits, accepting and rejecting cells, leaves
 *   raycast.c      the ray caster: the first root along a ray, one ray per pixel, picking
 *   reference.c    the reference's supersampled colour
 *
 * Cells (40 bytes): the image-plane intervals [ua, ub] x [va, vb] as floats (they are dyadic fractions of
 * the image size, exact in a float), the variance <f> (the priority), three ids for pruning (below) and
 * the depth as a node of the binary tree of t-splits: level L, index i (8 and 56 bits of one word),
 * t in [t_near + i h, t_near + (i + 1) h], h = (t_far - t_near) / 2^L.  Depth marching walks that tree
 * (fig. 3) without rounding drift.
 *
 * Pruning (isf/spec.h, docs/renderer.md "Pruning"): each cell carries two specialisations of the
 * surface: spec, which holds over the cell, and col, which holds over its column behind it (its image
 * rectangle from its near depth to t_far).  A cell is tested with its parent's spec and keeps what the
 * test decides; marching and the rays of leaves leave the cell, so they use col (refined per block as
 * the march descends).  A cell that reaches t_far has col = spec.
 *
 * Threads (workers.c, docs/renderer.md "Threads"): a refiner (struct worker) owns its queue, its table
 * of specialisations, its t-ancestry, its block of records and its counters; what all share (the
 * camera, the kernels, the pixels and the records) is read-only during a step but for the pixels and
 * records of the cells a refiner holds, which no other touches: the cells in the queues cover disjoint
 * parts of the image.  A cell taken from another refiner's queue is specialised anew from the root.
 */
#ifndef ISF_RENDER_INTERNAL_H
#define ISF_RENDER_INTERNAL_H

#include "isf/render.h"
#include "isf/spec.h"
#include "isf_api_internal.h"

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdint.h>

/* The phases of a render that a profile tells apart (BENCHMARKS.md, "Where the time goes"): kernel
 * calls (test_cell, value_at, the point kernel), queue operations, marching, shading, pixel writes.
 * Kept out of line so that perf attributes their own time to them; a call costs nanoseconds against
 * the microseconds of a kernel. */
#define PROFILED __attribute__((noinline))

#define MAX_LEVEL ISF_MAX_T_LEVEL /* t-tree depth: index * h stays exact in a double */
#define MARCH_BUDGET 4096         /* tests in one march (march.c) */
#define CHUNK_BITS 16
#define CHUNK (1u << CHUNK_BITS)
#define MAX_RECORDS 0xFFFFFFF0u
#define MAX_CHUNKS ((MAX_RECORDS >> CHUNK_BITS) + 1)
#define MAX_THREADS ISF_MAX_THREADS

typedef struct cell {
    float ua, ub, va, vb;
    float var;
    uint32_t spec, col;  /* specialisations (PLAIN: the plain kernels) */
    uint32_t tnode;      /* its t-ancestry (below) */
    uint64_t index : 52; /* < 2^52 */
    uint64_t level : 6;  /* <= 52 */
    uint64_t axis : 2;   /* its split_axis, as its last test found it: 1 'u', 2 'v', 3 't'; 0 unknown */
    uint64_t band : 1;   /* its last test showed a thin sheet across it (band_of in cells.c) */
    uint64_t empty : 2;  /* the halves of its split (split_axis) that its last test's affine form
                            excludes: 1 the first (front, or lower u or v), 2 the second (halves_empty) */
    uint64_t shown : 1;  /* a queued cell: its pixels show its record (it was rendered); else they are
                            rendered when a snapshot needs them (show_queued, progressive.c) */
} cell;

/* A band leaf (progressive.c) covers at most this many pixels, and its band meets it at no fewer than
 * this fraction of its pixel centres (band_of in cells.c) */
#define BAND_MAX_PIXELS 4096.0
#define BAND_INSIDE 0.5
/* and its band is at most this many leaf depths deep (searched a leaf depth a step) */
#define BAND_DEPTH 4
/* the chains of a worker's kept band ranges (cells.c, band_kept) */
#define BAND_HEADS 64

/* The queue's chunks of cells (queue.c). */
#define QUEUE_BUCKETS 1024
#define QCHUNK 64
typedef struct qchunk {
    struct qchunk *next;
    uint32_t lo, n; /* its cells c[lo .. n) */
    cell c[QCHUNK];
} qchunk;

/* The t-ancestry of the cells: a node per t-split, the split cell's t-block (level, index) and its
 * specialisation, which holds over its image rectangle and every block inside; a cell's node is the
 * deepest whose block holds the cell's and whose rectangle holds its own.  A march tests a block behind
 * its cell under the deepest ancestor that holds the block.  Node 0 is the root (the whole depth).  The
 * nodes live for the render, bounded (then cells keep their parent's node); each refiner has its own. */
typedef struct tnode {
    uint64_t index;
    uint32_t level, spec;
    uint32_t parent; /* UINT32_MAX for the root */
} tnode;

#define PLAIN UINT32_MAX /* no specialisation: the plain kernels */
#define TNODE_CHUNK_BITS 12
#define TNODE_CHUNK ((size_t)1 << TNODE_CHUNK_BITS)

typedef struct record {
    float rgb[3];
    float depth;
    float normal[3];
    float variance;
} record;

/* The counters of a step that each refiner keeps for itself; render.c adds them into the stats. */
typedef struct counters {
    uint64_t iterations, cells_pushed, cells_discarded, leaves, march_steps, raa_evals, point_evals, value_evals;
    uint64_t records, queue_dropped, marches_cut, band_leaves, band_searches, halves_excluded, live_nodes, steals, cells_stolen;
    uint32_t max_level, max_t_level;
} counters;

typedef struct worker {
    struct isf_renderer *r;
    int id;
    /* the queue (queue.c): queued mirrors its size for other refiners; mu guards the buckets, ncells
     * and the chunks when there are several refiners */
    qchunk *bucket[QUEUE_BUCKETS], *tail[QUEUE_BUCKETS]; /* each bucket's first and last chunk */
    uint64_t used[QUEUE_BUCKETS / 64]; /* the buckets in use */
    qchunk *spare;
    size_t nchunks;
    size_t ncells, peak_queue;
    size_t max_cells; /* max_queue / threads */
    atomic_size_t queued;
    atomic_uint top_bits; /* the float bits of the top cell's <f>, or 0 when empty */
    pthread_mutex_t mu;
    /* pruning */
    isf_specs *specs;  /* NULL: no pruning */
    uint8_t *decided;  /* the rAA kernel's decisions, ISF_CHOICE_BOTH between tests */
    uint8_t *plain_decided; /* plain_raa's, never read */
    uint8_t *dec_lanes; /* the batched kernel's: choice j of lane i at [j * ISF_LANES + i]; BOTH between calls */
    uint32_t *dec_which; /* the choices some lane of a batch decided (cells.c, test_lanes) */
    /* the t-ancestry's nodes, in chunks of TNODE_CHUNK that never move (a thief copies the chains of
     * the cells it takes while their owner adds nodes); NULL: no pruning */
    tnode **tchunks;
    size_t ntnodes, max_tnodes, ntchunks;
    /* its block of record indices [rec_next, rec_end) (records.c), and of the step's iterations */
    uint32_t rec_next, rec_end;
    uint64_t iterations_left;
    /* the ranges of the boxes whose tests showed a band (take_box), for their band leaves (band_leaf)
     * in the same iteration or batch: found by box and specialisation (cells.c, band_kept) */
    struct band_form *bands;
    int nbands, bands_cap;
    int band_head[BAND_HEADS];
    /* leaves whose ray search waits for the end of their batch, to run side by side (progressive.c) */
    struct leaf_search *pend;
    int npend, defer;
    counters c;
    pthread_t thread;
    int started; /* its thread runs (workers.c: started with the renderer, parked between steps) */
} __attribute__((aligned(128))) worker; /* (no cache line shared with another refiner's) */

struct isf_renderer {
    isf_camera cam;
    isf_shading shade;
    isf_render_options opt;
    isf_point_fn point;
    isf_raa_fn raa; /* NULL: plain_raa under plain_specs' root stands in for it (isf_kernels.raa) */
    isf_raa_spec_fn plain_raa;
    isf_specs *plain_specs;
    int batched; /* a batched rAA kernel, plain (raa_batch) or specialised (raa_batch_spec) */
    isf_raa_batch_fn raa_batch; /* NULL: no batches */
    isf_raa_batch_spec_fn raa_batch_spec; /* NULL: specialised cells are tested one a call */
    isf_value_fn value;
    isf_raa_spec_fn raa_spec;
    isf_point_spec_fn point_spec;
    isf_value_spec_fn value_spec;
    isf_point_batch_fn point_batch; /* NULL: a point a call (and with --no-batch) */
    isf_value_batch_fn value_batch;
    isf_point_batch_spec_fn point_batch_spec; /* NULL: specialised points one a call */
    isf_value_batch_spec_fn value_batch_spec;
    const isf_prune_info *prune; /* with pruning */
    uint32_t root_spec; /* 0 with pruning, else PLAIN */
    uint32_t root_live; /* the nodes the output uses (for live_nodes without pruning) */
    int band_leaves;    /* a cell whose range shows a thin sheet across it is finished pixel by pixel
                           (progressive.c, band_leaf; docs/renderer.md, "Band leaves") */
    uint32_t many_segs; /* a specialisation that lists this many segments or more is evaluated at points
                           by the plain kernels (cells.c, point_at) */
    double *params;
    double pu_len;     /* |pu|: a pixel's width at depth 1 */
    double light[3];   /* unit, towards the light */
    double t_near, t_far;
    double t_h[MAX_LEVEL + 1]; /* a t-block's depth per level: ldexp(t_far - t_near, -level) */
    int empty;         /* nothing can be in view */

    uint32_t *pix;     /* record index per pixel */
    record **chunks;   /* MAX_CHUNKS, allocated as needed; never moved during a step */
    size_t compact_at; /* progressive: records kept before the unreferenced ones are dropped */

    size_t max_queue;  /* cells all the queues keep at most */


    float *ss_rgb;     /* the reference's supersampled colour (samples > 1), 3 floats a pixel */

    float *curve;
    size_t curve_n, curve_cap;
    pthread_mutex_t curve_mu;

    /* the refiners: w[0] runs on the thread that steps, the others on threads of their own */
    worker *w;
    int nworkers, nworkers_made;
    /* a step (workers.c) */
    uint64_t step_budget;    /* iterations (0: no limit) */
    double step_deadline;    /* now_seconds() at which to stop (0: none) */
    /* what the refiners write during a step, on cache lines of its own (the fields above are read by
     * all of them all the time) */
    _Alignas(128) atomic_int stop; /* STOP_* : why the step ends */
    atomic_int idle;         /* refiners waiting for work (changed under pool_mu) */
    atomic_int active;       /* refiners running this step */
    atomic_uint_fast64_t step_iterations; /* reserved by the refiners, in blocks */
    atomic_uint_fast64_t curve_iterations; /* with variance_every and several refiners */
    atomic_uint_fast64_t ray_next; /* ray caster: the next pixel */
    pthread_mutex_t pool_mu;
    pthread_cond_t pool_cv;
    /* the refiners' threads between steps (workers.c, gang_*): a step is a generation; they wait for
     * the next, and the step for all of them to end theirs */
    pthread_mutex_t gang_mu;
    pthread_cond_t gang_go, gang_end;
    uint64_t gang_gen;
    int gang_busy, gang_quit, gang_made;
    size_t nrecords;   /* record indices handed out (under rec_mu during a step with several refiners) */
    pthread_mutex_t rec_mu;
    _Alignas(128) char shared_end;

    isf_stats st;
    pthread_mutex_t mu;
    atomic_int cancel;
    /* the C API (api.c): the message of its last failure on this renderer, and what to call when it
     * is destroyed (the surface's reference) */
    char message[ISF_RENDERER_MESSAGE_SIZE];
    void (*on_destroy)(void *);
    void *on_destroy_arg;
    int started, locks_made;
};

enum { STOP_NONE = 0, STOP_DONE, STOP_BUDGET, STOP_CANCEL, STOP_COMPACT };

/* The functions below are the renderer's own, but external to its files: the library is static, so
 * each gets the isf__ prefix (the macros keep the code readable). */
#define now_seconds isf__now_seconds
#define rec_new isf__rec_new
#define compact_records isf__compact_records
#define fill_pixels isf__fill_pixels
#define test_cell isf__test_cell
#define test_children isf__test_children
#define iterate_batch isf__iterate_batch
#define test_child isf__test_child
#define tnode_holding isf__tnode_holding
#define spec_behind_at isf__spec_behind_at
#define tnode_split isf__tnode_split
#define point_at isf__point_at
#define value_at isf__value_at
#define refine_root isf__refine_root
#define points_at isf__points_at
#define values_at isf__values_at
#define refine_roots isf__refine_roots
#define shade_color isf__shade_color
#define shade_point isf__shade_point
#define queue_push isf__queue_push
#define queue_pop isf__queue_pop
#define steal_from isf__steal_from
#define march isf__march
#define march_batch isf__march_batch
#define start_progressive isf__start_progressive
#define iterate isf__iterate
#define first_root isf__first_root
#define cast_rays isf__cast_rays
#define first_roots isf__first_roots
#define first_roots_one isf__first_roots_one
#define root_begin isf__root_begin
#define test_boxes isf__test_boxes
#define reference_samples isf__reference_samples
#define worker_init isf__worker_init
#define worker_free isf__worker_free
#define run_workers isf__run_workers
#define gang_start isf__gang_start
#define gang_stop isf__gang_stop

/* small helpers (render.c) */
double now_seconds(void);
static inline double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static inline double norm3(const double a[3]) { return sqrt(dot3(a, a)); }

/* records.c */
static inline record *rec_at(const struct isf_renderer *r, uint32_t i) {
    return &r->chunks[i >> CHUNK_BITS][i & (CHUNK - 1)];
}
uint32_t rec_new(worker *w); /* a new record's index, or 0 (the background) when out of memory or indices */
void compact_records(struct isf_renderer *r);
/* pixels whose centres (i + 1/2) lie in [a, b) */
static inline void pixel_span(double a, double b, int n, int *lo, int *hi) {
    int l = (int)ceil(a - 0.5), h = (int)ceil(b - 0.5);
    if (l < 0) l = 0;
    if (h > n) h = n;
    *lo = l;
    *hi = h;
}
void fill_pixels(struct isf_renderer *r, double ua, double ub, double va, double vb, uint32_t rec);

/* cells.c */
/* The depths of the t-block (level, index). */
static inline void cell_t(const struct isf_renderer *r, uint32_t level, uint64_t index, double *ta, double *tb) {
    double h = r->t_h[level]; /* ldexp(t_far - t_near, -level) */
    *ta = r->t_near + (double)index * h;
    *tb = (index + 1 == (1ull << level)) ? r->t_far : r->t_near + (double)(index + 1) * h;
}
int test_cell(worker *w, uint32_t spec, double ua, double ub, double va, double vb, double ta, double tb, float *var,
              uint32_t *refined);

/* The rAA kernel over the box under spec (which must hold over it), f its range; counted as an
 * evaluation, and nothing else is (decisions dropped). */
void raa_over(worker *w, uint32_t spec, double ua, double ub, double va, double vb, double ta, double tb, isf_raa *f);
int band_of(const struct isf_renderer *r, const isf_raa *f, double wt, double ua, double ub, double va, double vb, double ta,
            double tb);
int test_child(worker *w, cell *c);
void test_children(worker *w, cell *const *c, int n, int *hit); /* test_child of n <= 2 BATCH_CELLS cells, batched */
/* A box of the frustum to test (test_cell's arguments and results), for test_boxes. */
typedef struct box_test {
    double ua, ub, va, vb, ta, tb;
    uint32_t spec; /* holds over the box; on return, refined by the test where it hit */
    float var;     /* on return: <f> */
    int hit;       /* on return: whether 0 may lie in the range */
    uint8_t axis;  /* a cell's split_axis ('u', 'v', 't'; band and empty are then computed), else 0 */
    uint8_t t_halves; /* without axis: empty is computed for the halves in t (a ray's interval), no band */
    uint8_t band;  /* on return: whether it showed a thin sheet across the box (band_of) */
    uint8_t empty; /* on return: the halves along axis (or t) its affine form excludes (halves_empty) */
    double wt;     /* where axis: the box's half-depth along its central ray (cell_extents'), for band_of */
} box_test;
void test_box(worker *w, box_test *b); /* test_cell of b, with band and empty where b->axis */
void test_boxes(worker *w, box_test *b, int n); /* test_box of n <= 2 BATCH_CELLS boxes, batched */
void box_of_cell(const struct isf_renderer *r, const cell *c, box_test *b);
void cell_took(cell *c, const box_test *b);
/* The range a test found over a box that showed a band (take_box keeps it, until bands_reset at the next
 * iteration or batch): the box's range under spec, the cell's refined specialisation, which is the
 * same doubles as evaluating it again (a refinement keeps only the operands that test itself chose);
 * 0 when none is kept. */
int band_kept(worker *w, uint32_t spec, double ua, double ub, double va, double vb, double ta, double tb, isf_raa *f);
void bands_reset(worker *w);
static inline int reaches_far(const cell *c) { return c->index + 1 == (1ull << c->level); }
int block_holding(const struct isf_renderer *r, uint32_t level, double t0, double t1, uint32_t *level_out,
                  uint64_t *index_out);
uint32_t tnode_holding(const worker *w, uint32_t n, uint32_t level, uint64_t index);
uint32_t spec_behind(const worker *w, uint32_t tnode, uint32_t col, uint32_t level, uint64_t index, int *held_level);
/* spec_behind from the node *cursor, which it moves to the ancestor found: for the blocks behind one
 * cell taken front to back, whose deepest ancestor holding them only ever moves up its t-ancestry (the
 * chain's nodes all hold the cell's block; one holds a block behind it when it holds their common
 * ancestor, which only grows as the blocks move back, or stays as a block is split), the same results
 * as spec_behind from the cell's node, the chain walked once. */
uint32_t spec_behind_at(const worker *w, uint32_t *cursor, uint32_t col, uint32_t level, uint64_t index, int *held_level);
/* The largest block of the t-tree that starts at block j of level k (at most that block's level):
 * where a march, or a leaf's ray test, goes on from j. */
static inline void block_from(uint32_t k, uint64_t j, uint32_t *level, uint64_t *index) {
    while (k > 0 && (j & 1) == 0) {
        j >>= 1;
        k--;
    }
    *level = k, *index = j;
}
uint32_t tnode_split(worker *w, const cell *c);
uint32_t tnode_push(worker *w, uint32_t parent, uint32_t level, uint64_t index, uint32_t spec);
static inline const tnode *tnode_at(const worker *w, uint32_t n) {
    return &w->tchunks[n >> TNODE_CHUNK_BITS][n & (TNODE_CHUNK - 1)];
}
/* The extents of eq. 9 (without the factors of 2), and the pixel footprint at the cell's depth. */
static inline void cell_extents(const struct isf_renderer *r, const cell *c, double *wu, double *wv, double *wt,
                                double *foot) {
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
/* How an iteration splits c (eq. 9): 'u' or 'v' in the image plane, 't' in depth; 0 for a cell at the
 * level cap that covers at most a pixel (a leaf: nothing to do). */
static inline int split_axis_of(const struct isf_renderer *r, const cell *c, double wu, double wv, double wt) {
    int uv_leaf = (c->ub - c->ua) <= 1.0f && (c->vb - c->va) <= 1.0f;
    if (uv_leaf || c->level >= MAX_LEVEL) {
        /* queued only for its depth (or at the level cap): split in t, or in the image plane when the
         * tree is at its deepest */
        if (c->level >= MAX_LEVEL) return uv_leaf ? 0 : wu >= wv ? 'u' : 'v';
        return 't';
    }
    if (wt >= wu && wt >= wv) return 't';
    return wu >= wv ? 'u' : 'v';
}
/* cell.axis's code of a split axis ('u', 'v', 't'; else 0, unknown), and the axis of a code */
static inline unsigned axis_code(int axis) { return axis == 'u' ? 1u : axis == 'v' ? 2u : axis == 't' ? 3u : 0u; }
static inline int axis_of_code(unsigned code) { return code == 1 ? 'u' : code == 2 ? 'v' : code == 3 ? 't' : 0; }
/* (split_axis_of: from c's extents, cell_extents') */
static inline int split_axis(const struct isf_renderer *r, const cell *c) {
    double wu, wv, wt, foot;
    cell_extents(r, c, &wu, &wv, &wt, &foot);
    return split_axis_of(r, c, wu, wv, wt);
}
void point_at(worker *w, uint32_t spec, const double x[3], double out[4]);
double value_at(worker *w, uint32_t spec, const double d[3], double t);
double refine_root(worker *w, uint32_t spec, const double d[3], double a, double b, double fa, double fb, double tol,
                   int maxit);
/* The same for n <= ISF_POINT_LANES points (rays) at once, under spec, which holds at all of them: one
 * call of the batched kernel where there is one (else a call a point); the same doubles and counters as
 * n calls of point_at, value_at, refine_root (each of whose rays has its own bracket and tol). */
void points_at(worker *w, uint32_t spec, int n, const double (*x)[3], double (*out)[4]);
void values_at(worker *w, uint32_t spec, int n, const double (*d)[3], const double *t, double *f);
void refine_roots(worker *w, uint32_t spec, int n, const double (*d)[3], const double *a, const double *b, const double *fa,
                  const double *fb, const double *tol, int maxit, double *root);
static inline void ray_dir(const struct isf_renderer *r, double u, double v, double d[3]) {
    for (int k = 0; k < 3; k++) d[k] = u * r->cam.pu[k] + v * r->cam.pv[k] + r->cam.pt[k];
}

/* shade.c */
void shade_color(const struct isf_renderer *r, const double x[3], const double g[3], float rgb[3], float normal[3]);
uint32_t shade_point(worker *w, const double x[3], const double g[3], double variance);

/* queue.c: a refiner's own queue; steal_from moves about half of victim's cells into thief's (their
 * specialisations reset to the root's), returns how many */
#define queue_top isf__queue_top
#define queue_free isf__queue_free
#define queue_each isf__queue_each
int queue_push(worker *w, const cell *c); /* 0 when full (counted) */
int queue_pop(worker *w, cell *out);
float queue_top(const worker *w); /* the top cell's <f>, 0 when empty */
void queue_free(worker *w);
void queue_each(worker *w, void (*fn)(worker *, cell *)); /* every queued cell, in place */
size_t steal_from(worker *thief, worker *victim);

/* march.c: 1 with c moved to the first cell behind it that may hold the surface, 2 when the march was
 * cut at c->index, 0 when nothing lies behind */
int march(worker *w, cell *c);
void march_batch(worker *w, cell *const *c, int n, int *result); /* march on each, their tests batched */

/* progressive.c */
void start_progressive(worker *w); /* the root cell */
void iterate(worker *w, cell c);   /* one iteration on a cell taken from the queue */
#define show_queued isf__show_queued
void show_queued(isf_renderer *r); /* renders the queued cells not shown yet (a snapshot, between steps) */
/* cells taken from the queue together, with a batched kernel: four calls' lanes, so that their children's
 * calls are full (16 cells gave the sphere calls of about 9 lanes; docs/renderer.md, "The loop") */
#define BATCH_CELLS (4 * ISF_LANES)
#ifndef SCALAR_GROUP
#define SCALAR_GROUP 2 /* a batch of at most this many specialised cells is tested one a call */
#endif
void iterate_batch(worker *w, cell *c, int n); /* iterate on each of n <= BATCH_CELLS cells, their tests batched */

/* raycast.c */
enum {
    ROOT_RAY,   /* the ray caster: the first interval of ray_tolerance footprints */
    ROOT_LEAF,  /* a progressive leaf without a sign change near it: the ray caster's rule at 1/16 of
                   a footprint (an exact rule costs twice as much where the surface has detail finer
                   than a pixel, for a coverage that differs at a few silhouette pixels in 10^4) */
    ROOT_EXACT  /* the reference: a sign change within 2^-16 footprints, or 2^-40 of the depth */
};
int first_root(worker *w, uint32_t spec, double u, double v, int mode, const double d[3], double t_start,
               double *t_hit, float *var_hit);
#define RAY_BATCH ISF_LANES /* rays searched side by side (the ray caster, the reference's samples) */
/* A search for the first root along a ray (first_root), resumable: root_begin, then first_roots. */
typedef struct root_search {
    struct {
        double a, b;
        uint32_t spec; /* holds over the interval (refined by its parent interval's test) */
    } stack[2 * MAX_LEVEL + 8];
    int sp, exact, result; /* result: -1 while searching, then 1 (a root at t) or 0 */
    double u, v, d[3], tol_px, t;
    float var; /* with a root: the variance of its interval */
    /* a leaf's search (root_begin_leaf; end > 0): the blocks of the t-tree behind the leaf, at its level
     * lk, from next to end, each under its own specialisation (its deepest t-ancestor's, else col) */
    uint64_t next, end;
    uint32_t lk, col, tnode;
    /* a leaf's search may first test one interval where f comes nearest 0 (progressive.c,
     * touch_at): [touch_a, touch_b] under touch_spec; if it passes, the root is at touch_t (touch: 1
     * to test, 2 in flight, 0 done or none) */
    int touch;
    double touch_a, touch_b, touch_t;
    uint32_t touch_spec;
} root_search;
void root_begin(root_search *s, const struct isf_renderer *r, uint32_t spec, double u, double v, int mode,
                const double d[3], double t_start);
void root_begin_leaf(root_search *s, const struct isf_renderer *r, const cell *c, double u, double v, const double d[3],
                     double t_start);
void first_roots(worker *w, root_search *const *s, int n); /* n <= RAY_BATCH searches side by side (test_boxes) */
void first_roots_one(worker *w, root_search *s);    /* one search to its end, a test at a time */
void cast_rays(worker *w, uint64_t p, int n);    /* pixels p .. p + n - 1 (n <= RAY_BATCH) */
/* A leaf whose pixel's ray is searched from the leaf on (progressive.c), waiting for its batch. */
typedef struct leaf_search {
    cell c;
    root_search s;
} leaf_search;
#define LEAF_PENDING RAY_BATCH

/* reference.c: the supersampled colour of pixel (i, j) */
void reference_samples(worker *w, int i, int j);

/* workers.c */
int worker_init(struct isf_renderer *r, worker *w, int id);
void worker_free(worker *w);
/* Runs a step's refiners until the image is complete, the budget is spent, it is cancelled, or the
 * records need a compaction: returns STOP_*. */
int run_workers(struct isf_renderer *r);
void gang_start(struct isf_renderer *r); /* the refiners' threads, from isf_renderer_new */
void gang_stop(struct isf_renderer *r);  /* ... ended and joined, from isf_renderer_destroy */

#endif
