#pragma once
// PNG figures of a run, drawn with OpenCV (core/imgproc/imgcodecs only): a top-down view
// like Fig. 4 of the paper and time plots of phi(x_p), psi(x_c; x_p) and the tracking distance.
#include <cinechaser/core/Options.h>
#include <cinechaser/simulation/RunRecord.h>
#include <cinechaser/world/OccupancyGrid.h>

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace cinechaser {

/// Options of the figures (INI section chosen by the caller, e.g. [figures]).
struct FigureOptions : public StageOptions {
  double pixels_per_metre = 25;  ///< [px/m] scale of the top-down view
  int max_map_px = 2000;  ///< [px] cap on the top-down plot's larger side (scale shrinks to fit)
  double los_stamp_period_s = 2.0;  ///< [s] period of the line-of-sight stamps (chaser -> aim)
  bool skip_floor_layers = true;    ///< ignore grid layers that are almost fully occupied (a floor)
  double floor_layer_fraction = 0.9;  ///< [-] occupied fraction from which a layer counts as floor
  int plot_width_px = 1200;           ///< [px] width of the time plots
  int panel_height_px = 240;          ///< [px] height of each time-plot panel
  double desired_distance_m = 0;      ///< [m] d_des drawn in the distance panel (0: not drawn)

  void loadFromConfigFile(const mrpt::config::CConfigFileBase& c, const std::string& s) override;
  void saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const override;
  void validate(const std::string& section) const override;
};

/// Per grid layer (bottom to top): at least `fraction` of its cells are occupied (a floor).
std::vector<bool> floorLayers(const OccupancyGrid& grid, double fraction);

/// Maps data coordinates of one plot to pixels (x right, y up).
struct PlotFrame {
  cv::Rect area;                                      ///< [px] plot area inside the image
  double x_min = 0, x_max = 1, y_min = 0, y_max = 1;  ///< data range shown in `area`
  cv::Point2d toPixel(double x, double y) const;
};

/// A rendered figure and the frames of its plots (for checks and overlays).
struct Figure {
  cv::Mat image;                  ///< CV_8UC3, BGR
  std::vector<PlotFrame> frames;  ///< top-down: 1 frame (metres); time plots: phi_p, psi, distance
};

/// Top-down view: obstacles coloured by the height of their top (per grid column, floor layers
/// skipped; colour bar in metres), via-points G1.., the target and chaser paths, line-of-sight
/// stamps every los_stamp_period_s, occlusion spots (target positions of samples whose line of
/// sight is blocked), start markers, axes in metres, legend and `title`. `grid` may be null
/// (no obstacles drawn). Throws std::invalid_argument if there is nothing to draw.
Figure renderTopDownFigure(const RunRecord& run, const OccupancyGrid* grid,
                           const FigureOptions& opt, const std::string& title);

/// Three stacked panels over t [s]: phi(x_p) (target clearance in the visibility field),
/// psi(x_c; x_p) and |x_c - aim|, with occlusion intervals shaded red and out-of-FOV intervals
/// grey. Throws std::invalid_argument for a run without samples.
Figure renderTimePlots(const RunRecord& run, const FigureOptions& opt, const std::string& title);

/// Top-down slice of an online map at height `z`: the layer of cells holding z, free cells
/// white, occupied dark, unknown grey; with `run` (may be null) its target and chaser paths and,
/// when it has depth scans, every 10th sensor position. Throws std::invalid_argument for an empty
/// grid or z outside it.
Figure renderKnownSpaceFigure(const OccupancyGrid& known, double z, const RunRecord* run,
                              const FigureOptions& opt, const std::string& title);

/// Encodes `image` as PNG and writes it atomically; throws std::runtime_error on failure.
void writePng(const std::string& path, const cv::Mat& image);

}  // namespace cinechaser
