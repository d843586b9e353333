# Camshaft state at the input (drive) end. REP 103 units.
std_msgs/Header header   # stamp: wall-clock time of this model instant (see SimulationMetadata)
float64 model_time       # model time [s] since the start of the run
float64 angle            # cam angle at the input end [rad], [0, 2 pi), 0 at cylinder 1 firing TDC
float64 speed            # cam speed at the input end [rad/s], positive in the direction of rotation
float64 drive_torque     # torque the drive applies at the input end [N m]
