// GEODESIA_ALWAYS_INLINE, written after a lambda's parameter list: inline its body into every
// call. GCC leaves large lambdas called from several places in a hot loop as calls (Fast
// Marching's per-corner update: 9 arguments per call, 7-11 % of the march).
#pragma once

#if defined(__GNUC__) || defined(__clang__)
#define GEODESIA_ALWAYS_INLINE __attribute__((always_inline))
#else
#define GEODESIA_ALWAYS_INLINE
#endif
