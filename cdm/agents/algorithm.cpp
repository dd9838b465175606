#include "cdm/agents/algorithm.h"

#include <filesystem>

#include <fmt/format.h>

#include "cdm/core/atomic_file.h"
#include "cdm/core/checksummed_file.h"

namespace cdm::agents {
namespace {

const std::string kCheckpointMagic = "CDMCKPT1";

}  // namespace

double IterationStats::value(const std::string& name) const {
  for (const auto& [key, v] : values)
    if (key == name) return v;
  throw Error(fmt::format("iteration statistics have no column '{}'", name));
}

ClosedLoopView Algorithm::closed_loop_view() {
  throw Error(fmt::format("{} offers no closed loop to examine (a deterministic policy over a replay buffer): "
                          "certificates and noise studies cover cdm, learned_ccm, mbpo, sac and td3",
                          name()));
}

void save_checkpoint(const Algorithm& algorithm, const std::string& path) {
  torch::serialize::OutputArchive ar, inner;
  ar.write("fingerprint", c10::IValue(algorithm.fingerprint()));
  ar.write("torch_rng", at::detail::getDefaultCPUGenerator().get_state());
  algorithm.save(inner);
  ar.write("algorithm", inner);
  write_text_atomic(path, checksummed(archive_bytes(ar), kCheckpointMagic));
}

namespace {

// The message of an exception raised while parsing an archive, without LibTorch's backtrace.
std::string reason(const std::exception& e) {
  if (const auto* c10 = dynamic_cast<const c10::Error*>(&e)) return c10->what_without_backtrace();
  return e.what();
}

}  // namespace

void load_checkpoint(Algorithm& algorithm, const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(fmt::format("checkpoint '{}' does not exist", path));
  const auto content = read_checksummed(path, kCheckpointMagic);
  torch::serialize::InputArchive ar;
  try {
    // Read onto the CPU: every piece is then copied onto the device of what it is loaded into, so that a
    // checkpoint written on a GPU loads on a machine without one, and the other way round.
    ar.load_from(content.payload.data(), content.payload.size(), torch::kCPU);
  } catch (const std::exception& e) {
    // LibTorch's archive reader raises c10::Error, and std::out_of_range or std::bad_alloc for
    // some malformed archives.
    throw InputError(fmt::format("checkpoint '{}' is corrupt or not a CDM checkpoint: {}", path, reason(e)));
  }
  try {
    c10::IValue fp;
    if (!ar.try_read("fingerprint", fp) || !fp.isString()) {
      throw InputError(fmt::format("checkpoint '{}' is not a CDM checkpoint (no fingerprint)", path));
    }
    if (fp.toStringRef() != algorithm.fingerprint()) {
      throw InputError(fmt::format("checkpoint '{}' does not match this run: it holds [{}], the run is [{}]", path,
                                   fp.toStringRef(), algorithm.fingerprint()));
    }
    torch::Tensor torch_rng;
    torch::serialize::InputArchive inner;
    ar.read("torch_rng", torch_rng);
    ar.read("algorithm", inner);
    algorithm.load(inner);
    auto gen = at::detail::getDefaultCPUGenerator();
    gen.set_state(torch_rng);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(fmt::format("checkpoint '{}' is incomplete or corrupt: {}", path, reason(e)));
  }
}

}  // namespace cdm::agents
