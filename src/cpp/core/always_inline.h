// GEODESIA_ALWAYS_INLINE, written after a lambda's parameter list: inline its body into every
// call. GCC leaves large lambdas called from several places in a hot loop as calls (Fast
// Marching's per-corner update: 9 arguments per call, 7-11 % of the march).
#pragma once

// GEODESIA_NEVER_INLINE, placed the same way: keep a rarely taken branch's body out of a hot
// loop (inlined, it changed how GCC compiled the loop around it: 15 % slower when never run).

#if defined(__GNUC__) || defined(__clang__)
#define GEODESIA_ALWAYS_INLINE __attribute__((always_inline))
#define GEODESIA_NEVER_INLINE __attribute__((noinline, cold))
#else
#define GEODESIA_ALWAYS_INLINE
#define GEODESIA_NEVER_INLINE
#endif
