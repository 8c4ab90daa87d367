/*
 * Shading records and the pixel buffer.  Each pixel holds the index of a shading record (4 bytes a
 * pixel); a record is written once, for every cell that is rendered (its shade, depth, normal and
 * variance at its centre), and record 0 is the background.  Rendering a cell writes its record's index
 * into the pixels whose centres lie in its projection, so children overwrite their parent; queued
 * cells are rendered when a snapshot first needs them (show_queued), so the snapshot, which then
 * resolves indices into the AOVs, is always the best image so far.  Records live
 * in chunks that never move during a step; each refiner takes indices in blocks, so that it writes
 * its records while the others write theirs.
 */
#include "render_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* A new record; returns its index, or 0 (the background) when out of memory or indices. */
uint32_t rec_new(worker *w) {
    isf_renderer *r = w->r;
    if (w->rec_next == w->rec_end) {
        /* a block: one record with a single refiner (the indices stay dense), 64 with several */
        uint32_t want = r->nworkers > 1 ? 64 : 1;
        if (r->nworkers > 1) pthread_mutex_lock(&r->rec_mu);
        size_t first = r->nrecords, end = first + want;
        if (end > MAX_RECORDS) end = MAX_RECORDS;
        int ok = first < end;
        for (size_t c = first >> CHUNK_BITS; ok && c <= (end - 1) >> CHUNK_BITS; c++)
            if (!r->chunks[c]) ok = (r->chunks[c] = malloc(CHUNK * sizeof(record))) != NULL;
        if (ok) r->nrecords = end;
        if (r->nworkers > 1) {
            /* the step stops for a compaction (a single refiner checks between its iterations) */
            int none = STOP_NONE;
            if (r->nrecords >= r->compact_at) atomic_compare_exchange_strong(&r->stop, &none, STOP_COMPACT);
            pthread_mutex_unlock(&r->rec_mu);
        }
        if (!ok) return 0;
        w->rec_next = (uint32_t)first;
        w->rec_end = (uint32_t)end;
    }
    w->c.records++;
    return w->rec_next++;
}

/* Records that no pixel shows any more (children overwrote their cell) are dropped once there are
 * compact_at records: the live ones are copied, in pixel order, into fresh chunks and the pixels
 * renumbered.  A record shared by a rectangle of pixels stays shared (its pixel's left or upper
 * neighbour has the same record); one whose pixels were split apart by its children's may be copied
 * more than once, so at most one record a pixel survives.  Only between iterations, when no refiner
 * runs and no index is held anywhere but in the pixels, under the lock (snapshots wait); the
 * refiners' blocks are given up.  When memory for the copy is missing, the records are kept as they are
 * and a compaction is tried again later. */
void compact_records(isf_renderer *r) {
    size_t w = (size_t)r->cam.width, npix = w * (size_t)r->cam.height;
    size_t most = npix + 1 < r->nrecords ? npix + 1 : r->nrecords;
    size_t need = (most + CHUNK - 1) / CHUNK;
    record **nc = calloc(need, sizeof *nc);
    uint32_t *row = malloc(2 * w * sizeof *row); /* the row above: old and new index per column */
    int ok = nc && row;
    for (size_t c = 0; ok && c < need; c++) ok = (nc[c] = malloc(CHUNK * sizeof(record))) != NULL;
    if (!ok) {
        if (nc)
            for (size_t c = 0; c < need; c++) free(nc[c]);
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
    for (size_t c = 0; c < MAX_CHUNKS; c++) {
        free(r->chunks[c]);
        r->chunks[c] = c < need ? nc[c] : NULL;
    }
    free(nc);
    free(row);
    r->nrecords = n;
    for (int i = 0; i < r->nworkers; i++) r->w[i].rec_next = r->w[i].rec_end = 0;
    if (r->compact_at < 2 * n) r->compact_at = 2 * n;
    r->st.compactions++;
}


PROFILED void fill_pixels(isf_renderer *r, double ua, double ub, double va, double vb, uint32_t rec) {
    int i0, i1, j0, j1;
    pixel_span(ua, ub, r->cam.width, &i0, &i1);
    pixel_span(va, vb, r->cam.height, &j0, &j1);
    for (int j = j0; j < j1; j++) {
        uint32_t *row = r->pix + (size_t)j * r->cam.width;
        for (int i = i0; i < i1; i++) row[i] = rec;
    }
}
