// uvs.imaging in Python: a target found in a photo (chessboard, dot grid, AprilTag board), each feature with its id and its
// point on the target, and two detections matched by id (the pixels the main job takes).
#include <string>
#include <tuple>
#include <utility>
#include <vector>
#include <variant>

#include "bindings.h"
#include "uvs/camera/CentralCamera.h"
#include "uvs/common/Error.h"
#include "uvs/imaging/Targets.h"

namespace uvs::python {

namespace {

// A grey image from a path, or from a 2-D uint8 array (copied into ViSP's image).
vpImage<unsigned char> imageOf(const py::object& image) {
  if (py::isinstance<py::str>(image)) return imaging::readGrayImage(image.cast<std::string>());
  const auto a = py::array_t<unsigned char, py::array::c_style | py::array::forcecast>::ensure(image);
  if (!a || a.ndim() != 2)
    throw common::InputError("image: a path, or a grey image as a 2-D uint8 array (rows, columns)");
  vpImage<unsigned char> I(static_cast<unsigned>(a.shape(0)), static_cast<unsigned>(a.shape(1)));
  std::copy(a.data(), a.data() + a.size(), I.bitmap);
  return I;
}

py::object detectionOrNone(const common::Result<imaging::TargetDetection>& d) {
  if (!d.ok()) return py::none();
  return py::cast(*d);
}

}  // namespace

void bindImaging(py::module_& m) {
  py::class_<imaging::TargetDetection>(m, "TargetDetection", "A target's features found in one image.")
      .def_property_readonly("pixels", [](const imaging::TargetDetection& d) { return rows2(d.pixels); }, "(N, 2) pixels")
      .def_property_readonly("target_points", [](const imaging::TargetDetection& d) { return RowsX3(d.target_points.transpose()); },
                             "(N, 3) points in the target's frame (metres)")
      .def_readonly("ids", &imaging::TargetDetection::ids, "each feature's id (row * columns + column)");
  py::class_<imaging::MatchedFeatures>(m, "MatchedFeatures", "The features two detections share, in the same order.")
      .def_property_readonly("first", [](const imaging::MatchedFeatures& f) { return rows2(f.first); })
      .def_property_readonly("second", [](const imaging::MatchedFeatures& f) { return rows2(f.second); })
      .def_property_readonly("target_points", [](const imaging::MatchedFeatures& f) { return RowsX3(f.target_points.transpose()); })
      .def_readonly("ids", &imaging::MatchedFeatures::ids);
  m.def(
      "detect_chessboard",
      [](const py::object& image, int columns, int rows, double square_m) {
        try {
          return detectionOrNone(imaging::detectChessboard(imageOf(image), {columns, rows, square_m}));
        } catch (const std::invalid_argument& e) {
          throw common::InputError(e.what());
        }
      },
      py::arg("image"), py::arg("columns"), py::arg("rows"), py::arg("square_m"),
      R"doc(The chessboard of columns x rows inner corners (squares of square_m metres) in a photo (a path or a
2-D uint8 array): a TargetDetection, or None when the board is not seen whole. ValueError for a bad target
or an unreadable file.)doc");
  m.def(
      "detect_dot_grid",
      [](const py::object& image, int columns, int rows, double spacing_m, bool light_dots) {
        try {
          return detectionOrNone(imaging::detectDotGrid(imageOf(image), {columns, rows, spacing_m, light_dots}));
        } catch (const std::invalid_argument& e) {
          throw common::InputError(e.what());
        }
      },
      py::arg("image"), py::arg("columns"), py::arg("rows"), py::arg("spacing_m"), py::arg("light_dots") = false,
      "The symmetric dot grid in a photo: a TargetDetection, or None when it is not seen whole.");
  m.def(
      "detect_april_tags",
      [](const py::object& image, const std::vector<std::tuple<int, double, std::pair<double, double>>>& tags) {
        imaging::AprilTagBoard board;
        for (const auto& [id, size, centre] : tags)
          board.tags.push_back({id, size, Eigen::Vector2d(centre.first, centre.second)});
        try {
          return detectionOrNone(imaging::detectAprilTags(imageOf(image), board));
        } catch (const std::invalid_argument& e) {
          throw common::InputError(e.what());
        }
      },
      py::arg("image"), py::arg("tags"),
      R"doc(The AprilTags (family 36h11) of a board on one plane in a photo (a path or a 2-D uint8 array). tags:
(id, size_m, (centre_x_m, centre_y_m)) for each tag, its black square's side and centre on the board (x right,
y down as printed). A TargetDetection of every found tag's four corners (corner c: 0 top-left, 1 top-right,
2 bottom-right, 3 bottom-left as printed; id 4 * tag id + c), or None when fewer than two of the tags are
found. ValueError for a bad board (fewer than 2 tags, an id outside 0..586 or repeated, a size <= 0).)doc");
  m.def(
      "numbered_like",
      [](const camera::CentralCamera& cam, const imaging::TargetDetection& reference, const imaging::TargetDetection& other) {
        const auto r = imaging::numberedLike(cam, reference, other);
        if (!r.ok()) throw common::InputError(r.status().message);
        return *r;
      },
      py::arg("camera"), py::arg("reference"), py::arg("other"),
      "other's features numbered like reference's (the grid's symmetry resolved by the two views' resected poses)");
  m.def(
      "match_by_id",
      [](const imaging::TargetDetection& a, const imaging::TargetDetection& b, int min_common) {
        const auto r = imaging::matchById(a, b, min_common);
        if (!r.ok()) throw common::InputError(r.status().message);
        return *r;
      },
      py::arg("first"), py::arg("second"), py::arg("min_common") = 4,
      "The features of two detections with the same id (ValueError when fewer than min_common are shared).");
}

}  // namespace uvs::python
