# All active cam-tappet contacts at one instant.
std_msgs/Header header
float64 model_time           # [s]
CamContact[] contacts
