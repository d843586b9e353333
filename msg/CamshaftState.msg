# Camshaft bending and angular vibration at every FE node. Empty arrays from a model
# without a flexible shaft (the kinematic model).
std_msgs/Header header
float64 model_time             # [s]
float64[] node_position        # node positions along the axis from the input end [m]
float64[] deflection_y         # bending deflection in plane y [m] (tappet-axis reference plane)
float64[] deflection_z         # bending deflection in plane z [m]
float64[] angular_deviation    # node angle minus the rigid input angle [rad]
