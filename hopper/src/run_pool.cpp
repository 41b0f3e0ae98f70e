#include "silo/hopper/run_pool.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <exception>
#include <iostream>
#include <mutex>
#include <thread>

#include "silo/core/error.hpp"

namespace silo::hopper {

std::vector<CachedRun> RunOrReuseAll(const std::vector<HopperScene>& scenes,
                                     const RunPoolOptions& options) {
  if (options.jobs < 1) throw Error(fmt::format("run pool: jobs = {}: must be >= 1", options.jobs));
  if (options.threads < 1)
    throw Error(fmt::format("run pool: threads = {}: must be >= 1", options.threads));
  // Identical scenes (e.g. the same outlet in two rounds) are run once: two workers must never
  // write the same run folder.
  std::vector<std::size_t> first_of(scenes.size());
  std::vector<std::size_t> unique;
  {
    std::vector<std::string> dirs;
    for (std::size_t i = 0; i < scenes.size(); ++i) {
      const std::string d = RunDirOf(scenes[i], options.runs_dir, options.engine);
      const auto it = std::find(dirs.begin(), dirs.end(), d);
      first_of[i] = it == dirs.end() ? unique.size() : std::size_t(it - dirs.begin());
      if (it == dirs.end()) {
        dirs.push_back(d);
        unique.push_back(i);
      }
    }
  }
  std::vector<CachedRun> out(unique.size());
  std::vector<std::exception_ptr> errors(unique.size());
  auto in_order = [&] {
    std::vector<CachedRun> all;
    for (std::size_t i = 0; i < scenes.size(); ++i) all.push_back(out[first_of[i]]);
    return all;
  };
  const int workers = std::min<int>(options.jobs, static_cast<int>(unique.size()));
  // One slot per run while it runs (released on every path, exceptions included).
  auto run_one = [&](const HopperScene& scene, bool progress) {
    struct Hold {
      RunSlots* slots;
      explicit Hold(RunSlots* s) : slots(s) {
        if (slots) slots->Acquire();
      }
      ~Hold() {
        if (slots) slots->Release();
      }
    } hold(options.slots);
    return RunOrReuse(scene, options.runs_dir, options.threads, progress, options.engine);
  };
  if (workers <= 1) {
    for (std::size_t u = 0; u < unique.size(); ++u)
      out[u] = run_one(scenes[unique[u]], options.progress && options.slots == nullptr);
    return in_order();
  }
  std::atomic<std::size_t> next{0};
  std::mutex print;
  auto work = [&] {
    for (std::size_t u = next++; u < unique.size(); u = next++) {
      const HopperScene& scene = scenes[unique[u]];
      try {
        out[u] = run_one(scene, false);
        if (options.progress && !out[u].reused) {
          const std::lock_guard<std::mutex> lock(print);
          std::cerr << fmt::format("  run {} done ({})\n", scene.name, out[u].dir);
        }
      } catch (...) {
        errors[u] = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int w = 0; w < workers; ++w) pool.emplace_back(work);
  for (auto& t : pool) t.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  return out;
}

}  // namespace silo::hopper
