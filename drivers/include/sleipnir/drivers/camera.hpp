#pragma once
// The vehicle's camera, as images with the time they were captured on the stack's clock:
//   - "device:N" or "/dev/videoN": an OpenCV capture device (V4L2), grey frames of the size asked;
//     "device:N+M" is a two-camera rig, both grabbed before either is decoded so the pair is
//     as close to simultaneous as the devices allow;
//   - "folder:DIR": images played back in real time. With DIR/frames.csv (a log's, see
//     record/log.hpp: t_s,left,right per frame) each frame comes at its recorded offset from
//     the first and pairs come as pairs; without it the folder's images (.png, .pgm, .jpg), in
//     name order, come at rate_hz. A frame's capture time is the moment it was due, however late
//     it is read and however long it takes to decode. The folder ends when its frames do;
//   - "none": no camera (the corridor alone).
// The images are raw: the mirror box's whole sensor frame, or a pair before rectification;
// turning them into the rectified pair is perception's (perception/rig_input.hpp).

#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "sleipnir/core/clock.hpp"
#include "sleipnir/core/params.hpp"

namespace sleipnir::drivers {

struct CameraOptions {
  std::string source = "none";
  double rate_hz = 10.0;
  int width_px = 1280;
  int height_px = 1024;

  static const core::ParamTable<CameraOptions>& params();
};

/// One capture: `image` is the mirror box's frame or the left camera's, `second` the right camera's (or empty).
struct CapturedFrame {
  cv::Mat image, second;
  double t_s = 0.0;      // capture time on the clock the source was given (before decoding)
  std::string name;      // the file or "device:0 frame 17", for messages
};

enum class CameraStatus {
  kOk,
  kTimeout,  // no frame within the timeout
  kEnd,      // a folder has played all its frames
  kError,    // the device failed or a file would not decode; see last_error()
};

class CameraSource {
 public:
  virtual ~CameraSource() = default;
  /// Waits at most timeout_s for the next frame.
  virtual CameraStatus grab(CapturedFrame& out, double timeout_s) = 0;
  virtual std::string name() const = 0;
  virtual std::string last_error() const = 0;
  /// Whether frames come as pairs (two cameras) rather than single sensor frames.
  virtual bool pairs() const = 0;
};

/// Opens options.source; returns nullptr for "none". Throws core::InputError naming the source
/// when it is malformed, a device cannot be opened or a folder holds no frames.
std::unique_ptr<CameraSource> open_camera(const CameraOptions& options, const core::Clock& clock);

}  // namespace sleipnir::drivers
