#pragma once
// The footage of a run: the onboard view as an MJPG AVI (alone or beside the top-down view), a
// contact sheet of it, and the options of these outputs (INI section [output]).
#include <cinechaser/core/Options.h>
#include <cinechaser/report/Figures.h>
#include <cinechaser/report/OnboardView.h>
#include <cinechaser/simulation/ChaseHarness.h>
#include <cinechaser/simulation/RunRecord.h>

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace cinechaser {

/// Which video a run writes.
enum class VideoMode {
  kOff,        ///< off: none
  kOnboard,    ///< onboard: the onboard view
  kSideBySide  ///< side_by_side: the onboard view beside the top-down view
};
const char* toString(VideoMode mode);

/// Options of a run's footage and 3D scene, INI section [output].
struct OutputOptions : public StageOptions {
  VideoMode video = VideoMode::kOff;  ///< the video written (off | onboard | side_by_side)
  int video_width = 320;              ///< [px] width of the onboard view
  int video_height = 240;             ///< [px] height of the onboard view (and of the video)
  double video_fps = 10;              ///< [Hz] frames per second of run time
  double contact_sheet_period_s = 5;  ///< [s] run time between the contact sheet's frames
  FramingGuide framing_guide = FramingGuide::kThirds;  ///< guide over the onboard view
                                                       ///< (off | centre | thirds)
  bool scene3d = false;  ///< write the run as an MRPT 3D scene (run.3Dscene)
  OnboardRenderer renderer = OnboardRenderer::kRaster;  ///< how the onboard view is rendered
                                                        ///< (raster | sphere_trace)
  int render_threads = 1;  ///< [-] threads per onboard frame (0: one per core); more cut the
                           ///< wall time and add CPU time

  void loadFromConfigFile(const mrpt::config::CConfigFileBase& c, const std::string& s) override;
  void saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const override;
  void validate(const std::string& section) const override;
};

/// File names written by writeFootage.
inline constexpr const char* kOnboardVideoFile = "onboard.avi";
inline constexpr const char* kSideBySideVideoFile = "side_by_side.avi";
inline constexpr const char* kContactSheetFile = "contact_sheet.png";

/// The sample shown by each video frame: frame k is at t_0 + k / fps (t_0: the first sample) and
/// shows the last sample at or before that time. There are round(duration * fps) frames, with
/// duration = t_last - t_0 (at least one frame for a run with samples, none without).
std::vector<std::size_t> videoFrameSamples(const RunRecord& run, double fps);

/// What the footage is made from.
struct FootageInput {
  const RunRecord* run = nullptr;
  OnboardWorld world;  ///< what the onboard view is rendered from (the field for sphere_trace)
  /// The grid of world.field: the raster renderer meshes its occupied voxels, unless world.mesh
  /// is given.
  const OccupancyGrid* voxels = nullptr;
  const OccupancyGrid* grid = nullptr;  ///< for the top-down view (may be null)
  CameraOptions camera;
  FigureOptions figures;  ///< of the top-down view beside the onboard view
};

/// One side-by-side frame: `onboard` on the left, `topdown` (a top-down figure of the run,
/// scaled to the same height) on the right with the drone, its field of view and the target at
/// `sample`.
cv::Mat sideBySideFrame(const cv::Mat& onboard, const Figure& topdown, const RunSample& sample,
                        const CameraOptions& camera);

/// Writes the video chosen by `output.video` (nothing when off) and the contact sheet into
/// `dir`, each atomically, calling `progress(t, duration)` after each frame. Returns the paths
/// written. Throws std::runtime_error when the video cannot be written, std::invalid_argument
/// for a run without samples, an empty field (sphere_trace) or neither a mesh nor a grid
/// (raster).
std::vector<std::string> writeFootage(const std::string& dir, const FootageInput& input,
                                      const OutputOptions& output,
                                      const ProgressCallback& progress = {});

}  // namespace cinechaser
