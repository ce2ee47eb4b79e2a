// The perceptually ordered colour scale the 2D and 3D views share (turbo-like: 0 dark blue,
// 0.5 green, 1 dark red), as RGB bytes: the 3D view's geometry is computed here without Qt GUI.
#pragma once

namespace gw::document {

// t in [0, 1] (clamped; NaN is 0) -> rgb[0..2].
void scaleRgb(double t, unsigned char rgb[3]);

}  // namespace gw::document
