# expect: 2:17: error: schema_version: 2 is out of range (expected an integer in [1, 1])
schema_version: 2
