/*
 * Reduced affine arithmetic: the rules of every operation (see isf/raa.h for the contract).
 *
 * How the rules stay conservative under floating point (round-to-nearest, no mode switch):
 *  - U = 2^-53 is the unit roundoff.  A coefficient computed by one rounding is off by at most U times
 *    its magnitude; longer formulas add their own terms explicitly (the magnitudes of their parts, so
 *    cancellation is covered).
 *  - The point kernel rounds too: its value of op(p, q) is off the exact one by 1 ulp (2U relative) for
 *    + - * / sqrt, and by at most 2 ulps (4U) for the libm functions.  Every rule adds that margin, so a
 *    range encloses both the exact real result and the double the point kernel computes.
 *  - Non-linear rules use the affine approximation f(x) ~ alpha*x + zeta +- delta.  alpha is any slope
 *    (the Chebyshev secant, or the derivative on tiny intervals); zeta and delta come from rigorous
 *    bounds of e(x) = f(x) - alpha*x over the input's interval, computed piece by piece where f is
 *    convex, concave or linear: on a convex piece e is at most its larger endpoint value and at least
 *    any tangent line (taken at m, where f'(m) ~ alpha), and mirrored on a concave piece.  Every value of
 *    f used for those bounds carries its libm error.  No bound is ever taken from samples.
 *  - finish() adds the relative error over all coefficients, then rounds k up by 2^-46 relative plus
 *    DBL_MIN, which dominates the rounding of the sums that form k.
 *  - The hull: every rule also computes an interval image of its operands' ranges (the affine range and
 *    the hull intersected, bounds() below), with ends rounded outward (hdn/hup: monotone rounding keeps
 *    the point kernel's double inside, the margin keeps the exact real result inside), libm values
 *    widened by their error.  Infinite ends are values too (a half-line holds +inf); an image that may
 *    be NaN (inf - inf, 0 * inf) is top.
 * A value with a non-finite affine coefficient is affine top; with an unbounded hull too it is top, the
 * whole line; every rule maps top to top.
 */
#include "raa_rules.h"


/* ---------------------------------------------------------------------------------------------- */
/* construction and queries                                                                       */

void isf_raa_const(isf_raa *z, double c) {
    set_exact(z, c);
    if (!isfinite(c)) set_top(z);
}
void isf_raa_top(isf_raa *z) { set_top(z); }
void isf_raa_make(isf_raa *z, double c, double u, double v, double t, double k) { make_raa(z, c, u, v, t, k); }
void isf_raa_var(isf_raa *z, const isf_raa *x) { isf_raa_make(z, x->c, x->u, x->v, x->t, x->k); }
int isf_raa_is_top(const isf_raa *x) {
    if (!top_in(x)) return 0;
    return !(x->lo > -INFINITY) && !(x->hi < INFINITY);
}
int isf_raa_affine_ok(const isf_raa *x) { return affine_ok(x); }
double isf_raa_radius(const isf_raa *x) { return radius_of(x); }
void isf_raa_range(const isf_raa *x, double *lo, double *hi) { bounds(x, lo, hi); }
int isf_raa_may_contain_zero(const isf_raa *x) {
    double a, b;
    bounds(x, &a, &b);
    return holds_zero(a, b);
}

/* ---------------------------------------------------------------------------------------------- */
/* linear operations                                                                              */


void isf_raa_add(isf_raa *z, const isf_raa *x, const isf_raa *y) {
    isf_raa r;
    if (plain_pair(x, y)) { /* (the frequent case alone: no hull to compute) */
        add_affine(&r, x, y);
        *z = r;
        return;
    }
    double a, b, c, d; /* (bounds: a stored range in two loads) */
    bounds(x, &a, &b);
    bounds(y, &c, &d);
    if (add_lane_b(&r, x, y, a, b, c, d)) {
        *z = r;
        return;
    }
    int plain = neutral(x) && neutral(y); /* (then the sum's affine range is all a hull could say) */
    if (top_in(x) || top_in(y)) { /* fix: two tops whose huge coefficients cancel gave a finite value */
        set_affine_top(&r);
        plain = 0;
    } else {
        add_affine(&r, x, y);
    }
    if (!plain) {
        double lo, hi;
        hull_add(x, y, &lo, &hi);
        set_hull(&r, lo, hi);
    }
    *z = r;
}

void isf_raa_sub(isf_raa *z, const isf_raa *x, const isf_raa *y) {
    isf_raa r;
    if (plain_pair(x, y)) { /* (the frequent case alone: no hull to compute) */
        sub_affine(&r, x, y);
        *z = r;
        return;
    }
    double a, b, c, d; /* (bounds: a stored range in two loads) */
    bounds(x, &a, &b);
    bounds(y, &c, &d);
    if (sub_lane_b(&r, x, y, a, b, c, d)) {
        *z = r;
        return;
    }
    int plain = neutral(x) && neutral(y);
    if (top_in(x) || top_in(y)) { /* fix: two tops whose huge coefficients cancel gave a finite value */
        set_affine_top(&r);
        plain = 0;
    } else {
        sub_affine(&r, x, y);
    }
    if (!plain) {
        double lo, hi;
        hull_sub(x, y, &lo, &hi);
        set_hull(&r, lo, hi);
    }
    *z = r;
}

void isf_raa_neg(isf_raa *z, const isf_raa *x) {
    isf_raa r;
    if (!neg_lane(&r, x)) {
        set_affine_top(&r);
        set_image(&r, r.lo, r.hi);
    }
    *z = r;
}

void isf_raa_scale(isf_raa *z, const isf_raa *x, double c) {
    if (!isfinite(c)) { /* an infinite or NaN constant: nothing is kept */
        set_top(z);
        return;
    }
    isf_raa r;
    if (neutral(x) && !top_in(x)) { /* (the frequent case alone: no hull to compute) */
        scale_plain(&r, x, c);
        *z = r;
        return;
    }
    double xa, xb; /* (bounds: a stored range in two loads) */
    bounds(x, &xa, &xb);
    if (scale_lane_b(&r, x, c, xa, xb)) {
        *z = r;
        return;
    }
    if (top_in(x)) { /* fix: a top whose |c| + R overflows, scaled down, gave a finite value */
        set_affine_top(&r);
    } else {
        (void)scale_lane(&r, x, c);
        if (neutral(x)) {
            *z = r;
            return;
        }
    }
    double a, b, lo, hi;
    bounds(x, &a, &b);
    hull_scale(a, b, c, &lo, &hi);
    set_image(&r, lo, hi);
    *z = r;
}

void isf_raa_divc(isf_raa *z, const isf_raa *x, double c) {
    isf_raa r;
    if (!top_in(x) && neutral(x) && c != 0.0) { /* (the frequent case alone: no hull to compute) */
        divc_affine(&r, x, c);
        *z = r;
        return;
    }
    if (divc_lane(&r, x, c)) { /* (what the batch form's loop takes: the same doubles as below) */
        *z = r;
        return;
    }
    /* the rest: an affine top, c = 0, a NaN end of the image, or a hull the lane form leaves to
     * isf__raa_store_hull_rare */
    if (top_in(x)) /* fix: a top whose |c| + R overflows, scaled down, gave a finite value */
        set_affine_top(&r);
    else
        divc_affine(&r, x, c);
    double a, b;
    bounds(x, &a, &b);
    double p = a / c, q = b / c, lo = NAN, hi = NAN;
    if (p == p && q == q && c != 0.0) { /* (x / 0 may be NaN: 0 / 0) */
        lo = hdn(fmin(p, q));
        hi = hup(fmax(p, q));
    }
    set_image(&r, lo, hi);
    *z = r;
}

/* ---------------------------------------------------------------------------------------------- */
/* products                                                                                       */


void isf_raa_mul(isf_raa *z, const isf_raa *x, const isf_raa *y) {
    isf_raa r;
    if (!exact_value(x) && !exact_value(y) && !top_in(x) && !top_in(y)) {
        double rr;
        mul_affine(&r, x, y, &rr);
        if (!mul_wants_hull(x, y, rr)) { /* (the frequent case alone: no interval product) */
            *z = r;
            return;
        }
    }
    {
        double a, b, c, d; /* (bounds: a stored range in two loads) */
        bounds(x, &a, &b);
        bounds(y, &c, &d);
        if (mul_lane_b(&r, x, y, a, b, c, d)) {
            *z = r;
            return;
        }
    }
    /* an exact operand (a param, or a value that is constant over the cell): the scale rule, cheaper
     * and as tight */
    if (exact_value(y)) {
        isf_raa_scale(z, x, y->c);
        return;
    }
    if (exact_value(x)) {
        isf_raa_scale(z, y, x->c);
        return;
    }
    double lx, hx, ly, hy, lo, hi, rr;
    if (top_in(x) || top_in(y)) {
        bounds(x, &lx, &hx);
        bounds(y, &ly, &hy);
        hull_mul(lx, hx, ly, hy, &lo, &hi);
        set_affine_top(&r);
        set_hull(&r, lo, hi);
        *z = r;
        return;
    }
    mul_affine(&r, x, y, &rr);
    /* the interval product where it may be narrower (mul_wants_hull): the test spares the common case
     * its cost */
    if (mul_wants_hull(x, y, rr)) {
        bounds(x, &lx, &hx);
        bounds(y, &ly, &hy);
        hull_mul(lx, hx, ly, hy, &lo, &hi);
        set_hull(&r, lo, hi);
    }
    *z = r;
}

void isf_raa_square(isf_raa *z, const isf_raa *x) {
    isf_raa r;
    double a, b, lo, hi;
    bounds(x, &a, &b);
    if (square_lane_b(&r, x, a, b)) {
        *z = r;
        return;
    }
    square_image(a, b, &lo, &hi);
    if (top_in(x)) {
        set_affine_top(&r);
        set_image(&r, lo, hi);
        *z = r;
        return;
    }
    square_affine(&r, x);
    set_image(&r, lo, hi);
    *z = r;
}

/* ---------------------------------------------------------------------------------------------- */
/* the affine approximation of a non-linear function, piece by piece                              */

/* Interval [lo, hi] as a value with only the private symbol (hi >= lo, rigorous), its hull [lo, hi]; an
 * infinite end gives an affine top with that hull. */
static void emit_interval(isf_raa *z, double lo, double hi) {
    isf_raa r;
    if (lo != lo || hi != hi || lo > hi) {
        set_top(z);
        return;
    }
    if (!(lo > -INFINITY && hi < INFINITY)) {
        set_affine_top(&r);
    } else {
        r.c = 0.5 * lo + 0.5 * hi;
        r.u = r.v = r.t = 0.0;
        double kk = 0.5 * hi - 0.5 * lo;
        finish(&r, kk + 2 * U * (fabs(r.c) + kk), 0);
        if (top_in(&r)) set_affine_top(&r);
    }
    r.lo = lo;
    r.hi = hi;
    *z = r;
}


/* store_hull where hull_lane cannot (raa_rules.h): a NaN end, or z's affine part top. */
void isf__raa_store_hull_rare(isf_raa *z, double lo, double hi) {
    if (lo != lo || hi != hi) {
        set_top(z);
        return;
    }
    if (lo > hi) lo = -INFINITY, hi = INFINITY; /* (no image: nothing known from it) */
    if (top_in(z)) {
        if (lo > -INFINITY && hi < INFINITY) {
            emit_interval(z, lo, hi);
            return;
        }
        set_affine_top(z);
    }
    z->lo = lo;
    z->hi = hi;
}

/* ---------------------------------------------------------------------------------------------- */
/* reciprocal and division                                                                        */

/* 1/x on [a, b] with a > 0: convex and decreasing. */
static void recip_pos(isf_raa *z, const isf_raa *x, double a, double b) {
    double fa = 1.0 / a, fb = 1.0 / b;
    double ilo = fb, ihi = fa;
    widen(&ilo, &ihi, U);
    double alpha = -1.0 / (a * b);
    double m = sqrt(a) * sqrt(b); /* f'(m) = -1/m^2 = alpha */
    if (!(alpha > -INFINITY) || !(alpha < 0.0)) {
        /* a*b overflowed or underflowed: use the derivative at an endpoint, a valid slope too */
        alpha = -1.0 / (b * b);
        m = b;
    }
    if (!(alpha > -0x1p960)) {
        /* b*b underflowed too, or the error terms would overflow near |alpha| ~ 2^1023 (a tiny narrow
         * x): slope 0, i.e. the interval [1/b, 1/a] (1/x is monotone). */
        ebounds e0;
        eb_init(&e0);
        piece(&e0, x->c, a, b, 0.0, LINEAR, fa, fb, 0, 0, 0, 2 * U, fa);
        emit(z, x, 0.0, &e0, ilo, ihi);
        return;
    }
    m = clampd(m, a, b);
    ebounds e;
    eb_init(&e);
    piece(&e, x->c, a, b, alpha, CONVEX, fa, fb, m, 1.0 / m, -1.0 / (m * m), 2 * U, fa);
    emit(z, x, alpha, &e, ilo, ihi);
}

void isf_raa_recip(isf_raa *z, const isf_raa *x) {
    double a, b;
    bounds(x, &a, &b);
    if (holds_zero(a, b)) {
        set_top(z); /* 0 in the divisor: the whole line, never a finite range */
        return;
    }
    if (top_in(x)) { /* 1/x is monotone on each side of 0; 1/inf = 0 */
        double lo = 1.0 / b, hi = 1.0 / a;
        widen(&lo, &hi, U);
        if (a > 0.0 && lo < 0.0) lo = 0.0;
        if (b < 0.0 && hi > 0.0) hi = 0.0;
        hull_only(z, lo, hi);
        return;
    }
    if (a > 0.0) {
        recip_pos(z, x, a, b);
    } else {
        isf_raa nx, r;
        isf_raa_neg(&nx, x);
        recip_pos(&r, &nx, -b, -a);
        isf_raa_neg(z, &r);
    }
}

void isf_raa_div(isf_raa *z, const isf_raa *x, const isf_raa *y) {
    /* x * (1/y): the product encloses the exact quotient; its rounding margin covers the point
     * kernel's single rounding of x / y. */
    isf_raa r;
    isf_raa_recip(&r, y);
    isf_raa_mul(z, x, &r);
}

/* ---------------------------------------------------------------------------------------------- */
/* sqrt, exp, log                                                                                 */

void isf_raa_sqrt(isf_raa *z, const isf_raa *x) {
    double a, b;
    bounds(x, &a, &b);
    if (sqrt_lane_b(z, x, a, b)) return;
    if (b <= 0.0) {
        set_exact(z, 0.0); /* every value clamps to 0 */
        return;
    }
    double sb = sqrt(b), sa = a > 0.0 ? sqrt(a) : 0.0;
    double ilo = sa, ihi = sb;
    widen(&ilo, &ihi, U);
    if (ilo < 0.0) ilo = 0.0;
    if (top_in(x)) {
        hull_only(z, ilo, ihi);
        return;
    }
    ebounds e;
    double alpha;
    if (a > 0.0) {
        (void)sqrt_pos(&e, &alpha, &ilo, &ihi, x, a, b, 0);
    } else if (a == 0.0) {
        alpha = 1.0 / sb; /* the secant from 0 */
        double m = clampd(0.25 / (alpha * alpha), a, b);
        double sm = sqrt(m);
        eb_init(&e);
        piece(&e, x->c, a, b, alpha, CONCAVE, 0.0, sb, m, sm, 0.5 / sm, 2 * U, sb);
    } else {
        eb_init(&e);
        /* Straddles 0: constant 0 on [a, 0], concave on [0, b]; the secant over [a, b]. */
        alpha = sb / (b - a);
        piece(&e, x->c, a, 0.0, alpha, LINEAR, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        double m = clampd(0.25 / (alpha * alpha), DBL_MIN, b);
        double sm = sqrt(m);
        piece(&e, x->c, 0.0, b, alpha, CONCAVE, 0.0, sb, m, sm, 0.5 / sm, 2 * U, sb);
    }
    emit(z, x, alpha, &e, ilo, ihi);
}

void isf_raa_exp(isf_raa *z, const isf_raa *x) {
    double a, b;
    bounds(x, &a, &b);
    double ea = exp(a), eb = exp(b);
    double ilo = ea, ihi = eb;
    widen(&ilo, &ihi, LIBM_REL);
    if (ilo < 0.0) ilo = 0.0;
    if (top_in(x) || !(eb < INFINITY)) {
        /* an overflow at the upper end: the half-line [e^a, inf] (the point kernel's exp is inf there) */
        hull_only(z, ilo, ihi);
        return;
    }
    double w = b - a, alpha;
    if (tiny_width(a, b) || w == 0.0)
        alpha = exp(0.5 * a + 0.5 * b);
    else if (w < 1.0)
        alpha = ea * (expm1(w) / w); /* the secant, without cancellation */
    else
        alpha = (eb - ea) / w;
    double m = alpha > 0.0 ? clampd(log(alpha), a, b) : a;
    double em = exp(m);
    ebounds e;
    eb_init(&e);
    piece(&e, x->c, a, b, alpha, CONVEX, ea, eb, m, em, em, LIBM_REL, eb);
    emit(z, x, alpha, &e, ilo, ihi);
}

void isf_raa_log(isf_raa *z, const isf_raa *x) {
    const double L = log(DBL_MIN); /* log(x) for every x < DBL_MIN (the language's clamp) */
    double a, b;
    bounds(x, &a, &b);
    if (b <= DBL_MIN) {
        set_exact(z, L);
        return;
    }
    double lb = log(b);
    double ilo = a >= DBL_MIN ? log(a) : L, ihi = lb;
    widen(&ilo, &ihi, LIBM_REL);
    if (top_in(x) || !(b < INFINITY)) {
        hull_only(z, ilo, ihi);
        return;
    }
    ebounds e;
    eb_init(&e);
    double alpha;
    if (a >= DBL_MIN) {
        double la = log(a);
        if (tiny_width(a, b))
            alpha = 2.0 / (a + b);
        else
            alpha = log1p((b - a) / a) / (b - a);
        double m = clampd(1.0 / alpha, a, b);
        piece(&e, x->c, a, b, alpha, CONCAVE, la, lb, m, log(m), 1.0 / m, LIBM_REL, fmax(fabs(la), fabs(lb)));
    } else {
        alpha = (lb - L) / (b - a);
        piece(&e, x->c, a, DBL_MIN, alpha, LINEAR, L, L, 0, 0, 0, LIBM_REL, fabs(L));
        double m = clampd(1.0 / alpha, DBL_MIN, b);
        piece(&e, x->c, DBL_MIN, b, alpha, CONCAVE, L, lb, m, log(m), 1.0 / m, LIBM_REL, fmax(fabs(lb), fabs(L)));
    }
    emit(z, x, alpha, &e, ilo, ihi);
}

/* ---------------------------------------------------------------------------------------------- */
/* powers                                                                                         */

/* Relative error of x^n computed by binary powering (point_ops.hpp), |n| <= 2^31: the k-th squaring
 * doubles the relative error of the running square, so the factor for bit k carries (2^k - 1) U, and
 * the products add one rounding per set bit: at most (|n| + bits) U. */
static double powi_rel(int n) {
    unsigned un = n < 0 ? 0u - (unsigned)n : (unsigned)n;
    int bits = 0;
    for (unsigned v = un; v; v >>= 1) bits++;
    return ((double)un + 2.0 * bits + 4.0) * U;
}

/* Shared by powi and pow: f(y) = y^r on [p, q] within [0, inf), convex or concave, measured from c0;
 * m from alpha. */
static void power_piece(ebounds *e, double c0, double p, double q, double r, double alpha, int shape, double rel) {
    double fp = pow(p, r), fq = pow(q, r);
    double m = (p + q) * 0.5;
    if (alpha > 0.0 && r != 1.0) {
        double mm = pow(alpha / r, 1.0 / (r - 1.0));
        if (mm >= 0.0) m = mm;
    }
    m = clampd(m, p, q);
    double fm = pow(m, r), dm = r * pow(m, r - 1.0);
    if (m == 0.0) dm = r > 1.0 ? 0.0 : (r == 1.0 ? 1.0 : INFINITY);
    if (!isfinite(dm)) {
        /* tangent at 0 of a concave y^r (0 < r < 1) is vertical: use the endpoint q instead */
        m = q;
        fm = fq;
        dm = r * pow(q, r - 1.0);
    }
    piece(e, c0, p, q, alpha, shape, fp, fq, m, fm, dm, rel, fmax(fabs(fp), fabs(fq)));
}

void isf_raa_powi(isf_raa *z, const isf_raa *x, int n) {
    if (n == 0) {
        set_exact(z, 1.0);
        return;
    }
    if (n == 1) {
        double lo = x->lo, hi = x->hi;
        *z = *x;
        if (top_in(z)) { /* the canonical affine top, the hull kept */
            set_affine_top(z);
            set_image(z, lo, hi);
        }
        return;
    }
    if (n == 2) {
        isf_raa_square(z, x);
        return;
    }
    if (n < 0) {
        /* the point kernel computes 1 / x^|n| */
        isf_raa p;
        if (n == -2147483647 - 1) {
            /* |n| = 2^31 does not fit an int.  The point kernel's x^(2^31) is its x^(2^30) squared once
             * more: the square rule covers that rounding. */
            isf_raa h;
            isf_raa_powi(&h, x, 1 << 30);
            isf_raa_square(&p, &h);
        } else {
            isf_raa_powi(&p, x, -n);
        }
        isf_raa_recip(z, &p);
        return;
    }
    double a, b;
    bounds(x, &a, &b);
    double r = (double)n;
    double rel = LIBM_REL + powi_rel(n);
    double fa = pow(a, r), fb = pow(b, r);
    int odd = n & 1;
    /* the interval image: monotone for odd n; for even n, its minimum is at the point nearest 0 */
    double ilo, ihi;
    if (odd) ilo = fa, ihi = fb;
    else if (a >= 0.0) ilo = fa, ihi = fb;
    else if (b <= 0.0) ilo = fb, ihi = fa;
    else ilo = 0.0, ihi = fmax(fa, fb);
    widen(&ilo, &ihi, rel);
    if (!odd && ilo < 0.0) ilo = 0.0;
    if (top_in(x) || !(fabs(fa) < INFINITY && fabs(fb) < INFINITY)) {
        hull_only(z, ilo, ihi);
        return;
    }
    double alpha = tiny_width(a, b) ? r * pow(0.5 * a + 0.5 * b, r - 1.0) : (fb - fa) / (b - a);
    /* For negative x the mirror y = -x is used: x - c = -(y - (-c)), so pieces of y are measured from
     * -c; for odd n, x^n = -y^n and e(x) = -e_y(y) with the same slope; for even n, x^n = y^n and
     * e(x) = e_y(y) with the slope -alpha. */
    ebounds e;
    eb_init(&e);
    double c = x->c;
    if (a >= 0.0) {
        power_piece(&e, c, a, b, r, alpha, CONVEX, rel);
    } else if (b <= 0.0 && odd) {
        ebounds m;
        eb_init(&m);
        power_piece(&m, -c, -b, -a, r, alpha, CONVEX, rel);
        e.lo = -m.hi;
        e.hi = -m.lo;
    } else if (b <= 0.0) {
        power_piece(&e, -c, -b, -a, r, -alpha, CONVEX, rel);
    } else if (odd) {
        ebounds m;
        eb_init(&m);
        power_piece(&m, -c, 0.0, -a, r, alpha, CONVEX, rel);
        e.lo = -m.hi;
        e.hi = -m.lo;
        power_piece(&e, c, 0.0, b, r, alpha, CONVEX, rel);
    } else {
        power_piece(&e, -c, 0.0, -a, r, -alpha, CONVEX, rel);
        power_piece(&e, c, 0.0, b, r, alpha, CONVEX, rel);
    }
    emit(z, x, alpha, &e, ilo, ihi);
}

/* pow(x, y) (a negative base with a non-integer y counts as 0).  An exact exponent r (a constant or a
 * param): an integer r is x^r with its sign, the rule of powi (whose margins cover C's pow, within an
 * ulp of the exact power, as well as binary powering); a non-integer r is max(x, 0)^r, piece by piece.
 * A variable exponent: exp(y * log(x)) for a base above DBL_MIN, else top (pow(0, y) may be 0, 1 or
 * inf). */
void isf_raa_pow(isf_raa *z, const isf_raa *x, const isf_raa *y) {
    if (top_in(x) || top_in(y)) {
        set_top(z);
        return;
    }
    double a, b;
    bounds(x, &a, &b);
    if (y->u == 0.0 && y->v == 0.0 && y->t == 0.0 && y->k == 0.0) {
        double r = y->c;
        if (r == floor(r) && fabs(r) <= 2147483647.0) {
            isf_raa_powi(z, x, (int)r);
            return;
        }
        if (r < 0.0 && a < DBL_MIN) {
            set_top(z); /* the pole at 0 */
            return;
        }
        if (b <= 0.0) {
            set_exact(z, 0.0); /* every base counts as 0, and 0^r = 0 for r > 0 */
            return;
        }
        double fa = a > 0.0 ? pow(a, r) : 0.0, fb = pow(b, r);
        if (!(fa < INFINITY && fb < INFINITY)) {
            set_top(z);
            return;
        }
        int shape = (r > 1.0 || r < 0.0) ? CONVEX : CONCAVE;
        double ilo = fmin(fa, fb), ihi = fmax(fa, fb); /* monotone on [0, inf) */
        widen(&ilo, &ihi, LIBM_REL);
        if (ilo < 0.0) ilo = 0.0;
        ebounds e;
        eb_init(&e);
        double alpha;
        if (a < 0.0) {
            /* 0 on [a, 0], y^r on [0, b]: the secant from (a, 0) to (b, b^r) */
            alpha = fb / (b - a);
            piece(&e, x->c, a, 0.0, alpha, LINEAR, 0.0, 0.0, 0, 0, 0, 0.0, 0.0);
            power_piece(&e, x->c, 0.0, b, r, alpha, shape, LIBM_REL);
        } else {
            alpha = tiny_width(a, b) ? r * pow(0.5 * a + 0.5 * b, r - 1.0) : (fb - fa) / (b - a);
            if (r < 0.0) {
                /* decreasing convex: tangent where r*m^(r-1) = alpha (alpha < 0) */
                double m = alpha < 0.0 ? pow(alpha / r, 1.0 / (r - 1.0)) : a;
                m = clampd(m, a, b);
                piece(&e, x->c, a, b, alpha, CONVEX, fa, fb, m, pow(m, r), r * pow(m, r - 1.0), LIBM_REL, fmax(fa, fb));
            } else {
                power_piece(&e, x->c, a, b, r, alpha, shape, LIBM_REL);
            }
        }
        emit(z, x, alpha, &e, ilo, ihi);
        return;
    }
    if (a < DBL_MIN) {
        set_top(z);
        return;
    }
    isf_raa l, p;
    isf_raa_log(&l, x);
    isf_raa_mul(&p, y, &l);
    isf_raa_exp(z, &p);
    /* libm pow vs exp(y log x) */
    if (!top_in(z)) z->k = up(z->k + LIBM_REL * (fabs(z->c) + rad(z)));
    widen(&z->lo, &z->hi, LIBM_REL);
    if (z->lo < 0.0) z->lo = 0.0;
}

/* ---------------------------------------------------------------------------------------------- */
/* sin and cos                                                                                    */

/* f = sin (is_cos = 0) or cos.  Pieces between inflection points (k*pi for sin, pi/2 + k*pi for cos),
 * on each of which f is concave or convex; the extremum of f inside a piece (where f' = 0) gives the
 * interval image. */
static void sinusoid(isf_raa *z, const isf_raa *x, int is_cos) {
    if (top_in(x)) {
        set_top(z);
        return;
    }
    double a, b;
    bounds(x, &a, &b);
    if (!(b - a < TWO_PI) || fabs(a) > 0x1p40 || fabs(b) > 0x1p40) {
        set_exact(z, 0.0);
        z->k = 1.0; /* [-1, 1]: libm's sin and cos never leave it */
        z->lo = -1.0;
        z->hi = 1.0;
        return;
    }
#define F(s) (is_cos ? cos(s) : sin(s))
#define DF(s) (is_cos ? -sin(s) : cos(s))
    double fa = F(a), fb = F(b);
    double alpha = tiny_width(a, b) ? DF(0.5 * a + 0.5 * b) : (fb - fa) / (b - a);
    double phase = is_cos ? 0.5 * PI : 0.0;
    double j = floor((a - phase) / PI); /* index of the piece that holds a */
    double ilo = fmin(fa, fb), ihi = fmax(fa, fb);
    ebounds e;
    eb_init(&e);
    double p = a;
    double slack = 0.0;
    /* guard == 0 runs the first piece even when a == b (an exact operand) */
    for (int guard = 0; guard < 4 && (p < b || guard == 0); guard++, j += 1.0) {
        double edge = phase + (j + 1.0) * PI; /* next inflection point, off by a few ulps */
        double q = edge < b ? edge : b;
        if (q < p) q = p;
        if (edge < b) slack += 0x1p-49 * (fabs(edge) + 1.0);
        /* sin is concave on (2k pi, (2k+1) pi); cos is concave on (-pi/2 + 2k pi, pi/2 + 2k pi) */
        int jeven = fmod(fabs(j), 2.0) == 0.0;
        int concave = is_cos ? !jeven : jeven;
        /* tangent where f'(m) = alpha (f' is monotone on the piece), m = start + s, s in [0, pi]:
         * sin: cos(start + s) = +-cos(s) = alpha; cos: -sin(start + s) = -+cos(s) = alpha */
        double start = phase + j * PI;
        double target = (is_cos ? !jeven : jeven) ? alpha : -alpha;
        double m = start + acos(clampd(target, -1.0, 1.0));
        m = clampd(m, p, q);
        double fp = F(p), fq = F(q), dp = DF(p), dq = DF(q);
        piece(&e, x->c, p, q, alpha, concave ? CONCAVE : CONVEX, fp, fq, m, F(m), DF(m), LIBM_REL, 1.0);
        /* an extremum inside (f' changes sign, or nearly vanishes at an end): +1 on a concave piece,
         * -1 on a convex one */
        if (dp * dq <= 0.0 || fabs(dp) < 1e-7 || fabs(dq) < 1e-7) {
            if (concave) ihi = 1.0;
            else ilo = -1.0;
        }
        p = q;
    }
#undef F
#undef DF
    if (p < b) {
        set_top(z); /* cannot happen for widths below 2 pi; never guess */
        return;
    }
    /* Inflection points computed in floating point are off by a few ulps: near them the convexity
     * assumed may be wrong over a sliver, where e moves by at most (1 + |alpha|) times its width. */
    e.lo -= 2.0 * slack * (1.0 + fabs(alpha));
    e.hi += 2.0 * slack * (1.0 + fabs(alpha));
    widen(&ilo, &ihi, LIBM_REL);
    ilo = fmax(ilo - slack, -1.0);
    ihi = fmin(ihi + slack, 1.0);
    emit(z, x, alpha, &e, ilo, ihi);
}

void isf_raa_sin(isf_raa *z, const isf_raa *x) { sinusoid(z, x, 0); }
void isf_raa_cos(isf_raa *z, const isf_raa *x) { sinusoid(z, x, 1); }

/* ---------------------------------------------------------------------------------------------- */
/* abs, min, max, floor, fract                                                                    */

void isf_raa_abs(isf_raa *z, const isf_raa *x) {
    /* (abs_lane, for batches, computes the same without the branches) */
    double a, b;
    bounds(x, &a, &b);
    if (a >= 0.0) {
        *z = *x; /* fabs is exact */
    } else if (b <= 0.0) {
        isf_raa_neg(z, x);
    } else if (top_in(x)) {
        hull_only(z, 0.0, nmax(-a, b));
    } else {
        double alpha = (a + b) / (b - a);
        ebounds e;
        eb_init(&e);
        piece(&e, x->c, a, 0.0, alpha, LINEAR, -a, 0.0, 0, 0, 0, 0.0, 0.0);
        piece(&e, x->c, 0.0, b, alpha, LINEAR, 0.0, b, 0, 0, 0, 0.0, 0.0);
        emit(z, x, alpha, &e, 0.0, nmax(-a, b));
    }
}

/* min (is_max = 0) or max of x and y.  Returns the choice that holds at every point of the cell: ISF_CHOICE_LEFT
 * when the point kernel's min(x, y) is x's double wherever x and y are evaluated there (x <= y for min: its
 * select keeps x on ties), ISF_CHOICE_RIGHT when it is y's (y < x strictly: a tie would keep x, whose zero
 * sign or gradient may differ), else ISF_CHOICE_BOTH.  The ranges enclose the point kernel's doubles, so
 * the decisions hold for them too.  (minmax_lane, for batches, computes the same without the branches;
 * here each radius is computed once, and the difference's affine range once, for bounds, sub's hull and
 * the decision, and passed to the cores of raa_rules.h's helpers, bounds_r, hull_range and hull_within:
 * the same doubles as the helpers computing them again.) */
static int minmax(isf_raa *z, const isf_raa *x, const isf_raa *y, int is_max) {
    double rx = rad(x), ry = rad(y);
    int fx = fabs(x->c) + rx < INFINITY, fy = fabs(y->c) + ry < INFINITY; /* (!top_in) */
    int nx = neutral(x), ny = neutral(y);
    int plain = nx && ny && fx && fy;
    double lx, hx, ly, hy;
    bounds_r(x, rx, fx, &lx, &hx); /* (before z is written: z may be x or y) */
    bounds_r(y, ry, fy, &ly, &hy);
    if (!plain) {
        /* disjoint ranges decide at once (the hulls may decide where the affine difference cannot) */
        if (hx <= ly) { /* x <= y everywhere */
            *z = is_max ? *y : *x;
            return is_max ? (hx < ly ? ISF_CHOICE_RIGHT : ISF_CHOICE_BOTH) : ISF_CHOICE_LEFT;
        }
        if (hy <= lx) { /* x >= y everywhere */
            *z = is_max ? *x : *y;
            return is_max ? ISF_CHOICE_LEFT : (hy < lx ? ISF_CHOICE_RIGHT : ISF_CHOICE_BOTH);
        }
        if (!fx || !fy) {
            hull_only(z, is_max ? dmax(lx, ly) : dmin(lx, ly), is_max ? dmax(hx, hy) : dmin(hx, hy));
            return ISF_CHOICE_BOTH;
        }
    }
    /* d = x - y, its radius rd and affine range [pa, pb] (affine_bounds) */
    isf_raa d;
    sub_affine(&d, x, y);
    double rd = rad(&d);
    int fd = fabs(d.c) + rd < INFINITY; /* (!top_in) */
    double pa, pb;
    affine_range(d.c, rd, &pa, &pb);
    double a, b;
    if (plain) {
        a = fd ? pa : -INFINITY, b = fd ? pb : INFINITY; /* (bounds of a neutral d) */
    } else {
        /* sub_lane_b: the interval image of the difference, intersected (sum_hull, hull_lane) */
        double lo, hi;
        hull_sub_b(lx, hx, ly, hy, &lo, &hi);
        if (!(lo == lo && hi == hi && fd)) {
            isf_raa_sub(&d, x, y); /* (the lane form does not hold: the rule) */
            bounds(&d, &a, &b);
        } else {
            hull_range(&d, lo, hi, pa, pb, 1); /* (hull_lane: nx & ny is 0 here) */
            /* bounds(&d): its stored range where finite, else the affine range within the hull */
            if (stored_range(d.lo, d.hi)) a = d.lo, b = d.hi;
            else hull_within(d.lo, d.hi, pa, pb, 1, &a, &b);
        }
    }
    if (b <= 0.0) { /* x <= y everywhere */
        *z = is_max ? *y : *x;
        return is_max ? (b < 0.0 ? ISF_CHOICE_RIGHT : ISF_CHOICE_BOTH) : ISF_CHOICE_LEFT;
    }
    if (a >= 0.0) { /* x >= y everywhere */
        *z = is_max ? *x : *y;
        return is_max ? ISF_CHOICE_LEFT : (a > 0.0 ? ISF_CHOICE_RIGHT : ISF_CHOICE_BOTH);
    }
    /* straddling: the blend of x and y, and its interval image (raa_rules.h) */
    isf_raa r;
    minmax_blend(&r, x, y, a, b, is_max);
    double il, ih;
    minmax_image(x, y, lx, hx, ly, hy, a, b, is_max, &il, &ih);
    set_hull(&r, il, ih);
    *z = r;
    return ISF_CHOICE_BOTH;
}

void isf_raa_min(isf_raa *z, const isf_raa *x, const isf_raa *y) { (void)minmax(z, x, y, 0); }
void isf_raa_max(isf_raa *z, const isf_raa *x, const isf_raa *y) { (void)minmax(z, x, y, 1); }
int isf_raa_min_choice(isf_raa *z, const isf_raa *x, const isf_raa *y) { return minmax(z, x, y, 0); }
int isf_raa_max_choice(isf_raa *z, const isf_raa *x, const isf_raa *y) { return minmax(z, x, y, 1); }

/* The choices of a specialised rAA kernel (isf/kernel.h): *state decided, the kept operand (the other
 * may not have been computed); else the rule, whose decision goes to *decided. */
static int minmax_spec(isf_raa *z, const isf_raa *x, const isf_raa *y, const uint8_t *state, uint8_t *decided,
                       int is_max) {
    if (*state != ISF_CHOICE_BOTH) {
        *z = *state == ISF_CHOICE_LEFT ? *x : *y;
        return 0;
    }
    int c = minmax(z, x, y, is_max);
    if (c != ISF_CHOICE_BOTH) *decided = (uint8_t)c;
    return c != ISF_CHOICE_BOTH;
}
int isf_raa_min_spec(isf_raa *z, const isf_raa *x, const isf_raa *y, const uint8_t *state, uint8_t *decided) {
    return minmax_spec(z, x, y, state, decided, 0);
}
int isf_raa_max_spec(isf_raa *z, const isf_raa *x, const isf_raa *y, const uint8_t *state, uint8_t *decided) {
    return minmax_spec(z, x, y, state, decided, 1);
}

void isf_raa_floor(isf_raa *z, const isf_raa *x) {
    double a, b;
    bounds(x, &a, &b);
    if (a != a || b != b || (a == -INFINITY && b == INFINITY)) {
        set_top(z);
        return;
    }
    double fa = floor(a), fb = floor(b);
    if (fa == fb)
        set_exact(z, fa); /* (an infinite end: floor(inf) = inf, exact only for a == b) */
    else
        emit_interval(z, fa, fb);
}

void isf_raa_fract(isf_raa *z, const isf_raa *x) {
    double a, b;
    bounds(x, &a, &b);
    if (!(a > -INFINITY && b < INFINITY)) {
        set_top(z); /* inf - floor(inf) is NaN */
        return;
    }
    double fa = floor(a), fb = floor(b);
    if (fa == fb && !top_in(x)) {
        isf_raa r = *x;
        r.c = x->c - fa;
        finish(&r, x->k, 2);
        set_image(&r, hdn(a - fa), hup(b - fa));
        *z = r;
    } else {
        /* [0, 1]: x - floor(x) rounds to 1 for tiny negative x */
        set_exact(z, 0.5);
        z->k = 0.5;
        z->lo = 0.0;
        z->hi = 1.0;
    }
}

/* ---------------------------------------------------------------------------------------------- */
/* comparisons, logic, selection                                                                  */

static inline void set_bool(isf_raa *z, double lo, double hi) {
    z->c = 0.5 * (lo + hi);
    z->u = z->v = z->t = 0.0;
    z->k = 0.5 * (hi - lo);
    z->lo = lo;
    z->hi = hi;
}
static inline void bool_range(const isf_raa *x, double *lo, double *hi) {
    if (top_in(x)) { /* fix: a top boolean may be false or true (its NaN bounds were dropped by fmin/fmax) */
        *lo = 0.0;
        *hi = 1.0;
        return;
    }
    *lo = x->c - x->k;
    *hi = x->c + x->k;
}
static inline int exact(const isf_raa *x) { return x->u == 0.0 && x->v == 0.0 && x->t == 0.0 && x->k == 0.0; }

/* strict: x < y (else x <= y) */
static void less(isf_raa *z, const isf_raa *x, const isf_raa *y, int strict) {
    if (exact(x) && exact(y) && !top_in(x) && !top_in(y)) {
        int r = strict ? x->c < y->c : x->c <= y->c;
        set_bool(z, r, r);
        return;
    }
    isf_raa d;
    isf_raa_sub(&d, x, y);
    double a, b;
    bounds(&d, &a, &b); /* (top: the whole line, undecided) */
    if (strict ? b < 0.0 : b <= 0.0)
        set_bool(z, 1, 1);
    else if (strict ? a >= 0.0 : a > 0.0)
        set_bool(z, 0, 0);
    else
        set_bool(z, 0, 1);
}

void isf_raa_lt(isf_raa *z, const isf_raa *x, const isf_raa *y) { less(z, x, y, 1); }
void isf_raa_le(isf_raa *z, const isf_raa *x, const isf_raa *y) { less(z, x, y, 0); }
void isf_raa_gt(isf_raa *z, const isf_raa *x, const isf_raa *y) { less(z, y, x, 1); }
void isf_raa_ge(isf_raa *z, const isf_raa *x, const isf_raa *y) { less(z, y, x, 0); }

void isf_raa_eq(isf_raa *z, const isf_raa *x, const isf_raa *y) {
    if (exact(x) && exact(y) && !top_in(x) && !top_in(y)) {
        int r = x->c == y->c;
        set_bool(z, r, r);
        return;
    }
    isf_raa d;
    isf_raa_sub(&d, x, y);
    double a, b;
    bounds(&d, &a, &b); /* (top: the whole line, undecided) */
    if (a > 0.0 || b < 0.0)
        set_bool(z, 0, 0);
    else
        set_bool(z, 0, 1);
}

void isf_raa_ne(isf_raa *z, const isf_raa *x, const isf_raa *y) {
    isf_raa e;
    isf_raa_eq(&e, x, y);
    isf_raa_not(z, &e);
}

void isf_raa_and(isf_raa *z, const isf_raa *x, const isf_raa *y) {
    double l1, h1, l2, h2;
    bool_range(x, &l1, &h1);
    bool_range(y, &l2, &h2);
    set_bool(z, fmin(l1, l2), fmin(h1, h2));
}

void isf_raa_or(isf_raa *z, const isf_raa *x, const isf_raa *y) {
    double l1, h1, l2, h2;
    bool_range(x, &l1, &h1);
    bool_range(y, &l2, &h2);
    set_bool(z, fmax(l1, l2), fmax(h1, h2));
}

void isf_raa_not(isf_raa *z, const isf_raa *x) {
    double l, h;
    bool_range(x, &l, &h);
    set_bool(z, 1.0 - h, 1.0 - l);
}

void isf_raa_join(isf_raa *z, const isf_raa *a, const isf_raa *b) {
    double la, ha, lb, hb;
    bounds(a, &la, &ha);
    bounds(b, &lb, &hb);
    double lo = fmin(la, lb), hi = fmax(ha, hb); /* the interval hull of the two */
    if (top_in(a) || top_in(b)) {
        hull_only(z, lo, hi);
        return;
    }
    /* Affine join: z = (a + b)/2 in the shared symbols; the half-differences go to k. */
    isf_raa r;
    r.c = 0.5 * a->c + 0.5 * b->c;
    r.u = 0.5 * a->u + 0.5 * b->u;
    r.v = 0.5 * a->v + 0.5 * b->v;
    r.t = 0.5 * a->t + 0.5 * b->t;
    double kk = fmax(a->k, b->k) + 0.5 * (fabs(a->c - b->c) + fabs(a->u - b->u) + fabs(a->v - b->v) +
                                          fabs(a->t - b->t));
    finish(&r, kk, 2);
    set_hull(&r, lo, hi);
    *z = r;
}

/* select(cond, a, b): ISF_CHOICE_LEFT where cond is true over the whole cell (the value is a's), RIGHT where it
 * is false. */
int isf_raa_select_choice(isf_raa *z, const isf_raa *cond, const isf_raa *a, const isf_raa *b) {
    double lo, hi;
    bool_range(cond, &lo, &hi);
    if (lo == 1.0) {
        *z = *a;
        return ISF_CHOICE_LEFT;
    }
    if (hi == 0.0) {
        *z = *b;
        return ISF_CHOICE_RIGHT;
    }
    isf_raa_join(z, a, b);
    return ISF_CHOICE_BOTH;
}
void isf_raa_select(isf_raa *z, const isf_raa *cond, const isf_raa *a, const isf_raa *b) {
    (void)isf_raa_select_choice(z, cond, a, b);
}
int isf_raa_select_spec(isf_raa *z, const isf_raa *cond, const isf_raa *a, const isf_raa *b, const uint8_t *state,
                        uint8_t *decided) {
    if (*state != ISF_CHOICE_BOTH) {
        *z = *state == ISF_CHOICE_LEFT ? *a : *b;
        return 0;
    }
    int c = isf_raa_select_choice(z, cond, a, b);
    if (c != ISF_CHOICE_BOTH) *decided = (uint8_t)c;
    return c != ISF_CHOICE_BOTH;
}
