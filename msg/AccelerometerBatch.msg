# A batch of consecutive samples of one accelerometer channel at a fixed rate (the virtual
# accelerometer). Sample k of this batch is at header.stamp + k / sample_rate and carries the
# global index first_sample_index + k: a jump in the index between batches is a gap.
std_msgs/Header header       # stamp of the first sample in the batch
uint64 first_sample_index    # global index of samples[0] since the start of the run
float64 sample_rate          # [Hz]
string channel               # graph name of the element, e.g. "in_2"
string unit                  # unit of samples, "m/s^2"
string measurement_point     # where and along which axis, e.g. "valve, along the valve axis"
float32[] samples
