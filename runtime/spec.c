/*
 * Specialisations (isf/spec.h): interned choice vectors, each with its live nodes.
 *
 * An entry is one block: its header, the choice bytes, the live bitmap.  Choices are canonical (dead ones
 * are BOTH), so regions that compute the same nodes the same way share an entry.  The index is open
 * addressing on a 64-bit hash of the choices, grown at half load.  Memory: nchoices + nodes / 8 bytes an
 * entry, 4 per segment it computes, plus the header and 16 to 32 bytes of index, and a memo of recent
 * refinements; the bound counts all of it.  The entries' pointers live in chunks of 1024 that never
 * move (a table sized for its bound), so that another thread may read an entry while the owner adds
 * others (isf/spec.h).
 *
 * Refining (the renderer's hot path) costs little: a refinement seen recently is found in the memo
 * from its parent and decisions; a new one walks only its parent's live nodes, since a refinement
 * keeps nothing alive that its parent does not.
 */
#include "isf/spec.h"

#include <stdlib.h>
#include <string.h>

#define DEFAULT_MAX_BYTES ((size_t)64 << 20)
#define EPC_BITS 10
#define EPC ((size_t)1 << EPC_BITS) /* entry pointers a chunk */

typedef struct entry {
    isf_spec view;   /* points into this block */
    uint64_t hash;
    uint32_t nlive;
} entry;

/* A refinement already made: parent (its id + 1; 0: an empty slot, as calloc leaves it, so that a slot's
 * page is touched only once used) and the decisions it took (choice index * 4 + byte, in choice order)
 * give child.  Direct-mapped on a hash of the key; a slot is overwritten by the next key that maps there. */
#define MEMO_PAIRS 23
typedef struct memo_slot {
    uint32_t parent, child, n;
    uint32_t pair[MEMO_PAIRS];
} memo_slot;

struct isf_specs {
    isf_prune_info info; /* its arrays owned here */
    uint32_t *args;
    isf_choice *choices;
    int32_t *choice_of; /* per node: its choice's index, or -1 */
    uint32_t *seg_guard, *seg_start;
    entry ***top; /* chunks of EPC entry pointers */
    size_t ntop;
    size_t n;
    uint64_t *index; /* per slot: the hash's high 32 bits, then id + 1 (0: empty); a probe reads no entry
                        whose hash differs there */
    size_t index_cap;
    size_t bytes, max_bytes, refused;
    memo_slot *memo; /* recent refinements (isf_specs_refine), memo_mask + 1 slots; NULL: none */
    size_t memo_mask;
    uint8_t *merged; /* nchoices bytes */
    uint8_t *live;   /* its live nodes */
    uint32_t *segs;  /* and its segments */
    uint32_t *drop; /* nchoices: the decisions a refinement takes (isf_specs_refine) */
};

/* A live node i, choice j (or -1) of it: marks what it needs in live, its kept operand where its choice
 * is decided, else its operands. */
static inline void mark_operands(const isf_prune_info *info, const uint8_t *choice, uint32_t i, int64_t j, uint8_t *live) {
#define SET(n) (live[(n) >> 3] |= (uint8_t)(1u << ((n) & 7)))
    if (j >= 0 && choice[j] != ISF_CHOICE_BOTH) {
        SET(choice[j] == ISF_CHOICE_LEFT ? info->choices[j].left : info->choices[j].right);
        return;
    }
    const uint32_t *a = info->args + ISF_NODE_ARGS * (size_t)i;
    for (int k = 0; k < ISF_NODE_ARGS; k++)
        if (a[k] != ISF_NO_ARG) SET(a[k]);
#undef SET
}

uint32_t isf_prune_live(const isf_prune_info *info, uint8_t *choice, uint8_t *live, int canon) {
    memset(live, 0, ((size_t)info->nodes + 7) / 8);
    if (info->nodes == 0) return 0;
#define LIVE(i) (live[(i) >> 3] & (1u << ((i) & 7)))
#define SET(i) (live[(i) >> 3] |= (uint8_t)(1u << ((i) & 7)))
    /* the choices are in node order: walk both downwards together */
    uint32_t nl = 0;
    int64_t j = (int64_t)info->nchoices - 1;
    SET(info->output);
    for (uint32_t i = info->nodes; i-- > 0;) {
        int is_choice = 0;
        while (j >= 0 && info->choices[j].node > i) j--;
        if (j >= 0 && info->choices[j].node == i) is_choice = 1;
        if (!LIVE(i)) {
            if (is_choice && canon) choice[j] = ISF_CHOICE_BOTH;
            continue;
        }
        nl++;
        mark_operands(info, choice, i, is_choice ? j : -1, live);
    }
#undef LIVE
#undef SET
    return nl;
}

uint32_t isf_prune_segs(const isf_prune_info *info, const uint8_t *live, uint32_t *segs) {
    uint32_t n = 0;
    for (uint32_t k = 0; k < info->nsegments; k++) {
        uint32_t g = info->segment_guard[k];
        if (g == ISF_NO_ARG || (live[g >> 3] & (1u << (g & 7)))) segs[n++] = k;
    }
    return n;
}

uint32_t isf_prune_standin(const isf_prune_info *info, const uint8_t *choice) {
    /* the choices are in node order, and a kept operand comes before its choice: one walk downwards */
    uint32_t o = info->output;
    for (int64_t j = (int64_t)info->nchoices - 1; j >= 0; j--) {
        if (info->choices[j].node > o) continue;
        if (info->choices[j].node < o || choice[j] == ISF_CHOICE_BOTH) break;
        o = choice[j] == ISF_CHOICE_LEFT ? info->choices[j].left : info->choices[j].right;
    }
    return o;
}

uint32_t isf_prune_cut(const isf_prune_info *info, uint32_t node, const uint32_t *segs, uint32_t nsegs) {
    if (!info->segment_start || !info->nsegments) return nsegs;
    /* node's segment: the last whose first node is at most node */
    uint32_t lo = 0, hi = info->nsegments; /* segment_start[lo] <= node < segment_start[hi] */
    while (hi - lo > 1) {
        uint32_t m = lo + (hi - lo) / 2;
        if (info->segment_start[m] <= node) lo = m;
        else hi = m;
    }
    uint32_t n = 0;
    while (n < nsegs && segs[n] <= lo) n++;
    return n;
}

/* The segments of the live nodes in s->live (into s->segs), cut at the stand-in of the choices in
 * s->merged, which goes to *out: an entry's segs, nsegs and out. */
static uint32_t entry_segs(isf_specs *s, uint32_t *out) {
    *out = isf_prune_standin(&s->info, s->merged);
    return isf_prune_cut(&s->info, *out, s->segs, isf_prune_segs(&s->info, s->live, s->segs));
}

/* A hash of the choices, 8 bytes a step (FNV-1a's constants on words, then a final mix). */
static uint64_t hash_bytes(const uint8_t *p, size_t n) {
    uint64_t h = 1469598103934665603ull;
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        uint64_t w;
        memcpy(&w, p + i, 8);
        h = (h ^ w) * 1099511628211ull;
        h ^= h >> 32;
    }
    for (; i < n; i++) h = (h ^ p[i]) * 1099511628211ull;
    h ^= h >> 29;
    h *= 0xbf58476d1ce4e5b9ull;
    return h ^ (h >> 32);
}

_Static_assert(ISF_CHOICE_BOTH == 0, "live_within clears dead choices with a mask");

static entry *E(const isf_specs *s, size_t id) { return s->top[id >> EPC_BITS][id & (EPC - 1)]; }
static uint64_t index_word(uint64_t hash, uint32_t id) { return (hash >> 32 << 32) | ((uint64_t)id + 1); }

static size_t live_bytes(const isf_specs *s) { return ((size_t)s->info.nodes + 7) / 8; }
/* An entry's block: its header, the choices, the live bitmap, then its segments (4-byte aligned). */
static size_t block_bytes(const isf_specs *s, uint32_t nsegs) {
    size_t b = sizeof(entry) + s->info.nchoices + live_bytes(s);
    return (b + 3) / 4 * 4 + 4 * (size_t)nsegs;
}
/* What an entry costs against the bound: its block and its pointer. */
static size_t entry_bytes(const isf_specs *s, uint32_t nsegs) { return block_bytes(s, nsegs) + sizeof(entry *); }

/* Adds an entry for choice (canonical) with its live nodes (nlive of them); returns its id, or UINT32_MAX
 * when memory is out. */
static uint32_t add_entry(isf_specs *s, const uint8_t *choice, const uint8_t *live, uint32_t nlive, const uint32_t *segs,
                          uint32_t nsegs, uint32_t out, uint64_t h) {
    if (s->n >= 0xFFFFFFF0u) return UINT32_MAX;
    size_t t = s->n >> EPC_BITS;
    if (t >= s->ntop) return UINT32_MAX;
    if (!s->top[t] && !(s->top[t] = calloc(EPC, sizeof(entry *)))) return UINT32_MAX;
    if (2 * (s->n + 1) > s->index_cap) {
        size_t cap = s->index_cap ? 2 * s->index_cap : 128;
        uint64_t *ix = calloc(cap, sizeof *ix);
        if (!ix) return UINT32_MAX;
        for (size_t i = 0; i < s->n; i++) {
            size_t k = (size_t)E(s, i)->hash & (cap - 1);
            while (ix[k]) k = (k + 1) & (cap - 1);
            ix[k] = index_word(E(s, i)->hash, (uint32_t)i);
        }
        s->bytes += (cap - s->index_cap) * sizeof *ix;
        free(s->index);
        s->index = ix;
        s->index_cap = cap;
    }
    size_t size = block_bytes(s, nsegs);
    entry *e = malloc(size);
    if (!e) return UINT32_MAX;
    uint8_t *c = (uint8_t *)(e + 1), *l = c + s->info.nchoices;
    uint32_t *sg = (uint32_t *)((uint8_t *)e + (size - 4 * (size_t)nsegs));
    memcpy(c, choice, s->info.nchoices);
    memcpy(l, live, live_bytes(s));
    if (nsegs) memcpy(sg, segs, 4 * (size_t)nsegs);
    e->view.choice = c;
    e->view.live = l;
    e->view.segs = sg;
    e->view.nsegs = nsegs;
    e->view.out = out;
    e->hash = h;
    e->nlive = nlive;
    uint32_t id = (uint32_t)s->n++;
    s->top[id >> EPC_BITS][id & (EPC - 1)] = e;
    size_t k = (size_t)h & (s->index_cap - 1);
    while (s->index[k]) k = (k + 1) & (s->index_cap - 1);
    s->index[k] = index_word(h, id);
    s->bytes += entry_bytes(s, nsegs);
    return id;
}

/* The memo of refinements: the largest power of two of slots up to 32768 that takes at most a
 * sixteenth of the bound (none for a tiny bound), counted in it. */
static void make_memo(isf_specs *s) {
    size_t slots = 32768;
    while (slots && slots * sizeof(memo_slot) > s->max_bytes / 16) slots /= 2;
    if (slots < 16 || s->bytes + slots * sizeof(memo_slot) > s->max_bytes) return;
    s->memo = calloc(slots, sizeof(memo_slot));
    if (!s->memo) return;
    s->memo_mask = slots - 1;
    s->bytes += slots * sizeof(memo_slot);
}

isf_specs *isf_specs_create(const isf_prune_info *info, size_t max_bytes) {
    if (!info || info->nchoices == 0 || info->nodes == 0) return NULL;
    isf_specs *s = calloc(1, sizeof *s);
    if (!s) return NULL;
    s->info = *info;
    s->max_bytes = max_bytes ? max_bytes : DEFAULT_MAX_BYTES;
    s->args = malloc(ISF_NODE_ARGS * (size_t)info->nodes * sizeof *s->args);
    s->choices = malloc(info->nchoices * sizeof *s->choices);
    s->choice_of = malloc((size_t)info->nodes * sizeof *s->choice_of);
    s->merged = calloc(info->nchoices, 1);
    s->live = malloc(((size_t)info->nodes + 7) / 8);
    s->seg_guard = malloc(((size_t)info->nsegments + 1) * sizeof *s->seg_guard);
    s->segs = malloc(((size_t)info->nsegments + 1) * sizeof *s->segs);
    s->seg_start = info->segment_start ? malloc(((size_t)info->nsegments + 1) * sizeof *s->seg_start) : NULL;
    s->drop = malloc(info->nchoices * sizeof *s->drop);
    /* the most entries the bound allows (each at least its block without segments), and a chunk */
    s->ntop = (s->max_bytes / entry_bytes(s, 0)) / EPC + 2;
    s->top = calloc(s->ntop, sizeof *s->top);
    if (!s->args || !s->choices || !s->choice_of || !s->merged || !s->live || !s->seg_guard || !s->segs || !s->top ||
        (info->segment_start && !s->seg_start) || !s->drop) {
        isf_specs_destroy(s);
        return NULL;
    }
    memcpy(s->args, info->args, ISF_NODE_ARGS * (size_t)info->nodes * sizeof *s->args);
    memcpy(s->choices, info->choices, info->nchoices * sizeof *s->choices);
    for (uint32_t i = 0; i < info->nodes; i++) s->choice_of[i] = -1;
    for (uint32_t j = 0; j < info->nchoices; j++) s->choice_of[info->choices[j].node] = (int32_t)j;
    if (info->nsegments) memcpy(s->seg_guard, info->segment_guard, info->nsegments * sizeof *s->seg_guard);
    if (info->nsegments && s->seg_start) memcpy(s->seg_start, info->segment_start, info->nsegments * sizeof *s->seg_start);
    s->info.segment_start = s->seg_start;
    s->info.args = s->args;
    s->info.choices = s->choices;
    s->info.segment_guard = s->seg_guard;
    s->bytes = sizeof *s + 4 * sizeof(uint32_t) * info->nodes + (sizeof(isf_choice) + 1) * info->nchoices +
               s->ntop * sizeof *s->top + 12 * ((size_t)info->nsegments + 1) + 4 * (size_t)info->nchoices;
    /* the root: every choice undecided */
    uint32_t nl = isf_prune_live(&s->info, s->merged, s->live, 1);
    uint32_t out, ns = entry_segs(s, &out);
    if (add_entry(s, s->merged, s->live, nl, s->segs, ns, out, hash_bytes(s->merged, info->nchoices)) != 0) {
        isf_specs_destroy(s);
        return NULL;
    }
    make_memo(s); /* (none when out of memory: refinements then intern every time) */
    return s;
}

void isf_specs_destroy(isf_specs *s) {
    if (!s) return;

    for (size_t i = 0; i < s->n; i++) free(E(s, i));
    if (s->top)
        for (size_t t = 0; t < s->ntop; t++) free(s->top[t]);
    free(s->top);
    free(s->index);
    free(s->args);
    free(s->choices);
    free(s->choice_of);
    free(s->memo);
    free(s->merged);
    free(s->live);
    free(s->seg_guard);
    free(s->seg_start);
    free(s->segs);
    free(s->drop);
    free(s);
}

const isf_spec *isf_specs_get(const isf_specs *s, uint32_t id) { return &E(s, id)->view; }
uint32_t isf_specs_live(const isf_specs *s, uint32_t id) { return E(s, id)->nlive; }
uint32_t isf_specs_nchoices(const isf_specs *s) { return s->info.nchoices; }
size_t isf_specs_count(const isf_specs *s) { return s->n; }
size_t isf_specs_bytes(const isf_specs *s) { return s->bytes; }
size_t isf_specs_refused(const isf_specs *s) { return s->refused; }

/* isf_prune_live(&s->info, s->merged, s->live, 1) where s->merged refines the choices of entry within
 * (it keeps every choice within decided, and decides besides only choices live within): the nodes live
 * under s->merged are live within, so the walk visits within's live nodes alone, from the top down (a
 * node's operands come before it).  (A choice dead within is undecided in s->merged already, as within's
 * choices are canonical.) */
static uint32_t live_within(isf_specs *s, uint32_t within) {
    const isf_prune_info *in = &s->info;
    const uint8_t *wl = E(s, within)->view.live;
    uint8_t *live = s->live, *choice = s->merged;
    size_t nb = live_bytes(s);
    memset(live, 0, nb);
    live[in->output >> 3] |= (uint8_t)(1u << (in->output & 7));
    uint32_t nl = 0;
    for (size_t b = nb; b-- > 0;) {
        unsigned bits = wl[b];
        while (bits) {
            int k = 31 - __builtin_clz(bits);
            bits &= ~(1u << k);
            uint32_t i = (uint32_t)(8 * b + (size_t)k);
            int32_t j = s->choice_of[i];
            if (!(live[b] & (1u << k))) {
                if (j >= 0) choice[j] = ISF_CHOICE_BOTH;
                continue;
            }
            nl++;
            mark_operands(in, choice, i, j, live);
        }
    }
    return nl;
}

/* The segments of s->live where it lies within entry within's (a refinement's): within's listed
 * segments whose guard is still live, cut at the stand-in of s->merged (into *out).  Those are all:
 * the refinement's stand-in is within's or below it on the chain of decided choices, so its cut comes
 * no later than within's, and its live nodes are within's. */
static uint32_t segs_within(isf_specs *s, uint32_t within, uint32_t *out) {
    const isf_spec *w = &E(s, within)->view;
    const uint32_t *guard = s->info.segment_guard;
    uint32_t n = 0;
    *out = isf_prune_standin(&s->info, s->merged);
    for (uint32_t q = 0; q < w->nsegs; q++) {
        uint32_t k = w->segs[q], g = guard[k];
        s->segs[n] = k;
        n += g == ISF_NO_ARG || (s->live[g >> 3] & (1u << (g & 7)));
    }
    return isf_prune_cut(&s->info, *out, s->segs, n);
}

/* The entry whose (canonical) choices are choice, their hash h; UINT32_MAX when there is none. */
static uint32_t find_entry(const isf_specs *s, const uint8_t *choice, uint64_t h) {
    for (size_t k = (size_t)h & (s->index_cap - 1); s->index[k]; k = (k + 1) & (s->index_cap - 1)) {
        if ((s->index[k] >> 32) != (h >> 32)) continue;
        uint32_t id = (uint32_t)s->index[k] - 1;
        const entry *e = E(s, id);
        if (e->hash == h && memcmp(e->view.choice, choice, s->info.nchoices) == 0) return id;
    }
    return UINT32_MAX;
}

/* add_entry where the bound allows it (the entry and the index's growth), else fallback, counted as
 * refused. */
static uint32_t add_bounded(isf_specs *s, const uint8_t *choice, const uint8_t *live, uint32_t nlive, const uint32_t *segs,
                            uint32_t nsegs, uint32_t out, uint64_t h, uint32_t fallback) {
    uint32_t id = UINT32_MAX;
    if (s->bytes + entry_bytes(s, nsegs) + (2 * (s->n + 1) > s->index_cap ? s->index_cap * sizeof *s->index : 0) <= s->max_bytes)
        id = add_entry(s, choice, live, nlive, segs, nsegs, out, h);
    if (id == UINT32_MAX) {
        s->refused++;
        return fallback;
    }
    return id;
}

/* The entry for the choices in s->merged (made canonical here), or fallback when the table is full;
 * within: an entry whose choices s->merged refines as live_within needs, or UINT32_MAX. */
static uint32_t intern_merged(isf_specs *s, uint32_t within, uint32_t fallback) {
    uint32_t nl = within != UINT32_MAX ? live_within(s, within) : isf_prune_live(&s->info, s->merged, s->live, 1);
    uint64_t h = hash_bytes(s->merged, s->info.nchoices);
    uint32_t id = find_entry(s, s->merged, h);
    if (id != UINT32_MAX) return id;
    uint32_t out, ns = within != UINT32_MAX ? segs_within(s, within, &out) : entry_segs(s, &out);
    return add_bounded(s, s->merged, s->live, nl, s->segs, ns, out, h, fallback);
}

uint32_t isf_specs_refine(isf_specs *s, uint32_t parent, uint8_t *decided) {
    uint32_t nc = s->info.nchoices;
    /* The decisions that refine the parent: of choices live and undecided in it (the others are dead
     * or decided there already: a batched kernel may decide them from other lanes), as choice index *
     * 4 + byte, in choice order.  (Decisions are few: 8 bytes a look, ISF_CHOICE_BOTH being 0.) */
    const isf_spec *ps = &E(s, parent)->view;
    const uint8_t *pc = ps->choice;
    uint32_t *drop = s->drop, nd = 0;
    for (uint32_t j0 = 0; j0 < nc; j0 += 8) {
        uint64_t word = 0;
        if (nc - j0 >= 8) memcpy(&word, decided + j0, 8);
        else memcpy(&word, decided + j0, nc - j0);
        if (!word) continue;
        for (uint32_t j = j0; j < j0 + 8 && j < nc; j++)
            if (decided[j] != ISF_CHOICE_BOTH) {
                uint32_t node = s->info.choices[j].node;
                if (pc[j] == ISF_CHOICE_BOTH && (ps->live[node >> 3] & (1u << (node & 7)))) drop[nd++] = j * 4u + decided[j];
                decided[j] = ISF_CHOICE_BOTH;
            }
    }
    if (nd == 0) return parent;
    /* The result is a function of parent and those decisions alone (entries never change, and a
     * refused refinement is not remembered), so a refinement made before gives the same id without the
     * walk over the graph that interning starts with. */
    memo_slot *slot = NULL;
    if (s->memo && nd <= MEMO_PAIRS) {
        uint64_t h = 1469598103934665603ull ^ parent;
        for (uint32_t k = 0; k < nd; k++) h = (h ^ drop[k]) * 1099511628211ull;
        slot = &s->memo[(h ^ (h >> 29)) & s->memo_mask];
        if (slot->parent == parent + 1 && slot->n == nd && memcmp(slot->pair, drop, nd * sizeof *drop) == 0)
            return slot->child;
    }
    memcpy(s->merged, pc, nc);
    for (uint32_t k = 0; k < nd; k++) s->merged[drop[k] >> 2] = (uint8_t)(drop[k] & 3);
    size_t refused = s->refused;
    uint32_t id = intern_merged(s, parent, parent);
    if (slot && s->refused == refused) {
        slot->parent = parent + 1, slot->child = id, slot->n = nd;
        memcpy(slot->pair, drop, nd * sizeof *drop);
    }
    return id;
}

uint32_t isf_specs_adopt(isf_specs *s, const isf_specs *from, uint32_t id) {
    const entry *e = E(from, id);
    /* (its choices are canonical, and its live nodes, segments, stand-in and hash are what interning
     * them here would compute: the same graph) */
    uint32_t mine = find_entry(s, e->view.choice, e->hash);
    if (mine != UINT32_MAX) return mine;
    return add_bounded(s, e->view.choice, e->view.live, e->nlive, e->view.segs, e->view.nsegs, e->view.out, e->hash, 0);
}

uint32_t isf_specs_intern(isf_specs *s, const uint8_t *choice) {
    memcpy(s->merged, choice, s->info.nchoices);
    return intern_merged(s, UINT32_MAX, 0);
}
