# One window of the live comparison (comparison_node): a measured accelerometer channel against
# the simulator's virtual accelerometer over the same number of cam cycles, in the angle domain
# (README, "Comparing with a measurement": the definitions of every metric).
std_msgs/Header header          # stamp: wall-clock time the window was evaluated
string channel                  # e.g. "in_2"
string measured_source          # topic
string simulated_source         # topic
string alignment                # how the measured cam angle was found
bool aligned_by_correlation     # true: no measured cam reference, phase by correlation
bool partial                    # true: the measured window had gaps (gaps field)
uint32 gaps                     # gaps in the measured window
uint32 measured_cycles          # whole cam cycles averaged
uint32 simulated_cycles
float64 measured_scatter        # cycle-to-cycle scatter of the measured average [-]
float64 mean_speed_rpm          # measured, cam [r/min]
float64 pearson_r
float64 nrmse
float64 peak_to_peak_ratio
float64 sprague_geers_magnitude
float64 sprague_geers_phase
float64 sprague_geers_comprehensive
float64 shift_deg               # cam angle; positive: the simulation lags
float64 measured_peak_hz        # largest Welch PSD peak of the measured window (20 Hz .. 5 kHz)
float64 simulated_peak_hz       # the simulated peak matched to it within 3 %; NaN if none
float64 measured_peak_coherence # coherence of the measured cycles with the simulation at that peak's order [0..1]; NaN if not defined
string verdict                  # good | fair | poor (README)
