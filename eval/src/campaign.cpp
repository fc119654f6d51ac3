#include "sleipnir/eval/campaign.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>

#include "sleipnir/eval/trial_report.hpp"

namespace sleipnir::eval {

std::vector<SiteVisitSummary> run_campaign(const navigation::Corridor& corridor, const navigation::SpeedProfile& profile,
                                           const SiteVisitOptions& options, const CampaignOptions& c,
                                           const CampaignProgressFn& progress) {
  const int jobs = c.jobs > 0 ? c.jobs : int(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<SiteVisitSummary> summaries(std::size_t(std::max(0, c.trials)));
  std::atomic<int> next{0}, done{0};
  std::mutex mutex;  // the first error and the progress callback
  std::exception_ptr error;
  auto worker = [&] {
    for (int i = next++; i < c.trials; i = next++) {
      {
        std::lock_guard lock(mutex);
        if (error) return;
      }
      try {
        const auto seed = std::uint32_t(c.first_seed + std::uint32_t(i));
        const auto cans = place_cans(corridor, options.obstacles, seed);
        const auto r = run_site_visit(corridor, profile, cans, options, seed);
        if (!c.pictures.empty()) write_trial_pictures(c.pictures, corridor, r, c.transposed_camera);
        summaries[std::size_t(i)] = r.summary;
      } catch (...) {
        std::lock_guard lock(mutex);
        if (!error) error = std::current_exception();
      }
      const int d = ++done;
      if (progress) {
        std::lock_guard lock(mutex);
        progress(d, c.trials);
      }
    }
  };
  std::vector<std::thread> pool;
  for (int j = 0; j < std::min(jobs, c.trials); ++j) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  return summaries;
}

}  // namespace sleipnir::eval
