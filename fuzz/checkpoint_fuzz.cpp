// The checkpoint loader, on a small SAC run on Pendulum. The first byte picks the mode:
// - even: the rest is the whole file (frame, length, CRC-32, archive), as `eval` and `--resume`
//   meet a damaged file;
// - odd: the rest is a list of edits of a real checkpoint of the run, entry by entry (delete an
//   entry; replace a tensor by one of another dtype, shape or values; put NaN, infinities or huge
//   values into it; drop or add an element), written back as a well-formed, correctly framed file:
//   what CDM's own loaders must refuse with a message, however the content is wrong.
// Bytes given to LibTorch's archive parser with a correct CRC but a malformed archive are not
// fuzzed: LibTorch 1.13's TorchScript importer crashes on some of them (docs/reliability.md, "Fuzzing").

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include <torch/torch.h>

#include "cdm/agents/algorithm.h"
#include "cdm/agents/sac_agent.h"
#include "cdm/core/atomic_file.h"
#include "cdm/core/checksummed_file.h"
#include "cdm/core/error.h"
#include "experiments/algorithms.h"
#include "fuzz/fuzz_target.h"

namespace {

std::string scratch(const char* what) {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir ? dir : "/tmp") + "/cdm_checkpoint_fuzz." + std::to_string(::getpid()) + "." + what;
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_all(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// The run every input is loaded into, and the archive of one of its checkpoints.
struct Fixture {
  std::unique_ptr<cdm::agents::Algorithm> algorithm;
  std::string payload;  // the archive inside the checkpoint's frame
  Fixture() {
    silence_logging();
    auto c = cdm::experiments::make_run_config("sac");
    c.steps = 300;
    c.device = "cpu";
    auto& s = c.settings<cdm::agents::SacSettings>();
    s.schedule.warmup_steps = 200;
    s.schedule.iteration_steps = 100;
    s.sac.hidden_width = 8;
    algorithm = cdm::experiments::make_algorithm("sac", c, torch::kCPU);
    for (int i = 0; i < 3; ++i) algorithm->iterate();
    const auto path = scratch("base");
    cdm::agents::save_checkpoint(*algorithm, path);
    payload = read_all(path).substr(24);  // magic, length, CRC-32: 8 bytes each
    std::remove(path.c_str());
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

// Reads the input's bytes in order; zeros once they run out.
struct Bytes {
  const uint8_t* p;
  size_t n;
  size_t at = 0;
  uint8_t next() { return at < n ? p[at++] : 0; }
  bool done() const { return at >= n; }
};

struct Edit {
  int target;  // entry number in the archive's depth-first order
  uint8_t op;
  uint8_t a, b, c;
};

const double kSpecial[] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity(), 1e300, -1e300, 1e10, -1, 0, 4e9, 2.5};

// A tensor of `t`'s kind changed as `e` says.
torch::Tensor edited(const torch::Tensor& t, const Edit& e) {
  const auto dtypes = {torch::kFloat, torch::kDouble, torch::kLong, torch::kInt, torch::kUInt8, torch::kBool};
  switch (e.op % 5) {
    case 1: {  // another dtype
      const auto d = *(dtypes.begin() + e.a % dtypes.size());
      return t.to(d);
    }
    case 2: {  // special values at one element
      auto x = t.clone();
      if (x.numel() == 0) return x;
      auto flat = x.view({-1});
      const double v = kSpecial[e.b % (sizeof kSpecial / sizeof kSpecial[0])];
      if (x.is_floating_point()) {
        // Through a double tensor: a value beyond float's range becomes an infinity, as on disk.
        flat.narrow(0, e.a % flat.numel(), 1).copy_(torch::full({1}, v, torch::kDouble));
      } else if (x.scalar_type() != torch::kBool && std::isfinite(v)) {
        const auto i = static_cast<int64_t>(std::fmax(std::fmin(v, 9e18), -9e18));
        flat.narrow(0, e.a % flat.numel(), 1).copy_(torch::full({1}, i, torch::kLong));  // wraps, as on disk
      }
      return x;
    }
    case 3: {  // one element fewer or more
      auto flat = t.reshape({-1});
      if (e.a & 1) return torch::cat({flat, flat.narrow(0, 0, std::min<int64_t>(1, flat.numel()))});
      return flat.narrow(0, 0, std::max<int64_t>(0, flat.numel() - 1));
    }
    default: {  // another shape
      std::vector<int64_t> shape;
      for (int i = 0; i < e.a % 4; ++i) shape.push_back((i == 0 ? e.b : e.c) % 9);
      return torch::ones(shape, t.options());
    }
  }
}

// Copies `in` into `out` depth-first, numbering entries, deleting or replacing the edited ones.
void copy(torch::serialize::InputArchive& in, torch::serialize::OutputArchive& out, const std::vector<Edit>& edits,
          int& counter) {
  for (const auto& key : in.keys()) {
    const int number = counter++;
    const Edit* edit = nullptr;
    for (const auto& e : edits)
      if (e.target == number) edit = &e;
    if (edit && edit->op % 5 == 0) continue;  // deleted
    torch::serialize::InputArchive sub;
    torch::Tensor t;
    c10::IValue v;
    if (in.try_read(key, sub)) {
      torch::serialize::OutputArchive out_sub;
      copy(sub, out_sub, edits, counter);
      out.write(key, out_sub);
    } else if (in.try_read(key, t, false)) {
      out.write(key, edit ? edited(t, *edit) : t, false);
    } else if (in.try_read(key, t, true)) {
      out.write(key, edit ? edited(t, *edit) : t, true);
    } else if (in.try_read(key, v)) {
      if (edit && v.isString()) v = c10::IValue(v.toStringRef().substr(0, edit->a % (v.toStringRef().size() + 1)));
      out.write(key, v);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = scratch("pt");
  auto& f = fixture();
  if (size == 0) return 0;
  std::string file;
  if (data[0] & 1) {
    Bytes in{data + 1, size - 1};
    std::vector<Edit> edits;
    while (!in.done() && edits.size() < 8) {
      Edit e;
      e.target = in.next();
      e.op = in.next();
      e.a = in.next();
      e.b = in.next();
      e.c = in.next();
      edits.push_back(e);
    }
    torch::serialize::InputArchive base;
    base.load_from(f.payload.data(), f.payload.size());
    torch::serialize::OutputArchive out;
    int counter = 0;
    copy(base, out, edits, counter);
    file = cdm::checksummed(cdm::archive_bytes(out), "CDMCKPT1");
  } else {
    file.assign(reinterpret_cast<const char*>(data) + 1, size - 1);
  }
  write_all(path, file);
  try {
    cdm::agents::load_checkpoint(*f.algorithm, path);
  } catch (const cdm::Error&) {
  }
  std::remove(path.c_str());
  return 0;
}
