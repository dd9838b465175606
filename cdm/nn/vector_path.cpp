#include "cdm/nn/vector_path.h"

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <vector>

#include "cdm/core/error.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <cpuid.h>
#define CDM_X86 1
#endif

namespace cdm::nn {
namespace {

bool has(const char* feature) {
#ifdef CDM_X86
  // __builtin_cpu_supports needs a literal; the features this file asks about are spelled out.
  const std::string f(feature);
  if (f == "sse4.2") return __builtin_cpu_supports("sse4.2");
  if (f == "avx") return __builtin_cpu_supports("avx");
  if (f == "avx2") return __builtin_cpu_supports("avx2");
  if (f == "fma") return __builtin_cpu_supports("fma");
  if (f == "avx512f") return __builtin_cpu_supports("avx512f");
  if (f == "avx512bw") return __builtin_cpu_supports("avx512bw");
  if (f == "avx512vl") return __builtin_cpu_supports("avx512vl");
  if (f == "avx512vnni") return __builtin_cpu_supports("avx512vnni");
#endif
  (void)feature;
  return false;
}

// -1 until the first use; then the path as an int.
std::atomic<int> g_path{-1};

VectorPath initial_path() {
  const char* env = std::getenv("CDM_VECTOR_PATH");
  if (env == nullptr || *env == '\0') return best_vector_path();
  const auto path = parse_vector_path(env, "CDM_VECTOR_PATH");
  if (!vector_path_supported(path)) {
    throw InputError("CDM_VECTOR_PATH=" + std::string(env) + ": this processor does not run it (best: " +
                     to_string(best_vector_path()) + ")");
  }
  return path;
}

}  // namespace

VectorPath best_vector_path() {
  if (has("avx512f") && has("avx2") && has("fma")) return VectorPath::avx512;
  if (has("avx2") && has("fma")) return VectorPath::avx2;
  return VectorPath::baseline;
}

bool vector_path_supported(VectorPath path) { return static_cast<int>(path) <= static_cast<int>(best_vector_path()); }

VectorPath vector_path() {
  int p = g_path.load(std::memory_order_relaxed);
  if (p < 0) {
    int fresh = static_cast<int>(initial_path());
    g_path.compare_exchange_strong(p, fresh);
    p = g_path.load(std::memory_order_relaxed);
  }
  return static_cast<VectorPath>(p);
}

void set_vector_path(VectorPath path) {
  if (!vector_path_supported(path)) {
    throw InputError("vector path " + to_string(path) + ": this processor does not run it (best: " +
                     to_string(best_vector_path()) + ")");
  }
  g_path.store(static_cast<int>(path), std::memory_order_relaxed);
}

std::string to_string(VectorPath path) {
  switch (path) {
    case VectorPath::avx512:
      return "avx512";
    case VectorPath::avx2:
      return "avx2";
    default:
      return "baseline";
  }
}

VectorPath parse_vector_path(const std::string& name, const std::string& what) {
  if (name == "avx512") return VectorPath::avx512;
  if (name == "avx2") return VectorPath::avx2;
  if (name == "baseline") return VectorPath::baseline;
  throw InputError(what + ": unknown vector path '" + name + "' (expected avx512, avx2 or baseline)");
}

void check_vector_environment() { (void)initial_path(); }

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) {
        auto name = line.substr(colon + 1);
        name.erase(0, name.find_first_not_of(" \t"));
        if (!name.empty()) return name;
      }
    }
  }
#ifdef CDM_X86
  unsigned regs[12] = {};
  if (__get_cpuid_max(0x80000000u, nullptr) >= 0x80000004u) {
    for (unsigned i = 0; i < 3; ++i) {
      __get_cpuid(0x80000002u + i, &regs[4 * i], &regs[4 * i + 1], &regs[4 * i + 2], &regs[4 * i + 3]);
    }
    std::string brand(reinterpret_cast<const char*>(regs), sizeof(regs));
    brand = brand.c_str();
    brand.erase(0, brand.find_first_not_of(' '));
    if (!brand.empty()) return brand;
  }
#endif
  return "unknown";
}

std::string cpu_vector_extensions() {
  std::string out;
  for (const char* f : {"sse4.2", "avx", "avx2", "fma", "avx512f", "avx512bw", "avx512vl", "avx512vnni"}) {
    if (!has(f)) continue;
    if (!out.empty()) out += ' ';
    out += f;
  }
  return out.empty() ? std::string("none") : out;
}

}  // namespace cdm::nn
