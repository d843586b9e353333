// Cam phasing from the firing order: the one place per-cam phases come from.
//
// Convention (DESIGN.md): cam angle is measured at the input end, positive in the direction
// of rotation, zero at cylinder 1's firing TDC; a four-stroke engine with n cylinders fires
// every 2 pi / n of cam angle, in the order given (1-3-4-2: cylinders 1, 3, 4, 2 at 0, 90,
// 180, 270 deg).
#pragma once

#include "valvetrain_hil/model/engine_parameters.h"

namespace valvetrain_hil::model {

/// Wraps an angle to [0, 2 pi).
double wrap_angle(double angle_rad);

/// Cam angle of the cylinder's firing TDC; throws std::invalid_argument if the cylinder is not
/// in the firing order.
double firing_tdc_cam_angle(const Phasing& phasing, int cylinder);

/// Cam angle at which the lobe centre of `cam` passes its tappet axis, in [0, 2 pi).
double lobe_centre_cam_angle(const Phasing& phasing, const CamParameters& cam);

}  // namespace valvetrain_hil::model
