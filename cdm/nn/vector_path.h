#pragma once
// The vector instruction set of the project's hand-written loops (the fused batch-norm/ReLU/dropout,
// the fused tangent passes, the in-place ReLU, gradient clipping, Adam): each is compiled three
// times, for AVX-512F, for AVX2 and for the x86-64 baseline (SSE2), and runs the copy that
// vector_path() names. By default that is the widest the processor supports; the environment
// variable CDM_VECTOR_PATH (`avx512`, `avx2`, `baseline`) or set_vector_path() chooses a narrower
// one, so that every path can be measured and tested on one machine. The paths give the same
// values: the loops are element-wise or keep a fixed lane structure (tests/nn/vector_path_test.cpp),
// except Adam, whose AVX2 kernel (used by the AVX-512 path too) fuses its multiply-adds.
//
// CDM_VECTOR_KERNEL(ret, name, params, args) defines `ret name params`, dispatching to copies of
// `name##_body` (an always-inline function with the same parameters) compiled for each path.

#include <string>

namespace cdm::nn {

enum class VectorPath { baseline, avx2, avx512 };

// The widest path this processor runs: avx512 with AVX-512F, avx2 with AVX2 and FMA, else baseline.
VectorPath best_vector_path();
// The path the loops take: set_vector_path()'s, else CDM_VECTOR_PATH's, else best_vector_path().
VectorPath vector_path();
// Chooses the path for the process (benchmarks, tests). One this processor lacks is an InputError.
void set_vector_path(VectorPath path);
// Whether the processor runs `path`.
bool vector_path_supported(VectorPath path);
std::string to_string(VectorPath path);
// "avx512", "avx2" or "baseline"; anything else is an InputError naming `what`.
VectorPath parse_vector_path(const std::string& name, const std::string& what);
// Throws InputError when CDM_VECTOR_PATH names an unknown path or one this processor lacks (the
// programs call it first).
void check_vector_environment();

// The processor's model name ("AMD EPYC 7B13", from /proc/cpuinfo or CPUID; "unknown" if neither)
// and its vector extensions among SSE4.2, AVX, AVX2, FMA, AVX-512F/BW/VL/VNNI ("avx2 fma ...").
std::string cpu_model();
std::string cpu_vector_extensions();

}  // namespace cdm::nn

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define CDM_VECTOR_KERNEL(ret, name, params, args)                                        \
  __attribute__((target("avx512f"), noinline)) ret name##_avx512 params {                 \
    return name##_body args;                                                              \
  }                                                                                       \
  __attribute__((target("avx2"), noinline)) ret name##_avx2 params { return name##_body args; } \
  __attribute__((noinline)) ret name##_baseline params { return name##_body args; }       \
  ret name params {                                                                       \
    switch (::cdm::nn::vector_path()) {                                                   \
      case ::cdm::nn::VectorPath::avx512:                                                 \
        return name##_avx512 args;                                                        \
      case ::cdm::nn::VectorPath::avx2:                                                   \
        return name##_avx2 args;                                                          \
      default:                                                                            \
        return name##_baseline args;                                                      \
    }                                                                                     \
  }
#else
#define CDM_VECTOR_KERNEL(ret, name, params, args) \
  ret name params { return name##_body args; }
#endif

// The attributes of a kernel body: inlined into each path's copy, compiled there for its ISA.
#define CDM_VECTOR_BODY inline __attribute__((always_inline))
