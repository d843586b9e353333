# A bench integration test in one file (README, "Scenario files"): a speed ramp and three
# injected output faults for the bench controller to notice. Times are model time [s]; at_cycle
# counts cam revolutions since the start. `valvetrain run CONFIG --can vcan0 --scenario THIS`.
schema_version: 1
name: ramp_with_faults
seed: 7
end_s: 2.4
actions:
  - {at_s: 0.0, speed_rpm: 600}
  - {at_s: 0.3, ramp_to_rpm: 900, ramp_rpm_per_s: 400}
  # The heartbeat (vt_status) stops for 0.4 s: a controller with a 300 ms timeout must alarm.
  - {at_s: 0.5, fault: heartbeat_stop, for_s: 0.4}
  # The cam state's CRC is corrupted on every frame for 50 ms.
  - {at_s: 1.2, fault: bad_crc, frame: vt_cam_state, for_s: 0.05}
  # The cam state's alive counter freezes for 50 ms (CRC valid).
  - {at_s: 1.6, fault: freeze_counter, frame: vt_cam_state, for_s: 0.05}
  - {at_cycle: 25, oil_temperature_C: 110}
