#include <cinechaser/core/CameraModel.h>
#include <cinechaser/io/AtomicFile.h>
#include <cinechaser/report/Figures.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <cinechaser/io/TextFormat.h>

namespace cinechaser {

void FigureOptions::loadFromConfigFile(const mrpt::config::CConfigFileBase& c,
                                       const std::string& s) {
  MRPT_LOAD_CONFIG_VAR(pixels_per_metre, double, c, s);
  MRPT_LOAD_CONFIG_VAR(max_map_px, int, c, s);
  MRPT_LOAD_CONFIG_VAR(los_stamp_period_s, double, c, s);
  MRPT_LOAD_CONFIG_VAR(skip_floor_layers, bool, c, s);
  MRPT_LOAD_CONFIG_VAR(floor_layer_fraction, double, c, s);
  MRPT_LOAD_CONFIG_VAR(plot_width_px, int, c, s);
  MRPT_LOAD_CONFIG_VAR(panel_height_px, int, c, s);
  MRPT_LOAD_CONFIG_VAR(desired_distance_m, double, c, s);
}

void FigureOptions::saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const {
  MRPT_SAVE_CONFIG_VAR_COMMENT(pixels_per_metre, "[px/m] scale of the top-down view");
  MRPT_SAVE_CONFIG_VAR_COMMENT(max_map_px, "[px] cap on the top-down plot's larger side");
  MRPT_SAVE_CONFIG_VAR_COMMENT(los_stamp_period_s, "[s] period of the line-of-sight stamps");
  MRPT_SAVE_CONFIG_VAR_COMMENT(skip_floor_layers,
                               "ignore grid layers that are almost fully occupied");
  MRPT_SAVE_CONFIG_VAR_COMMENT(floor_layer_fraction,
                               "[-] occupied fraction from which a layer is floor");
  MRPT_SAVE_CONFIG_VAR_COMMENT(plot_width_px, "[px] width of the time plots");
  MRPT_SAVE_CONFIG_VAR_COMMENT(panel_height_px, "[px] height of each time-plot panel");
  MRPT_SAVE_CONFIG_VAR_COMMENT(desired_distance_m,
                               "[m] d_des drawn in the distance panel (0: none)");
}

void FigureOptions::validate(const std::string& s) const {
  requireOption(std::isfinite(pixels_per_metre) && pixels_per_metre > 0, s, "pixels_per_metre",
                pixels_per_metre, "must be > 0");
  requireOption(max_map_px >= 100 && max_map_px <= 20000, s, "max_map_px", max_map_px,
                "must be in [100, 20000]");
  requireOption(std::isfinite(los_stamp_period_s) && los_stamp_period_s > 0, s,
                "los_stamp_period_s", los_stamp_period_s, "must be > 0");
  requireOption(floor_layer_fraction > 0 && floor_layer_fraction <= 1, s, "floor_layer_fraction",
                floor_layer_fraction, "must be in (0, 1]");
  requireOption(plot_width_px >= 300 && plot_width_px <= 20000, s, "plot_width_px", plot_width_px,
                "must be in [300, 20000]");
  requireOption(panel_height_px >= 100 && panel_height_px <= 5000, s, "panel_height_px",
                panel_height_px, "must be in [100, 5000]");
  requireOption(std::isfinite(desired_distance_m) && desired_distance_m >= 0, s,
                "desired_distance_m", desired_distance_m, "must be >= 0");
}

std::vector<bool> floorLayers(const OccupancyGrid& grid, double fraction) {
  const auto& g = grid.geometry();
  std::vector<bool> floor(g.nz, false);
  for (int k = 0; k < g.nz; ++k) {
    std::size_t n = 0;
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) n += grid.occupied(i, j, k);
    floor[k] = n >= fraction * g.nx * g.ny;
  }
  return floor;
}

cv::Point2d PlotFrame::toPixel(double x, double y) const {
  const double u = area.x + (x - x_min) / (x_max - x_min) * area.width;
  const double v = area.y + area.height - (y - y_min) / (y_max - y_min) * area.height;
  return {u, v};
}

namespace {

const cv::Scalar kWhite(255, 255, 255), kBlack(0, 0, 0), kAxisGrey(90, 90, 90),
    kGridGrey(225, 225, 225);
const cv::Scalar kTargetColour(40, 40, 215);     // red (BGR)
const cv::Scalar kChaserColour(150, 60, 0);      // dark blue
const cv::Scalar kLosColour(130, 130, 130);      // grey
const cv::Scalar kOcclusionColour(200, 0, 200);  // magenta
const cv::Scalar kViaColour(0, 0, 0);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kFontScale = 0.5, kTitleScale = 0.7;

cv::Point px(const cv::Point2d& p) {
  return {static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))};
}

void text(cv::Mat& img, const std::string& s, cv::Point org, double scale = kFontScale,
          const cv::Scalar& colour = kBlack, int thickness = 1) {
  cv::putText(img, s, org, kFont, scale, colour, thickness, cv::LINE_AA);
}

cv::Size textSize(const std::string& s, double scale = kFontScale, int thickness = 1) {
  int base = 0;
  return cv::getTextSize(s, kFont, scale, thickness, &base);
}

/// Ticks at a 1/2/5 x 10^k step giving about `target` intervals over [lo, hi].
std::vector<double> niceTicks(double lo, double hi, int target, double* step_out) {
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  const double step = (norm < 1.5 ? 1 : norm < 3 ? 2 : norm < 7 ? 5 : 10) * mag;
  std::vector<double> t;
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step; v += step)
    t.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
  *step_out = step;
  return t;
}

std::string tickLabel(double v, double step) {
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  return textformat::formatFixed(v, decimals);
}

/// Frame, grid lines, ticks and tick labels of a plot; `x_label`/`y_label` may be empty.
void drawAxes(cv::Mat& img, const PlotFrame& f, const std::string& x_label,
              const std::string& y_label, bool grid_lines, bool x_tick_labels = true) {
  double sx = 1, sy = 1;
  const auto xt = niceTicks(f.x_min, f.x_max, std::max(2, f.area.width / 110), &sx);
  const auto yt = niceTicks(f.y_min, f.y_max, std::max(2, f.area.height / 60), &sy);
  const int bottom = f.area.y + f.area.height, left = f.area.x;
  for (const double x : xt) {
    const int u = px(f.toPixel(x, f.y_min)).x;
    if (grid_lines) cv::line(img, {u, f.area.y}, {u, bottom}, kGridGrey, 1);
    cv::line(img, {u, bottom}, {u, bottom + 5}, kAxisGrey, 1);
    if (x_tick_labels) {
      const std::string s = tickLabel(x, sx);
      text(img, s, {u - textSize(s).width / 2, bottom + 20});
    }
  }
  for (const double y : yt) {
    const int v = px(f.toPixel(f.x_min, y)).y;
    if (grid_lines) cv::line(img, {left, v}, {left + f.area.width, v}, kGridGrey, 1);
    cv::line(img, {left - 5, v}, {left, v}, kAxisGrey, 1);
    const std::string s = tickLabel(y, sy);
    text(img, s, {left - 9 - textSize(s).width, v + 5});
  }
  cv::rectangle(img, f.area, kAxisGrey, 1);
  if (!x_label.empty())
    text(img, x_label, {left + f.area.width / 2 - textSize(x_label).width / 2, bottom + 42});
  if (!y_label.empty()) {
    // Rotated label: draw horizontally on a patch, rotate, paste left of the tick labels.
    const cv::Size ts = textSize(y_label);
    cv::Mat patch(ts.height + 10, ts.width + 4, CV_8UC3, kWhite);
    text(patch, y_label, {2, ts.height + 3});
    cv::Mat rot;
    cv::rotate(patch, rot, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int x0 = std::max(0, left - 58 - rot.cols);
    const int y0 = std::clamp(f.area.y + f.area.height / 2 - rot.rows / 2, 0,
                              std::max(0, img.rows - rot.rows));
    if (x0 + rot.cols <= img.cols && y0 + rot.rows <= img.rows)
      rot.copyTo(img(cv::Rect(x0, y0, rot.cols, rot.rows)));
  }
}

/// 256-entry colour map for obstacle heights: viridis, lightened so paths stay visible.
cv::Mat heightLut() {
  cv::Mat grey(1, 256, CV_8UC1);
  for (int i = 0; i < 256; ++i) grey.at<uchar>(0, i) = static_cast<uchar>(i);
  cv::Mat lut;
  cv::applyColorMap(grey, lut, cv::COLORMAP_VIRIDIS);
  cv::addWeighted(lut, 0.7, cv::Mat(lut.size(), lut.type(), kWhite), 0.3, 0, lut);
  return lut;
}

cv::Vec3b heightColour(const cv::Mat& lut, double h, double lo, double hi) {
  const double a = std::clamp((h - lo) / (hi - lo), 0.0, 1.0);
  return lut.at<cv::Vec3b>(0, static_cast<int>(std::lround(a * 255)));
}

/// [m] top of the highest occupied (non-floor) cell per column (row-major ny x nx, NaN: none).
std::vector<double> columnTops(const OccupancyGrid& grid, const FigureOptions& opt) {
  const auto& g = grid.geometry();
  const std::vector<bool> floor = opt.skip_floor_layers
                                      ? floorLayers(grid, opt.floor_layer_fraction)
                                      : std::vector<bool>(g.nz, false);
  std::vector<double> tops(static_cast<std::size_t>(g.nx) * g.ny,
                           std::numeric_limits<double>::quiet_NaN());
  for (int j = 0; j < g.ny; ++j) {
    for (int i = 0; i < g.nx; ++i) {
      for (int k = g.nz - 1; k >= 0; --k) {
        if (!floor[k] && grid.occupied(i, j, k)) {
          tops[static_cast<std::size_t>(j) * g.nx + i] = g.min.z + (k + 1) * g.resolution;
          break;
        }
      }
    }
  }
  return tops;
}

void drawPolyline(cv::Mat& img, const PlotFrame& f, const std::vector<cv::Point2d>& pts,
                  const cv::Scalar& colour, int thickness) {
  std::vector<cv::Point> p;
  p.reserve(pts.size());
  for (const auto& q : pts) p.push_back(px(f.toPixel(q.x, q.y)));
  if (p.size() >= 2) cv::polylines(img, p, false, colour, thickness, cv::LINE_AA);
}

void legendLine(cv::Mat& img, cv::Point at, const cv::Scalar& colour, int thickness,
                const std::string& label) {
  cv::line(img, at, at + cv::Point(28, 0), colour, thickness, cv::LINE_AA);
  text(img, label, at + cv::Point(36, 5));
}

void legendMarker(cv::Mat& img, cv::Point at, const std::string& label,
                  const std::function<void(cv::Mat&, cv::Point)>& draw) {
  draw(img, at + cv::Point(14, 0));
  text(img, label, at + cv::Point(36, 5));
}

/// A top-down figure: `f` maps [x0, x1] × [y0, y1] at `ppm` pixels per metre into a plot area
/// with margins for the axes and title, and `legend_px` to its right for the legend; the image
/// is white and at least `min_height` pixels tall.
Figure mapFigure(PlotFrame& f, double x0, double y0, double x1, double y1, double ppm,
                 int legend_px, int min_height) {
  f.x_min = x0;
  f.x_max = x1;
  f.y_min = y0;
  f.y_max = y1;
  const int w = std::max(50, static_cast<int>(std::lround((x1 - x0) * ppm)));
  const int h = std::max(50, static_cast<int>(std::lround((y1 - y0) * ppm)));
  constexpr int kLeft = 80, kTop = 50, kBottom = 60;
  f.area = cv::Rect(kLeft, kTop, w, h);
  Figure fig;
  fig.image =
      cv::Mat(std::max(h + kTop + kBottom, min_height), w + kLeft + legend_px, CV_8UC3, kWhite);
  return fig;
}

void drawDiamond(cv::Mat& img, cv::Point c, int r, const cv::Scalar& colour) {
  std::vector<cv::Point> d = {c + cv::Point(0, -r), c + cv::Point(r, 0), c + cv::Point(0, r),
                              c + cv::Point(-r, 0)};
  cv::fillConvexPoly(img, d, colour, cv::LINE_AA);
}

}  // namespace

Figure renderTopDownFigure(const RunRecord& run, const OccupancyGrid* grid,
                           const FigureOptions& opt, const std::string& title) {
  opt.validate("figures");
  // Data range: the grid's footprint and everything drawn.
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  auto include = [&](double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
  };
  for (const auto& s : run.samples) {
    include(s.target.x, s.target.y);
    include(s.chaser.x, s.chaser.y);
  }
  for (const auto& g : run.via_points) include(g.x, g.y);
  const bool have_grid = grid != nullptr && !grid->geometry().empty();
  if (!std::isfinite(x0) && !have_grid)
    throw std::invalid_argument("renderTopDownFigure: no samples, via-points or grid to draw");
  if (std::isfinite(x0)) {  // a margin around the paths
    x0 -= 1;
    y0 -= 1;
    x1 += 1;
    y1 += 1;
  }
  if (have_grid) {
    const auto& g = grid->geometry();
    include(g.min.x, g.min.y);
    include(g.max().x, g.max().y);
  }
  const double span = std::max(x1 - x0, y1 - y0);
  const double ppm = std::min(opt.pixels_per_metre, opt.max_map_px / std::max(span, 1e-6));

  PlotFrame f;
  Figure fig = mapFigure(f, x0, y0, x1, y1, ppm, 300, 430);
  cv::Mat& img = fig.image;

  // Obstacles coloured by height: a one-pixel-per-cell image resized into the grid's footprint.
  const cv::Mat lut = heightLut();
  double h_lo = 0, h_hi = 1;
  bool any_obstacle = false;
  if (have_grid) {
    const auto& g = grid->geometry();
    const auto tops = columnTops(*grid, opt);
    h_lo = std::numeric_limits<double>::infinity();
    h_hi = -h_lo;
    for (const double t : tops) {
      if (std::isnan(t)) continue;
      h_lo = std::min(h_lo, t);
      h_hi = std::max(h_hi, t);
      any_obstacle = true;
    }
    if (any_obstacle) {
      h_lo = std::min(h_lo, g.min.z);  // colours run from the grid's bottom
      if (h_hi - h_lo < 1e-6) h_hi = h_lo + 1;
      cv::Mat cells(g.ny, g.nx, CV_8UC3, kWhite), mask(g.ny, g.nx, CV_8UC1, cv::Scalar(0));
      for (int j = 0; j < g.ny; ++j) {
        for (int i = 0; i < g.nx; ++i) {
          const double t = tops[static_cast<std::size_t>(j) * g.nx + i];
          if (std::isnan(t)) continue;
          cells.at<cv::Vec3b>(g.ny - 1 - j, i) =
              heightColour(lut, t, h_lo, h_hi);  // image rows go down
          mask.at<uchar>(g.ny - 1 - j, i) = 255;
        }
      }
      const cv::Point a = px(f.toPixel(g.min.x, g.max().y)), b = px(f.toPixel(g.max().x, g.min.y));
      const cv::Rect dst = cv::Rect(a, b) & f.area;
      if (dst.area() > 0) {
        cv::Mat big, big_mask;
        cv::resize(cells, big, cv::Size(b.x - a.x, b.y - a.y), 0, 0, cv::INTER_NEAREST);
        cv::resize(mask, big_mask, big.size(), 0, 0, cv::INTER_NEAREST);
        const cv::Rect src(dst.x - a.x, dst.y - a.y, dst.width, dst.height);
        big(src).copyTo(img(dst), big_mask(src));
      }
    }
  }
  drawAxes(img, f, "x [m]", "y [m]", false);

  // Line-of-sight stamps every los_stamp_period_s: chaser -> aim.
  double next_stamp = run.samples.empty() ? 0 : run.samples.front().t;
  for (const auto& s : run.samples) {
    if (s.t + 1e-9 < next_stamp) continue;
    next_stamp += opt.los_stamp_period_s;
    const cv::Point c = px(f.toPixel(s.chaser.x, s.chaser.y)), t = px(f.toPixel(s.aim.x, s.aim.y));
    cv::line(img, c, t, s.line_of_sight_free ? kLosColour : kOcclusionColour, 1, cv::LINE_AA);
    cv::circle(img, c, 3, kChaserColour, cv::FILLED, cv::LINE_AA);
    cv::circle(img, t, 3, kTargetColour, cv::FILLED, cv::LINE_AA);
  }
  std::vector<cv::Point2d> target, chaser;
  for (const auto& s : run.samples) {
    target.emplace_back(s.target.x, s.target.y);
    chaser.emplace_back(s.chaser.x, s.chaser.y);
  }
  drawPolyline(img, f, target, kTargetColour, 2);
  drawPolyline(img, f, chaser, kChaserColour, 2);
  for (const auto& s : run.samples) {  // occlusion spots on the target path
    if (!s.line_of_sight_free)
      cv::circle(img, px(f.toPixel(s.target.x, s.target.y)), 4, kOcclusionColour, 1, cv::LINE_AA);
  }
  if (!run.samples.empty()) {
    const auto& s0 = run.samples.front();
    cv::drawMarker(img, px(f.toPixel(s0.target.x, s0.target.y)), kTargetColour, cv::MARKER_SQUARE,
                   12, 2);
    cv::drawMarker(img, px(f.toPixel(s0.chaser.x, s0.chaser.y)), kChaserColour, cv::MARKER_SQUARE,
                   12, 2);
  }
  for (std::size_t i = 0; i < run.via_points.size(); ++i) {
    const cv::Point p = px(f.toPixel(run.via_points[i].x, run.via_points[i].y));
    drawDiamond(img, p, 7, kViaColour);
    text(img, "G" + std::to_string(i + 1), p + cv::Point(9, -7), kFontScale, kViaColour, 1);
  }

  // Title, legend and colour bar to the right of the plot.
  text(img, title, {f.area.x, 30}, kTitleScale, kBlack, 2);
  const int lx = f.area.br().x + 30;
  int ly = f.area.y + 10;
  legendLine(img, {lx, ly}, kTargetColour, 2, "target path");
  legendLine(img, {lx, ly += 24}, kChaserColour, 2, "chaser path");
  legendLine(img, {lx, ly += 24}, kLosColour, 1,
             "line of sight (every " + textformat::formatDouble(opt.los_stamp_period_s) + " s)");
  legendLine(img, {lx, ly += 24}, kOcclusionColour, 1, "blocked line of sight");
  legendMarker(img, {lx, ly += 24}, "occluded target", [](cv::Mat& m, cv::Point c) {
    cv::circle(m, c, 4, kOcclusionColour, 1, cv::LINE_AA);
  });
  legendMarker(img, {lx, ly += 24}, "via-point G1..",
               [](cv::Mat& m, cv::Point c) { drawDiamond(m, c, 7, kViaColour); });
  legendMarker(img, {lx, ly += 24}, "start", [](cv::Mat& m, cv::Point c) {
    cv::drawMarker(m, c, kAxisGrey, cv::MARKER_SQUARE, 12, 2);
  });
  if (any_obstacle) {
    ly += 40;
    text(img, "obstacle top [m]", {lx, ly});
    const cv::Rect bar(lx, ly + 12, 22, std::max(120, std::min(260, img.rows - ly - 40)));
    for (int r = 0; r < bar.height; ++r) {
      const double hh = h_hi - (h_hi - h_lo) * r / (bar.height - 1);
      cv::line(img, {bar.x, bar.y + r}, {bar.x + bar.width - 1, bar.y + r},
               cv::Scalar(heightColour(lut, hh, h_lo, h_hi)), 1);
    }
    cv::rectangle(img, bar, kAxisGrey, 1);
    double step = 1;
    for (const double t : niceTicks(h_lo, h_hi, 5, &step)) {
      const int v =
          bar.y + static_cast<int>(std::lround((h_hi - t) / (h_hi - h_lo) * (bar.height - 1)));
      cv::line(img, {bar.x + bar.width, v}, {bar.x + bar.width + 5, v}, kAxisGrey, 1);
      text(img, tickLabel(t, step), {bar.x + bar.width + 9, v + 5});
    }
  }
  fig.frames.push_back(f);
  return fig;
}

Figure renderKnownSpaceFigure(const OccupancyGrid& known, double z, const RunRecord* run,
                              const FigureOptions& opt, const std::string& title) {
  constexpr std::size_t kScanMarkerStride = 10;  // every 10th scan position is marked
  opt.validate("figures");
  const GridGeometry& g = known.geometry();
  const int k = g.cellIndex(z, g.min.z);
  if (g.empty() || k < 0 || k >= g.nz) {
    std::ostringstream os;
    os << "renderKnownSpaceFigure: z = " << z << " m is outside the grid's heights " << g.min.z
       << " .. " << g.max().z << " m (" << g.nx << "x" << g.ny << "x" << g.nz << " cells)";
    throw std::invalid_argument(os.str());
  }
  const double x0 = g.min.x, y0 = g.min.y, x1 = g.max().x, y1 = g.max().y;
  const double ppm =
      std::min(opt.pixels_per_metre, opt.max_map_px / std::max(std::max(x1 - x0, y1 - y0), 1e-6));
  PlotFrame f;
  Figure fig = mapFigure(f, x0, y0, x1, y1, ppm, 260, 260);
  cv::Mat& img = fig.image;
  const cv::Vec3b free_c(255, 255, 255), occupied_c(50, 50, 50), unknown_c(185, 185, 185);
  cv::Mat cells(g.ny, g.nx, CV_8UC3);
  std::size_t counts[3] = {0, 0, 0};
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const auto c = known.cell(i, j, k);
      ++counts[c];
      cells.at<cv::Vec3b>(g.ny - 1 - j, i) = c == OccupancyGrid::kFree       ? free_c
                                             : c == OccupancyGrid::kOccupied ? occupied_c
                                                                             : unknown_c;
    }
  cv::Mat big;
  cv::resize(cells, big, f.area.size(), 0, 0, cv::INTER_NEAREST);
  big.copyTo(img(f.area));
  drawAxes(img, f, "x [m]", "y [m]", false);
  if (run) {
    std::vector<cv::Point2d> target, chaser;
    for (const auto& s : run->samples) {
      target.emplace_back(s.target.x, s.target.y);
      chaser.emplace_back(s.chaser.x, s.chaser.y);
    }
    for (std::size_t n = 0; n < run->scans.size(); n += kScanMarkerStride)
      cv::circle(img, px(f.toPixel(run->scans[n].origin.x, run->scans[n].origin.y)), 3,
                 kOcclusionColour, cv::FILLED, cv::LINE_AA);
    drawPolyline(img, f, target, kTargetColour, 2);
    drawPolyline(img, f, chaser, kChaserColour, 2);
  }
  text(img, title, {f.area.x, 30}, kTitleScale, kBlack, 2);
  const int lx = f.area.br().x + 30;
  int ly = f.area.y + 10;
  const double n = static_cast<double>(g.nx) * g.ny;
  const auto swatch = [&](const cv::Vec3b& c, const std::string& label, std::size_t count) {
    cv::rectangle(img, cv::Rect(lx, ly - 8, 22, 14), cv::Scalar(c), cv::FILLED);
    cv::rectangle(img, cv::Rect(lx, ly - 8, 22, 14), kAxisGrey, 1);
    text(img, label + " " + textformat::formatFixed(100.0 * count / n, 1) + " %",
         {lx + 30, ly + 4});
    ly += 24;
  };
  swatch(free_c, "free", counts[OccupancyGrid::kFree]);
  swatch(occupied_c, "occupied", counts[OccupancyGrid::kOccupied]);
  swatch(unknown_c, "unknown", counts[OccupancyGrid::kUnknown]);
  if (run) {
    legendLine(img, {lx, ly}, kTargetColour, 2, "target path");
    legendLine(img, {lx, ly += 24}, kChaserColour, 2, "chaser path");
    if (!run->scans.empty())
      legendMarker(img, {lx, ly += 24}, "every 10th depth scan", [](cv::Mat& m, cv::Point c) {
        cv::circle(m, c, 3, kOcclusionColour, cv::FILLED, cv::LINE_AA);
      });
    ly += 24;
  }
  text(img, "slice z = " + textformat::formatFixed(g.min.z + (k + 0.5) * g.resolution, 2) + " m",
       {lx, ly + 10});
  fig.frames.push_back(f);
  return fig;
}

Figure renderTimePlots(const RunRecord& run, const FigureOptions& opt, const std::string& title) {
  opt.validate("figures");
  const auto& S = run.samples;
  if (S.empty())
    throw std::invalid_argument("renderTimePlots: run '" + run.name + "' has no samples");
  struct Series {
    std::string label;
    std::vector<double> v;
    cv::Scalar colour;
  };
  std::vector<Series> panels = {{"phi(x_p) [m]", {}, cv::Scalar(30, 120, 30)},
                                {"psi(x_c; x_p) [m]", {}, cv::Scalar(150, 60, 0)},
                                {"|x_c - x_p| [m]", {}, cv::Scalar(40, 40, 40)},
                                {"framing error [deg]", {}, cv::Scalar(0, 90, 200)},
                                {"view rate [deg/s]", {}, cv::Scalar(140, 0, 140)}};
  for (std::size_t i = 0; i < S.size(); ++i) {
    const RunSample& s = S[i];
    panels[0].v.push_back(s.phi_target);
    panels[1].v.push_back(s.psi);
    panels[2].v.push_back((s.chaser - s.aim).norm());
    panels[3].v.push_back(s.framing_error * 180 / M_PI);
    const double dt = i > 0 ? s.t - S[i - 1].t : 0.0;
    panels[4].v.push_back(dt > 0 ? angleBetween(opticalAxis(s.yaw, s.pitch),
                                                opticalAxis(S[i - 1].yaw, S[i - 1].pitch)) *
                                       180 / M_PI / dt
                                 : std::numeric_limits<double>::quiet_NaN());
  }
  const double t0 = S.front().t, t1 = S.size() > 1 && S.back().t > t0 ? S.back().t : t0 + 1;
  constexpr int kLeft = 110, kRight = 30, kTop = 60, kGap = 14, kBottom = 60;
  const int pw = opt.plot_width_px - kLeft - kRight, ph = opt.panel_height_px;
  Figure fig;
  const int n = static_cast<int>(panels.size());
  fig.image = cv::Mat(kTop + n * ph + (n - 1) * kGap + kBottom, opt.plot_width_px, CV_8UC3, kWhite);
  cv::Mat& img = fig.image;
  text(img, title, {kLeft, 28}, kTitleScale, kBlack, 2);
  const std::string note =
      "shaded: red = line of sight blocked, grey = target outside the field of view";
  text(img, note, {kLeft, 50}, 0.45, kAxisGrey);

  for (std::size_t p = 0; p < panels.size(); ++p) {
    PlotFrame f;
    f.area = cv::Rect(kLeft, kTop + static_cast<int>(p) * (ph + kGap), pw, ph);
    f.x_min = t0;
    f.x_max = t1;
    double lo = 0, hi = 0;
    for (const double v : panels[p].v) {
      if (!std::isfinite(v)) continue;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    if (p == 2 && opt.desired_distance_m > 0) hi = std::max(hi, opt.desired_distance_m);
    if (hi - lo < 1e-6) hi = lo + 1;
    f.y_min = lo;
    f.y_max = hi + 0.08 * (hi - lo);
    // Shaded intervals: sample i stands for [t_i, t_{i+1}].
    for (std::size_t i = 0; i < S.size(); ++i) {
      if (S[i].line_of_sight_free && S[i].in_fov) continue;
      const double ta = S[i].t, tb = i + 1 < S.size() ? S[i + 1].t : S[i].t;
      const int ua = px(f.toPixel(ta, 0)).x, ub = std::max(ua + 1, px(f.toPixel(tb, 0)).x);
      const cv::Scalar shade =
          !S[i].line_of_sight_free ? cv::Scalar(200, 200, 255) : cv::Scalar(225, 225, 225);
      cv::rectangle(img, cv::Rect(cv::Point(ua, f.area.y), cv::Point(ub, f.area.y + f.area.height)),
                    shade, cv::FILLED);
    }
    const bool last = p + 1 == panels.size();  // shared t axis: labels on the bottom panel only
    drawAxes(img, f, last ? "t [s]" : "", panels[p].label, true, last);
    if (f.y_min < 0) {
      const int v0 = px(f.toPixel(t0, 0)).y;
      cv::line(img, {f.area.x, v0}, {f.area.x + f.area.width, v0}, kAxisGrey, 1);
    }
    if (p == 2 && opt.desired_distance_m > 0) {  // dashed d_des
      const int v = px(f.toPixel(t0, opt.desired_distance_m)).y;
      for (int u = f.area.x; u < f.area.x + f.area.width; u += 12)
        cv::line(img, {u, v}, {std::min(u + 6, f.area.x + f.area.width), v}, kTargetColour, 1);
      text(img, "d_des", {f.area.x + 6, v - 6}, 0.45, kTargetColour);
    }
    std::vector<cv::Point2d> pts;
    for (std::size_t i = 0; i < S.size(); ++i) {
      if (std::isfinite(panels[p].v[i])) pts.emplace_back(S[i].t, panels[p].v[i]);
    }
    cv::Mat roi = img(f.area);  // clip the curve to the plot area
    PlotFrame local = f;
    local.area.x = 0;
    local.area.y = 0;
    drawPolyline(roi, local, pts, panels[p].colour, 2);
    fig.frames.push_back(f);
  }
  return fig;
}

void writePng(const std::string& path, const cv::Mat& image) {
  if (image.empty()) throw std::invalid_argument("writePng: empty image for '" + path + "'");
  std::vector<uchar> buf;
  if (!cv::imencode(".png", image, buf))
    throw std::runtime_error("cannot encode PNG for '" + path + "'");
  writeFileAtomic(path, std::string(buf.begin(), buf.end()));
}

}  // namespace cinechaser
