// GW_ROW_LOOP marks a hot per-pixel or per-point row loop: GCC compiles it for AVX-512
// (x86-64-v4), AVX2 and the baseline, and the loader picks the one the CPU runs. A file whose
// clones must agree bit for bit is compiled with -ffp-contract=off (no multiply-add is fused in
// one clone and not in another).
#pragma once

#define GW_ROW_LOOP __attribute__((target_clones("arch=x86-64-v4", "avx2", "default")))
