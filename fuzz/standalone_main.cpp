// The driver of a fuzz target where libFuzzer is not linked (GCC builds, CI): replays every file
// of the corpus directories given, then feeds random mutations of them (byte flips, insertions,
// deletions, splices, truncations) until -max_total_time=N seconds have passed (default 10) or
// -runs=N inputs were run. Not coverage-guided; `make fuzz` builds the libFuzzer targets. An input
// that crashes the target (an abort, an uncaught exception, a fault) is written to
// crash-standalone (or -artifact_prefix=P: Pcrash-standalone) before the process dies.

#include <algorithm>
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

#include "cdm/core/random.h"
#include "fuzz/fuzz_target.h"

namespace fs = std::filesystem;

namespace {

using Input = std::vector<uint8_t>;

// The input being run and where a crashing one goes, for the fatal-signal handler.
const uint8_t* g_input = nullptr;
size_t g_input_size = 0;
std::string g_artifact = "crash-standalone";

extern "C" void on_fatal_signal(int sig) {
  const int fd = ::open(g_artifact.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    if (g_input_size > 0 && ::write(fd, g_input, g_input_size) < 0) {
    }
    ::close(fd);
  }
  const char msg[] = "\nstandalone fuzz driver: fatal signal; the input is in ";
  if (::write(2, msg, sizeof msg - 1) < 0 || ::write(2, g_artifact.c_str(), g_artifact.size()) < 0 ||
      ::write(2, "\n", 1) < 0) {
  }
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

void run_one(const Input& x) {
  g_input = x.data();
  g_input_size = x.size();
  LLVMFuzzerTestOneInput(x.data(), x.size());
}

Input read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

Input mutate(const std::vector<Input>& corpus, cdm::Rng& rng) {
  Input x = corpus[rng.below(corpus.size())];
  const int edits = 1 + static_cast<int>(rng.below(8));
  for (int e = 0; e < edits; ++e) {
    switch (rng.below(6)) {
      case 0:  // flip a bit
        if (!x.empty()) x[rng.below(x.size())] ^= static_cast<uint8_t>(1u << rng.below(8));
        break;
      case 1:  // a random byte
        if (!x.empty()) x[rng.below(x.size())] = static_cast<uint8_t>(rng.below(256));
        break;
      case 2: {  // insert bytes, often printable
        const size_t at = rng.below(x.size() + 1), n = 1 + rng.below(8);
        const char* interesting = ",.:-=\n\t 0123456789eE+-nanif[]{}#'\"";
        for (size_t i = 0; i < n; ++i) {
          const auto b = rng.below(2) ? static_cast<uint8_t>(interesting[rng.below(std::strlen(interesting))])
                                      : static_cast<uint8_t>(rng.below(256));
          x.insert(x.begin() + static_cast<long>(at), b);
        }
        break;
      }
      case 3:  // delete a range
        if (!x.empty()) {
          const size_t at = rng.below(x.size()), n = 1 + rng.below(std::min<size_t>(16, x.size() - at));
          x.erase(x.begin() + static_cast<long>(at), x.begin() + static_cast<long>(at + n));
        }
        break;
      case 4: {  // splice in a piece of another input
        const auto& other = corpus[rng.below(corpus.size())];
        if (!other.empty()) {
          const size_t from = rng.below(other.size()), n = 1 + rng.below(std::min<size_t>(64, other.size() - from));
          const size_t at = rng.below(x.size() + 1);
          x.insert(x.begin() + static_cast<long>(at), other.begin() + static_cast<long>(from),
                   other.begin() + static_cast<long>(from + n));
        }
        break;
      }
      default:  // truncate
        if (!x.empty()) x.resize(rng.below(x.size()));
        break;
    }
  }
  return x;
}

}  // namespace

int main(int argc, char** argv) {
  double max_time = 10.0;
  long long max_runs = -1;
  uint64_t seed = 1;
  std::vector<Input> corpus;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("-max_total_time=", 0) == 0) {
      max_time = std::stod(a.substr(16));
    } else if (a.rfind("-runs=", 0) == 0) {
      max_runs = std::stoll(a.substr(6));
    } else if (a.rfind("-artifact_prefix=", 0) == 0) {
      g_artifact = a.substr(17) + "crash-standalone";
    } else if (a.rfind("-seed=", 0) == 0) {
      seed = std::stoull(a.substr(6));
    } else if (a.rfind("-", 0) == 0) {
      // libFuzzer flags without a meaning here.
    } else if (fs::is_directory(a)) {
      for (const auto& e : fs::directory_iterator(a))
        if (e.is_regular_file()) corpus.push_back(read_all(e.path()));
    } else {
      corpus.push_back(read_all(a));
    }
  }
  if (corpus.empty()) corpus.emplace_back();
  for (int sig : {SIGABRT, SIGSEGV, SIGBUS, SIGFPE, SIGILL}) ::signal(sig, on_fatal_signal);
  long long runs = 0;
  for (const auto& x : corpus) {
    run_one(x);
    ++runs;
  }
  cdm::Rng rng(seed);
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  while ((max_runs < 0 || runs < max_runs) && elapsed() < max_time) {
    const auto x = mutate(corpus, rng);
    run_one(x);
    ++runs;
  }
  std::cout << "Done " << runs << " runs in " << static_cast<long long>(elapsed()) << " second(s) ("
            << corpus.size() << " corpus inputs, no finding)\n";
  return 0;
}
