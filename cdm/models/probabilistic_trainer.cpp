#include "cdm/models/probabilistic_trainer.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "cdm/core/error.h"

namespace cdm::models {

void ModelTrainingConfig::visit(config::Visitor& v) {
  v.field("lr", lr, "Adam learning rate", config::open_closed(0, 1));
  v.field("weight_decay", weight_decay, "L2 weight decay of Adam", config::closed(0, 1));
  v.field("batch_size", batch_size, "minibatch rows per member", config::closed(1, 1 << 20));
  v.field("holdout_ratio", holdout_ratio, "fraction of the transitions held out to validate and choose elites",
          config::closed_open(0, 1));
  v.field("max_holdout", max_holdout, "at most this many held-out transitions", config::closed(1, 1 << 30));
  v.field("patience", patience, "stop after this many epochs without a relative improvement", config::closed(1, 1000));
  v.field("improvement", improvement, "relative validation improvement that counts (of any member)",
          config::closed(0, 1));
  v.field("max_epochs", max_epochs, "at most this many epochs per fit; 0 = until early stopping",
          config::closed(0, 1000000));
  v.field("bootstrap", bootstrap, "each member trains on its own resample (with replacement) of the training rows");
}

torch::Tensor random_permutation(int64_t n, Rng& rng) {
  std::vector<int64_t> p(static_cast<size_t>(n));
  std::iota(p.begin(), p.end(), int64_t{0});
  for (int64_t i = n - 1; i > 0; --i) {
    std::swap(p[static_cast<size_t>(i)], p[rng.below(static_cast<uint64_t>(i) + 1)]);
  }
  return torch::tensor(p, torch::kLong);
}

ProbabilisticTrainer::ProbabilisticTrainer(ProbabilisticEnsemble model, const ModelTrainingConfig& config)
    : model_(std::move(model)), config_(config), optimizer_(model_->parameters(), [&config] {
        nn::AdamOptions o;
        o.lr = config.lr;
        o.weight_decay = config.weight_decay;
        return o;
      }()) {}

FitResult ProbabilisticTrainer::fit(const data::Batch& data, Rng& rng) {
  const int64_t N = data.size();
  if (N < 2) throw Error("ProbabilisticTrainer: at least two transitions are needed");
  const auto device = model_->in_mean.device();
  const int64_t K = model_->members();
  auto on = [&device](const torch::Tensor& t) { return t.to(device); };
  const auto obs = on(data.obs), act = on(data.act), next_obs = on(data.next_obs), reward = on(data.reward);

  // Split.
  const auto perm = random_permutation(N, rng);
  int64_t n_val = std::min<int64_t>(config_.max_holdout, static_cast<int64_t>(std::floor(config_.holdout_ratio * N)));
  n_val = std::clamp<int64_t>(n_val, 0, N - 1);
  const auto val_idx = perm.narrow(0, 0, n_val);
  const auto train_idx = perm.narrow(0, n_val, N - n_val);
  const int64_t n_train = train_idx.size(0);

  model_->fit_input_normalizer(obs, act);
  model_->train();

  // Member k trains on rows members_rows[k] (a bootstrap resample, or all training rows).
  torch::Tensor member_rows;
  if (config_.bootstrap) {
    std::vector<int64_t> draws(static_cast<size_t>(K * n_train));
    for (auto& d : draws) d = static_cast<int64_t>(rng.below(static_cast<uint64_t>(n_train)));
    member_rows = train_idx.index_select(0, torch::tensor(draws, torch::kLong)).view({K, n_train});
  } else {
    member_rows = train_idx.unsqueeze(0).expand({K, n_train}).contiguous();
  }
  member_rows = on(member_rows);
  const auto val_rows = on(val_idx.numel() > 0 ? val_idx : train_idx);
  auto validate = [&] {
    const auto r = val_rows;
    return model_->member_mse(obs.index_select(0, r), act.index_select(0, r), next_obs.index_select(0, r),
                              reward.index_select(0, r));
  };
  auto snapshot = [this] {
    std::vector<torch::Tensor> w;
    for (const auto& p : model_->parameters()) w.push_back(p.detach().clone());
    return w;
  };

  auto best = validate();
  auto best_weights = snapshot();
  FitResult result;
  int since_improvement = 0;
  const int64_t B = config_.batch_size;
  while (config_.max_epochs == 0 || result.epochs < config_.max_epochs) {
    const auto order = on(random_permutation(n_train, rng));
    const auto rows = member_rows.index_select(1, order);
    double loss_sum = 0.0;
    int batches = 0;
    for (int64_t start = 0; start < n_train; start += B) {
      const auto idx = rows.narrow(1, start, std::min(B, n_train - start));  // [K, b]
      const auto flat = idx.reshape({-1});
      auto gather = [&](const torch::Tensor& t) {
        auto g = t.index_select(0, flat);
        std::vector<int64_t> shape = {idx.size(0), idx.size(1)};
        for (int64_t d = 1; d < t.dim(); ++d) shape.push_back(t.size(d));
        return g.view(shape);
      };
      auto loss = model_->loss(gather(obs), gather(act), gather(next_obs), gather(reward));
      optimizer_.zero_grad();
      loss.backward();
      optimizer_.step();
      loss_sum += loss.item<double>();
      ++batches;
    }
    ++result.epochs;
    result.train_loss = loss_sum / std::max(batches, 1);
    if (!std::isfinite(result.train_loss)) break;
    const auto score = validate();
    const auto gain = (best - score) / best.abs();
    if (gain.gt(config_.improvement).any().item<bool>()) {
      best = torch::minimum(best, score);
      best_weights = snapshot();
      since_improvement = 0;
    } else if (++since_improvement >= config_.patience) {
      break;
    }
  }
  {
    torch::NoGradGuard no_grad;
    const auto params = model_->parameters();
    for (size_t i = 0; i < params.size(); ++i) params[i].copy_(best_weights[i]);
  }
  model_->eval();
  // Elites by the validation MSE of the weights kept (each member's best score may come from
  // another epoch than the one restored).
  result.val_mse = validate().cpu();
  result.elites = std::get<1>(torch::sort(result.val_mse)).narrow(0, 0, model_->config().elites);
  model_->set_elites(result.elites);
  result.holdout = val_idx;
  return result;
}

}  // namespace cdm::models
