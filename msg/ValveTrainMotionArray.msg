# All active valve-train elements at one instant.
std_msgs/Header header
float64 model_time           # [s]
ValveTrainMotion[] elements
