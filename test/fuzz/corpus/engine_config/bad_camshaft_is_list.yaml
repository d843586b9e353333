# expect: 4:1: error: camshaft: expected a map of keys, found a list
schema_version: 1
camshaft:
- 1
