/* status.h - what every libmdq module shares: the status codes, the hand-eye setup, the
 * named tolerances and the version. Conventions (frames, storage, ownership): mdq.h. */
#ifndef MDQ_STATUS_H
#define MDQ_STATUS_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define MDQ_VERSION "0.1.0"

/* MDQ_DEPRECATED marks a declaration that goes away in a later release (GCC and Clang warn
   on its use; other compilers see nothing). */
#if defined(__GNUC__) || defined(__clang__)
#define MDQ_DEPRECATED __attribute__((deprecated))
#else
#define MDQ_DEPRECATED
#endif

typedef enum {
    MDQ_OK = 0,
    MDQ_E_NULL,            /* a required pointer argument is NULL */
    MDQ_E_NONFINITE,       /* an input (or a computed output) holds NaN or Inf */
    MDQ_E_NOT_UNIT,        /* a quaternion is zero or its norm is off 1 by > MDQ_UNIT_TOL,
                              or a dual quaternion's P.D exceeds MDQ_UNIT_TOL*(1+|D|) */
    MDQ_E_NOT_ORTHONORMAL, /* a rotation matrix is off orthonormal by > MDQ_ORTHO_TOL,
                              has det < 0, or a 4x4 bottom row is not 0 0 0 1 */
    MDQ_E_RANGE,           /* an argument is outside its documented range */
    MDQ_E_TOO_FEW,         /* not enough samples or motions for the solve */
    MDQ_E_DEGENERATE,      /* motion does not make X observable (e.g. all rotation axes
                              parallel, or no rotation at all) */
    MDQ_E_SIGN_AMBIGUOUS,  /* a near-180-degree input could not be sign-resolved and the
                              pending buffer is full; it was not accumulated */
    MDQ_E_NO_CONVERGENCE,  /* an iterative kernel hit its iteration cap */
    MDQ_E_FULL,            /* a caller-provided buffer is at capacity; nothing was stored */
    MDQ_STATUS_COUNT       /* number of codes; not a status */
} mdq_status;

/* One-line English description of s (never NULL; unknown codes give "unknown status"). */
const char *mdq_status_str(mdq_status s); /* stack: 8 B */
/* Short identifier of s, e.g. "MDQ_E_DEGENERATE" -> "degenerate", MDQ_OK -> "ok". */
const char *mdq_status_name(mdq_status s); /* stack: 8 B */

/* Tolerances, named once. */
#define MDQ_UNIT_TOL   1e-3   /* accepted |norm - 1| for input quaternions (then normalised) */
#define MDQ_ORTHO_TOL  1e-3   /* accepted max|R^T R - I| for input rotation matrices */
#define MDQ_EPS        1e-12  /* "zero" for unit-scale quantities (DQ_threshold) */

/* Which hand-eye problem (the chains: mdq.h, "Hand-eye setups"). */
typedef enum { MDQ_EYE_TO_HAND = 0, MDQ_EYE_IN_HAND = 1 } mdq_setup;

/* "eye-to-hand" / "eye-in-hand" <-> enum (name: "unknown" for an invalid value). Parse
   needs an exact match and returns MDQ_E_RANGE on anything else. */
const char *mdq_setup_name(mdq_setup s); /* stack: 8 B */
mdq_status mdq_setup_parse(const char *name, mdq_setup *dest); /* stack: 8 B */

#ifdef __cplusplus
}
#endif
#endif /* MDQ_STATUS_H */
