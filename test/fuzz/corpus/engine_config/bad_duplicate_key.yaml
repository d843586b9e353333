# expect: 5:1: error: engine: duplicate key
schema_version: 1
engine:
  name: a
engine:
  name: b
