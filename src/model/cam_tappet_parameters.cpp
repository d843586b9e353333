#include "valvetrain_hil/model/cam_tappet_parameters.h"

#include "valvetrain_hil/model/ehl_line_contact.h"
#include "valvetrain_hil/model/lubricant.h"

namespace valvetrain_hil::model {

CamTappetParameters cam_tappet_parameters(const EngineParameters& e, const CamParameters& cam,
                                          const ContactLaw& law) {
  CamTappetParameters p;
  p.law = law;
  p.base_circle_radius_m = cam.base_circle_radius_m;
  p.length_m = cam.width_m;
  p.reduced_modulus_Pa = reduced_modulus(e.surfaces.cam_youngs_modulus_Pa, e.surfaces.cam_poisson_ratio,
                                         e.surfaces.tappet_youngs_modulus_Pa, e.surfaces.tappet_poisson_ratio);
  p.viscosity_Pa_s = viscosity_at(e.lubricant, e.lubricant.temperature_K);
  p.pressure_viscosity_1_Pa = e.lubricant.pressure_viscosity_1_Pa;
  p.film_material_term = dowson_higginson_material_term(p.pressure_viscosity_1_Pa, p.reduced_modulus_Pa);
  p.limiting_shear_stress_Pa = e.lubricant.limiting_shear_stress_Pa;
  p.roughness_m = e.surfaces.composite_roughness_m;
  p.boundary_friction = e.surfaces.boundary_friction_coefficient;
  p.eta_beta_sigma = e.surfaces.asperity_eta_beta_sigma;
  p.sigma_over_beta = e.surfaces.asperity_sigma_over_beta;
  return p;
}

}  // namespace valvetrain_hil::model
