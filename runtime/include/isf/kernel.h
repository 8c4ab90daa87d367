/*
 * isf/kernel.h: the ABI of the two kernels that isfc compiles for every surface.  The runtime calls
 * kernels only through these plain function pointers; it knows nothing of how they were made (JIT or
 * ahead of time).
 */
#ifndef ISF_KERNEL_H
#define ISF_KERNEL_H

#include "isf/raa.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Point kernel: out[0] = f(p), out[1..3] = the gradient of f at p (double precision).
 * params: the surface's params, in declaration order. */
typedef void (*isf_point_fn)(const double p[3], const double *params, double out[4]);

/* Value kernel: the point kernel's out[0] alone, for root finding (isfc emits it beside the two). */
typedef double (*isf_value_fn)(const double p[3], const double *params);

/* rAA kernel: *out encloses f over the region spanned by the three rAA coordinates xyz[0..2] (sharing
 * the symbols e_u, e_v, e_t; each with its own private symbol). */
typedef void (*isf_raa_fn)(const isf_raa xyz[3], const double *params, isf_raa *out);

#ifdef __cplusplus
}
#endif
#endif
