# test/rostest/scenario.test: the node's ~scenario_file (model actions and a fault from model time 0).
schema_version: 1
name: node_scenario
seed: 3
actions:
  - {at_s: 0.2, speed_rpm: 600}
  - {at_s: 0.5, fault: heartbeat_stop, for_s: 0.3}
