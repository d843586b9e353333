# expect: 2:1: error: expected a map of keys, found a list
- schema_version
- 1
