// Fuzzes the log reader (`sleipnir replay`, `sleipnir log check`): the input is a log directory
// (each file as a 4-byte little-endian length and its bytes, in the order of kFiles); any one is
// read or refused with a core::InputError naming a file of the log, never a crash; what is read
// is consistent (the GPS reads add up to the bytes); and a log that reads still reads when any
// one of its files is cut at any byte (what a crash leaves), holding no more than before.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "sleipnir/core/error.hpp"
#include "sleipnir/record/log.hpp"

namespace {

namespace fs = std::filesystem;
using sleipnir::record::Log;
using sleipnir::record::LogCounts;

constexpr const char* kFiles[] = {"manifest.json", "checkpoints.csv", "control.csv", "gps_index.csv",
                                  "gps.log",       "can_rx.log",      "can_tx.log",  "frames.csv"};
constexpr std::size_t kFileCount = sizeof(kFiles) / sizeof(kFiles[0]);

std::optional<Log> read_or_refuse(const fs::path& dir) {
  try {
    auto log = Log::read(dir);
    std::size_t total = 0;
    for (const auto& r : log.gps_reads) total += r.second;
    if (total != log.gps_bytes.size()) std::abort();
    return log;
  } catch (const sleipnir::core::InputError& e) {
    if (std::string(e.what()).rfind(dir.string(), 0) != 0) std::abort();  // a file of the log is named
  }
  return std::nullopt;
}

bool within(const LogCounts& a, const LogCounts& b) {
  return a.gps_bytes <= b.gps_bytes && a.gps_reads <= b.gps_reads && a.can_rx <= b.can_rx && a.can_tx <= b.can_tx &&
         a.frames <= b.frames && a.cycles <= b.cycles;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fs::path dir = fs::temp_directory_path() / ("sleipnir-log-fuzz-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "frames");
  std::size_t pos = 0;
  std::string contents[kFileCount];
  for (std::size_t k = 0; k < kFileCount && pos + 4 <= size; ++k) {
    const std::size_t n = std::size_t(data[pos]) | std::size_t(data[pos + 1]) << 8 | std::size_t(data[pos + 2]) << 16 |
                          std::size_t(data[pos + 3]) << 24;
    pos += 4;
    const std::size_t take = std::min(n, size - pos);
    contents[k].assign(reinterpret_cast<const char*>(data + pos), take);
    pos += take;
    std::ofstream(dir / kFiles[k], std::ios::binary) << contents[k];
  }
  const auto log = read_or_refuse(dir);
  if (!log || pos >= size) return 0;
  if (contents[0].find("sleipnir-log/1") != std::string::npos) return 0;  // written whole at the end: no checkpoints
  // Cut one file (not the manifest: it is written whole, atomically) where the rest of the input says.
  const std::size_t k = 1 + data[pos] % (kFileCount - 1);
  const std::size_t cut = pos + 1 < size ? (std::size_t(data[pos + 1]) * 257) % (contents[k].size() + 1) : 0;
  std::ofstream(dir / kFiles[k], std::ios::binary | std::ios::trunc) << contents[k].substr(0, cut);
  const auto cut_log = read_or_refuse(dir);
  if (!cut_log) std::abort();  // a cut is never a reason to refuse a log that read
  if (!within(cut_log->counts(), log->counts())) std::abort();
  return 0;
}
