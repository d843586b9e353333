# The simulator node's state, 10 Hz (and on every change of mode or degraded flag).
std_msgs/Header header
string mode                    # realtime, fast, paused
bool degraded                  # the bench should not trust the outputs (README, "Running on a bench")
string degraded_reason         # none, backlog beyond the limit, consecutive deadline misses, solver error
uint64 deadline_misses         # ticks whose compute ran past the next deadline, since start
uint32 consecutive_misses
float64 backlog_s              # model time behind the wall clock
uint64 solver_errors
string last_error
string speed_source            # parameter, topic, service, can, scenario: the most recent command
float64 commanded_speed_rad_s  # camshaft input speed in force (before the ramp)
float64 model_speed_rad_s      # the model's camshaft input speed now
bool live_speed                # false: this model ignores speed commands (reference model)
float64 oil_temperature_K      # live oil temperature in force (0: the configured one)
string config_file             # the engine file the model was built from (changes on reload)
string can_interface           # empty: no CAN
bool can_degraded              # CAN outputs not to be trusted: the interface is unavailable or the bench speed is lost
string can_state               # off, open, unavailable: <reason>, bench speed lost
uint64 can_frames_sent
uint64 can_frames_taken        # can/interface "memory": frames its far end has taken (make soak)
uint64 can_backpressure        # sends refused by a full transmit queue (counted, not fatal)
uint64 can_bad_frames          # bench frames with a bad CRC, counter or length (ignored)
string phase_lock              # off, locking, locked, lost (~can/phase_lock; README, "Phase lock to the bench")
float64 phase_error_rad        # bench angle minus model angle at the same instant
uint64 phase_reindexes         # bench angle jumps taken as an encoder re-index
string scenario_file           # the scenario running (~scenario_file, ~run_scenario); empty: none
uint64 fault_events            # injected output faults' starts and ends so far (the node's log has each)
bool faults_active             # an injected output fault is active now
uint64 ring_drops              # samples the publisher thread could not take in time
float64 model_time_s
float64 real_time_factor       # model time over wall time since start
