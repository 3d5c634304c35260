#pragma once
/// \file Plot.h
/// Headless PNG figures (MathGL): line plots in panels, image-plane plots
/// with the image border, log scales, marker lines.

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace uvs::report {

struct Curve {
  std::vector<double> x, y;
  std::string label;  ///< legend entry; empty for none
  /// MathGL style: colour letter, line ('-' solid, '|' dashed, ':' dotted, ' ' none),
  /// width digit, marker ('o', '+', 'x', 's', 'd', `#o` filled). Empty: automatic.
  std::string style;
};

/// One set of axes.
struct Axes {
  std::string title, xlabel, ylabel;
  std::vector<Curve> curves;
  bool log_y = false;
  /// Image plane: v grows downwards and the rectangle [0, image_width] x
  /// [0, image_height] is drawn; the range covers it and the data.
  bool image_frame = false;
  double image_width = 0.0, image_height = 0.0;
  std::optional<std::array<double, 4>> range;  ///< xmin, xmax, ymin, ymax; automatic if absent
  std::vector<double> vertical_lines;          ///< e.g. an event iteration
  bool legend = true;
  int legend_corner = 1;  ///< MathGL corner: 0 bottom left, 1 bottom right, 2 top left, 3 top right
};

struct Figure {
  int width_px = 1100, height_px = 800;
  int columns = 1;  ///< panels are laid out row-major in this many columns
  std::vector<Axes> panels;
};

/// A 3D scene: curves (paths, point sets) and spheres (obstacles).
struct Curve3 {
  std::vector<double> x, y, z;
  std::string label;
  std::string style;  ///< as Curve::style
};
struct Sphere {
  double x, y, z, radius;
  std::string colour = "r";
};
struct Scene3 {
  std::string title, xlabel = "x", ylabel = "y", zlabel = "z";
  std::vector<Curve3> curves;
  std::vector<Sphere> spheres;
  double elevation_deg = 25.0, azimuth_deg = 35.0;  ///< view direction
  int width_px = 1000, height_px = 850;
};
void savePng(const Scene3& scene, const std::filesystem::path& file);

/// Axes for curves against one variable.
Axes lineAxes(std::string title, std::string xlabel, std::string ylabel, bool log_y = false);
/// Axes of an image plane: u, v in pixels, v downwards, the width x height border drawn, no legend.
Axes imageAxes(std::string title, double width, double height);
/// A figure of one panel, as a PNG (900 x 600 unless told).
void savePng(const Axes& single, const std::filesystem::path& file, int width_px = 900, int height_px = 600);

/// Renders the figure to a PNG file. \throws std::runtime_error if it cannot be written.
void savePng(const Figure& figure, const std::filesystem::path& file);

}  // namespace uvs::report
