/*
 * isf/spec.h: the specialisations of a surface (pruning; the kernels' side is in isf/kernel.h).
 *
 * A table of specialisations, each a vector of choices (ISF_CHOICE_* per min, max or select node) with
 * the nodes it leaves live, interned: two regions with the same choices share one entry, and most cells
 * have their parent's.  Entry 0 is the root: every choice undecided, every node that the output uses
 * live.  The table is bounded in bytes; once full, a region keeps its parent's specialisation (fewer
 * nodes skipped, the same values).  Entries live as long as the table (a render): nothing is freed
 * earlier, which the bound makes safe.  One table per refiner: only its owner may add entries, but
 * another thread may read (isf_specs_get, isf_specs_live) an entry it learned of through a
 * synchronisation with the owner after the entry was made (entries never move).
 */
#ifndef ISF_SPEC_H
#define ISF_SPEC_H

#include "isf/kernel.h"

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The nodes the output needs under the choices choice (a decided choice needs only its kept operand), as
 * a bitmap of (nodes + 7) / 8 bytes (isf_spec.live).  Returns the number of live nodes.  With canon,
 * the choices of dead nodes are set to ISF_CHOICE_BOTH in choice (no kernel reads them: a dead node
 * stays dead in every region inside), so that specialisations that differ only there are one. */
uint32_t isf_prune_live(const isf_prune_info *info, uint8_t *choice, uint8_t *live, int canon);

/* The segments (isf_prune_info.segment_guard) that the live nodes live compute, in order, into segs (room
 * for info->nsegments); returns how many: every unguarded segment and those whose guard is live. */
uint32_t isf_prune_segs(const isf_prune_info *info, const uint8_t *live, uint32_t *segs);

/* The node that stands in for the output under the choices choice (isf_spec.out): from the output down,
 * while the node is a decided choice, its kept operand. */
uint32_t isf_prune_standin(const isf_prune_info *info, const uint8_t *choice);

/* How many of the segments segs[0 .. nsegs - 1] (increasing) come no later than node's segment: the
 * prefix a kernel reading the surface at node (isf_spec.out) computes.  Nothing after node's segment is
 * needed there: every live node after it is on the chain of decided choices above it.  nsegs when
 * info->segment_start is NULL. */
uint32_t isf_prune_cut(const isf_prune_info *info, uint32_t node, const uint32_t *segs, uint32_t nsegs);

typedef struct isf_specs isf_specs;

/* A table for the graph of info (copied), holding at most max_bytes of specialisations (0: a default of
 * 64 MiB); NULL when out of memory or info has no choice. */
isf_specs *isf_specs_create(const isf_prune_info *info, size_t max_bytes);
void isf_specs_destroy(isf_specs *s); /* NULL is fine */

const isf_spec *isf_specs_get(const isf_specs *s, uint32_t id);
uint32_t isf_specs_live(const isf_specs *s, uint32_t id); /* its live nodes */
uint32_t isf_specs_nchoices(const isf_specs *s);

/* The specialisation of a region inside entry parent's where a kernel decided more: decided holds, per
 * choice, ISF_CHOICE_LEFT or _RIGHT where the kernel decided it and ISF_CHOICE_BOTH elsewhere (the
 * parent's choices are kept there).  Returns its id (a new entry, or the one already there), or parent
 * when the table is full.  decided is cleared to ISF_CHOICE_BOTH on return. */
uint32_t isf_specs_refine(isf_specs *s, uint32_t parent, uint8_t *decided);

/* The entry with the choices choice (nchoices bytes, from another table of the same graph: made
 * canonical in a copy), or 0 (the root) when the table is full. */
uint32_t isf_specs_intern(isf_specs *s, const uint8_t *choice);

/* isf_specs_intern(s, isf_specs_get(from, id)->choice) for a table from of the same graph, without the
 * walk over the graph: the entry's live nodes, segments and stand-in are copied (a thread taking cells
 * from another's queue: the same id, or 0 when s is full). */
uint32_t isf_specs_adopt(isf_specs *s, const isf_specs *from, uint32_t id);

size_t isf_specs_count(const isf_specs *s); /* entries */
size_t isf_specs_bytes(const isf_specs *s); /* their memory, the table's index included */
size_t isf_specs_refused(const isf_specs *s); /* refinements refused because the table was full */

#ifdef __cplusplus
}
#endif
#endif
