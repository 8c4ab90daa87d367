/*
 * The two-thread model of section 2.5: a refiner thread that steps the renderer, and a display thread
 * that wakes at a fixed rate, takes a snapshot and hands it on, sleeping in between.  Steps are short
 * (10 ms), so a snapshot never waits long for the lock, and the refiner never waits for the display
 * longer than one snapshot takes.
 */
#include "isf/render.h"

#include <errno.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <time.h>

#define STEP_SECONDS 0.01

struct isf_refiner {
    pthread_t thread;
    isf_renderer *r;
};

static void *refiner_main(void *p) {
    isf_refiner *t = p;
    isf_stats st;
    do {
        isf_renderer_stats(t->r, &st);
        if (st.cancelled) break;
    } while (!isf_renderer_step(t->r, 0, STEP_SECONDS));
    return NULL;
}

isf_refiner *isf_refiner_start(isf_renderer *r) {
    if (!r) return NULL;
    isf_refiner *t = calloc(1, sizeof *t);
    if (!t) return NULL;
    t->r = r;
    if (pthread_create(&t->thread, NULL, refiner_main, t) != 0) {
        free(t);
        return NULL;
    }
    return t;
}

void isf_refiner_join(isf_refiner *t) {
    if (!t) return;
    pthread_join(t->thread, NULL);
    free(t);
}

struct isf_display {
    pthread_t thread;
    isf_renderer *r;
    double period;
    isf_image out;
    isf_frame_fn frame;
    void *user;
    atomic_int stop;
    pthread_mutex_t mu;
    pthread_cond_t cv;
};

static void *display_main(void *p) {
    isf_display *d = p;
    struct timespec next;
    clock_gettime(CLOCK_MONOTONIC, &next);
    while (1) {
        double s = (double)next.tv_sec + 1e-9 * next.tv_nsec + d->period;
        next.tv_sec = (time_t)s;
        next.tv_nsec = (long)((s - (double)next.tv_sec) * 1e9);
        /* sleep until the next frame, or until stopped */
        pthread_mutex_lock(&d->mu);
        while (!atomic_load(&d->stop)) {
            struct timespec now;
            clock_gettime(CLOCK_MONOTONIC, &now);
            if (now.tv_sec > next.tv_sec || (now.tv_sec == next.tv_sec && now.tv_nsec >= next.tv_nsec)) break;
            /* the condition variable uses the realtime clock: wait in short slices */
            struct timespec until;
            clock_gettime(CLOCK_REALTIME, &until);
            until.tv_nsec += 2000000;
            if (until.tv_nsec >= 1000000000L) until.tv_sec++, until.tv_nsec -= 1000000000L;
            pthread_cond_timedwait(&d->cv, &d->mu, &until);
        }
        pthread_mutex_unlock(&d->mu);
        int stopping = atomic_load(&d->stop);
        /* the statistics first: when they say done, the snapshot taken after them is the final image
         * (taken the other way round, the refiner could finish in between, and the last frame shown
         * would be one before the end) */
        isf_stats st;
        isf_renderer_stats(d->r, &st);
        isf_renderer_snapshot(d->r, &d->out);
        d->frame(d->user, &d->out, &st);
        if (stopping || st.done || st.cancelled) break;
    }
    return NULL;
}

isf_display *isf_display_start(isf_renderer *r, double hz, const isf_image *out, isf_frame_fn frame, void *user) {
    if (!r || !out || !frame || !(hz > 0) || hz > 1000) return NULL;
    isf_display *d = calloc(1, sizeof *d);
    if (!d) return NULL;
    d->r = r;
    d->period = 1.0 / hz;
    d->out = *out;
    d->frame = frame;
    d->user = user;
    atomic_init(&d->stop, 0);
    pthread_mutex_init(&d->mu, NULL);
    pthread_cond_init(&d->cv, NULL);
    if (pthread_create(&d->thread, NULL, display_main, d) != 0) {
        pthread_mutex_destroy(&d->mu);
        pthread_cond_destroy(&d->cv);
        free(d);
        return NULL;
    }
    return d;
}

void isf_display_stop(isf_display *d) {
    if (!d) return;
    pthread_mutex_lock(&d->mu);
    atomic_store(&d->stop, 1);
    pthread_cond_signal(&d->cv);
    pthread_mutex_unlock(&d->mu);
    pthread_join(d->thread, NULL);
    pthread_mutex_destroy(&d->mu);
    pthread_cond_destroy(&d->cv);
    free(d);
}
