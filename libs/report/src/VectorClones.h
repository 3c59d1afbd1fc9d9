#pragma once
// CINECHASER_VECTOR_CLONES: a function whose loops the compiler vectorises, compiled twice, for
// AVX2 (twice the lanes of the baseline SSE2) and for any x86-64, the one the CPU runs chosen when
// the program loads. Without FMA: the results are the same on either.
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
#define CINECHASER_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define CINECHASER_VECTOR_CLONES
#endif
