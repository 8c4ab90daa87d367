/*
 * The rules' shared part (runtime/raa.c, runtime/raa_lanes.c): the helpers every rule uses, and the
 * common case of the frequent rules without a branch ("lane forms"), which the batch forms vectorise.
 * How the rules stay conservative is written at the top of raa.c.  Everything here is static inline:
 * a rule alone and a rule over a batch compile the same formulas, and with -ffp-contract=off (the
 * runtime's flags) round the same way, vector or scalar.
 */
#ifndef ISF_RAA_RULES_H
#define ISF_RAA_RULES_H

#include "isf/raa.h"

/* Every helper and lane form is inlined whole: a vector loop over a rule's lanes may contain no call. */
#define ALWAYS_INLINE static inline __attribute__((always_inline))

#include <float.h>
#include <math.h>

#define U 0x1p-53
#define LIBM_REL (4 * U) /* glibc's exp, log, sin, cos, pow: within 1 ulp; we allow 2 */
#define TWO_PI 6.283185307179586
#define PI 3.141592653589793

/* ---------------------------------------------------------------------------------------------- */
/* helpers                                                                                        */

ALWAYS_INLINE double up(double x) { return x * (1.0 + 0x1p-46) + DBL_MIN; }
/* min and max of two doubles that are not NaN (fmin and fmax are calls into libm) */
ALWAYS_INLINE double dmin(double a, double b) { return a < b ? a : b; }
ALWAYS_INLINE double dmax(double a, double b) { return a > b ? a : b; }
/* min and max that ignore a NaN operand, as fmin and fmax do, without their calls */
ALWAYS_INLINE double nmin(double a, double b) { return a < b || b != b ? a : b; }
ALWAYS_INLINE double nmax(double a, double b) { return a > b || b != b ? a : b; }
ALWAYS_INLINE double rad(const isf_raa *x) { return fabs(x->u) + fabs(x->v) + fabs(x->t) + x->k; }
/* the affine part is unusable (affine top); the hull may still bound the value */
ALWAYS_INLINE int top_in(const isf_raa *x) { return !(fabs(x->c) + rad(x) < INFINITY); }
ALWAYS_INLINE void set_affine_top(isf_raa *z) {
    z->c = NAN;
    z->u = z->v = z->t = 0.0;
    z->k = INFINITY;
}
ALWAYS_INLINE void set_top(isf_raa *z) {
    set_affine_top(z);
    z->lo = -INFINITY;
    z->hi = INFINITY;
}
/* The hull (-inf, +inf) beside a finite affine part means "no more than the affine range": the value's
 * range is then computed from the affine part when a rule needs it.  Values made without information
 * beyond their affine range carry it (exact values, coordinates, linear combinations of such values),
 * so that the linear rules stay as cheap as without a hull.  Any other hull of a value with a finite
 * affine part is stored intersected with the affine range: reading the range is then two loads. */
ALWAYS_INLINE int neutral(const isf_raa *x) { return x->lo == -INFINITY && x->hi == INFINITY; }
ALWAYS_INLINE void set_neutral(isf_raa *z) {
    z->lo = -INFINITY;
    z->hi = INFINITY;
}
ALWAYS_INLINE void set_exact(isf_raa *z, double c) {
    z->c = c;
    z->u = z->v = z->t = z->k = 0.0;
    set_neutral(z); /* (its affine range is [c, c]) */
}
/* isf_raa_make: the affine form c + u eu + v ev + t et +- k, its hull neutral; top where a coefficient
 * is not finite or k is not >= 0 */
ALWAYS_INLINE void make_raa(isf_raa *z, double c, double u, double v, double t, double k) {
    z->c = c;
    z->u = u;
    z->v = v;
    z->t = t;
    z->k = k;
    set_neutral(z); /* (its range: the affine range) */
    if (top_in(z) || !(k >= 0.0)) set_top(z);
}
/* isf_raa_var where its operand is finite: a copy of the affine part, the hull neutral */
ALWAYS_INLINE int var_lane(isf_raa *r, const isf_raa *x) {
    r->c = x->c;
    r->u = x->u;
    r->v = x->v;
    r->t = x->t;
    r->k = x->k;
    set_neutral(r);
    return (!top_in(r)) & (x->k >= 0.0);
}
/* *r = c ? *a : *b, field by field (a select of each double, no branch) */
ALWAYS_INLINE void select_raa(isf_raa *r, int c, const isf_raa *a, const isf_raa *b) {
    r->c = c ? a->c : b->c;
    r->u = c ? a->u : b->u;
    r->v = c ? a->v : b->v;
    r->t = c ? a->t : b->t;
    r->k = c ? a->k : b->k;
    r->lo = c ? a->lo : b->lo;
    r->hi = c ? a->hi : b->hi;
}
/* A double >= s (resp. <= s) as real numbers, for s the rounded value of a real sum. */
ALWAYS_INLINE double next_up(double s) { return s + (fabs(s) * 0x1p-50 + 0x1p-1060); }
ALWAYS_INLINE double next_down(double s) { return s - (fabs(s) * 0x1p-50 + 0x1p-1060); }
/* The same for a hull end s = fl(p op q) of doubles p, q (one rounding: 2 ulps cover the point kernel's
 * double, below or above by monotone rounding, and the exact real result); an infinite end stays. */
ALWAYS_INLINE double hup(double s) { return fabs(s) < INFINITY ? s + (fabs(s) * 0x1p-51 + 0x1p-1070) : s; }
ALWAYS_INLINE double hdn(double s) { return fabs(s) < INFINITY ? s - (fabs(s) * 0x1p-51 + 0x1p-1070) : s; }

/* Rigorous interval [a, b] of an affine part with centre c and radius r = rad(x) (finite), and of the
 * affine part of a value x that is not affine top. */
ALWAYS_INLINE void affine_range(double c, double r, double *a, double *b) {
    int z0 = r == 0.0;
    r = z0 ? 0.0 : up(r);
    double lo = c - r, hi = c + r;
    *a = z0 ? lo : next_down(lo);
    *b = z0 ? hi : next_up(hi);
}
ALWAYS_INLINE void affine_bounds(const isf_raa *x, double *a, double *b) { affine_range(x->c, rad(x), a, b); }

/* The range [a, b] of a value: its stored range when that is finite (stored_range), else the affine
 * range (when the affine part is finite) intersected with the hull (hull_within, the hull [lo, hi]
 * within the affine range [p, q] where fin: the affine part finite, !top_in).  Either end may be
 * infinite for affine top.  bounds_lane computes it without a branch (the lane forms); bounds takes
 * the stored range's shortcut first, bounds_r too with the radius its caller computed: the same
 * values. */
ALWAYS_INLINE void hull_within(double lo, double hi, double p, double q, int fin, double *a, double *b) {
    int known = lo <= hi; /* (NaN ends: nothing known from the hull) */
    double l = known ? lo : -INFINITY, h = known ? hi : INFINITY;
    l = fin && p > l ? p : l;
    h = fin && q < h ? q : h;
    int crossed = fin && l > h; /* (cannot be for sound operands) */
    *a = crossed ? p : l;
    *b = crossed ? q : h;
}
ALWAYS_INLINE int stored_range(double lo, double hi) { return lo > -INFINITY && hi < INFINITY && lo <= hi; }
ALWAYS_INLINE void bounds_lane(const isf_raa *x, double *a, double *b) {
    double lo = x->lo, hi = x->hi;
    int stored = stored_range(lo, hi);
    double p, q, l, h;
    affine_bounds(x, &p, &q); /* (NaN for an affine top: not used) */
    hull_within(lo, hi, p, q, !top_in(x), &l, &h);
    *a = stored ? lo : l;
    *b = stored ? hi : h;
}
ALWAYS_INLINE void bounds(const isf_raa *x, double *a, double *b) {
    double lo = x->lo, hi = x->hi;
    if (stored_range(lo, hi)) {
        *a = lo;
        *b = hi;
        return;
    }
    bounds_lane(x, a, b);
}
/* (bounds_r: r = rad(x), fin = !top_in(x)) */
ALWAYS_INLINE void bounds_r(const isf_raa *x, double r, int fin, double *a, double *b) {
    double lo = x->lo, hi = x->hi;
    if (stored_range(lo, hi)) {
        *a = lo;
        *b = hi;
        return;
    }
    double p, q;
    affine_range(x->c, r, &p, &q);
    hull_within(lo, hi, p, q, fin, a, b);
}

/* isf_raa_radius: the radius of the value's range (the affine radius or the hull's half-width, the
 * smaller), rounded up; infinite for an unbounded range. */
/* radius_in is its core, for x's range [a, b] (bounds') */
ALWAYS_INLINE double radius_in(const isf_raa *x, double a, double b) {
    int unbounded = !(a > -INFINITY && b < INFINITY);
    double h = 0.5 * b - 0.5 * a; /* (rounded up below) */
    h = up(h);
    double r = rad(x);
    r = r == 0.0 ? 0.0 : up(r);
    h = !top_in(x) && r < h ? r : h;
    return unbounded ? INFINITY : h;
}
ALWAYS_INLINE double radius_of(const isf_raa *x) {
    double a, b;
    bounds_lane(x, &a, &b); /* (bounds without its shortcut: the same values, no branch) */
    return radius_in(x, a, b);
}
ALWAYS_INLINE int affine_ok(const isf_raa *x) { return !top_in(x); }
/* whether a range [a, b] (bounds') may hold 0 (NaN ends: it may) */
ALWAYS_INLINE int holds_zero(double a, double b) { return !(a > 0.0) && !(b < 0.0); }

/* Whether a hull [lo, hi] says more than the affine range [a, b] it lies in: one of its ends is inside
 * by more than 2^-30 of the affine width (beyond rounding), or it tells a sign the affine range does
 * not.  Otherwise the value is left neutral: its range is the affine range (no wider, to rounding), and
 * the linear rules after it keep their fast path. */
ALWAYS_INLINE int informative(double lo, double hi, double a, double b) {
    int sign = (a < 0.0 && lo >= 0.0) || (b > 0.0 && hi <= 0.0); /* a sign the affine form cannot tell */
    double w = 0x1p-30 * (b - a);
    return sign | (lo - a > w) | (b - hi > w);
}

/* Sets the hull of z (whose affine part is set) to [lo, hi]; NaN ends make z top.  An affine top with a
 * finite hull becomes the hull as an affine form (its private symbol), so later rules keep the affine
 * arithmetic going; a hull that is the whole line with an affine top is top.  With a finite affine
 * part, intersect: the hull is intersected with z's rigorous affine range (set_hull, for binary rules,
 * whose affine result may be the tighter one); without, it is stored as it is (set_image, for the
 * interval image of a unary rule over its operand's range: it lies within the result's affine range
 * already, since the affine result encloses f over that range).
 *
 * hull_lane does the common case, z's affine part finite and no NaN end, without a branch, and returns
 * 0 for the others, which isf__raa_store_hull_rare (raa.c) does from the same lo and hi. */
/* hull_range is its core, z's affine range [a, b] given (rigorous where intersect) */
ALWAYS_INLINE void hull_range(isf_raa *z, double lo, double hi, double a, double b, int intersect) {
    int empty = lo > hi; /* (no image: nothing known from it) */
    lo = empty ? -INFINITY : lo;
    hi = empty ? INFINITY : hi;
    int keep = informative(lo, hi, a, b);
    if (intersect) {
        lo = a > lo ? a : lo;
        hi = b < hi ? b : hi;
        int crossed = lo > hi; /* (cannot be for sound operands) */
        lo = crossed ? a : lo;
        hi = crossed ? b : hi;
    }
    z->lo = keep ? lo : -INFINITY;
    z->hi = keep ? hi : INFINITY;
}
ALWAYS_INLINE int hull_lane(isf_raa *z, double lo, double hi, int intersect) {
    int ok = lo == lo && hi == hi && !top_in(z);
    double a, b;
    if (intersect) {
        affine_bounds(z, &a, &b);
    } else {
        double r = rad(z); /* (for the decision only: no margins needed) */
        a = z->c - r;
        b = z->c + r;
    }
    hull_range(z, lo, hi, a, b, intersect);
    return ok;
}
void isf__raa_store_hull_rare(isf_raa *z, double lo, double hi);
ALWAYS_INLINE void store_hull(isf_raa *z, double lo, double hi, int intersect) {
    if (!hull_lane(z, lo, hi, intersect)) isf__raa_store_hull_rare(z, lo, hi);
}
ALWAYS_INLINE void set_hull(isf_raa *z, double lo, double hi) { store_hull(z, lo, hi, 1); }
ALWAYS_INLINE void set_image(isf_raa *z, double lo, double hi) { store_hull(z, lo, hi, 0); }

/* z->c, u, v, t are set; kk >= 0 is the private part plus explicit error terms; rel (in units of U)
 * is added over the magnitude of every coefficient.  The hull is left neutral: a rule with more to say
 * sets it after. */
/* z's affine part made affine top where bad, or where it overflowed (without a branch) */
ALWAYS_INLINE void affine_top_unless_finite(isf_raa *z, int bad) {
    bad |= !(fabs(z->c) + rad(z) < INFINITY);
    z->c = bad ? NAN : z->c;
    z->u = bad ? 0.0 : z->u;
    z->v = bad ? 0.0 : z->v;
    z->t = bad ? 0.0 : z->t;
    z->k = bad ? INFINITY : z->k;
}
ALWAYS_INLINE void finish(isf_raa *z, double kk, double rel) {
    double mag = fabs(z->c) + fabs(z->u) + fabs(z->v) + fabs(z->t) + kk;
    z->k = up(kk + rel * U * mag);
    set_neutral(z);
    affine_top_unless_finite(z, 0);
}

/* Hull images of the linear operations, from the operands' ranges; an end that is NaN (inf - inf)
 * makes the result top in set_hull. */
/* (the _b forms here and below take the operands' ranges, bounds' or bounds_lane's, which are the same
 * doubles: the rules, whose bounds reads a stored range in two loads, pass them) */
ALWAYS_INLINE void hull_add_b(double a, double b, double c, double d, double *lo, double *hi) {
    double l = a + c, h = b + d;
    int nan = l != l || h != h;
    l = nan ? NAN : l;
    h = nan ? NAN : h;
    *lo = hdn(l);
    *hi = hup(h);
}
ALWAYS_INLINE void hull_add(const isf_raa *x, const isf_raa *y, double *lo, double *hi) {
    double a, b, c, d;
    bounds_lane(x, &a, &b);
    bounds_lane(y, &c, &d);
    hull_add_b(a, b, c, d, lo, hi);
}
ALWAYS_INLINE void hull_sub_b(double a, double b, double c, double d, double *lo, double *hi) {
    double l = a - d, h = b - c;
    int nan = l != l || h != h;
    l = nan ? NAN : l;
    h = nan ? NAN : h;
    *lo = hdn(l);
    *hi = hup(h);
}
ALWAYS_INLINE void hull_sub(const isf_raa *x, const isf_raa *y, double *lo, double *hi) {
    double a, b, c, d;
    bounds_lane(x, &a, &b);
    bounds_lane(y, &c, &d);
    hull_sub_b(a, b, c, d, lo, hi);
}
/* [a, b] * c for an exact c; 0 * inf is NaN (the point kernel's too). */
ALWAYS_INLINE void hull_scale(double a, double b, double c, double *lo, double *hi) {
    double p = a * c, q = b * c;
    int nan = p != p || q != q;
    *lo = nan ? NAN : hdn(dmin(p, q));
    *hi = nan ? NAN : hup(dmax(p, q));
}

ALWAYS_INLINE int exact_value(const isf_raa *x) { return x->u == 0.0 && x->v == 0.0 && x->t == 0.0 && x->k == 0.0; }

/* [a, b] * [c, d]: the extreme corner products, rounded outward; a NaN corner (0 * inf) is NaN. */
ALWAYS_INLINE void hull_mul(double a, double b, double c, double d, double *lo, double *hi) {
    double p1 = a * c, p2 = a * d, p3 = b * c, p4 = b * d;
    int nan = p1 != p1 || p2 != p2 || p3 != p3 || p4 != p4;
    *lo = nan ? NAN : hdn(dmin(dmin(p1, p2), dmin(p3, p4)));
    *hi = nan ? NAN : hup(dmax(dmax(p1, p2), dmax(p3, p4)));
}

enum { LINEAR = 0, CONVEX = 1, CONCAVE = -1 };

/* Bounds of e(x) = f(x) - alpha*(x - c0) collected piece by piece.  Measuring the linear part from c0
 * (the operand's centre) keeps every error term proportional to the cell's radius, not to the size of
 * its coordinates: a planet-sized x with centimetre cells stays tight. */
typedef struct {
    double lo, hi;
} ebounds;

ALWAYS_INLINE void eb_init(ebounds *e) {
    e->lo = INFINITY;
    e->hi = -INFINITY;
}

/*
 * Extends *e to cover e(x) = f(x) - alpha*(x - c0) for x in [p, q], on which f is convex, concave or
 * linear.  fp = f(p), fq = f(q); for curved pieces a tangent at m in [p, q]: fm = f(m), dm = f'(m).
 * rel: the relative error of every f value used here and of the point kernel's own f; fbound >= |f|
 * on [p, q] (for the point kernel's margin).
 */
ALWAYS_INLINE void piece(ebounds *e, double c0, double p, double q, double alpha, int shape, double fp, double fq, double m,
                         double fm, double dm, double rel, double fbound) {
    double sp = p - c0, sq = q - c0; /* each off by at most U times itself */
    double ap = alpha * sp, aq = alpha * sq;
    double ep = fp - ap, eq = fq - aq;
    double errp = (rel + 4 * U) * (fabs(fp) + fabs(ap)) + 2 * U * fabs(ap);
    double errq = (rel + 4 * U) * (fabs(fq) + fabs(aq)) + 2 * U * fabs(aq);
    double lo = nmin(ep - errp, eq - errq);
    double hi = nmax(ep + errp, eq + errq);
    if (shape != LINEAR) {
        /* The line through (m, fm) with slope dm, minus alpha*(x - c0), at its extreme over [p, q]:
         * fm + dm*(x - m) - alpha*(x - c0) = (fm - dm*(m - c0)) + (dm - alpha)*(x - c0). */
        double sm = m - c0;
        double dsm = dm * sm;
        double t0 = fm - dsm;
        double s = dm - alpha;
        double tp = s * sp, tq = s * sq;
        double smax = nmax(fabs(sp), fabs(sq));
        double err = (rel + 4 * U) * (fabs(fm) + fabs(dsm)) + 2 * U * fabs(dsm) + rel * fabs(dm) * (q - p) +
                     4 * U * (fabs(dm) + fabs(alpha)) * smax + 4 * U * (fabs(tp) + fabs(tq));
        if (shape == CONVEX)
            lo = t0 + nmin(tp, tq) - err; /* convex f lies above its tangents */
        else
            hi = t0 + nmax(tp, tq) + err; /* concave f lies below its tangents */
    }
    double margin = rel * fbound;
    lo -= margin;
    hi += margin;
    lo = lo >= -INFINITY ? lo : -INFINITY; /* NaN: make the result top below */
    hi = hi <= INFINITY ? hi : INFINITY;
    e->lo = lo < e->lo ? lo : e->lo;
    e->hi = hi > e->hi ? hi : e->hi;
}


/* [lo, hi] widened by rel relative (the libm error of the values and the point kernel's rounding), and
 * by 16 subnormal ulps absolute (below DBL_MIN the error of a libm value is absolute: an ulp of 2^-1074;
 * an absolute DBL_MIN here would double a result near underflow). */
ALWAYS_INLINE void widen(double *lo, double *hi, double rel) {
    double l = *lo, h = *hi;
    *lo = fabs(l) < INFINITY ? l - (2 * rel * fabs(l) + 0x1p-1070) : l;
    *hi = fabs(h) < INFINITY ? h + (2 * rel * fabs(h) + 0x1p-1070) : h;
}

/*
 * z = alpha*(x - x.c) + zeta +- delta, where [e->lo, e->hi] bounds f(x) - alpha*(x - x.c) over x's
 * range (the pieces were measured from c0 = x.c), and the hull [ilo, ihi], a rigorous interval image of
 * f over the same range.
 */
ALWAYS_INLINE void emit_affine(isf_raa *r, const isf_raa *x, double alpha, const ebounds *e) {
    double zeta = 0.5 * e->lo + 0.5 * e->hi;
    double delta = 0.5 * e->hi - 0.5 * e->lo;
    delta += 2 * U * (fabs(zeta) + fabs(delta)); /* covers the rounding of zeta and delta */
    r->c = zeta;
    r->u = alpha * x->u;
    r->v = alpha * x->v;
    r->t = alpha * x->t;
    finish(r, fabs(alpha) * x->k + delta, 2);
}
ALWAYS_INLINE int emit_finite(double alpha, const ebounds *e) {
    return e->lo > -INFINITY && e->hi < INFINITY && fabs(alpha) < INFINITY;
}
/* emit without a branch where the bounds, alpha and the result are finite; 0 otherwise (emit then) */
ALWAYS_INLINE int emit_lane(isf_raa *z, const isf_raa *x, double alpha, const ebounds *e, double ilo, double ihi) {
    emit_affine(z, x, alpha, e);
    return emit_finite(alpha, e) & hull_lane(z, ilo, ihi, 0);
}
ALWAYS_INLINE void emit(isf_raa *z, const isf_raa *x, double alpha, const ebounds *e, double ilo, double ihi) {
    isf_raa r;
    emit_affine(&r, x, alpha, e);
    if (!emit_finite(alpha, e)) set_affine_top(&r);
    set_image(&r, ilo, ihi);
    *z = r;
}

/* z = the hull [lo, hi] alone, for an operand whose affine part is top. */
ALWAYS_INLINE void hull_only(isf_raa *z, double lo, double hi) {
    isf_raa r;
    set_affine_top(&r);
    set_image(&r, lo, hi);
    *z = r;
}

ALWAYS_INLINE int tiny_width(double a, double b) { return (b - a) <= 0x1p-20 * (fabs(a) + fabs(b)); }
ALWAYS_INLINE double clampd(double x, double lo, double hi) { return x < lo ? lo : (x > hi ? hi : x); }

/* ---------------------------------------------------------------------------------------------- */
/* the common cases of the rules, without a branch                                                */
/*
 * X_lane(r, ...) computes rule X's result where its common case holds and returns 1 there; where it
 * returns 0, *r is not the result and the rule's full form (raa.c) decides.  Every full rule with a lane
 * form starts with it, and the batch forms (raa_lanes.c) run it over a batch's lanes in a loop the
 * compiler vectorises, then the full rule on the lanes it did not take: one definition of each rule,
 * the same doubles for a value alone and in a batch.  The common case: operands with a finite affine
 * part and a hull that is neutral or finite; results that do not overflow.
 */

/* the affine part of x + y, its hull neutral */
ALWAYS_INLINE void add_affine(isf_raa *r, const isf_raa *x, const isf_raa *y) {
    r->c = x->c + y->c;
    r->u = x->u + y->u;
    r->v = x->v + y->v;
    r->t = x->t + y->t;
    finish(r, x->k + y->k, 2); /* U per coefficient; U for the point kernel's rounding */
}
/* both operands neutral and finite: the affine part is the result */
ALWAYS_INLINE int plain_pair(const isf_raa *x, const isf_raa *y) {
    return neutral(x) & neutral(y) & (!top_in(x)) & (!top_in(y));
}
/* The hull [lo, hi] of a sum or difference r of x and y (whose affine part is set), where an operand is
 * not neutral; whether the lane form holds. */
ALWAYS_INLINE int sum_hull(isf_raa *r, const isf_raa *x, const isf_raa *y, double lo, double hi) {
    isf_raa h = *r;
    int hull_ok = hull_lane(&h, lo, hi, 1);
    int plain = neutral(x) & neutral(y);
    r->lo = plain ? r->lo : h.lo;
    r->hi = plain ? r->hi : h.hi;
    return (!top_in(x)) & (!top_in(y)) & (plain | hull_ok);
}
/* (x's range [a, b], y's [c, d]) */
ALWAYS_INLINE int add_lane_b(isf_raa *r, const isf_raa *x, const isf_raa *y, double a, double b, double c, double d) {
    add_affine(r, x, y);
    /* neutral operands: the affine range is all a hull could say; else the interval image too */
    double lo, hi;
    hull_add_b(a, b, c, d, &lo, &hi);
    return sum_hull(r, x, y, lo, hi);
}
ALWAYS_INLINE int add_lane(isf_raa *r, const isf_raa *x, const isf_raa *y) {
    double a, b, c, d;
    bounds_lane(x, &a, &b);
    bounds_lane(y, &c, &d);
    return add_lane_b(r, x, y, a, b, c, d);
}

/* the affine part of x - y, its hull neutral */
ALWAYS_INLINE void sub_affine(isf_raa *r, const isf_raa *x, const isf_raa *y) {
    r->c = x->c - y->c;
    r->u = x->u - y->u;
    r->v = x->v - y->v;
    r->t = x->t - y->t;
    finish(r, x->k + y->k, 2); /* U per coefficient; U for the point kernel's rounding */
}
ALWAYS_INLINE int sub_lane_b(isf_raa *r, const isf_raa *x, const isf_raa *y, double a, double b, double c, double d) {
    sub_affine(r, x, y);
    /* neutral operands: the affine range is all a hull could say; else the interval image too */
    double lo, hi;
    hull_sub_b(a, b, c, d, &lo, &hi);
    return sum_hull(r, x, y, lo, hi);
}
ALWAYS_INLINE int sub_lane(isf_raa *r, const isf_raa *x, const isf_raa *y) {
    double a, b, c, d;
    bounds_lane(x, &a, &b);
    bounds_lane(y, &c, &d);
    return sub_lane_b(r, x, y, a, b, c, d);
}

ALWAYS_INLINE int neg_lane(isf_raa *r, const isf_raa *x) {
    r->c = -x->c; /* exact */
    r->u = -x->u;
    r->v = -x->v;
    r->t = -x->t;
    r->k = x->k;
    r->lo = -x->hi;
    r->hi = -x->lo;
    return (!top_in(r));
}

/* x * c for an exact c, the plain case of isf_raa_scale */
ALWAYS_INLINE void scale_plain(isf_raa *r, const isf_raa *x, double c) {
    r->c = x->c * c;
    r->u = x->u * c;
    r->v = x->v * c;
    r->t = x->t * c;
    finish(r, fabs(c) * x->k, 2);
}
/* x * c for an exact c */
ALWAYS_INLINE int scale_lane_b(isf_raa *r, const isf_raa *x, double c, double a, double b) {
    scale_plain(r, x, c);
    double lo, hi;
    hull_scale(a, b, c, &lo, &hi);
    isf_raa h = *r;
    int hull_ok = hull_lane(&h, lo, hi, 0);
    int plain = neutral(x); /* (then the affine result says it all) */
    r->lo = plain ? r->lo : h.lo;
    r->hi = plain ? r->hi : h.hi;
    return (fabs(c) < INFINITY) & (!top_in(x)) & (plain | hull_ok);
}
ALWAYS_INLINE int scale_lane(isf_raa *r, const isf_raa *x, double c) {
    double a, b;
    bounds_lane(x, &a, &b);
    return scale_lane_b(r, x, c, a, b);
}

/* The affine part of x / c for a value that is not affine top (its hull neutral). */
ALWAYS_INLINE void divc_affine(isf_raa *r, const isf_raa *x, double c) {
    r->c = x->c / c;
    r->u = x->u / c;
    r->v = x->v / c;
    r->t = x->t / c;
    finish(r, x->k / fabs(c), 2);
}
/* x / c, the rule's common cases (isf_raa_divc) without a branch: a finite affine part and c != 0, with
 * the interval image of the operand's range where it has a hull. */
ALWAYS_INLINE int divc_lane(isf_raa *r, const isf_raa *x, double c) {
    divc_affine(r, x, c);
    double a, b;
    bounds_lane(x, &a, &b); /* (bounds' values, without its shortcut) */
    double p = a / c, q = b / c;
    double lo = hdn(dmin(p, q)), hi = hup(dmax(p, q)); /* (p, q not NaN where it holds; hdn and hup make
                                                          either zero's sign the same end) */
    isf_raa h = *r;
    int hull_ok = hull_lane(&h, lo, hi, 0);
    int plain = neutral(x); /* (then the affine result says it all) */
    r->lo = plain ? r->lo : h.lo;
    r->hi = plain ? r->hi : h.hi;
    return (!top_in(x)) & (c != 0.0) & (plain | (hull_ok & (p == p) & (q == q)));
}

/* The rules add, sub and scale for callers of the rules in C (the noises): the rule's frequent case
 * (plain operands: the affine result alone) inline, as the rule takes it first; else the rule. */
ALWAYS_INLINE void sum_rule(isf_raa *z, const isf_raa *x, const isf_raa *y, int is_sub) {
    if (plain_pair(x, y)) {
        isf_raa r;
        if (is_sub)
            sub_affine(&r, x, y);
        else
            add_affine(&r, x, y);
        *z = r;
    } else if (is_sub) {
        isf_raa_sub(z, x, y);
    } else {
        isf_raa_add(z, x, y);
    }
}
ALWAYS_INLINE void add_rule(isf_raa *z, const isf_raa *x, const isf_raa *y) { sum_rule(z, x, y, 0); }
ALWAYS_INLINE void sub_rule(isf_raa *z, const isf_raa *x, const isf_raa *y) { sum_rule(z, x, y, 1); }
ALWAYS_INLINE void scale_rule(isf_raa *z, const isf_raa *x, double c) {
    if (fabs(c) < INFINITY && neutral(x) && !top_in(x)) {
        isf_raa r;
        scale_plain(&r, x, c);
        *z = r;
    } else {
        isf_raa_scale(z, x, c);
    }
}

/* The affine product of x and y, neither exact nor affine top; *rr is the product of their radii. */
ALWAYS_INLINE void mul_affine(isf_raa *r, const isf_raa *x, const isf_raa *y, double *rr_out) {
    double pu = x->u * y->u, pv = x->v * y->v, pt = x->t * y->t;
    double diag = fabs(pu) + fabs(pv) + fabs(pt);
    double cc = x->c * y->c;
    /* The diagonal terms x_i*y_i*e_i^2 lie in x_i*y_i*[0, 1]: their midpoint goes to the centre. */
    r->c = cc + 0.5 * (pu + pv + pt);
    double a1 = x->c * y->u, a2 = y->c * x->u;
    double b1 = x->c * y->v, b2 = y->c * x->v;
    double c1 = x->c * y->t, c2 = y->c * x->t;
    r->u = a1 + a2;
    r->v = b1 + b2;
    r->t = c1 + c2;
    double rx = rad(x), ry = rad(y);
    double rr = rx * ry;
    /* Off-diagonal products of the deviations, plus half of each diagonal one. */
    double rest = rr - 0.5 * diag;
    rest = rest < 0.0 ? 0.0 : rest;
    double kk = fabs(x->c) * y->k + fabs(y->c) * x->k + rest;
    double err = 2 * U * (fabs(cc) + diag) + U * (fabs(a1) + fabs(a2) + fabs(b1) + fabs(b2) + fabs(c1) + fabs(c2)) +
                 8 * U * rr;
    finish(r, kk + err, 2);
    *rr_out = rr;
}
/* Whether the interval product is worth computing beside the affine one: it can be narrower only when
 * an operand carries a hull, or when the product of the radii is comparable to the linear part
 * (otherwise both are about |x.c| ry + |y.c| rx). */
ALWAYS_INLINE int mul_wants_hull(const isf_raa *x, const isf_raa *y, double rr) {
    return (!neutral(x)) | (!neutral(y)) | (rr >= 0.5 * (fabs(x->c) * rad(y) + fabs(y->c) * rad(x)));
}
ALWAYS_INLINE int mul_lane_b(isf_raa *r, const isf_raa *x, const isf_raa *y, double lx, double hx, double ly, double hy) {
    double rr, lo, hi;
    mul_affine(r, x, y, &rr);
    hull_mul(lx, hx, ly, hy, &lo, &hi);
    isf_raa h = *r;
    int hull_ok = hull_lane(&h, lo, hi, 1);
    int want = mul_wants_hull(x, y, rr);
    r->lo = want ? h.lo : r->lo;
    r->hi = want ? h.hi : r->hi;
    return (!exact_value(x)) & (!exact_value(y)) & (!top_in(x)) & (!top_in(y)) & ((!want) | hull_ok);
}
ALWAYS_INLINE int mul_lane(isf_raa *r, const isf_raa *x, const isf_raa *y) {
    double lx, hx, ly, hy;
    bounds_lane(x, &lx, &hx);
    bounds_lane(y, &ly, &hy);
    return mul_lane_b(r, x, y, lx, hx, ly, hy);
}

/* The affine square of a value that is not affine top (the result's hull left neutral). */
ALWAYS_INLINE void square_affine(isf_raa *r, const isf_raa *x) {
    /* x = c + d with |d| <= R: x^2 = c^2 + 2c*d + d^2 and d^2 lies in [0, R^2]. */
    double R = rad(x);
    R = R == 0.0 ? 0.0 : up(R);
    double h = 0.5 * (R * R);
    double cc = x->c * x->c;
    r->c = cc + h;
    double two_c = 2.0 * x->c;
    r->u = two_c * x->u;
    r->v = two_c * x->v;
    r->t = two_c * x->t;
    double kk = fabs(two_c) * x->k + h;
    finish(r, kk + U * cc + 2 * U * h, 2);
}
/* The interval square of [a, b], rounded outward. */
ALWAYS_INLINE void square_image(double a, double b, double *lo, double *hi) {
    int pos = a >= 0.0, negv = b <= 0.0;
    double aa = a * a, bb = b * b;
    double l = pos ? aa : negv ? bb : 0.0;
    double h = pos ? bb : negv ? aa : dmax(aa, bb);
    *lo = dmax(hdn(l), 0.0);
    *hi = hup(h);
}
ALWAYS_INLINE int square_lane_b(isf_raa *r, const isf_raa *x, double a, double b) {
    double lo, hi;
    square_image(a, b, &lo, &hi);
    square_affine(r, x);
    return (!top_in(x)) & hull_lane(r, lo, hi, 0);
}
ALWAYS_INLINE int square_lane(isf_raa *r, const isf_raa *x) {
    double a, b;
    bounds_lane(x, &a, &b);
    return square_lane_b(r, x, a, b);
}

/* sqrt of a value whose range [a, b] has a > 0: concave, the secant's slope 1 / s, s = sqrt a + sqrt b
 * (without cancellation), and the tangent parallel to it above.  It touches at m = (s / 2)^2, where
 * sqrt m = s / 2 and sqrt'(m) = 1 / s, the slope itself: no third root and no more division.  With s and
 * 1 / s rounded and m = (s / 2)^2 rounded (and clamped to [a, b], which moves it by a few ulps at most:
 * s / 2 lies between the rounded roots), s / 2 is within 2U of sqrt m and 1 / s within 2.5U of
 * sqrt'(m), so the tangent's values carry 4U (piece's rel, which also covers the roots at the ends, U / 2
 * each, and the point kernel's correctly rounded sqrt).  That needs m normal: where s < 2^-510, (s /
 * 2)^2 may round to a subnormal with an error far above U relative, and the tangent is taken at m =
 * 1 / (4 alpha^2) with its own root and derivative, as the rule did before (the lane form leaves those
 * lanes to the rule: the return value, s, tells). */
#define SQRT_TANGENT_FROM 0x1p-510 /* (the least s for the tangent at (s / 2)^2: m stays normal) */
ALWAYS_INLINE double sqrt_pos(ebounds *e, double *alpha, double *ilo, double *ihi, const isf_raa *x, double a, double b,
                              int lane) {
    double sb = sqrt(b), sa = sqrt(a);
    double l = sa, h = sb;
    widen(&l, &h, U);
    *ilo = l < 0.0 ? 0.0 : l;
    *ihi = h;
    double s = sa + sb;
    *alpha = 1.0 / s; /* the secant (sqrt b - sqrt a)/(b - a) */
    double m, sm, dm, rel;
    if (lane || s >= SQRT_TANGENT_FROM) {
        sm = 0.5 * s;
        m = clampd(sm * sm, a, b);
        dm = *alpha;
        rel = 4 * U;
    } else {
        m = clampd(0.25 / (*alpha * *alpha), a, b);
        sm = sqrt(m);
        dm = 0.5 / sm;
        rel = 2 * U;
    }
    eb_init(e);
    piece(e, x->c, a, b, *alpha, CONCAVE, sa, sb, m, sm, dm, rel, sb);
    return s;
}
ALWAYS_INLINE int sqrt_lane_b(isf_raa *r, const isf_raa *x, double a, double b) {
    double alpha, ilo, ihi;
    ebounds e;
    double s = sqrt_pos(&e, &alpha, &ilo, &ihi, x, a, b, 1);
    return (a > 0.0) & (b < INFINITY) & (s >= SQRT_TANGENT_FROM) & (!top_in(x)) & emit_lane(r, x, alpha, &e, ilo, ihi);
}
ALWAYS_INLINE int sqrt_lane(isf_raa *r, const isf_raa *x) {
    double a, b;
    bounds_lane(x, &a, &b);
    return sqrt_lane_b(r, x, a, b);
}

/* |x|: x itself where its range is >= 0, -x where <= 0, else the secant over the range, linear pieces. */
ALWAYS_INLINE int abs_lane(isf_raa *r, const isf_raa *x) {
    double a, b;
    bounds_lane(x, &a, &b);
    isf_raa n, s;
    int neg_ok = neg_lane(&n, x);
    double alpha = (a + b) / (b - a);
    ebounds e;
    eb_init(&e);
    piece(&e, x->c, a, 0.0, alpha, LINEAR, -a, 0.0, 0, 0, 0, 0.0, 0.0);
    piece(&e, x->c, 0.0, b, alpha, LINEAR, 0.0, b, 0, 0, 0, 0.0, 0.0);
    int s_ok = emit_lane(&s, x, alpha, &e, 0.0, nmax(-a, b));
    int pos = a >= 0.0, negv = b <= 0.0;
    select_raa(r, pos, x, negv ? &n : &s);
    return pos | (negv & neg_ok) | ((!pos) & (!negv) & (!top_in(x)) & s_ok);
}

/* min (is_max = 0) or max of x and y, neither top, where their difference d = x - y straddles zero: d's
 * range [a, b], a < 0 < b (it holds the real x - y at every point of the cell).  With a slope alpha in
 * [-1, 1], |d| = alpha d + e(d), and e is convex, 0 at d = 0 and largest at an end, so 0 <= e <= E =
 * max(e(a), e(b)) = max(-a (1 + alpha), b (1 - alpha)).  Then min(x, y) = (x + y - |d|)/2 = p x + q y -
 * e/2, for p = (1 - alpha)/2 and q = (1 + alpha)/2 (max: p x + q y + e/2, p = (1 + alpha)/2): one affine
 * combination of the operands, its centre moved by E/4 and its private radius p kx + q ky + E/4.
 * (Computing it as (x + y)/2 - |x - y|/2 rule by rule took five rules, and their radii added up to
 * max(p, q) (kx + ky) + E/4, no tighter.)  p and q are doubles with p + q = 1 exactly: the one of them
 * in [1/2, 1] is rounded, the other is 1 minus it (exact, Sterbenz), and alpha = q - p is then exact
 * too (2q - 1, or 1 - 2p).  Each coefficient is two products and a sum (the centre one more): their
 * roundings are within 4U of the magnitudes of their parts, which the radius takes (cancellation
 * included); up() covers the sum that forms it.  The hull is left neutral (the caller intersects it). */
ALWAYS_INLINE void minmax_blend(isf_raa *r, const isf_raa *x, const isf_raa *y, double a, double b, int is_max) {
    double alpha = (a + b) / (b - a);
    alpha = alpha > 1.0 ? 1.0 : alpha < -1.0 ? -1.0 : alpha; /* (any slope is sound; NaN cannot be: a < 0 < b) */
    /* the weight of the operand that is larger at the range's wider end */
    double wide = 0.5 * (1.0 + fabs(alpha)), narrow = 1.0 - wide; /* wide in [1/2, 1]: narrow exact */
    /* min: x weighs (1 - alpha)/2, the narrow weight where alpha >= 0; max: x weighs (1 + alpha)/2 */
    int x_wide = is_max ? alpha >= 0.0 : alpha < 0.0;
    double p = x_wide ? wide : narrow, q = x_wide ? narrow : wide;
    double al = is_max ? p - q : q - p; /* exact: the slope these weights make */
    double E = dmax(-a * (1.0 + al), b * (1.0 - al)); /* 1 + al and 1 - al are exact (2q, 2p) */
    E = up(E);
    double e4 = 0.25 * E, sgn = is_max ? 1.0 : -1.0;
    double pc = p * x->c, qc = q * y->c;
    double pu = p * x->u, qu = q * y->u, pv = p * x->v, qv = q * y->v, pt = p * x->t, qt = q * y->t;
    r->c = pc + qc + sgn * e4;
    r->u = pu + qu;
    r->v = pv + qv;
    r->t = pt + qt;
    double kk = p * x->k + q * y->k + e4;
    double mag = fabs(pc) + fabs(qc) + e4 + fabs(pu) + fabs(qu) + fabs(pv) + fabs(qv) + fabs(pt) + fabs(qt) + kk;
    r->k = up(kk + 4 * U * mag);
    set_neutral(r);
    /* (an unbounded d, x - y overflowing: nothing affine is known; the caller's hull is the range) */
    affine_top_unless_finite(r, !(a > -INFINITY && b < INFINITY));
}

/* The interval image of a straddling min (is_max = 0) or max of x and y, whose ranges are [lx, hx] and
 * [ly, hy] and whose difference's is [a, b] (finite, a < 0 < b): [min(lx, ly), min(hx, hy)] (max:
 * [max(lx, ly), max(hx, hy)]; min and max round nothing), narrowed by the sum's range: min = (x + y)/2 -
 * |x - y|/2 lies in [(lo(x + y) - max(-a, b))/2, hi(x + y)/2], max in [lo(x + y)/2, (hi(x + y) + max(-a,
 * b))/2].  x + y has shared symbols: its affine range may be narrower than [lx + ly, hx + hy], and the
 * blend's affine part does not keep it where alpha is not 0.  The ends are rounded outward. */
ALWAYS_INLINE void minmax_image(const isf_raa *x, const isf_raa *y, double lx, double hx, double ly, double hy,
                                double a, double b, int is_max, double *lo, double *hi) {
    isf_raa s;
    add_affine(&s, x, y);
    double sl, sh;
    affine_bounds(&s, &sl, &sh); /* (x, y not affine top: s is finite or, overflowing, infinite or NaN) */
    double il = hdn(lx + ly), ih = hup(hx + hy); /* (one rounding each, outward) */
    sl = sl > il ? sl : il;
    sh = sh < ih ? sh : ih;
    double m = dmax(-a, b);
    /* (one rounding each, outward: halving is exact, and hdn and hup cover one below DBL_MIN too) */
    double l = hdn(is_max ? 0.5 * sl : 0.5 * (sl - m)), h = hup(is_max ? 0.5 * (sh + m) : 0.5 * sh);
    double l0 = is_max ? dmax(lx, ly) : dmin(lx, ly), h0 = is_max ? dmax(hx, hy) : dmin(hx, hy);
    int usable = l == l && h == h; /* (NaN from an overflow: the plain image alone) */
    *lo = usable && l > l0 ? l : l0;
    *hi = usable && h < h0 ? h : h0;
}

/* min (is_max = 0) or max of two operands that are not top (raa.c, minmax, says what *choice means):
 * the same doubles as minmax, without its branches, wherever the lane forms it is made of hold (the
 * return value).  An operand with a hull (not neutral) is decided first by the disjoint ranges, as
 * minmax does, then by the affine difference; neutral operands by the difference alone. */
ALWAYS_INLINE int minmax_lane(isf_raa *r, const isf_raa *x, const isf_raa *y, int is_max, int *choice) {
    isf_raa d, h;
    int plain = plain_pair(x, y);
    double lx, hx, ly, hy;
    bounds_lane(x, &lx, &hx);
    bounds_lane(y, &ly, &hy);
    int hle = (!plain) & (hx <= ly), hge = (!plain) & (!hle) & (hy <= lx); /* the ranges decide */
    int ok = sub_lane_b(&d, x, y, lx, hx, ly, hy); /* (isf_raa_sub, wherever it holds) */
    double a, b;
    bounds_lane(&d, &a, &b);
    int dle = (!hle) & (!hge) & (b <= 0.0), dge = (!hle) & (!hge) & (!dle) & (a >= 0.0);
    int le = hle | dle, ge = hge | dge; /* x <= y everywhere; x >= y everywhere */
    int strict = hle ? hx < ly : hge ? hy < lx : dle ? b < 0.0 : a > 0.0;
    /* straddling: the blend of x and y (a and b finite where it is used) */
    minmax_blend(&h, x, y, a, b, is_max);
    /* the interval image [min(lo), min(hi)] (or max): min and max round nothing */
    double il, ih;
    minmax_image(x, y, lx, hx, ly, hy, a, b, is_max, &il, &ih);
    int sok = hull_lane(&h, il, ih, 1);
    const isf_raa *lo_side = is_max ? y : x, *hi_side = is_max ? x : y;
    select_raa(r, le, lo_side, ge ? hi_side : &h);
    int c_le = is_max ? (strict ? ISF_CHOICE_RIGHT : ISF_CHOICE_BOTH) : ISF_CHOICE_LEFT;
    int c_ge = is_max ? ISF_CHOICE_LEFT : (strict ? ISF_CHOICE_RIGHT : ISF_CHOICE_BOTH);
    *choice = le ? c_le : ge ? c_ge : ISF_CHOICE_BOTH;
    return (!top_in(x)) & (!top_in(y)) & ok & (!top_in(&d)) & (le | ge | sok);
}

#endif
