#include "sleipnir/eval/campaign.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <exception>
#include <mutex>
#include <thread>

#include <fmt/format.h>

#include "sleipnir/core/error.hpp"
#include "sleipnir/core/files.hpp"
#include "sleipnir/eval/trial_record.hpp"
#include "sleipnir/eval/trial_report.hpp"

namespace sleipnir::eval {

namespace fs = std::filesystem;

namespace {

double cpu_seconds(int who) {
  rusage u{};
  getrusage(who, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

std::string host_name() {
  char buf[256] = {};
  return gethostname(buf, sizeof buf - 1) == 0 ? std::string(buf) : std::string();
}

}  // namespace

nlohmann::json CampaignProgress::to_json() const {
  return {{"shard", shard},         {"trials", trials},       {"done", done},
          {"resumed", resumed},     {"failed", failed},       {"running", running},
          {"elapsed_s", elapsed_s}, {"rate_per_h", rate_per_h}, {"eta_s", eta_s < 0.0 ? nlohmann::json(nullptr) : nlohmann::json(eta_s)},
          {"state", state},         {"failed_seeds", failed_seeds}};
}

fs::path progress_file(const fs::path& dir, const Shard& shard) {
  return dir / (shard.count == 1 ? std::string("progress.json")
                                 : fmt::format("progress-shard-{}-of-{}.json", shard.index, shard.count));
}

void open_campaign_dir(const fs::path& dir, const CampaignManifest& manifest) {
  std::error_code ec;
  fs::create_directories(trials_dir(dir), ec);
  if (ec) throw core::InputError(dir.string(), "", "cannot create the campaign folder: " + ec.message());
  if (const auto existing = CampaignManifest::read(dir)) {
    const auto diff = existing->difference(manifest);
    if (!diff.empty()) {
      throw core::InputError(manifest_path(dir).string(), "",
                             "the folder holds another campaign (" + diff + " differs); give another --out");
    }
    return;
  }
  if (fs::exists(dir / "summary.json")) {
    throw core::InputError((dir / "summary.json").string(), "",
                           "the folder holds a report that is not a campaign's (no campaign.json); give another --out");
  }
  manifest.write(dir);
}

CampaignRun run_campaign(const navigation::Corridor& corridor, const navigation::SpeedProfile& profile,
                         const SiteVisitOptions& options, const CampaignManifest& manifest, const CampaignOptions& c,
                         const core::Clock& clock, const std::atomic<bool>* stop, const CampaignProgressFn& on_progress) {
  const double t_start = clock.now_s(), cpu_start = cpu_seconds(RUSAGE_SELF);
  CampaignProgress p;
  p.shard = c.shard.to_string();

  // The share, and which of it is already done (each finished file checked before anything runs).
  std::vector<std::uint32_t> todo;
  for (std::uint32_t i = 0; i < manifest.seeds.count; ++i) {
    if (!c.shard.owns(i)) continue;
    ++p.trials;
    const std::uint32_t seed = manifest.seeds.first + i;
    const auto file = trial_file(c.dir, seed);
    if (fs::exists(file)) {
      const auto r = read_trial_record(file, manifest);
      ++p.done;
      ++p.resumed;
      if (!r.succeeded()) {
        ++p.failed;
        p.failed_seeds.push_back(seed);
      }
    } else {
      todo.push_back(seed);
    }
  }
  // Leftovers of this shard's trials that a killed run was writing.
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(trials_dir(c.dir), ec)) {
    const auto name = e.path().filename().string();
    const auto tmp = name.find(".json.tmp-");
    if (tmp == std::string::npos) continue;
    const auto seed = trial_file_seed(e.path().parent_path() / name.substr(0, tmp + 5));
    if (seed && manifest.seeds.contains(*seed) && c.shard.owns(*seed - manifest.seeds.first)) fs::remove(e.path(), ec);
  }

  const std::string host = host_name();
  const auto config_id = manifest.identity.config_id();
  const auto build = manifest.identity.build();
  std::mutex mutex;  // the progress, its file and the first error
  std::exception_ptr error;
  std::atomic<bool> failed_stop{false};
  std::size_t next = 0;
  int ran = 0;
  auto stopping = [&] { return failed_stop.load() || (stop && stop->load()); };
  auto report = [&] {  // under the lock
    p.elapsed_s = clock.now_s() - t_start;
    p.rate_per_h = p.elapsed_s > 0.0 ? ran / p.elapsed_s * 3600.0 : 0.0;
    p.eta_s = ran > 0 ? (p.trials - p.done) / (ran / p.elapsed_s) : -1.0;
    if (p.done == p.trials) p.eta_s = 0.0;
    core::write_text_atomically(progress_file(c.dir, c.shard), p.to_json().dump(2) + "\n");
    if (on_progress) on_progress(p);
  };
  {
    std::lock_guard lock(mutex);
    report();
  }
  // A stop, or another trial's error, ends the running trials at their next control cycle.
  const std::function<bool()> cancelled = stopping;
  auto worker = [&] {
    for (;;) {
      std::uint32_t seed = 0;
      {
        std::lock_guard lock(mutex);
        if (next >= todo.size() || stopping()) return;
        seed = todo[next++];
        ++p.running;
      }
      try {
        const double t0 = clock.now_s(), cpu0 = cpu_seconds(RUSAGE_THREAD);
        const auto scene = site_visit_scene(corridor, options, seed);  // the cans and the course's draws
        auto trial = options;
        trial.world = scene.world;
        const auto r = run_site_visit(corridor, profile, scene.obstacles, trial, seed, {}, nullptr, nullptr, cancelled);
        if (r.interrupted) {
          std::lock_guard lock(mutex);
          --p.running;
          continue;
        }
        write_trial_pictures(trials_dir(c.dir), corridor, r, c.transposed_camera);
        TrialRecord rec;
        rec.seed = seed;
        rec.summary = r.summary.to_json();
        rec.wall_s = clock.now_s() - t0;
        rec.cpu_s = cpu_seconds(RUSAGE_THREAD) - cpu0;
        rec.host = host;
        rec.config_id = config_id;
        rec.build = build;
        write_trial_record(c.dir, rec);
        std::lock_guard lock(mutex);
        --p.running;
        ++p.done;
        ++ran;
        if (!rec.succeeded()) {
          ++p.failed;
          p.failed_seeds.insert(std::upper_bound(p.failed_seeds.begin(), p.failed_seeds.end(), seed), seed);
        }
        report();
      } catch (...) {
        std::lock_guard lock(mutex);
        --p.running;
        if (!error) error = std::current_exception();
        failed_stop = true;
      }
    }
  };
  const int jobs = c.jobs > 0 ? c.jobs : int(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (int j = 0; j < std::min<int>(jobs, int(todo.size())); ++j) pool.emplace_back(worker);
  for (auto& t : pool) t.join();

  CampaignRun run;
  run.interrupted = !error && p.done < p.trials;
  p.state = error ? "failed" : run.interrupted ? "interrupted" : "finished";
  {
    std::lock_guard lock(mutex);
    report();
  }
  run.progress = p;
  run.process_cpu_s = cpu_seconds(RUSAGE_SELF) - cpu_start;
  if (error) std::rethrow_exception(error);
  return run;
}

}  // namespace sleipnir::eval
