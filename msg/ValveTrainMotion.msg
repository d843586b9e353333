# Motion and forces of one valve-train element at one instant.
string name                  # element display name, e.g. "Ex.1"
float64 valve_lift           # valve displacement off its seat [m]
float64 valve_velocity       # [m/s]
float64 valve_acceleration   # [m/s^2]
float64 pushrod_force        # axial pushrod force, compressive positive [N]
float64 spring_force         # valve spring force on the retainer [N]
float64 seat_force           # valve seat force on the valve [N], 0 off the seat
