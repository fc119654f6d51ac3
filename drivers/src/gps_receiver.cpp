#include "sleipnir/drivers/gps_receiver.hpp"

namespace sleipnir::drivers {

GpsReceiver::GpsReceiver(ByteStream& stream, const core::Clock& clock, GpsDecoderOptions options, bool configure_navcom)
    : stream_(stream), clock_(clock), options_(options), decoder_(options), configure_navcom_(configure_navcom), buf_(4096) {
  check_navcom_interval(options_.navcom);
}

StreamStatus GpsReceiver::poll(double timeout_s, std::vector<ReceivedFix>& out) {
  if (configure_navcom_ && !configured_ && decoder_.protocol() == GpsProtocol::kNavcom) {
    // A protocol chosen by configuration: configure before the first byte.
    stream_.write(navcom_startup_commands(options_.navcom));
    configured_ = true;
  }
  const StreamResult r = stream_.read(buf_, timeout_s);
  const double now = clock_.now_s();
  if (r.bytes > 0) decoder_.push(std::span(buf_.data(), r.bytes), fixes_);
  if (r.status == StreamStatus::kEnd) decoder_.flush(fixes_);
  for (auto& f : fixes_) out.push_back({std::move(f), now});
  fixes_.clear();
  if (configure_navcom_ && !configured_ && decoder_.protocol() == GpsProtocol::kNavcom) {
    stream_.write(navcom_startup_commands(options_.navcom));  // recognised in this read
    configured_ = true;
  }
  return r.status;
}

void GpsReceiver::flush(std::vector<ReceivedFix>& out) {
  decoder_.flush(fixes_);
  const double now = clock_.now_s();
  for (auto& f : fixes_) out.push_back({std::move(f), now});
  fixes_.clear();
}

}  // namespace sleipnir::drivers
