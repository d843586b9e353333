# expect: 2:17: error: schema_version: 'one' is not an integer in [1, 1]
schema_version: one
