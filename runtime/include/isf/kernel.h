/*
 * isf/kernel.h: the ABI of the two kernels that isfc compiles for every surface.  The runtime calls
 * kernels only through these plain function pointers; it knows nothing of how they were made (JIT or
 * ahead of time).
 */
#ifndef ISF_KERNEL_H
#define ISF_KERNEL_H

#include "isf/raa.h"

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Point kernel: out[0] = f(p), out[1..3] = the gradient of f at p (double precision).
 * params: the surface's params, in declaration order. */
typedef void (*isf_point_fn)(const double p[3], const double *params, double out[4]);

/* Value kernel: the point kernel's out[0] alone, for root finding (isfc emits it beside the two). */
typedef double (*isf_value_fn)(const double p[3], const double *params);

/* Batched point and value kernels: the same doubles as isf_point_fn and isf_value_fn, bit for bit, at
 * ISF_POINT_LANES points at once (vector code, lanes across points), each lane computed: the caller fills
 * every lane (a batch of fewer points repeats one).  Structure of arrays: coordinate k of lane i is
 * p[k * ISF_POINT_LANES + i]; the value kernel's out[i] is f at lane i's point, the point kernel's
 * out[k * ISF_POINT_LANES + i] is lane i's out[k] (value, then the gradient's three components).
 * Functions with no vector form (libm's, the noises) are called lane by lane. */
#define ISF_POINT_LANES 4
typedef void (*isf_point_batch_fn)(const double *p, const double *params, double *out);
typedef void (*isf_value_batch_fn)(const double *p, const double *params, double *out);

/* rAA kernel: *out encloses f over the region spanned by the three rAA coordinates xyz[0..2] (sharing
 * the symbols e_u, e_v, e_t; each with its own private symbol). */
typedef void (*isf_raa_fn)(const isf_raa xyz[3], const double *params, isf_raa *out);

/* Batched rAA kernel: lanes 0 to n-1 of *out (1 <= n <= ISF_LANES) enclose f over the n regions whose
 * coordinates are the same lanes of xyz[0..2]; lane i holds the doubles isf_raa_fn gives for lane i's
 * coordinates alone.  The other lanes of *out are undefined. */
typedef void (*isf_raa_batch_fn)(int n, const isf_raa_lanes xyz[3], const double *params, isf_raa_lanes *out);

/* ---- specialised kernels (pruning: runtime/spec.c, docs/renderer.md "Pruning") ----
 *
 * The choices of a surface are its min, max and select nodes.  Over a region where one operand of a
 * choice decides (isf_raa_min_choice: the point kernel's result is that operand's double everywhere in
 * it), the other operand, and every node only it uses, need not be computed.  A specialisation says per
 * choice which operand decides (ISF_CHOICE_BOTH: not known), and per graph node whether it is computed.
 * A region's specialisation holds in every region inside it, so a cell's children start from their
 * parent's and refine it.  The same isf_spec drives all three kernels; with every choice BOTH and every
 * node live they compute what the plain kernels compute, bit for bit (tests/unit/prune_test.cpp). */
typedef struct isf_spec {
    const uint8_t *choice; /* one byte per choice: ISF_CHOICE_BOTH, _LEFT or _RIGHT (isf/raa.h) */
    const uint8_t *live;   /* one bit per graph node, node i at bit i % 8 of live[i / 8]: set where it is
                              computed (isf_prune_live) */
    const uint32_t *segs;  /* the segments it computes (isf_prune_info.segment_guard), in increasing
                              order: those whose guard is live, and every unguarded one (isf_prune_segs),
                              up to out's (isf_prune_cut) */
    uint32_t nsegs;
    /* The node whose value (and gradient, and rAA range) is the surface's under these choices: the
     * output, or where the output is a decided choice, its kept operand, and so on down a chain of
     * decided choices (isf_prune_standin).  The loop forms compute segs and read the surface there, so
     * that the chain, copies all, is not run (the straight-line forms compute it: the same doubles). */
    uint32_t out;
} isf_spec;

/* rAA under a specialisation.  Every undecided choice that it computes and finds decided over the region
 * gets decided[j] = ISF_CHOICE_LEFT or _RIGHT; the kernel returns how many.  No other byte of decided is
 * written. */
typedef int (*isf_raa_spec_fn)(const isf_raa xyz[3], const double *params, const isf_spec *spec, uint8_t *decided,
                               isf_raa *out);
/* The specialisations of a batch of cells, one per lane (isf_raa_batch_spec_fn). */
typedef struct isf_spec_lanes {
    const uint8_t *choice[ISF_LANES]; /* lane i's choices (its isf_spec's choice); all ISF_LANES readable:
                                         lanes past the batch's n may repeat lane 0's */
    const uint8_t *live; /* the nodes live in some lane's specialisation: the union of their live bitmaps
                            (a superset does too); the straight-line form computes these */
    /* The segments live in some lane's specialisation (isf_prune_segs of live; a superset does too), in
     * increasing order, and the node every lane's surface is read at: the lanes' common stand-in
     * (isf_spec.out) with the segments cut there (isf_prune_cut; a batch of one specialisation passes its
     * segs, nsegs and out), or the output with them all.  The loop form (graphs of more than
     * ISF_SPEC_LOOP_NODES nodes) computes these. */
    const uint32_t *segs;
    uint32_t nsegs;
    uint32_t out;
} isf_spec_lanes;
/* The batched rAA kernel, each lane under its own specialisation: lane i of *out is isf_raa_spec_fn's for
 * lane i's coordinates under lane i's specialisation {choice[i], its live nodes}, bit for bit, and what
 * it decides of choice j goes to decided[j * ISF_LANES + i].  A node live in spec->live (the loop form: of
 * a segment spec->segs lists) is computed for
 * every lane, so a lane may also decide choices that are dead in its own specialisation (from values it
 * does not use): the caller discards those (isf_specs_refine would drop them too, as dead choices are
 * canonical).  No other byte of decided is written; returns how many decisions were made, over all
 * lanes. */
typedef int (*isf_raa_batch_spec_fn)(int n, const isf_raa_lanes xyz[3], const double *params,
                                     const isf_spec_lanes *spec, uint8_t *decided, isf_raa_lanes *out);
/* Point and value kernels under a specialisation that holds at p. */
typedef void (*isf_point_spec_fn)(const double p[3], const double *params, const isf_spec *spec, double out[4]);
typedef double (*isf_value_spec_fn)(const double p[3], const double *params, const isf_spec *spec);
/* The batched point and value kernels under a specialisation that holds at every lane's point. */
typedef void (*isf_point_batch_spec_fn)(const double *p, const double *params, const isf_spec *spec, double *out);
typedef void (*isf_value_batch_spec_fn)(const double *p, const double *params, const isf_spec *spec, double *out);

/* The shape of the graph that specialisations need (isfc makes it beside the kernels). */
#define ISF_NO_ARG 0xFFFFFFFFu
#define ISF_NODE_ARGS 4 /* arguments a node has at most (a level of detail's fractal sum) */
typedef struct isf_choice {
    uint32_t node;        /* the min, max or select node */
    uint32_t left, right; /* the operand kept by ISF_CHOICE_LEFT and by _RIGHT (select: its two arms) */
} isf_choice;
typedef struct isf_prune_info {
    uint32_t nodes;            /* nodes of the graph */
    uint32_t output;           /* the surface's node */
    uint32_t nchoices;
    const uint32_t *args;      /* ISF_NODE_ARGS per node: its arguments, ISF_NO_ARG where it has fewer */
    const isf_choice *choices; /* in node order */
    /* The segments: maximal runs of consecutive nodes that are computed together under every
     * specialisation.  Per segment, in node order, the node whose live bit decides it, or ISF_NO_ARG
     * for a run computed under every specialisation.  The one-cell rAA kernel under a specialisation
     * computes the segments its segs lists, one jump each, and skips the others without a test. */
    uint32_t nsegments;
    const uint32_t *segment_guard;
    const uint32_t *segment_start; /* per segment its first node (NULL: not known; nothing is cut) */
} isf_prune_info;

/* The specialised point and value kernels of a graph of more than this many nodes loop over the
 * segments their specialisation lists, a jump each (smaller ones are straight-line code that tests
 * every segment): where a specialisation lists many segments, the plain kernels, which compute the same
 * doubles, are the faster, and the renderer calls them instead.  isfc's kernels, JIT and ahead of time. */
#define ISF_SPEC_LOOP_NODES 400

#ifdef __cplusplus
}
#endif
#endif
