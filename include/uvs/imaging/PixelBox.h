#pragma once
/// \file PixelBox.h
/// A rectangle of whole pixels, in ViSP's pixel convention (column u, row v; the pixel's centre at integers).

#include <algorithm>

namespace uvs::imaging {

/// The pixels u0..u1 x v0..v1, bounds included; empty when u1 < u0 or v1 < v0.
struct PixelBox {
  int u0 = 0, v0 = 0, u1 = -1, v1 = -1;
  bool empty() const { return u1 < u0 || v1 < v0; }
  PixelBox intersection(const PixelBox& b) const {
    return {std::max(u0, b.u0), std::max(v0, b.v0), std::min(u1, b.u1), std::min(v1, b.v1)};
  }
  long area() const { return empty() ? 0 : long(u1 - u0 + 1) * long(v1 - v0 + 1); }
};

}  // namespace uvs::imaging
