// The GEMM floor of the updates, and the GEMM libraries on their shapes (one thread).
//
// BM_GemmRate/<update>/<n>/<m>: the matrix products that one update makes (recorded with
// nn::GemmRecorder from a real ensemble, SAC or metric update or stability term with its backward
// pass, paper sizes) run again with the same shapes, layouts and oneDNN kernels and nothing else
// (bench::replay_products): the update's floor. Counters: flops
// (per update) and GFLOP/s. `cdm bench-report` states each update as a multiple of its floor.
// BM_GemmLibrary/<library>_<update>/<n>/<m>: the same products with OpenBLAS (through LibTorch's
// mm, the kernels the environment selects), oneDNN's sgemm and Eigen's product.

#include <benchmark/benchmark.h>

#include <ATen/Parallel.h>
#include <Eigen/Core>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "bench/contraction_setup.h"
#include "bench/gemm_floor.h"
#include "cdm/agents/sac.h"
#include "cdm/contraction/metric_learner.h"
#include "cdm/contraction/stability.h"
#include "cdm/core/random.h"
#include "cdm/models/dynamics_ensemble.h"
#include "cdm/models/ensemble_trainer.h"
#include "cdm/nn/gemm.h"
#include "cdm/nn/mlp.h"

namespace {

using namespace cdm;
constexpr int64_t kGemmBatch = 256;

std::vector<nn::GemmCall> ensemble_update_calls(int64_t n, int64_t m) {
  seed_torch(0);
  models::DynamicsEnsembleConfig c;
  models::DynamicsEnsemble model(n, m, c);
  models::EnsembleTrainer trainer(model, models::OptimizerConfig{});
  const auto obs = torch::randn({c.members, kGemmBatch, n}), act = torch::randn({c.members, kGemmBatch, m});
  const auto next = obs + 0.1 * torch::randn({c.members, kGemmBatch, n});
  trainer.step(obs, act, next);
  nn::GemmRecorder recorder;
  trainer.step(obs, act, next);
  return recorder.calls();
}

std::vector<nn::GemmCall> sac_update_calls(int64_t n, int64_t m) {
  seed_torch(0);
  agents::SacLearner learner(n, m, {}, {}, agents::SacConfig{}, torch::kCPU);
  data::Batch batch;
  batch.obs = torch::randn({kGemmBatch, n});
  batch.act = torch::rand({kGemmBatch, m}) * 2 - 1;
  batch.reward = torch::randn({kGemmBatch});
  batch.next_obs = torch::randn({kGemmBatch, n});
  batch.terminated = torch::zeros({kGemmBatch});
  learner.update(batch);
  nn::GemmRecorder recorder;
  learner.update(batch);
  return recorder.calls();
}

std::vector<nn::GemmCall> metric_update_calls(int64_t n) {
  bench::ContractionSetup s(n, bench::action_dim_for(n));
  contraction::MetricLearner learner(s.metric, models::OptimizerConfig{}, contraction::ContractionLossConfig{},
                                     contraction::DisplacementConfig{});
  learner.update(s.f, s.pi, s.x, s.u, s.tangents);
  nn::GemmRecorder recorder;
  learner.update(s.f, s.pi, s.x, s.u, s.tangents);
  return recorder.calls();
}

// The stability term on its batch with its backward pass into the policy, as BM_StabilityTerm runs it.
std::vector<nn::GemmCall> stability_term_calls(int64_t n) {
  bench::ContractionSetup s(n, bench::action_dim_for(n));
  const auto x = s.x.slice(0, 0, bench::kStabilityBatch), u = s.u.slice(0, 0, bench::kStabilityBatch);
  auto run = [&] {
    nn::FrozenParameters frozen(*s.model);
    contraction::policy_stability_term(s.metric, s.f, s.pi, x, u, contraction::DisplacementConfig{},
                                       contraction::ContractionLossConfig{}, 10.0, s.tangents)
        .backward();
  };
  run();
  nn::GemmRecorder recorder;
  run();
  return recorder.calls();
}

std::vector<nn::GemmCall> calls_for(const std::string& update, int64_t n, int64_t m) {
  if (update == "ensemble") return ensemble_update_calls(n, m);
  if (update == "sac") return sac_update_calls(n, m);
  if (update == "metric") return metric_update_calls(n);
  return stability_term_calls(n);
}

void BM_GemmRate(benchmark::State& state, const std::string& update) {
  at::set_num_threads(1);
  bench::replay_products(state, calls_for(update, state.range(0), state.range(1)));
}
BENCHMARK_CAPTURE(BM_GemmRate, ensemble, std::string("ensemble"))
    ->Args({17, 6})
    ->Args({3, 1})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GemmRate, sac, std::string("sac"))->Args({17, 6})->Args({3, 1})->Unit(benchmark::kMillisecond);
// BM_MetricUpdate/<n> and BM_StabilityTerm/jvp/<n>'s products (m follows from n).
BENCHMARK_CAPTURE(BM_GemmRate, metric, std::string("metric"))
    ->Args({17, 6})
    ->Args({3, 1})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GemmRate, stability, std::string("stability"))
    ->Args({17, 6})
    ->Args({3, 1})
    ->Unit(benchmark::kMillisecond);

// Operands of one recorded call, contiguous in its layout.
struct Operands {
  nn::GemmCall call;
  torch::Tensor a, b, c;  // a, b as stored (transposed layouts stored transposed)
};

std::vector<Operands> operands_for(const std::vector<nn::GemmCall>& calls) {
  std::vector<Operands> r;
  for (const auto& c : calls) {
    Operands o{c, {}, {}, {}};
    o.a = c.trans_a == 'N' ? torch::rand({c.batch, c.m, c.k}) : torch::rand({c.batch, c.k, c.m});
    o.b = c.trans_b == 'N' ? torch::rand({c.batch, c.k, c.n}) : torch::rand({c.batch, c.n, c.k});
    o.c = torch::zeros({c.batch, c.m, c.n});
    r.push_back(o);
  }
  return r;
}

void run_openblas(std::vector<Operands>& ops) {
  for (auto& o : ops) {
    for (int64_t i = 0; i < o.call.batch; ++i) {
      const auto a = o.call.trans_a == 'N' ? o.a[i] : o.a[i].t();
      const auto b = o.call.trans_b == 'N' ? o.b[i] : o.b[i].t();
      auto c = o.c[i];
      if (o.call.accumulate) {
        c.addmm_(a, b);
      } else {
        at::mm_out(c, a, b);
      }
    }
  }
}

void run_eigen(std::vector<Operands>& ops) {
  using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  using Map = Eigen::Map<Matrix>;
  for (auto& o : ops) {
    const auto& k = o.call;
    for (int64_t i = 0; i < k.batch; ++i) {
      Map c(o.c[i].data_ptr<float>(), k.m, k.n);
      Map a(o.a[i].data_ptr<float>(), k.trans_a == 'N' ? k.m : k.k, k.trans_a == 'N' ? k.k : k.m);
      Map b(o.b[i].data_ptr<float>(), k.trans_b == 'N' ? k.k : k.n, k.trans_b == 'N' ? k.n : k.k);
      if (!k.accumulate) c.setZero();
      if (k.trans_a == 'N' && k.trans_b == 'N') {
        c.noalias() += a * b;
      } else if (k.trans_a == 'N') {
        c.noalias() += a * b.transpose();
      } else if (k.trans_b == 'N') {
        c.noalias() += a.transpose() * b;
      } else {
        c.noalias() += a.transpose() * b.transpose();
      }
    }
  }
}

void BM_GemmLibrary(benchmark::State& state, const std::string& library, const std::string& update) {
  at::set_num_threads(1);
  Eigen::setNbThreads(1);
  const auto calls = calls_for(update, state.range(0), state.range(1));
  auto ops = operands_for(calls);
  nn::GemmReplay replay(calls);
  auto run = [&] {
    if (library == "onednn") {
      replay.run();
    } else if (library == "openblas") {
      run_openblas(ops);
    } else {
      run_eigen(ops);
    }
  };
  run();
  for (auto _ : state) {
    run();
    benchmark::ClobberMemory();
  }
  bench::set_flop_counters(state, nn::total_flops(calls));
}
BENCHMARK_CAPTURE(BM_GemmLibrary, openblas_ensemble, std::string("openblas"), std::string("ensemble"))
    ->Args({17, 6})->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GemmLibrary, onednn_ensemble, std::string("onednn"), std::string("ensemble"))
    ->Args({17, 6})->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GemmLibrary, eigen_ensemble, std::string("eigen"), std::string("ensemble"))
    ->Args({17, 6})->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GemmLibrary, openblas_sac, std::string("openblas"), std::string("sac"))
    ->Args({17, 6})->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GemmLibrary, onednn_sac, std::string("onednn"), std::string("sac"))
    ->Args({17, 6})->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GemmLibrary, eigen_sac, std::string("eigen"), std::string("sac"))
    ->Args({17, 6})->Unit(benchmark::kMillisecond);

}  // namespace
