// `cdm bench-report`: the Markdown table of the benchmark ratios (see experiments/bench_report.h).

#include <fstream>
#include <memory>
#include <ostream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "cdm/core/error.h"
#include "experiments/bench_report.h"
#include "experiments/commands/commands.h"
#include "cdm/core/atomic_file.h"

namespace cdm::experiments {

void add_bench_report_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("bench-report", "Markdown table of the benchmark ratios from cdm_bench's JSON output");
  struct Options {
    std::string results, peer, out;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--results", o->results, "JSON written by cdm_bench --benchmark_out=FILE")->required();
  cmd->add_option("--peer", o->peer, "Output of the PyTorch-Python peer script (optional)");
  cmd->add_option("--out", o->out, "Write the Markdown here instead of standard output");
  cmd->callback([&action, o]() {
    action = [o](std::ostream& out) {
      std::ifstream in(o->results);
      if (!in) throw InputError(fmt::format("cannot read benchmark results '{}'", o->results));
      nlohmann::json results;
      try {
        results = nlohmann::json::parse(in);
      } catch (const nlohmann::json::exception& e) {
        throw InputError(fmt::format("benchmark results '{}' are not valid JSON: {}", o->results, e.what()));
      }
      std::vector<PeerTiming> peer;
      if (!o->peer.empty()) {
        std::ifstream p(o->peer);
        if (!p) throw InputError(fmt::format("cannot read peer output '{}'", o->peer));
        peer = parse_peer_output(p);
      }
      const auto md = bench_report_markdown(results, peer);
      if (o->out.empty()) {
        out << md;
      } else {
        write_text_atomic(o->out, md);
        out << "wrote " << o->out << '\n';
      }
      return 0;
    };
  });
}

}  // namespace cdm::experiments
