#include "envs/mujoco_env.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <map>
#include <mutex>

#include <fmt/format.h>
#include <torch/torch.h>

#include "cdm/core/embedded_text.h"
#include "cdm/core/error.h"

namespace cdm::envs {

// Defined in the build-generated embedded_models.cpp (see envs/CMakeLists.txt).
namespace detail {
extern const cdm::EmbeddedText kEmbeddedModels[];
extern const std::size_t kEmbeddedModels_count;
}  // namespace detail

namespace {

[[noreturn]] void throw_mujoco_error(const char* msg) { throw Error(fmt::format("MuJoCo error: {}", msg)); }

// Runtime warnings are also counted in mjData::warning, where check_mj_warnings
// reads them; the handler only keeps MuJoCo from writing MUJOCO_LOG.TXT.
void ignore_mujoco_warning(const char*) {}

struct ModelDeleter {
  void operator()(const mjModel* m) const noexcept { mj_deleteModel(const_cast<mjModel*>(m)); }
};

}  // namespace

void install_mujoco_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = throw_mujoco_error;
    mju_user_warning = ignore_mujoco_warning;
  });
}

MjModelPtr compile_mjcf(const std::string& xml, const std::string& name, std::string* warning) {
  install_mujoco_handlers();
  if (warning) warning->clear();
  if (xml.empty()) throw Error(fmt::format("MuJoCo model '{}': the MJCF text is empty", name));
  // mjVFS holds fixed arrays of 2000 file names; it lives on the heap.
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const std::string file = name + ".xml";
  if (mj_makeEmptyFileVFS(vfs.get(), file.c_str(), static_cast<int>(xml.size())) != 0) {
    throw Error(fmt::format("MuJoCo model '{}': cannot create the in-memory file", name));
  }
  const int index = mj_findFileVFS(vfs.get(), file.c_str());
  std::memcpy(vfs->filedata[index], xml.data(), xml.size());
  char message[1024] = "";
  mjModel* m = nullptr;
  try {
    m = mj_loadXML(file.c_str(), vfs.get(), message, sizeof(message));
  } catch (...) {
    mj_deleteVFS(vfs.get());
    throw;
  }
  mj_deleteVFS(vfs.get());
  std::string text(message);
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  if (!m) throw Error(fmt::format("MuJoCo could not compile model '{}': {}", name, text));
  if (warning) *warning = text;
  return MjModelPtr(m, ModelDeleter{});
}

std::vector<std::string> embedded_model_names() {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < detail::kEmbeddedModels_count; ++i) names.emplace_back(detail::kEmbeddedModels[i].name);
  std::sort(names.begin(), names.end());
  return names;
}

const std::string& embedded_model_xml(const std::string& name) {
  static const std::map<std::string, std::string> texts = [] {
    std::map<std::string, std::string> t;
    for (std::size_t i = 0; i < detail::kEmbeddedModels_count; ++i) {
      const auto& e = detail::kEmbeddedModels[i];
      t.emplace(e.name, std::string(e.text, e.size));
    }
    return t;
  }();
  const auto it = texts.find(name);
  if (it == texts.end()) {
    std::string known;
    for (const auto& [n, _] : texts) known += (known.empty() ? "" : ", ") + n;
    throw Error(fmt::format("no embedded MuJoCo model '{}'; embedded: {}", name, known));
  }
  return it->second;
}

MjModelPtr embedded_model(const std::string& name) {
  static std::mutex mutex;
  static std::map<std::string, MjModelPtr> cache;
  const std::string& xml = embedded_model_xml(name);
  std::lock_guard<std::mutex> lock(mutex);
  auto& slot = cache[name];
  if (!slot) slot = compile_mjcf(xml, name);
  return slot;
}

MjDataPtr make_mj_data(const mjModel* model) {
  install_mujoco_handlers();
  MjDataPtr d(mj_makeData(model));
  if (!d) throw Error("MuJoCo could not allocate mjData");
  return d;
}

int mj_warning_count(const mjData* d) {
  int n = 0;
  for (int i = 0; i < mjNWARNING; ++i) n += d->warning[i].number;
  return n;
}

void check_mj_warnings(mjData* d, const std::string& context) {
  if (mj_warning_count(d) == 0) return;
  std::string text;
  for (int i = 0; i < mjNWARNING; ++i) {
    const mjWarningStat w = d->warning[i];
    if (w.number == 0) continue;
    if (!text.empty()) text += "; ";
    text += fmt::format("{} (raised {} time{})", mju_warningText(i, w.lastinfo), w.number, w.number == 1 ? "" : "s");
    d->warning[i] = mjWarningStat{0, 0};
  }
  throw Error(fmt::format("{}: MuJoCo warning: {}", context, text));
}

MujocoEnv::MujocoEnv(MjModelPtr model, std::string name, int frame_skip, int obs_dim, int max_episode_steps,
                     const EnvOptions& options)
    : model_(std::move(model)),
      frame_skip_(frame_skip),
      version_(options.version),
      reset_noise_(options.reset_noise) {
  if (version_ != 4 && version_ != 5) {
    throw ConfigError(fmt::format("{}: version {} is not supported (4 or 5)", name, version_));
  }
  if (frame_skip_ < 1) throw ConfigError(fmt::format("{}: frame_skip {} must be >= 1", name, frame_skip_));
  data_ = make_mj_data(model_.get());
  const mjModel* m = model_.get();
  spec_.name = std::move(name);
  spec_.obs_dim = obs_dim;
  spec_.act_dim = m->nu;
  spec_.state_dim = m->nq + m->nv;
  spec_.act_low.resize(static_cast<size_t>(m->nu));
  spec_.act_high.resize(static_cast<size_t>(m->nu));
  for (int i = 0; i < m->nu; ++i) {
    spec_.act_low[i] = m->actuator_ctrlrange[2 * i];
    spec_.act_high[i] = m->actuator_ctrlrange[2 * i + 1];
  }
  spec_.max_episode_steps = max_episode_steps;
  spec_.dt = m->opt.timestep * frame_skip_;
  mj_forward(m, data_.get());
  check_mj_warnings(data_.get(), spec_.name);
}

void MujocoEnv::reset_into(double* obs) {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  mj_resetData(m, d);
  faulted_ = false;
  reset_model();
  try {
    mj_forward(m, d);
  } catch (...) {
    faulted_ = true;
    throw;
  }
  if (mj_warning_count(d) > 0) {
    faulted_ = true;
    check_mj_warnings(d, spec_.name + " reset");
  }
  steps_ = 0;
  observe(obs);
}

std::vector<double> MujocoEnv::state() const {
  const mjModel* m = model_.get();
  const mjData* d = data_.get();
  std::vector<double> s(static_cast<size_t>(m->nq + m->nv));
  std::copy(d->qpos, d->qpos + m->nq, s.begin());
  std::copy(d->qvel, d->qvel + m->nv, s.begin() + m->nq);
  return s;
}

void MujocoEnv::set_state(const std::vector<double>& s) {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  check_state(spec_.name, s, static_cast<size_t>(m->nq + m->nv));
  if (faulted_) mj_resetData(m, d);
  faulted_ = false;
  for (int i = 0; i < mjNWARNING; ++i) d->warning[i] = mjWarningStat{0, 0};
  std::copy(s.begin(), s.begin() + m->nq, d->qpos);
  std::copy(s.begin() + m->nq, s.end(), d->qvel);
  try {
    mj_forward(m, d);
  } catch (...) {
    faulted_ = true;
    throw;
  }
  if (mj_warning_count(d) > 0) {
    faulted_ = true;
    check_mj_warnings(d, spec_.name + " set_state");
  }
}

namespace {
// mjData's info header: the plain fields before its buffer pointers.
constexpr size_t kMjDataHeader = offsetof(mjData, buffer);
}  // namespace

void MujocoEnv::snapshot(ByteWriter& out) const {
  const mjData* d = data_.get();
  out.put(static_cast<uint64_t>(kMjDataHeader));
  out.put(static_cast<uint64_t>(d->nbuffer));
  out.put_raw(d, kMjDataHeader);
  out.put_raw(d->buffer, static_cast<size_t>(d->nbuffer));
  out.put(steps_);
  out.put(static_cast<uint8_t>(faulted_));
  out.put(rng_);
}

void MujocoEnv::restore(ByteReader& in) {
  mjData* d = data_.get();
  const auto header = in.get<uint64_t>(), nbuffer = in.get<uint64_t>();
  if (header != kMjDataHeader || nbuffer != static_cast<uint64_t>(d->nbuffer)) {
    throw Error(fmt::format("{}: its MuJoCo data ({} + {} bytes) is not {}'s ({} + {} bytes)", in.what(), header,
                            nbuffer, spec_.name, kMjDataHeader, d->nbuffer));
  }
  std::vector<uint8_t> info(kMjDataHeader);
  in.get_raw(info.data(), info.size());
  int nstack = 0, nbuffer_in_header = 0;
  std::memcpy(&nstack, info.data() + offsetof(mjData, nstack), sizeof nstack);
  std::memcpy(&nbuffer_in_header, info.data() + offsetof(mjData, nbuffer), sizeof nbuffer_in_header);
  if (nstack != d->nstack || nbuffer_in_header != d->nbuffer) {
    throw Error(fmt::format("{}: its MuJoCo data sizes are not {}'s", in.what(), spec_.name));
  }
  std::vector<uint8_t> buffer(static_cast<size_t>(nbuffer));
  in.get_raw(buffer.data(), buffer.size());
  const auto steps = in.get<int>();
  const bool faulted = in.get<uint8_t>() != 0;
  mjData saved_header;
  std::memcpy(static_cast<void*>(&saved_header), info.data(), info.size());
  const mjModel* m = model_.get();
  // Between steps MuJoCo's stack is empty and the counts lie within the model's buffers; a record
  // that says otherwise would make the next step write outside them.
  if (saved_header.pstack != 0 || saved_header.ncon < 0 || saved_header.ncon > m->nconmax ||
      saved_header.nefc < 0 || saved_header.nefc > m->njmax || saved_header.ne < 0 || saved_header.nf < 0 ||
      saved_header.ne + saved_header.nf > saved_header.nefc) {
    throw Error(fmt::format("{}: its MuJoCo data holds impossible counts (stack {}, {} contacts, {} constraints)",
                            in.what(), saved_header.pstack, saved_header.ncon, saved_header.nefc));
  }
  in.get(rng_);
  std::memcpy(static_cast<void*>(d), info.data(), info.size());
  std::memcpy(d->buffer, buffer.data(), buffer.size());
  for (int i = 0; i < mjNWARNING; ++i) d->warning[i] = mjWarningStat{0, 0};
  steps_ = steps;
  faulted_ = faulted;
  if (!faulted_) {
    try {
      check_state(spec_.name, state(), static_cast<size_t>(m->nq + m->nv));
    } catch (const InputError& e) {
      faulted_ = true;  // stepped only after a reset or set_state()
      throw Error(fmt::format("{}: {}", in.what(), e.what()));
    }
  }
}

void MujocoEnv::do_simulation(const double* action) {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  for (int i = 0; i < m->nu; ++i) {
    if (!std::isfinite(action[i])) {
      throw InputError(fmt::format("{}: action value {} (index {}) is not finite", spec_.name, action[i], i));
    }
  }
  std::copy(action, action + m->nu, d->ctrl);
  try {
    for (int k = 0; k < frame_skip_; ++k) mj_step(m, d);
  } catch (...) {
    faulted_ = true;
    throw;
  }
  if (mj_warning_count(d) > 0) {
    faulted_ = true;
    check_mj_warnings(d, fmt::format("{} step {}", spec_.name, steps_ + 1));
  }
}

int MujocoEnv::body_id(const char* name) const {
  const int id = mj_name2id(model_.get(), mjOBJ_BODY, name);
  if (id < 0) throw Error(fmt::format("{}: the model has no body '{}'", spec_.name, name));
  return id;
}

double MujocoEnv::sum_squares(const double* a, int n) {
  double s = 0.0;
  for (int i = 0; i < n; ++i) s += a[i] * a[i];
  return s;
}

torch::Tensor MujocoEnv::sum_squares(const torch::Tensor& a) {
  auto s = torch::zeros({a.size(0)}, a.options());
  for (int64_t j = 0; j < a.size(1); ++j) {
    const auto c = a.select(1, j);
    s = s + c * c;
  }
  return s;
}

const MujocoEnv* find_mujoco_env(const Env& env) {
  const Env* e = &env;
  while (const auto* w = dynamic_cast<const EnvWrapper*>(e)) e = &w->inner();
  return dynamic_cast<const MujocoEnv*>(e);
}

}  // namespace cdm::envs
