# One cam-tappet contact at one instant. NaN where the model has no value (see
# SimulationMetadata.fields_not_modelled).
string name                  # cam / element display name, e.g. "In.2"
float64 normal_force         # normal force between cam and tappet [N], >= 0
float64 friction_force       # friction force on the cam across the tappet axis [N]
float64 cam_torque           # torque of the contact on the cam, resisting rotation [N m]
float64 film_thickness       # EHL film thickness [m]; NaN while the contact is unloaded
float64 entraining_velocity  # mean entraining velocity u_m [m/s]
float64 contact_offset       # offset e of the contact point from the tappet axis [m]
float64 lift_kinematic       # cam lift at the current cam angle [m]
float64 tappet_displacement  # tappet displacement along its axis [m]
