# Provenance of a run: published latched by the node and written once into every bag.
std_msgs/Header header
string package_version
string git_revision          # project revision that produced the data ("-dirty" if modified)
string config_file           # engine description that was loaded
string config_sha256         # SHA-256 of its bytes
string engine_name
string model                 # "kinematic", "reference" or "realtime"
string model_description
string integrator            # solver name, "none" for the closed-form kinematic model
float64 relative_tolerance   # 0 where not applicable
float64 absolute_tolerance   # 0 where not applicable
float64 sample_rate          # internal sample grid [Hz]
float64 model_time_origin    # wall-clock (stamp) time of model time 0 [s since the epoch]
string[] element_names       # display names of the active elements, "In.2"
string[] element_graph_names # the same as graph names, "in_2"
string[] fields_not_modelled # outputs this model leaves NaN
string[] notes                # settings that differ from their documented defaults, e.g. a CAN rate unlike the DBC's
