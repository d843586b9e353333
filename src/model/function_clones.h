// The real-time step's hot functions built for x86-64-v3 (AVX2, FMA) beside the baseline, the
// variant chosen by the CPU at load time (GCC function multiversioning), so that one build
// runs everywhere (the CAN test VM's qemu64 included) and uses AVX2 where there is one.
// Internal to the physics layer.
//
// The level is named by its ISA, not by a CPU: with "arch=haswell" the loader asks
// __builtin_cpu_is("haswell"), true only on CPUs libgcc classifies as Haswell and false on any
// AMD CPU, so on this machine (AMD EPYC, Zen 3) every clone ran its baseline variant while
// callgrind, whose synthetic CPU reports itself as a Haswell, counted the AVX2 variants.
// "arch=x86-64-v3" tests the features themselves.
#pragma once

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define VT_CLONE_LEVEL "arch=x86-64-v3"
#define VT_CLONES __attribute__((target_clones(VT_CLONE_LEVEL, "default")))
#else
#define VT_CLONES
#endif
#define VT_INLINE __attribute__((always_inline)) inline
