/* status.c - status and setup names. */
#include "mdq.h"

const char *mdq_status_str(mdq_status s)
{
    switch (s) {
    case MDQ_OK: return "success";
    case MDQ_E_NULL: return "a required pointer argument is NULL";
    case MDQ_E_NONFINITE: return "an input or computed value is NaN or Inf";
    case MDQ_E_NOT_UNIT: return "a quaternion or dual quaternion is not unit";
    case MDQ_E_NOT_ORTHONORMAL: return "a matrix is not a proper rotation / rigid transform";
    case MDQ_E_RANGE: return "an argument is outside its documented range";
    case MDQ_E_TOO_FEW: return "not enough samples or motions for the solve";
    case MDQ_E_DEGENERATE: return "motions do not make the unknown observable";
    case MDQ_E_SIGN_AMBIGUOUS: return "near-180-degree input could not be sign-resolved";
    case MDQ_E_NO_CONVERGENCE: return "an iterative kernel hit its iteration cap";
    case MDQ_E_FULL: return "a caller-provided buffer is at capacity";
    default: return "unknown status";
    }
}

const char *mdq_status_name(mdq_status s)
{
    switch (s) {
    case MDQ_OK: return "ok";
    case MDQ_E_NULL: return "null";
    case MDQ_E_NONFINITE: return "nonfinite";
    case MDQ_E_NOT_UNIT: return "not-unit";
    case MDQ_E_NOT_ORTHONORMAL: return "not-orthonormal";
    case MDQ_E_RANGE: return "range";
    case MDQ_E_TOO_FEW: return "too-few";
    case MDQ_E_DEGENERATE: return "degenerate";
    case MDQ_E_SIGN_AMBIGUOUS: return "sign-ambiguous";
    case MDQ_E_NO_CONVERGENCE: return "no-convergence";
    case MDQ_E_FULL: return "full";
    default: return "unknown";
    }
}

const char *mdq_setup_name(mdq_setup s)
{
    switch (s) {
    case MDQ_EYE_TO_HAND: return "eye-to-hand";
    case MDQ_EYE_IN_HAND: return "eye-in-hand";
    default: return "unknown";
    }
}

/* Exact string equality without libc's strcmp: a freestanding build (docs/embedded.md)
   needs only libm and the memcpy/memmove/memset the compiler may call. */
static int same(const char *a, const char *b)
{
    while (*a && *a == *b) a++, b++;
    return *a == *b;
}

mdq_status mdq_setup_parse(const char *name, mdq_setup *dest)
{
    if (!name || !dest) return MDQ_E_NULL;
    if (same(name, "eye-to-hand")) {
        *dest = MDQ_EYE_TO_HAND;
        return MDQ_OK;
    }
    if (same(name, "eye-in-hand")) {
        *dest = MDQ_EYE_IN_HAND;
        return MDQ_OK;
    }
    return MDQ_E_RANGE;
}
